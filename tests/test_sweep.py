"""``taskqp sweep``: the same trials on every back-end, resume, errors, replay, bad input."""

from __future__ import annotations

import importlib.util
import json
import os
import shlex
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib.figure
import numpy as np
import pytest

from taskqp import sweep
from taskqp.cli import EXIT_ERROR, main
from taskqp.exceptions import InvalidInput
from taskqp.sims.scenario import SUBTASKS
from taskqp.sweep import COLUMNS, TIMING_COLUMNS, SweepConfig, Trial

# known planes, the three sub-tasks together, 1 s: about 1.5 s a trial
KINEMATIC = SweepConfig(
    "shelf",
    trials=3,
    calib_trans=(0.0, 0.05),
    calib_rot=(0.0, 5.0),
    seed=7,
    kinematic=True,
    duration=1.0,
    together=True,
)


def _exit_code(argv: Sequence[str]) -> int:
    """The exit code of ``taskqp argv``, whether argparse or the command gives it."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def _untimed(rows: Sequence[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in rows]


def _strict_json(path: Path) -> Any:
    def refuse(constant: str) -> None:
        raise ValueError(f"{path.name} holds {constant}")

    return json.loads(path.read_text(), parse_constant=refuse)


@pytest.fixture(scope="module")
def in_process(tmp_path_factory: pytest.TempPathFactory) -> sweep.SweepResult:
    """The kinematic sweep with one worker (in this process)."""
    out = tmp_path_factory.mktemp("one")
    return sweep.run_sweep(KINEMATIC, out, workers=1, progress=False)


def test_draws_depend_on_seed_and_index_only() -> None:
    """A trial's parameters depend on the seed and its number: more trials begin the same."""
    three = sweep.draw_trials(KINEMATIC)
    five = sweep.draw_trials(SweepConfig(**{**KINEMATIC.__dict__, "trials": 5}))
    assert five[:3] == three
    other = sweep.draw_trials(SweepConfig(**{**KINEMATIC.__dict__, "seed": 8}))
    assert other[0] != three[0]
    for trial in five:
        assert 0.0 <= trial.calib_trans <= 0.05 and 0.0 <= trial.calib_rot <= 5.0


def test_one_worker_writes_rows_summary_and_plots(in_process: sweep.SweepResult) -> None:
    """Every trial has a row of every column; summary.json is strict JSON; the plots exist."""
    out = in_process.files[0].parent
    assert [int(r["trial"]) for r in in_process.rows] == [0, 1, 2]
    assert in_process.ran == [0, 1, 2] and in_process.errors == []
    for row in in_process.rows:
        assert tuple(row) == COLUMNS and row["status"] == "ok"
        assert row["verdict"] in ("passed", "failed")
        assert float(row["err_shelf_m"]) < 0.01 and row["lost_at_end"] == row["frames"] == ""
        assert all(row[f"clearance_{c}_m"] for c in sweep.PAIR_CATEGORIES)
    assert sweep.SUBTASK_NAMES == SUBTASKS
    assert _untimed(sweep._read_rows(out / "trials.csv")) == _untimed(in_process.rows)
    summary = _strict_json(out / "summary.json")
    assert summary["trials"] == summary["ok"] == 3 and summary["errors"] == 0
    assert summary["success_rate"] == summary["passed"] / 3
    assert summary["settings"]["calib_trans"] == "0.0:0.05"
    assert summary["worst"][0]["command"].startswith("taskqp run shelf --calib-trans ")
    assert sum(map(sum, summary["success_by_bin"]["trials"])) == 3
    for png in ("success.png", "final_errors.png"):
        assert (out / png).stat().st_size > 5_000


def test_pool_gives_the_rows_of_one_worker(in_process: sweep.SweepResult, tmp_path: Path) -> None:
    """Two worker processes give the same rows as one (timing columns aside)."""
    pooled = sweep.run_sweep(KINEMATIC, tmp_path, workers=2, progress=False)
    assert _untimed(pooled.rows) == _untimed(in_process.rows)


def _require_ray() -> None:
    """Skip without ray, except where ``CI=true``: there the cluster extra is installed."""
    if importlib.util.find_spec("ray") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("ray is not importable where CI=true: expected the cluster extra")
        pytest.skip("ray is not installed (the cluster extra: pip install -e '.[cluster]')")


def test_ray_gives_the_rows_of_the_pool(in_process: sweep.SweepResult, tmp_path: Path) -> None:
    """A local Ray of two CPUs gives the same rows as the process pool and one worker."""
    _require_ray()
    on_ray = sweep.run_sweep(KINEMATIC, tmp_path, workers=2, backend="ray", progress=False)
    assert _untimed(on_ray.rows) == _untimed(in_process.rows)
    backend = on_ray.summary["backend"]
    assert backend["name"] == "ray" and backend["ray_startup_s"] > 0


