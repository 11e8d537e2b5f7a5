"""The projector's step in NumPy lines and compiled, side by side, with the native HQP's.

On the paper stack of ``benchmarks/step_time.py`` (the LWR4+ at the approach, 2000 states
of a 1 kHz closed loop), each state's levels built once, this times the scheme alone
(:func:`taskqp.schemes.projector.solve_projector`) as NumPy lines (``solve_rows``, the code
of record) and compiled (``compiled_solve_rows``, the default), and DAQP's native mode on
the same levels. The variants take turns, state by state and in ``R`` rounds, so that the
machine's drift falls on each alike. It also checks that the two give one ``q̇``.

Usage: ``python benchmarks/projector_kernels.py [--steps N] [--rounds R]``. Prints the
median and p95 [µs] of each and the ratio to the native mode's median, then the medians
over the states where the projector reaches no bound and where it saturates one.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import taskqp as tq
from taskqp.schemes import SchemeConfig
from taskqp.schemes.hqp import solve_native
from taskqp.schemes.projector import solve_projector, solve_rows
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import KinematicConfig, paper_stack
from taskqp.sims.scenario import approach


def paper_levels(steps: int) -> tuple[list, int]:
    """Each state's built levels along the closed loop of ``step_time.py``'s paper table."""
    robot = tq.robots.load("lwr4")
    corner = make_corner(0.10, 10.0, 0)
    approach(robot, corner, standoff=0.13)
    stack, _subtasks, _ = paper_stack(robot, corner, KinematicConfig())
    stack = tq.Stack([*stack.levels, [tq.tasks.JointVelocity(robot, "A3", 0.3)]])
    built = []
    for _ in range(steps):
        built.append(stack.build(robot))
        robot.update(robot.integrate(tq.solve(robot, stack).qdot, 1e-3))
    return built, robot.nv


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    built, nv = paper_levels(args.steps)
    config = SchemeConfig()
    variants = {
        "hqp daqp_native": lambda levels: solve_native(levels, nv, config),
        "projector, compiled": lambda levels: solve_projector(levels, nv, config),
        "projector, NumPy lines": lambda levels: solve_projector(levels, nv, config, solve_rows),
    }
    worst = max(
        float(
            np.abs(
                solve_projector(lv, nv, config)[0] - solve_projector(lv, nv, config, solve_rows)[0]
            ).max()
        )
        for lv in built
    )
    samples: dict[str, list[float]] = {name: [] for name in variants}
    for solve in variants.values():  # warm-up, untimed
        for levels in built[:200]:
            solve(levels)
    for _ in range(args.rounds):
        for levels in built:
            for name, solve in variants.items():
                start = time.perf_counter()
                solve(levels)
                samples[name].append(time.perf_counter() - start)
    print(f"\nThe scheme alone on the paper stack, {args.steps} states × {args.rounds} rounds")
    print("| variant | median µs | p95 µs | ratio to native |\n|---|---|---|---|")
    reference = float(np.median(samples["hqp daqp_native"]))
    for name, times in samples.items():
        median = float(np.median(times))
        print(
            f"| {name} | {median * 1e6:.1f} | {np.percentile(times, 95) * 1e6:.1f} "
            f"| {median / reference:.2f} |"
        )
    # the states where the projector saturates a row or scales a step, and the others
    saturates = np.array([solve_projector(lv, nv, config)[1].raw is not None for lv in built])
    saturates = np.tile(saturates, args.rounds)
    print("| states | " + " | ".join(variants) + " |\n|---|" + "---|" * len(variants))
    for label, where in (("no bound reached", ~saturates), ("a bound saturated", saturates)):
        medians = [f"{np.median(np.array(samples[name])[where]) * 1e6:.1f}" for name in variants]
        print(f"| {label} ({where.sum() // args.rounds}) | " + " | ".join(medians) + " |")
    print(f"largest |q̇ compiled − q̇ NumPy| over the states: {worst:.1e} rad/s")


if __name__ == "__main__":
    main()
