"""The taskqp command: help, demo output and files, error exit codes."""

from __future__ import annotations

import json
import multiprocessing
from collections.abc import Sequence
from pathlib import Path

import pytest

from taskqp.cli import EXIT_ERROR, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_PASSED, main


def _strict_json(path: Path) -> dict:
    """The file's JSON, refusing NaN and infinities (as strict parsers do)."""

    def refuse(constant: str) -> None:
        raise ValueError(f"{path.name} holds {constant}, which is not JSON")

    data: dict = json.loads(path.read_text(), parse_constant=refuse)
    return data


def _exit_code(argv: Sequence[str]) -> int:
    """The exit code of ``taskqp argv``, whether argparse or the command gives it."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def test_help_lists_commands(capsys: pytest.CaptureFixture[str]) -> None:
    """``taskqp --help`` names the demo and the other commands."""
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for command in ("demo", "solvers", "robots"):
        assert command in out


def test_demo_prints_distances_and_writes_results(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The demo (sensor in the loop) prints the final distances, writes a summary and plots.

    It converges: its verdict passes and it exits 0.
    """
    code = main(["demo", "--quiet", "--out", str(tmp_path)])
    assert code == EXIT_PASSED
    out = capsys.readouterr().out
    assert "shelf" in out and "wall1" in out and "wall2" in out
    assert "\nverdict: passed\n" in out and "nan" not in out
    summary = _strict_json(tmp_path / "summary.json")
    assert summary["verdict"]["passed"] is True and summary["verdict"]["failed"] == []
    assert summary["verdict"]["checks"]["planes_held"]["passed"] is True
    for name, target in (("shelf", 0.01), ("wall1", 0.02), ("wall2", 0.07)):
        task = summary["subtasks"][name]
        assert task["target_m"] == target
        assert task["max_abs_error_mm"] < 0.5
    for png in ("distances.png", "part_path.png", "joints.png"):
        assert (tmp_path / png).stat().st_size > 10_000
    assert summary["source"].startswith("depth sensor")
    assert summary["depth_frames"] == pytest.approx(181, abs=2)


def test_run_kinematic_and_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``taskqp run`` takes the scenario and the options; --kinematic uses known planes."""
    args = ["run", "redundancy", "--kinematic", "--quiet", "--no-plots", "--out", str(tmp_path)]
    assert main(args) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["source"].startswith("known planes")
    assert "redundancy" in capsys.readouterr().out


def test_sensor_options_reach_the_loop(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """--pipeline, --resolution and --no-predict set the sensor loop's configuration."""
    import taskqp.sims.sensing as sensing

    seen = []
    real = sensing.run_sensing

    def spy(config: sensing.SensingConfig, progress: object = None) -> sensing.SensingResult:
        seen.append(config)
        return real(config)

    monkeypatch.setattr(sensing, "run_sensing", spy)
    args = ["run", "shelf", "--noise", "none", "--resolution", "40x30", "--duration", "0.1"]
    args += ["--no-predict", "--pipeline", "parallel", "--quiet", "--no-plots"]
    # 0.1 s: walls 1 and 2 never start, so each run ends and fails its verdict (exit 1)
    assert main([*args, "--out", str(tmp_path)]) == EXIT_FAILED
    (config,) = seen
    assert not config.predict_planes and config.pipeline == "parallel"
    assert config.resolution == (40, 30)
    assert main([*args[:-5], "--quiet", "--no-plots", "--out", str(tmp_path)]) == EXIT_FAILED
    assert seen[-1].predict_planes and seen[-1].pipeline == "sequential"
    capsys.readouterr()


def test_bad_argument_exits_with_the_named_error(capsys: pytest.CaptureFixture[str]) -> None:
    """A negative duration ends with exit code 2 and the parameter's name."""
    assert _exit_code(["demo", "--duration", "-1", "--quiet", "--no-plots"]) == EXIT_ERROR
    assert "duration" in capsys.readouterr().err


def test_solvers_lists_backends(capsys: pytest.CaptureFixture[str]) -> None:
    """``taskqp solvers`` lists DAQP's native mode for hqp and numpy for the projector."""
    assert main(["solvers"]) == 0
    out = capsys.readouterr().out
    assert "daqp_native" in out and "numpy" in out


