"""The last level as DAQP's objective, against the same level as a soft one, side by side.

DAQP's native mode takes a last level of full rank (the whole-body stack's posture) as its
QP objective (:func:`taskqp.schemes.hqp._objective`) rather than as one more soft level.
This records the whole-body stack of ``benchmarks/step_time.py`` (Talos, level 0 the feet,
the limits and the support polygon; the left hand on a moving target; the gaze; the
posture) over a closed loop, then solves the same recorded states with the objective and
without it (the objective's pivot threshold set to infinity), in alternate rounds, and
prints the medians and the minima of ``solve_native``, the DAQP calls per step, their
iterations and time, and how far apart the two answers are.

Usage: ``python benchmarks/native_objective.py [--steps N] [--rounds R]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import daqp
import numpy as np
import pinocchio as pin

import taskqp as tq
from taskqp.schemes import hqp

sys.path.insert(0, str(Path(__file__).resolve().parent))
from step_time import DT, WARMUP, talos_setup, talos_stack


def record(steps: int) -> list[list[tq.stack.LevelRows]]:
    """The whole-body stack's rows at each step of a closed loop, after the warm-up."""
    setup = talos_setup()
    robot = setup.robot
    stack, hand = talos_stack(setup)
    q = robot.home.copy()
    built = []
    for i in range(WARMUP + steps):
        hand.set_target(setup.hand(i))
        robot.update(q)
        levels = stack.build(robot)
        result = tq.solve(robot, stack)
        if i >= WARMUP:
            built.append(levels)
        q = pin.integrate(robot.model, q, result.qdot * DT)
    return built


def timed(states: list[list[tq.stack.LevelRows]], objective: bool) -> dict[str, np.ndarray]:
    """``solve_native`` on each state: its time [µs], DAQP's calls, iterations, time, q̇."""
    hqp._OBJECTIVE_PIVOT = 1e-8 if objective else np.inf  # the objective's threshold
    solve, calls = daqp.solve, []

    def spy(*args: object, **kwargs: object) -> tuple:
        out = solve(*args, **kwargs)
        calls.append((out[3]["iterations"], out[3]["solve_time"] + out[3]["setup_time"]))
        return out

    hqp.daqp.solve = spy
    config = tq.schemes.SchemeConfig()
    times, per_step, qdots = [], [], []
    try:
        for levels in states:
            before = len(calls)
            start = time.perf_counter()
            qdot, _outcome, _used = hqp.solve_native(levels, levels[0]._nv, config)
            times.append(time.perf_counter() - start)
            per_step.append(len(calls) - before)
            qdots.append(qdot)
    finally:
        hqp.daqp.solve = solve
        hqp._OBJECTIVE_PIVOT = 1e-8
    daqp_calls = np.array(calls, float)
    return {
        "time": np.array(times) * 1e6,
        "calls": np.array(per_step, float),
        "iterations": daqp_calls[:, 0],
        "daqp": daqp_calls[:, 1] * 1e6,
        "qdot": np.array(qdots),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="recorded steps")
    parser.add_argument("--rounds", type=int, default=3, help="alternate rounds of each")
    args = parser.parse_args()
    states = record(args.steps)
    runs: dict[bool, list[dict[str, np.ndarray]]] = {True: [], False: []}
    for _ in range(args.rounds):
        for objective in (True, False):
            runs[objective].append(timed(states, objective))
    print(
        f"solve_native on {args.steps} recorded states of the whole-body stack (Talos, "
        f"nv = 38), {args.rounds} alternate rounds"
    )
    print("| last level | median µs | min µs | DAQP calls/step | iterations | DAQP µs |")
    print("|---|---|---|---|---|---|")
    for objective, label in ((True, "the objective"), (False, "a soft level")):
        pooled = {k: np.concatenate([r[k] for r in runs[objective]]) for k in ("time", "daqp")}
        first = runs[objective][0]
        print(
            f"| {label} | {np.median(pooled['time']):.1f} | {pooled['time'].min():.1f} | "
            f"{first['calls'].mean():.2f} | {np.median(first['iterations']):.0f} | "
            f"{np.median(pooled['daqp']):.1f} |"
        )
    soft, cost = runs[False][0]["qdot"], runs[True][0]["qdot"]
    gap = np.abs(soft - cost).max() / max(np.abs(soft).max(), 1e-300)
    print(f"largest |q̇ difference| over the states, relative to |q̇|: {gap:.2e}")
    ratio = np.median(np.concatenate([r["time"] for r in runs[True]])) / np.median(
        np.concatenate([r["time"] for r in runs[False]])
    )
    print(f"objective / soft level, medians: {ratio:.2f}")


if __name__ == "__main__":
    main()