def _fake_row(config: SweepConfig, trial: Trial) -> dict[str, str]:
    """A passed trial's row, without running it."""
    row = dict.fromkeys(COLUMNS, "")
    return row | {
        "trial": str(trial.index),
        "calib_trans_m": repr(trial.calib_trans),
        "calib_rot_deg": repr(trial.calib_rot),
        "seed": str(trial.seed),
        "status": "ok",
        "verdict": "passed",
        **{f"err_{n}_m": "0.0001" for n in ("shelf", "wall1", "wall2")},
        "wall_s": "0.0",
        "command": trial.command(config),
    }


def test_resume_runs_only_the_trials_not_written(tmp_path: Path) -> None:
    """Interrupted after two trials, the same sweep runs the other two and only those.

    With other settings, it refuses and names the difference.
    """
    config = SweepConfig("shelf", trials=4, kinematic=True, duration=1.0)
    calls: list[int] = []

    def interrupted(config: SweepConfig, trial: Trial) -> dict[str, str]:
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(trial.index)
        return _fake_row(config, trial)

    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(config, tmp_path, workers=1, progress=False, runner=interrupted)
    assert [r["trial"] for r in sweep._read_rows(tmp_path / "trials.csv")] == ["0", "1"]

    def counted(config: SweepConfig, trial: Trial) -> dict[str, str]:
        calls.append(trial.index)
        return _fake_row(config, trial)

    result = sweep.run_sweep(config, tmp_path, workers=1, progress=False, runner=counted)
    assert calls == [0, 1, 2, 3] and result.ran == [2, 3]
    assert [r["trial"] for r in result.rows] == ["0", "1", "2", "3"]
    again = sweep.run_sweep(config, tmp_path, workers=1, progress=False, runner=counted)
    assert calls == [0, 1, 2, 3] and again.ran == [] and len(again.rows) == 4
    more = SweepConfig("shelf", trials=5, kinematic=True, duration=1.0)
    assert sweep.run_sweep(more, tmp_path, workers=1, progress=False, runner=counted).ran == [4]

    other = SweepConfig("shelf", trials=5, kinematic=True, duration=2.0)
    with pytest.raises(InvalidInput, match=r"other settings \(duration 1\.0 there, 2\.0 here\)"):
        sweep.run_sweep(other, tmp_path, workers=1, progress=False, runner=counted)
    fewer = SweepConfig("shelf", trials=3, kinematic=True, duration=1.0)
    with pytest.raises(InvalidInput, match=r"holds trial 3: expected --trials > 3"):
        sweep.run_sweep(fewer, tmp_path, workers=1, progress=False, runner=counted)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_trial_that_raises_is_recorded_and_the_others_run(
    workers: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The trial's row holds the exception and its traceback; the other trials still run.

    A trial recorded with an error runs again when the sweep is resumed.
    """
    from taskqp.sims import kinematic, record

    config = SweepConfig(**{**KINEMATIC.__dict__, "duration": 0.5})
    doomed = sweep.draw_trials(config)[1].seed
    run = kinematic.run_kinematic

    def failing(cfg: kinematic.KinematicConfig, **kwargs: Any) -> record.KinematicResult:
        if cfg.seed == doomed:
            raise RuntimeError("boom")
        return run(cfg, **kwargs)

    monkeypatch.setattr(kinematic, "run_kinematic", failing)  # forked workers inherit it
    drawn: dict[str, Any] = {}  # each figure the sweep saves, by file name
    save = matplotlib.figure.Figure.savefig

    def keep(figure: matplotlib.figure.Figure, path: Any, *args: Any, **kwargs: Any) -> None:
        drawn[Path(path).name] = figure
        save(figure, path, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    result = sweep.run_sweep(config, tmp_path, workers=workers, progress=False)
    assert result.errors == [1]
    assert [r["status"] for r in result.rows] == ["ok", "error", "ok"]
    row = result.rows[1]
    assert row["error"] == "RuntimeError: boom" and row["verdict"] == ""
    assert "Traceback (most recent call last)" in row["traceback"]
    assert "in failing" in row["traceback"] and row["traceback"].endswith("RuntimeError: boom\n")
    assert result.summary["errors"] == 1 and result.summary["ok"] == 2
    assert result.summary["trials_with_errors"][0]["trial"] == 1
    (axes, *_) = drawn["success.png"].axes  # the raised trial marked where it was drawn
    assert axes.get_title().endswith(", 1 more raised (×)")
    (marks,) = [line for line in axes.get_lines() if line.get_marker() == "x"]
    drawn_at = sweep.draw_trials(config)[1]
    assert marks.get_xdata().tolist() == [drawn_at.calib_rot]
    assert marks.get_ydata().tolist() == pytest.approx([drawn_at.calib_trans * 100.0])
    monkeypatch.setattr(kinematic, "run_kinematic", run)
    resumed = sweep.run_sweep(config, tmp_path, workers=1, progress=False)
    assert resumed.ran == [1] and resumed.errors == []


def test_exit_code_is_one_when_a_trial_raises(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``taskqp sweep`` exits 1 if a trial raised, and names it on standard error.

    Without ``--quiet``, it draws no progress bar where standard error is not a terminal.
    """
    from taskqp.sims import kinematic, record

    def failing(cfg: kinematic.KinematicConfig, **kwargs: Any) -> record.KinematicResult:
        raise RuntimeError("boom")

    monkeypatch.setattr(kinematic, "run_kinematic", failing)
    argv = ["sweep", "shelf", "--kinematic", "--trials", "2", "--workers", "1"]
    assert _exit_code([*argv, "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "error: trial 1: RuntimeError: boom" in err
    assert "\r" not in err  # no progress bar where standard error is no terminal


def test_replay_command_reproduces_a_sensor_trial(tmp_path: Path) -> None:
    """The command listed with a trial, run alone, ends with that trial's final errors."""
    config = SweepConfig(
        "shelf", trials=1, seed=3, duration=1.0, together=True, calib_trans=(0.02, 0.08)
    )
    (row,) = sweep.run_sweep(config, tmp_path / "sweep", workers=1, progress=False).rows
    assert row["status"] == "ok" and row["frames"] == "31"
    argv = shlex.split(row["command"])
    assert argv[:2] == ["taskqp", "run"]
    out = tmp_path / "replay"
    assert _exit_code([*argv[1:], "--out", str(out), "--no-plots", "--quiet"]) in (0, 1)
    summary = _strict_json(out / "summary.json")
    for name, task in summary["subtasks"].items():
        error = np.max(np.abs(np.array(task["final_distances_m"]) - task["target_m"]))
        assert repr(float(error)) == row[f"err_{name}_m"]
    assert summary["verdict"]["passed"] is (row["verdict"] == "passed")


@pytest.mark.parametrize(
    ("option", "value", "expected"),
    [
        ("--calib-trans", "0.1:0", "expected LOW:HIGH with 0 <= LOW <= HIGH, got 0.1:0"),
        ("--calib-rot", "five", "expected LOW:HIGH (e.g. 0:0.10), got 'five'"),
        ("--trials", "0", "argument --trials: expected a positive integer, got 0"),
        ("--workers", "-2", "argument --workers: expected a positive integer, got -2"),
        ("--backend", "dask", "argument --backend: invalid choice: 'dask' (choose from"),
    ],
)
def test_bad_arguments_name_what_was_expected(
    option: str, value: str, expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Each bad value exits 2 with a message naming the expected value."""
    assert _exit_code(["sweep", "shelf", option, value]) == EXIT_ERROR
    assert expected in capsys.readouterr().err


def test_bad_settings_are_refused_before_any_trial(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A calibration range beyond recovery, or --address without Ray, exits 2 first."""
    argv = ["sweep", "shelf", "--trials", "1", "--quiet", "--out", str(tmp_path / "a")]
    assert _exit_code([*argv, "--calib-trans", "0:0.2"]) == EXIT_ERROR
    err = capsys.readouterr().err
    assert "expected errors the sensor can recover; the largest, 20 cm / 10 deg is beyond" in err
    assert "translation 20 cm >= 12.5 cm" in err
    assert _exit_code([*argv, "--address", "auto"]) == EXIT_ERROR
    assert "address: expected backend 'ray' with an address, got 'local'" in capsys.readouterr().err
    assert not (tmp_path / "a" / "trials.csv").exists()
    with pytest.raises(InvalidInput, match="trials: expected a positive integer"):
        SweepConfig(trials=0)


def test_command_resumes_and_refuses_other_settings(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A failed verdict exits 0; the same command again runs nothing; other settings exit 2."""
    argv = ["sweep", "shelf", "--kinematic", "--trials", "1", "--workers", "1", "--quiet"]
    argv += ["--out", str(tmp_path)]
    assert _exit_code([*argv, "--duration", "0.2"]) == 0  # 0.2 s: its verdict fails
    assert "0 passed, 1 failed their verdict, 0 errors" in capsys.readouterr().out
    assert _exit_code([*argv, "--duration", "0.2"]) == 0
    assert "1 trials (0 run now)" in capsys.readouterr().out
    assert _exit_code([*argv, "--duration", "0.3"]) == EXIT_ERROR
    assert "holds a sweep of other settings (duration 0.2 there, 0.3 here)" in (
        capsys.readouterr().err
    )


def test_another_arm_is_swept_and_replayed_as_taskqp_run_runs_it(tmp_path: Path) -> None:
    """``robot="iiwa14"``: each trial runs on it, and its command says ``--robot iiwa14``."""
    import dataclasses

    from taskqp import ToolNotSupported

    config = dataclasses.replace(KINEMATIC, robot="iiwa14", trials=1)
    trial = sweep.draw_trials(config)[0]
    assert trial.argv(config)[trial.argv(config).index("--robot") + 1] == "iiwa14"
    assert sweep.trial_config(config, trial).robot == "iiwa14"
    assert "--robot" not in trial.argv(KINEMATIC)  # the default arm: as before
    row = sweep.run_sweep(config, tmp_path, workers=1, progress=False).rows[0]
    assert row["status"] == "ok" and "--robot iiwa14" in row["command"]
    with pytest.raises(ToolNotSupported, match="talos"):
        SweepConfig(robot="talos")
