"""The taskqp command: help, demo output and files, error exit codes, progress, packaging."""

from __future__ import annotations

import argparse
import importlib.util
import json
import multiprocessing
import os
import re
import subprocess
import sys
import threading
from collections.abc import Iterator, Sequence
from importlib import metadata, resources
from pathlib import Path

import pytest

import taskqp
from taskqp import cli
from taskqp.cli import EXIT_ERROR, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_PASSED, main

ROOT = Path(__file__).resolve().parents[1]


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
    for command in ("demo", "solvers", "robots", "plot"):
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
    assert summary["config"]["kind"] == "sensing" and summary["config"]["scenario"] == "shelf"
    assert summary["versions"]["taskqp"] == taskqp.__version__
    assert summary["depth_frames"] == pytest.approx(181, abs=2)
    assert f"replay: {tmp_path / 'replay.html'} (" in out  # written by default
    assert (tmp_path / "replay.html").stat().st_size < 20e6


def test_html_writes_the_replay_into_out(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``run --html`` writes replay.html into --out and says where; it needs --out.

    The demo writes it unless given --no-html.
    """
    args = ["run", "shelf", "--kinematic", "--duration", "0.2", "--quiet", "--no-plots", "--html"]
    assert main([*args, "--out", str(tmp_path)]) == EXIT_FAILED  # too short for wall 2
    out = capsys.readouterr().out
    assert f"replay: {tmp_path / 'replay.html'} (" in out
    assert str(tmp_path / "replay.html") in out.splitlines()[-1]  # among the files written
    assert (tmp_path / "replay.html").read_text().startswith("<!DOCTYPE html>")
    assert main(args) == EXIT_ERROR
    assert "--html: expected --out FOLDER too" in capsys.readouterr().err
    assert cli.parser().parse_args(["demo"]).html is True
    assert cli.parser().parse_args(["demo", "--no-html"]).html is False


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
    """The progress bar takes one report, then the next report raises KeyboardInterrupt."""
    real = cli._Progress.__call__
    calls = []

    def progress(self: cli._Progress, t: float, duration: float) -> None:
        calls.append(t)
        if len(calls) > 1:
            raise KeyboardInterrupt
        real(self, t, duration)

    monkeypatch.setattr(cli._Progress, "__call__", progress)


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
    assert captured.err == "taskqp: interrupted\n"  # not a terminal: no progress bar
    assert "Traceback" not in captured.err
    assert not (tmp_path / "summary.json").exists()
    assert multiprocessing.active_children() == []


def test_version_is_the_installed_distribution_s(capsys: pytest.CaptureFixture[str]) -> None:
    """``taskqp --version`` prints ``taskqp <version>``, the version of the installed metadata."""
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"taskqp {metadata.version('taskqp')}\n"
    assert taskqp.__version__ == metadata.version("taskqp")  # one source: pyproject.toml


def _commands(top: argparse.ArgumentParser) -> Iterator[tuple[str, argparse.ArgumentParser]]:
    """The top parser and each sub-command's, with its name."""
    yield "taskqp", top
    for action in top._actions:
        if isinstance(action, argparse._SubParsersAction):
            yield from action.choices.items()


def _option_help(help_text: str) -> dict[str, str]:
    """Each option's entry of a ``--help`` text, by its first option string, on one line."""
    entries: dict[str, str] = {}
    current = None
    for line in help_text.splitlines():
        match = re.match(r"^  (-[\w-]+)", line)
        if match:
            current = match.group(1)
            entries[current] = line
        elif current is not None and line.startswith("   "):
            entries[current] += " " + line.strip()
        else:
            current = None
    return {k: " ".join(v.split()) for k, v in entries.items()}


def test_every_option_s_default_is_in_its_help(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each sub-command's ``--help`` shows the default of every option that takes a value.

    The options and their defaults come from the parser itself. A default of None is said in
    words (never "None"); a flag, which takes no value, is off unless given. No entry says
    its default twice.
    """
    monkeypatch.setenv("COLUMNS", "200")  # argparse wraps at the terminal's width
    checked = 0
    for name, command in _commands(cli.parser()):
        entries = _option_help(command.format_help())
        for action in command._actions:
            if not action.option_strings or action.nargs == 0:
                continue
            entry = entries[action.option_strings[0]]
            if action.default is None:
                assert "(default: " in entry and "None" not in entry, (name, entry)
            else:
                assert f"(default: {action.default})" in entry, (name, entry)
            assert entry.count("default") == 1, (name, entry)
            checked += 1
    assert checked >= 2 * 13  # demo's and run's value options


def test_progress_to_a_non_terminal_writes_no_carriage_return(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Without --quiet, a run whose standard error is not a terminal prints no progress."""
    args = ["run", "shelf", "--kinematic", "--duration", "1", "--no-plots"]
    assert main([*args, "--out", str(tmp_path)]) == EXIT_FAILED  # walls 1 and 2 never start
    captured = capsys.readouterr()
    assert "\r" not in captured.err and "\r" not in captured.out
    assert captured.err == ""


@pytest.mark.skipif(sys.platform == "win32", reason="needs a POSIX pseudo-terminal")
@pytest.mark.parametrize("interrupted", [False, True])
def test_progress_bar_on_a_terminal(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    interrupted: bool,
) -> None:
    """On a terminal (a pty) the run draws a tqdm bar of simulated time with the time left.

    Its line is ended when the run ends: full after a whole run; after Ctrl-C, where it
    stopped, with "taskqp: interrupted" on a line of its own.
    """
    import fcntl
    import struct
    import termios
    import tty

    master, slave = os.openpty()
    tty.setraw(slave)  # no newline translation: the bytes read are the bytes written
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # 100 columns
    terminal = os.fdopen(slave, "w", encoding="utf-8")
    received: list[bytes] = []

    def drain() -> None:
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # EIO: the terminal's other end is closed
                return
            if not chunk:
                return
            received.append(chunk)

    reader = threading.Thread(target=drain)
    reader.start()
    if interrupted:
        _interrupt_on_second_report(monkeypatch)
    monkeypatch.setattr(sys, "stderr", terminal)
    args = ["run", "shelf", "--kinematic", "--duration", "1", "--no-plots", "--out"]
    try:
        code = main([*args, str(tmp_path)])
    finally:
        terminal.close()
        reader.join(timeout=10)
        os.close(master)
    shown = b"".join(received).decode()
    assert "\r  t = 0.0 / 1.0 s |" in shown and " elapsed, " in shown and " left" in shown
    if interrupted:
        assert code == EXIT_INTERRUPTED
        assert "1.0 / 1.0 s" not in shown
        assert shown.endswith(" left\ntaskqp: interrupted\n")
    else:
        assert code == EXIT_FAILED  # walls 1 and 2 never start
        assert shown.endswith(" left\n") and "\r  t = 1.0 / 1.0 s |" in shown
    assert "Traceback" not in shown
    capsys.readouterr()


def test_distribution_ships_its_licence_and_type_marker() -> None:
    """The installed distribution carries LICENSE (Apache-2.0) and taskqp/py.typed (PEP 561)."""
    dist = metadata.distribution("taskqp")
    assert dist.metadata["License-Expression"] == "Apache-2.0"
    (licence,) = [f for f in dist.files or [] if f.name == "LICENSE"]
    text = licence.read_text()
    assert text.startswith("Copyright 2026 the taskqp authors\n")
    assert "Apache License\n" in text and "Version 2.0, January 2004" in text
    assert "END OF TERMS AND CONDITIONS" in text
    assert (resources.files("taskqp") / "py.typed").is_file()


def test_placo_is_a_bench_extra_only() -> None:
    """The ``bench`` extra holds placo and pink; taskqp's core needs neither.

    Every module of taskqp imports with placo made unimportable.
    """
    requires = metadata.requires("taskqp") or []
    core = [r for r in requires if "extra ==" not in r]
    assert not [r for r in core if r.startswith(("placo", "pin-pink"))]
    assert "pin==3.8.0" in core and "tqdm>=4.66" in core
    assert 'placo==0.10.2; extra == "bench"' in requires
    assert 'pin-pink==4.4.0; extra == "bench"' in requires
    code = (
        "import importlib, pkgutil, sys\n"
        "sys.modules['placo'] = None\n"
        "import taskqp\n"
        "for m in pkgutil.walk_packages(taskqp.__path__, 'taskqp.'):\n"
        "    importlib.import_module(m.name)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_step_time_names_the_bench_extra_when_placo_is_missing(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``benchmarks/step_time.py`` without placo stops before its first table, saying how."""
    spec = importlib.util.spec_from_file_location("step_time", ROOT / "benchmarks/step_time.py")
    assert spec is not None and spec.loader is not None
    step_time = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "step_time", step_time)
    spec.loader.exec_module(step_time)
    monkeypatch.setitem(sys.modules, "placo", None)  # import placo: ModuleNotFoundError
    for table in ("panda", "whole-body"):
        monkeypatch.setattr(sys, "argv", ["step_time.py", "--table", table, "--steps", "10"])
        with pytest.raises(SystemExit) as info:
            step_time.main()
        message = str(info.value.code)
        assert message.startswith("step_time.py: placo is not installed")
        assert 'pip install -e ".[bench]" (or make bench)' in message
    assert capsys.readouterr().out == ""  # no table started
    with pytest.raises(SystemExit, match="pin-pink is not installed"):
        step_time.peer("pink_not_installed", "pin-pink")


def test_panda_loop_times_the_build_alone_on_the_same_closed_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """``panda_loop.py --build`` runs the loop it times: the same states, to the last bit.

    Its build-only loop solves each step's rows untimed, before the next step, so the robot
    must end where the timed update + solve loop ends.
    """
    spec = importlib.util.spec_from_file_location("panda_loop", ROOT / "benchmarks/panda_loop.py")
    assert spec is not None and spec.loader is not None
    panda_loop = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "panda_loop", panda_loop)
    spec.loader.exec_module(panda_loop)
    robot = taskqp.robots.load("panda")
    q0 = robot.home
    robot.update(q0)
    target = panda_loop.panda_target(robot.frame_placement(panda_loop.HAND))
    samples, error = panda_loop.taskqp_loop(robot, q0, target, 300)
    solved = robot.q
    built, built_error = panda_loop.taskqp_loop(robot, q0, target, 300, build_only=True)
    assert samples.shape == built.shape == (300,)
    assert (samples > 0).all() and (built > 0).all()
    assert built_error == error < 0.01  # the hand on its circle, in both loops
    assert (robot.q == solved).all()
    assert not (solved == q0).all()  # the loop moved the robot
