"""The ``taskqp`` command."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .exceptions import InvalidInput, TaskQPError


def _execute(args: argparse.Namespace, title: str) -> int:
    from .sims import report
    from .sims.kinematic import KinematicConfig, print_progress, run_kinematic
    from .sims.sensing import SensingConfig, run_sensing

    progress = None if args.quiet else print_progress
    print(title)
    shared = {  # the fields of ScenarioConfig, common to both loops
        "scheme": args.scheme,
        "solver": args.solver,
        "duration": args.duration,
        "calib_trans": args.calib_trans,
        "calib_rot": args.calib_rot,
        "seed": args.seed,
    }
    if args.kinematic:
        config = KinematicConfig(**shared, redundancy=args.scenario == "redundancy")
        result = run_kinematic(config, progress=progress)
    else:
        try:
            width, height = (int(v) for v in args.resolution.lower().split("x"))
        except ValueError:
            raise InvalidInput(
                f"resolution: expected WxH in pixels (e.g. 80x60), got {args.resolution!r}"
            ) from None
        result = run_sensing(
            SensingConfig(
                **shared,
                scenario=args.scenario,
                noise=args.noise,
                dropout=args.dropout,
                outliers=args.outliers,
                resolution=(width, height),
                pipeline=args.pipeline,
                predict_planes=not args.no_predict,
            ),
            progress=progress,
        )
    print(report.table(result))
    if args.out is not None:
        files = report.write(result, Path(args.out), plots=not args.no_plots)
        print(f"wrote {', '.join(str(f) for f in files)}")
    return 0


def _demo(args: argparse.Namespace) -> int:
    return _execute(
        args,
        "taskqp demo: an LWR4+ brings a part to 1, 2 and 7 cm of a shelf and two walls it "
        f"sees with a depth sensor ({args.noise} noise, calibration error "
        f"{args.calib_trans * 100:.0f} cm / {args.calib_rot:.0f} deg)",
    )


def _run(args: argparse.Namespace) -> int:
    source = "known planes" if args.kinematic else f"depth sensor, {args.noise} noise"
    return _execute(args, f"taskqp run {args.scenario}: {args.scheme}, {source}")


def _add_run_options(p: argparse.ArgumentParser, out: str | None) -> None:
    p.add_argument("--scheme", default="hqp", choices=["hqp", "projector"])
    p.add_argument("--solver", default=None, help="QP back-end (see `taskqp solvers`)")
    p.add_argument("--noise", default="kinect", choices=["none", "kinect"])
    p.add_argument("--dropout", type=float, default=0.0, help="missing depth pixels, 0–1")
    p.add_argument("--outliers", type=float, default=0.0, help="wild depth pixels, 0–1")
    p.add_argument("--resolution", default="80x60", help="depth image WxH (up to 320x240)")
    p.add_argument("--calib-trans", type=float, default=0.10, help="calibration error [m]")
    p.add_argument("--calib-rot", type=float, default=10.0, help="calibration error [deg]")
    p.add_argument("--seed", type=int, default=0, help="draws the error's directions")
    p.add_argument("--duration", type=float, default=6.0, help="seconds [default 6]")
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
    p.add_argument("--out", default=out, help=f"results folder (default {out})")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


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


def parser() -> argparse.ArgumentParser:
    """The argument parser of ``taskqp``."""
    top = argparse.ArgumentParser(
        prog="taskqp",
        description="Sensor-based, strictly prioritized robot task control.",
    )
    sub = top.add_subparsers(dest="command", required=True)
    demo = sub.add_parser(
        "demo", help="the paper's shelf experiment with the depth sensor, 10 cm / 10° error"
    )
    _add_run_options(demo, "results/demo")
    demo.set_defaults(func=_demo, scenario="shelf")
    run = sub.add_parser("run", help="run a scenario: shelf (Fig. 4) or redundancy (Fig. 5)")
    run.add_argument("scenario", choices=["shelf", "redundancy"])
    _add_run_options(run, None)
    run.set_defaults(func=_run)
    sub.add_parser("solvers", help="list the installed QP back-ends").set_defaults(func=_solvers)
    sub.add_parser("robots", help="list the robot models").set_defaults(func=_robots)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``taskqp`` command."""
    args = parser().parse_args(argv)
    try:
        return int(args.func(args))
    except TaskQPError as exc:
        print(f"taskqp: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
