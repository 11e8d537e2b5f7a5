"""The ``taskqp`` command."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .exceptions import TaskQPError


def _demo(args: argparse.Namespace) -> int:
    from .sims import report
    from .sims.kinematic import KinematicConfig, print_progress, run_kinematic

    config = KinematicConfig(
        scheme=args.scheme,
        solver=args.solver,
        duration=args.duration,
        calib_trans=args.calib_trans,
        calib_rot=args.calib_rot,
        seed=args.seed,
        redundancy=args.redundancy,
    )
    print(
        "taskqp demo: LWR4+ brings the part to 1, 2 and 7 cm of a shelf and two walls "
        "(kinematic loop, known planes)"
    )
    result = run_kinematic(config, progress=None if args.quiet else print_progress)
    print(report.table(result))
    if args.out is not None:
        files = report.write(result, Path(args.out), plots=not args.no_plots)
        print(f"wrote {', '.join(str(f) for f in files)}")
    return 0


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
        "demo", help="run the paper's shelf experiment (kinematic loop) and print the distances"
    )
    demo.add_argument("--scheme", default="hqp", choices=["hqp", "projector", "weighted"])
    demo.add_argument("--solver", default=None, help="QP back-end (see `taskqp solvers`)")
    demo.add_argument("--duration", type=float, default=6.0, help="seconds [default 6]")
    demo.add_argument(
        "--calib-trans", type=float, default=0.10, help="calibration error [m] (default 0.10)"
    )
    demo.add_argument(
        "--calib-rot", type=float, default=10.0, help="calibration error [deg] (default 10)"
    )
    demo.add_argument("--seed", type=int, default=0, help="draws the error's directions")
    demo.add_argument(
        "--redundancy", action="store_true", help="add the 4th sub-task: a speed on joint A3"
    )
    demo.add_argument("--out", default="results/demo", help="results folder (default results/demo)")
    demo.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    demo.add_argument("--quiet", action="store_true", help="no progress bar")
    demo.set_defaults(func=_demo)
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
