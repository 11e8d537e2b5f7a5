"""How far DAQP's hierarchical mode leaves a feasible level, over the row's scale.

DAQP softens each level (``rho_soft``): in the whole stack's answer a level that the
levels above leave feasible can come out violated, by an amount the levels below drive.
For each random stack of ``tests/test_priority.py`` (moderate and harsh) and for a plane
target 1e4 m away below the LWR4+'s limits, this solves the whole stack with DAQP, takes
the first level it leaves unmet (not the last), solves the levels down to it alone, and,
where they meet it alone, records how far the whole stack's answer left it: the cases
that the native mode's check (:func:`taskqp.schemes.hqp.solve_native`) exists for, and
why it is made at every level DAQP leaves unmet rather than at small gaps only.

Usage: ``python benchmarks/native_softening.py [--stacks N]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import daqp
import numpy as np

import taskqp as tq
from taskqp._compiled import daqp_rows, plain
from taskqp.robots.build import assembly_arm
from taskqp.schemes.base import relative_gaps
from taskqp.stack import stack_rows

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from _helpers import as_stack, random_stack


def daqp_hierarchical(robot: tq.Robot, levels: list[list]) -> np.ndarray:
    """DAQP's hierarchical answer for the whole stack, as taskqp hands it over.

    The rows DAQP can take, a break point after each level, and the native mode's options
    (``rho_soft=1e-9``, ``primal_tol=1e-10``, docs/schemes.md).
    """
    built = tq.Stack(levels).build(robot)
    sizes = np.array([lv.size for lv in built if lv.size], np.intp)
    rows = stack_rows([lv for lv in built if lv.size], robot.nv)
    A, bu, bl, sense, breaks = daqp_rows(
        plain(rows.A), plain(rows.lower), plain(rows.upper), plain(rows.weight), sizes
    )
    x, _f, _flag, _info = daqp.solve(
        None, None, A, bu, bl, sense, breaks, rho_soft=1e-9, primal_tol=1e-10
    )
    return np.asarray(x)


def broken_gap(robot: tq.Robot, levels: list[list]) -> float | None:
    """How far DAQP's answer leaves its first unmet level (not the last), if feasible alone."""
    x = daqp_hierarchical(robot, levels)
    built = tq.Stack(levels).build(robot)
    tol = tq.schemes.SchemeConfig().feasibility_tol
    nonempty = [lv for lv in built if lv.size]
    for k, level in enumerate(nonempty[:-1]):
        rows = level.rows
        gap = float(np.max(relative_gaps(rows.A, rows.lower, rows.upper, x)))
        if gap > tol:
            alone = tq.solve(robot, tq.Stack(levels[: level.index + 1]), solver="daqp")
            return gap if alone.levels[level.index].worst <= tol else None
        del k
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stacks", type=int, default=1000, help="random stacks of each kind")
    args = parser.parse_args()
    robot = tq.robots.load("lwr4")
    print(f"taskqp {tq.__version__}; {args.stacks} stacks of each kind")
    print("| stacks   | levels broken | largest gap over a row's scale |")
    print("|----------|---------------|--------------------------------|")
    for harsh in (False, True):
        gaps = []
        for seed in range(args.stacks):
            levels = random_stack(seed + (10_000 if harsh else 0), harsh=harsh)
            gap = broken_gap(robot, as_stack(levels).levels)
            if gap is not None:
                gaps.append(gap)
        name = "harsh" if harsh else "moderate"
        largest = f"{max(gaps):.3g}" if gaps else "-"
        print(f"| {name:<8} | {len(gaps):>13} | {largest:>30} |")
    robot.update(robot.home)
    part = assembly_arm(robot)[1]
    far = tq.tasks.PointToPlane(
        "part", part.face_points("+z", 1)[0], tq.Plane(0.0, 0.0, 1.0, -0.15), target=1e4
    )
    limits = [tq.tasks.JointLimits(robot), tq.tasks.VelocityLimits(robot)]
    gap = broken_gap(robot, [limits, [far]])
    print(f"plane target 1e4 m below the LWR4+'s limits: level 0 off by {gap:.3g}")


if __name__ == "__main__":
    main()
