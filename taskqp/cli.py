"""The ``taskqp`` command.

Exit codes:

- 0: the run passed its verdict (or a listing command succeeded);
- 1: the run ended and failed its verdict (the failed checks are printed);
- 2: the command could not run: bad input (an argument out of range, an unwritable
  ``--out``, a calibration error beyond what the sensor can recover) or an error raised
  by taskqp, named on standard error;
- 130: interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

from . import __version__
from .exceptions import InvalidInput, TaskQPError

if TYPE_CHECKING:
    from .sims.assembly import AssemblyResult
    from .sims.kinematic import KinematicConfig
    from .sims.record import KinematicResult
    from .sims.sensing import SensingConfig

EXIT_PASSED = 0
EXIT_FAILED = 1
EXIT_ERROR = 2
EXIT_INTERRUPTED = 130
MAX_DURATION = 600.0  # [s]: every control step of a run is kept in memory
_EXIT_CODES = (
    "exit codes: 0 the run passed its verdict, 1 it failed its verdict, 2 bad input or an "
    "error (named), 130 interrupted"
)


# tqdm's fields: n and total are simulated seconds; elapsed and remaining are wall time
_BAR_FORMAT = "  t = {n:.1f} / {total:.1f} s |{bar:30}| {elapsed} elapsed, {remaining} left"


class _Progress:
    """The run's progress bar over simulated time, with the time left (a tqdm bar).

    The loops of :mod:`taskqp.sims` call it as ``progress(t, duration)``. The bar is drawn
    on standard error where that is a terminal, and not at all elsewhere (a log gets no
    carriage returns, nor a line). As a context manager it closes the bar on the way out,
    ending its line; after a run that ran to its end, the bar is full.
    """

    def __init__(self) -> None:
        self._bar: Any = None  # the tqdm bar, made by the first call

    def __call__(self, t: float, duration: float) -> None:
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=duration, disable=None, bar_format=_BAR_FORMAT)
        self._bar.update(min(t, duration) - self._bar.n)

    def __enter__(self) -> _Progress:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self._bar is not None:
            if kind is None:  # the run ran to its end
                self._bar.update(self._bar.total - self._bar.n)
            self._bar.close()
            self._bar = None


def _progress(args: argparse.Namespace) -> contextlib.AbstractContextManager[_Progress | None]:
    """The run's progress bar (None with ``--quiet``), to run the loop in."""
    return contextlib.nullcontext() if args.quiet else _Progress()


def run_config(args: argparse.Namespace) -> KinematicConfig | SensingConfig:
    """The run's settings from the arguments, every value checked before the run starts."""
    from .sims.corner import make_corner
    from .sims.kinematic import KinematicConfig
    from .sims.sensing import SensingConfig

    # the values the config classes leave to the run, checked here by what the run builds
    make_corner(args.calib_trans, args.calib_rot, args.seed)

    duration = args.duration
    if duration is None:  # the redundancy run goes on until the 4th sub-task has stopped
        duration = 10.0 if args.scenario == "redundancy" else 6.0
    shared = {  # the fields of ScenarioConfig, common to both loops
        "robot": _arm(args),
        "scheme": args.scheme,
        "solver": args.solver,
        "duration": duration,
        "activation_mode": args.activation_mode,
        "activation": (0.0, 0.0, 0.0) if args.together else (0.0, 2.0, 4.0),
        "calib_trans": args.calib_trans,
        "calib_rot": args.calib_rot,
        "seed": args.seed,
    }
    if args.kinematic:
        return KinematicConfig(**shared, redundancy=args.scenario == "redundancy")
    return SensingConfig(
        **shared,
        scenario=args.scenario,
        **_camera_options(args),  # the others: the arm's sensor, SensingConfig's defaults
        pipeline=args.pipeline,
        predict_planes=not args.no_predict,
        cloud_points=_replay_points() if args.html else 0,
    )


