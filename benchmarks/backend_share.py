"""How much of taskqp's weighted step is DAQP's own call, on the Panda and on Talos.

Each stack runs in its closed loop at 1 kHz (``robot.update`` + ``tq.solve``, weighted, on
``"daqp"``), with ``daqp.solve`` wrapped by a timer, so that one run gives, per step: the
whole step, the scheme's part (``SolveResult.timings.solve``, after the build), DAQP's call
and DAQP's own ``setup_time`` (its factorization of the Hessian) from its info. The stacks:
the common Panda stack (``panda_loop.py``) and Talos's stack on the tasks pink has
(``step_time.py``'s whole-body table: the feet, the limits, the hand, the posture).

Usage::

    .venv/bin/python benchmarks/backend_share.py [--steps N]

Prints the medians [µs] and DAQP's call as a share of the step and of the scheme's part.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import taskqp as tq
from taskqp.robots.panda import HOME as PANDA_HOME
from taskqp.schemes import qp

sys.path.insert(0, str(Path(__file__).resolve().parent))  # also when loaded from elsewhere
from panda_loop import DT, panda_stack, panda_target
from panda_loop import HAND as PANDA_HAND

WARMUP = 200


@contextmanager
def timed_daqp(calls: list[float], setups: list[float]) -> Iterator[None]:
    """``daqp.solve``, as the schemes call it, timed: each call's wall time and setup [s]."""
    solve = qp.daqp.solve

    def timed(*args: object, **kwargs: object) -> object:
        start = time.perf_counter()
        out = solve(*args, **kwargs)
        calls.append(time.perf_counter() - start)
        setups.append(out[3]["setup_time"])
        return out

    qp.daqp.solve = timed
    try:
        yield
    finally:
        qp.daqp.solve = solve


def loop(
    robot: tq.Robot,
    q0: np.ndarray,
    stack: tq.Stack,
    move: Callable[[int], None],
    steps: int,
) -> dict[str, np.ndarray]:
    """The closed loop's samples [s]: step, scheme, DAQP's call and its setup, per step."""
    calls: list[float] = []
    setups: list[float] = []
    step, scheme = np.empty(steps), np.empty(steps)
    q = q0.copy()
    with timed_daqp(calls, setups):
        for i in range(WARMUP + steps):
            move(i)
            start = time.perf_counter()
            robot.update(q)
            result = tq.solve(robot, stack, scheme="weighted", solver="daqp")
            end = time.perf_counter()
            q = robot.integrate(result.qdot, DT)
            if i >= WARMUP:
                step[i - WARMUP], scheme[i - WARMUP] = end - start, result.timings.solve
    if len(calls) != WARMUP + steps:  # one DAQP call a step: the shares below assume it
        raise SystemExit(f"expected one daqp.solve a step, got {len(calls)} in {steps + WARMUP}")
    return {
        "step": step,
        "scheme": scheme,
        "daqp call": np.array(calls[WARMUP:]),
        "daqp setup": np.array(setups[WARMUP:]),
    }


def panda(steps: int) -> dict[str, np.ndarray]:
    robot = tq.robots.load("panda")
    q0 = np.array(PANDA_HOME)
    robot.update(q0)
    target = panda_target(robot.frame_placement(PANDA_HAND))
    stack, pose = panda_stack(robot, q0)
    return loop(robot, q0, stack, lambda i: pose.set_target(target(i)), steps)


def talos(steps: int) -> dict[str, np.ndarray]:
    import step_time

    setup = step_time.talos_setup()
    stack, hand = step_time.talos_stack(setup, gaze=False, polygon=False)

    def move(i: int) -> None:
        hand.set_target(setup.hand(i))

    return loop(setup.robot, setup.robot.home, stack, move, steps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="timed steps a stack")
    args = parser.parse_args()
    print(f"taskqp {tq.__version__}, {args.steps} steps a stack after {WARMUP} untimed")
    print(
        "| stack | step µs | scheme µs | daqp call µs | its setup µs | call / step "
        "| call / scheme |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, run in (("Panda", panda), ("Talos, pink's tasks", talos)):
        m = {key: float(np.median(value) * 1e6) for key, value in run(args.steps).items()}
        print(
            f"| {name} | {m['step']:.1f} | {m['scheme']:.1f} | {m['daqp call']:.1f} | "
            f"{m['daqp setup']:.1f} | {m['daqp call'] / m['step']:.2f} | "
            f"{m['daqp call'] / m['scheme']:.2f} |"
        )


if __name__ == "__main__":
    main()
