"""The taskqp command: help, demo output and files, error exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from taskqp.cli import EXIT_FAILED, main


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
    """The demo (sensor in the loop) prints the final distances, writes a summary and plots."""
    code = main(["demo", "--quiet", "--out", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "shelf" in out and "wall1" in out and "wall2" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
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
    assert main(["demo", "--duration", "-1", "--quiet", "--no-plots"]) == 2
    assert "duration" in capsys.readouterr().err


def test_solvers_lists_backends(capsys: pytest.CaptureFixture[str]) -> None:
    """``taskqp solvers`` lists DAQP's native mode for hqp and numpy for the projector."""
    assert main(["solvers"]) == 0
    out = capsys.readouterr().out
    assert "daqp_native" in out and "numpy" in out