def _execute(args: argparse.Namespace, title: str) -> int:
    from .sims import report, verdict
    from .sims.kinematic import run_kinematic
    from .sims.sensing import SensingConfig, run_sensing

    config = run_config(args)
    calibration = None
    if isinstance(config, SensingConfig):
        calibration = verdict.check_calibration(config)
        if calibration.passed is False and not args.force:
            raise InvalidInput(
                f"calibration error {calibration.detail}; --force runs it anyway "
                "(its verdict then fails)"
            )
    out = _out(args)
    if out is not None:
        report.check_writable(out)  # before the run, not after it
    print(title)
    result: KinematicResult
    with _progress(args) as progress:
        if isinstance(config, SensingConfig):
            result = run_sensing(config, progress=progress)
        else:
            result = run_kinematic(config, progress=progress)
    print(report.table(result))
    outcome = verdict.evaluate(result, config.load_robot(), calibration)
    print(outcome.text())
    if out is not None:
        files = report.write(result, out, plots=not args.no_plots, verdict=outcome, config=config)
        if args.html:
            files.append(_write_replay(result, out, args))
        print(f"wrote {', '.join(str(f) for f in files)}")
    return EXIT_PASSED if outcome.passed else EXIT_FAILED


def _out(args: argparse.Namespace) -> Path | None:
    """The ``--out`` folder (None: none); ``--html`` needs one."""
    if args.html and args.out is None:
        raise InvalidInput("--html: expected --out FOLDER too (replay.html is written there)")
    return None if args.out is None else Path(args.out)


def _replay_points() -> int:
    """The points of each depth frame that the replay shows (:class:`ReplayConfig`)."""
    from .replay import ReplayConfig

    return ReplayConfig().max_points


def _write_replay(
    result: KinematicResult | AssemblyResult, out: Path, args: argparse.Namespace
) -> Path:
    """``replay.html`` of the run in ``out`` (:mod:`taskqp.replay`), said on a line; its path."""
    from . import replay, robots
    from .sims.assembly import AssemblyResult

    name = "demo" if args.command == "demo" else f"run {args.scenario}"
    config = replay.ReplayConfig(title=f"taskqp {name}")
    if isinstance(result, AssemblyResult):
        view = replay.assembly_replay(result, config)
    else:
        view = replay.arm_replay(result, robots.load(result.robot, tool=True), config)
    path = view.write(out / "replay.html")
    size = path.stat().st_size / 1e6
    print(f"replay: {path} ({size:.1f} MB, one file: open it in a browser, offline)")
    return path


_ARMS = {"lwr4": "an LWR4+", "iiwa14": "an LBR iiwa 14", "panda": "a Panda"}  # for the titles


def _arm_noise(args: argparse.Namespace) -> str:
    """The arm's sensor noise for a run's title: ``--noise``, or the sensor's own."""
    from .sims.sensing import SensingConfig

    return args.noise or SensingConfig.noise


def _demo(args: argparse.Namespace) -> int:
    return _execute(
        args,
        f"taskqp demo: {_ARMS[args.robot]} brings a part to 1, 2 and 7 cm of a shelf and two "
        f"walls it sees with a depth sensor ({_arm_noise(args)} noise, calibration error "
        f"{args.calib_trans * 100:.0f} cm / {args.calib_rot:.0f} deg)",
    )


def _run(args: argparse.Namespace) -> int:
    if args.scenario in _WHOLE_BODY:
        return _whole_body(args)
    source = "known planes" if args.kinematic else f"depth sensor, {_arm_noise(args)} noise"
    return _execute(args, f"taskqp run {args.scenario}: {_arm(args)}, {args.scheme}, {source}")


def _arm(args: argparse.Namespace) -> str:
    """The arm of an arm's run: ``--robot``, or the LWR4+ where it is not given."""
    return args.robot or "lwr4"


_ARM_ONLY = {  # the options of the arm's runs, with their defaults: the whole-body runs take none
    "noise": None,  # the camera options' None: not given, the camera's own
    "dropout": None,
    "outliers": None,
    "resolution": None,
    "force": False,
    "activation_mode": "held",
    "together": False,
    "pipeline": "sequential",
    "no_predict": False,
}