def test_short_run_fails_its_verdict_and_writes_strict_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A run too short for the walls to start exits 1, says why, and writes no NaN.

    The shelf's motion after wall 1 starts and the walls' convergence times do not apply:
    they are null, and the table says so instead of printing a number.
    """
    args = ["run", "shelf", "--kinematic", "--duration", "0.5", "--quiet", "--no-plots"]
    assert main([*args, "--out", str(tmp_path)]) == EXIT_FAILED
    out = capsys.readouterr().out
    assert "verdict: FAILED (converged)" in out
    assert "not started by the end (0.5 s): wall1 (at 2 s), wall2 (at 4 s)" in out
    assert "shelf moved" not in out and "wall 1 not started (at 2 s)" in out
    assert "nan" not in out.lower()
    summary = _strict_json(tmp_path / "summary.json")
    assert summary["verdict"]["failed"] == ["converged"]
    assert summary["shelf_motion_after_wall1_activation_mm"] is None
    for name in ("wall1", "wall2"):
        task = summary["subtasks"][name]
        assert task["started"] is False and task["convergence_time_s"] is None
    shelf = summary["subtasks"]["shelf"]
    assert shelf["started"] is True and shelf["convergence_time_s"] is None  # not yet in


def test_calibration_beyond_recovery_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """1 m / 90° (beyond what the tracker can match) exits 2 at once, naming the bound."""
    out_dir = tmp_path / "results"
    args = ["demo", "--calib-trans", "1", "--calib-rot", "90", "--quiet", "--out", str(out_dir)]
    assert main(args) == EXIT_ERROR
    captured = capsys.readouterr()
    assert "rotation 90 deg >= 40 deg" in captured.err
    assert "translation 100 cm >= 12.5 cm" in captured.err
    assert "--force runs it anyway" in captured.err
    assert captured.out == "" and not out_dir.exists()  # the run never started


def test_forced_calibration_beyond_recovery_fails_its_verdict(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """With --force at 1 m / 90° the approach pose is in collision: exit 2, naming the pair."""
    args = ["demo", "--calib-trans", "1", "--calib-rot", "90", "--force", "--quiet"]
    args += ["--noise", "none", "--resolution", "40x30", "--duration", "0.3", "--no-plots"]
    assert main([*args, "--out", str(tmp_path / "results")]) == EXIT_ERROR
    captured = capsys.readouterr()
    assert "approach pose in collision: link5_capsule0 and gripper_box0" in captured.err
    assert not (tmp_path / "results" / "summary.json").exists()  # the run never started


@pytest.mark.parametrize("blocker", ["file above", "file at"])
def test_unwritable_out_fails_before_the_run(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    blocker: str,
) -> None:
    """An --out that cannot be written exits 2 with its reason, before the run starts."""
    import taskqp.sims.kinematic as kinematic

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("the run started")

    monkeypatch.setattr(kinematic, "run_kinematic", never)
    (tmp_path / "file").write_text("in the way\n")
    out = tmp_path / "file" / "results" if blocker == "file above" else tmp_path / "file"
    assert main(["run", "shelf", "--kinematic", "--quiet", "--out", str(out)]) == EXIT_ERROR
    captured = capsys.readouterr()
    assert f"taskqp: error: out: cannot write results to '{out}'" in captured.err
    assert "Traceback" not in captured.err and captured.out == ""


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--seed", "-1"], "argument --seed: expected a non-negative integer, got -1"),
        (["--seed", "1.5"], "argument --seed: expected a non-negative integer, got '1.5'"),
        (["--resolution", "80.5x60"], "argument --resolution: expected WxH in pixels"),
        (["--resolution", "80x60x3"], "argument --resolution: expected WxH in pixels"),
        (["--resolution=-80x60"], "argument --resolution: expected WxH in pixels"),
        (["--resolution", "0x0"], "from 1×1 up to 320×240, got (0, 0)"),
        (["--resolution", "400x300"], "from 1×1 up to 320×240, got (400, 300)"),
        (["--duration", "1e9"], "argument --duration: expected seconds in (0, 600]"),
        (["--duration", "nan"], "argument --duration: expected seconds in (0, 600]"),
        (["--duration", "0"], "argument --duration: expected seconds in (0, 600]"),
        (["--calib-rot", "-5"], "calib_rot: expected a finite number >= 0, got -5.0"),
        (["--dropout", "2"], "dropout: expected a finite number in [0, 1), got 2.0"),
    ],
)
def test_bad_values_exit_2_with_a_named_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], fragment: str
) -> None:
    """Bad run options end with exit code 2 and the option's name, never a traceback."""
    args = ["demo", *argv, "--quiet", "--no-plots", "--out", str(tmp_path / "out")]
    assert _exit_code(args) == EXIT_ERROR
    captured = capsys.readouterr()
    assert fragment in captured.err
    assert "Traceback" not in captured.err and captured.out == ""
    assert not (tmp_path / "out").exists()


def _interrupt_on_second_report(monkeypatch: pytest.MonkeyPatch) -> None:
    """The progress line is drawn once, then the next report raises KeyboardInterrupt."""
    import taskqp.sims.kinematic as kinematic

    real = kinematic.print_progress
    calls = []

    def progress(t: float, duration: float) -> None:
        calls.append(t)
        if len(calls) > 1:
            raise KeyboardInterrupt
        real(t, duration)

    monkeypatch.setattr(kinematic, "print_progress", progress)


@pytest.mark.parametrize("loop", ["kinematic", "sensor, parallel"])
def test_ctrl_c_stops_cleanly(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    loop: str,
) -> None:
    """Ctrl-C mid-run exits 130 and says so on a line of its own: no traceback, no files.

    In the parallel pipeline the perception worker is stopped too.
    """
    _interrupt_on_second_report(monkeypatch)
    args = ["run", "shelf", "--duration", "1.5", "--no-plots", "--out", str(tmp_path)]
    if loop == "kinematic":
        args.append("--kinematic")
    else:
        args += ["--noise", "none", "--resolution", "40x30", "--pipeline", "parallel"]
    assert main(args) == EXIT_INTERRUPTED
    captured = capsys.readouterr()
    assert captured.err.startswith("\r  [")  # the progress line was drawn, then left
    assert captured.err.endswith("\ntaskqp: interrupted\n")
    assert "Traceback" not in captured.err
    assert not (tmp_path / "summary.json").exists()
    assert multiprocessing.active_children() == []