_WHOLE_BODY = {  # what each whole-body run does, for its title
    "humanoid": "feet held, places a part",
    "mobile": "drives and places a part",
}


_CAMERA_OPTIONS = ("noise", "dropout", "outliers", "resolution")  # the head camera's


def _camera_options(args: argparse.Namespace) -> dict[str, Any]:
    """The camera options given: each replaces the camera's own setting, the others stay."""
    return {
        name: getattr(args, name) for name in _CAMERA_OPTIONS if getattr(args, name) is not None
    }


def _whole_body(args: argparse.Namespace) -> int:
    """``taskqp run humanoid|mobile``: a whole-body robot places the part.

    The robot (``--robot``: Talos or G1, TIAGo) measures the planes with its head's camera
    (known planes with ``--kinematic``).
    """
    from dataclasses import replace

    from .sims import report, verdict, whole_body_robot
    from .sims.assembly import AssemblyConfig
    from .sims.humanoid import run_humanoid
    from .sims.mobile import run_mobile

    setup = whole_body_robot(args.scenario, args.robot)

    camera = not args.kinematic
    refused = [
        f"--{name.replace('_', '-')} {getattr(args, name)!r}"
        for name, default in _ARM_ONLY.items()
        if getattr(args, name) != default and not (camera and name in _CAMERA_OPTIONS)
    ]
    if refused:
        kept = (
            f"its head camera's ({', '.join('--' + n for n in _CAMERA_OPTIONS)}) only"
            if camera
            else "none (it runs against known planes)"
        )
        raise InvalidInput(
            f"run {args.scenario}: expected of the arm's sensor-loop options {kept}, its "
            f"sub-tasks released at 0, 2 and 4 s; got {', '.join(refused)}"
        )
    sensor = None
    if camera:
        sensor = replace(  # the robot's camera, with the options given
            setup.sensor,
            cloud_points=_replay_points() if args.html else 0,
            **_camera_options(args),
        )
    config = AssemblyConfig(
        scheme=args.scheme,
        solver=args.solver,
        duration=6.0 if args.duration is None else args.duration,
        calib_trans=args.calib_trans,
        calib_rot=args.calib_rot,
        seed=args.seed,
        sensor=sensor,
        robot=setup.name,
    )
    out = _out(args)
    if out is not None:
        report.check_writable(out)
    planes = f"head camera, {sensor.noise} noise" if sensor is not None else "known planes"
    print(
        f"taskqp run {args.scenario}: {setup.title}, {_WHOLE_BODY[args.scenario]} at 1, 2 and 7 "
        "cm of a shelf "
        f"and two walls ({args.scheme}, {planes}, calibration error "
        f"{args.calib_trans * 100:.0f} cm / {args.calib_rot:.0f} deg)"
    )
    run = run_humanoid if args.scenario == "humanoid" else run_mobile
    robot = setup.load()  # the run's, kept for its verdict
    with _progress(args) as progress:
        result: AssemblyResult = run(config, progress=progress, robot=robot)
    print(result.table())
    outcome = verdict.evaluate(result, robot)
    print(outcome.text())
    if out is not None:
        files = result.write(out, plots=not args.no_plots, verdict=outcome)
        if args.html:
            files.append(_write_replay(result, out, args))
        print(f"wrote {', '.join(str(f) for f in files)}")
    return EXIT_PASSED if outcome.passed else EXIT_FAILED


def at_least(minimum: int, expected: str) -> Callable[[str], int]:
    """An option's type: an integer ``>= minimum``; the error says ``expected`` and the value."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {value}")
        return value

    return parse


parse_seed = at_least(0, "a non-negative integer")  # --seed: numpy's generators take no other


def parse_duration(text: str) -> float:
    """``--duration``: seconds, finite, > 0 and at most :data:`MAX_DURATION`."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not 0.0 < value <= MAX_DURATION:  # NaN fails too
        raise argparse.ArgumentTypeError(
            f"expected seconds in (0, {MAX_DURATION:g}] (every step is kept in memory), got {text}"
        )
    return value


def parse_resolution(text: str) -> tuple[int, int]:
    """``--resolution``: ``WxH`` in whole pixels (the sensor checks the range)."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise argparse.ArgumentTypeError(f"expected WxH in pixels (e.g. 80x60), got {text!r}")
    return int(parts[0]), int(parts[1])


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows the default of each option that takes a value, as ``(default: …)``.

    An option whose default is None says in its own help what None means; a flag (an
    option that takes no value) is off unless given.
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or action.nargs == 0 or "(default:" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


def _add_run_options(
    p: argparse.ArgumentParser, out: str | None, duration: str, whole_body: bool = False
) -> None:
    from .robots import TOOL_ARMS

    if whole_body:
        from .sims.humanoid import HUMANOIDS
        from .sims.mobile import MOBILES

        humanoids, mobiles = ", ".join(HUMANOIDS), ", ".join(MOBILES)
        p.add_argument(
            "--robot",
            default=None,
            choices=[*TOOL_ARMS, *HUMANOIDS, *MOBILES],
            help="shelf and redundancy: the arm that carries the paper's tool (gripper, part, "
            f"depth sensor) to the corner ({', '.join(TOOL_ARMS)}), the structure at the same "
            f"place for each; humanoid: {humanoids}; mobile: {mobiles}, the structure placed "
            "for each (default: lwr4, talos, tiago)",
        )
    else:
        p.add_argument(
            "--robot",
            default="lwr4",
            choices=TOOL_ARMS,
            help="the arm that carries the paper's tool (gripper, part, depth sensor) to the "
            "corner; the structure stands at the same place for each",
        )
    p.add_argument(
        "--scheme",
        default="hqp",
        choices=["hqp", "projector"],
        help="hierarchical QP, or the null-space projector recursion",
    )
    p.add_argument(
        "--solver",
        default=None,
        help="QP back-end, see `taskqp solvers` (default: the scheme's own choice: daqp_native "
        "for hqp; the projector has only numpy and ignores this)",
    )
    p.add_argument(
        "--noise",
        default=None,
        choices=["none", "kinect"],
        help="depth noise: none, or a Kinect's axial noise, growing with the depth (default: "
        "the camera's own, kinect on every robot)",
    )
    p.add_argument(
        "--dropout", type=float, default=None, help="missing depth pixels, 0–1 (default: 0)"
    )
    p.add_argument(
        "--outliers", type=float, default=None, help="wild depth pixels, 0–1 (default: 0)"
    )
    p.add_argument(
        "--resolution",
        type=parse_resolution,
        default=None,
        help="depth image WxH, up to 320x240 (default: 80x60 on the arms, 160x120 for Talos's "
        "and TIAGo's head cameras, 240x135 for G1's D435)",
    )
    p.add_argument("--calib-trans", type=float, default=0.10, help="calibration error [m]")
    p.add_argument("--calib-rot", type=float, default=10.0, help="calibration error [deg]")
    p.add_argument(
        "--force",
        action="store_true",
        help="run a calibration error beyond what the sensor can recover (the verdict fails)",
    )
    p.add_argument("--seed", type=parse_seed, default=0, help="draws the error's directions (>= 0)")
    p.add_argument(
        "--duration",
        type=parse_duration,
        default=None,
        help=f"seconds, at most {MAX_DURATION:g} (default: {duration})",
    )
    p.add_argument(
        "--activation-mode",
        default="held",
        choices=["held", "enabled"],
        help="a sub-task before its time: in the stack with its distance held (the paper's "
        "reading), or out of it",
    )
    p.add_argument(
        "--together",
        action="store_true",
        help="start the three sub-tasks together at 0 s (the paper's Fig. 4b), not at 0, 2, 4 s",
    )
    p.add_argument(
        "--pipeline",
        default="sequential",
        choices=["sequential", "parallel"],
        help="perception in the loop, or in a worker process (planes one frame late)",
    )
    p.add_argument(
        "--no-predict",
        action="store_true",
        help="search each frame's planes from scratch (not from the previous frame's)",
    )
    p.add_argument("--kinematic", action="store_true", help="known planes, no sensor")
    p.add_argument(
        "--out",
        default=out,
        help="results folder" + ("" if out is not None else " (default: none, nothing is written)"),
    )
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar (it is drawn only where standard error is a terminal)",
    )


def _solvers(args: argparse.Namespace) -> int:
    from .schemes import SCHEMES, available_solvers

    for scheme in SCHEMES:
        print(f"{scheme:<10} {', '.join(available_solvers(scheme))}")
    return 0


def _robots(args: argparse.Namespace) -> int:
    from . import robots

    for name in robots.KNOWN:
        robot = robots.load(name)
        print(f"{name:<8} nq={robot.nq}  {robot.source}")
    return 0


def _plot(args: argparse.Namespace) -> int:
    """``taskqp plot DIR``: the PNG plots of a finished run, redrawn from its files."""
    from .sims import report

    data = report.read_run(Path(args.folder))
    out = Path(args.folder if args.out is None else args.out)
    report.check_writable(out)
    files = report.draw(data, out)
    print(f"wrote {', '.join(str(f) for f in files)}")
    return EXIT_PASSED


def parser() -> argparse.ArgumentParser:
    """The argument parser of ``taskqp``."""
    top = argparse.ArgumentParser(
        prog="taskqp",
        description="Sensor-based, strictly prioritized robot task control.",
        epilog=_EXIT_CODES,
        formatter_class=HelpFormatter,
    )
    top.add_argument("--version", action="version", version=f"taskqp {__version__}")
    sub = top.add_subparsers(dest="command", required=True)
    demo = sub.add_parser(
        "demo",
        help="the paper's shelf experiment with the depth sensor, 10 cm / 10° error",
        epilog=_EXIT_CODES,
        formatter_class=HelpFormatter,
    )
    _add_run_options(demo, "results/demo", "6")
    demo.add_argument(
        "--no-html",
        dest="html",
        action="store_false",
        help="skip replay.html, the run in one HTML file to open in a browser (written by default)",
    )
    demo.set_defaults(func=_demo, scenario="shelf")
    run = sub.add_parser(
        "run",
        help="run a scenario: shelf (Fig. 4), redundancy (Fig. 5), humanoid (Talos, G1) or "
        "mobile (TIAGo), their head camera measuring the planes",
        epilog=_EXIT_CODES,
        formatter_class=HelpFormatter,
    )
    run.add_argument("scenario", choices=["shelf", "redundancy", "humanoid", "mobile"])
    _add_run_options(run, None, "10 for redundancy, 6 for the others", whole_body=True)
    run.add_argument(
        "--html",
        action="store_true",
        help="also write replay.html into --out: the run in one HTML file to open in a browser",
    )
    run.set_defaults(func=_run)
    plot = sub.add_parser(
        "plot",
        help="redraw the PNG plots of a finished run from its summary.json and trajectory.npz",
        epilog="exit codes: 0 the plots were written, 2 the folder is not a run's (the missing "
        "file named) or --out cannot be written",
        formatter_class=HelpFormatter,
    )
    plot.add_argument("folder", help="a run's folder (taskqp run or taskqp demo --out)")
    plot.add_argument(
        "--out", default=None, help="write the plots there (default: into the run's folder)"
    )
    plot.set_defaults(func=_plot)
    for name, what, func in (
        ("solvers", "list the installed QP back-ends", _solvers),
        ("robots", "list the robot models", _robots),
    ):
        sub.add_parser(name, help=what, formatter_class=HelpFormatter).set_defaults(func=func)
    from . import sweep  # here, not at the top: taskqp.sweep uses this module's helpers

    sweep.add_parser(sub)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``taskqp`` command; returns its exit code (see the module's)."""
    args = parser().parse_args(argv)
    try:
        return int(args.func(args))
    except KeyboardInterrupt:  # the progress bar's line is ended by then
        print("taskqp: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except TaskQPError as exc:
        print(f"taskqp: error: {exc}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
