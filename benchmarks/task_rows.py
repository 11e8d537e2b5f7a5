"""Time the tasks' compiled rows against their numpy functions, side by side, in one run.

Two tasks compute their rows through a seam (``ROWS`` in their modules): the plane rows
(:func:`taskqp.tasks.point_to_plane.point_plane_rows`) and the gaze
(:func:`taskqp.tasks.gaze.gaze_rows`), each the numpy code of record with a compiled twin in
:mod:`taskqp._kernels`. This script times both forms: the function alone, and a control
step's share of the task (``robot.update`` then ``linearize``: a task computes its rows
once per update). It runs on the LWR4+ (nv = 7) and Talos (nv = 38), at random states, the
two forms taking turns in blocks so that the machine's drift falls on each alike.

Usage: ``python benchmarks/task_rows.py [--calls N] [--rounds R]``. Prints the median [µs]
of each form and the ratio numpy / compiled.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

import taskqp as tq
from taskqp import _kernels
from taskqp.tasks import gaze, point_to_plane

FACE = np.array([[0.02, 0.01, 0.1], [-0.03, 0.02, 0.12], [0.01, -0.04, 0.09]])
BLOCK = 200


def median_us(call: Callable[[], object], calls: int) -> float:
    """Median wall time of ``call()`` over ``calls`` calls [µs]."""
    out = np.empty(calls)
    for i in range(calls):
        start = time.perf_counter()
        call()
        out[i] = time.perf_counter() - start
    return float(np.median(out) * 1e6)


def cases(
    robot: tq.Robot, frame: str
) -> list[tuple[str, Callable[[], object], Callable[[], object]]]:
    """(name, numpy form, compiled form) of each timed call at the robot's current state."""
    T, J = robot.frame_state(frame)
    plane = np.array([0.2, -0.3, 0.93, -0.1])
    plane[:3] /= np.linalg.norm(plane[:3])
    target, axis = np.array([0.6, 0.3, 0.2]), np.array([0.0, 0.0, 1.0])
    planes = tq.tasks.PlaneToPlane(frame, FACE, tq.Plane(*plane), target=0.01)
    look = tq.tasks.Gaze(frame, target)
    out: list[tuple[str, Callable[[], object], Callable[[], object]]] = [
        (
            "plane rows, 3 points",
            lambda: point_to_plane.point_plane_rows(plane, T, FACE, J),
            lambda: _kernels.point_plane_rows(plane, T, FACE, J),
        ),
        (
            "gaze rows",
            lambda: gaze.gaze_rows(target, T, axis, J),
            lambda: _kernels.gaze_rows(target, T, axis, J),
        ),
    ]
    q = robot.q
    out.append(("robot.update alone", lambda: robot.update(q), lambda: robot.update(q)))
    tasks: tuple[tuple[str, tq.tasks.Task], ...] = (
        ("update + PlaneToPlane rows", planes),
        ("update + Gaze rows", look),
    )
    for name, task in tasks:
        out.append((name, task_call(task, robot, q), task_call(task, robot, q)))
    return out


def task_call(task: tq.tasks.Task, robot: tq.Robot, q: np.ndarray) -> Callable[[], object]:
    """``robot.update(q)`` then ``task.linearize(robot)`` (its form the one the seams hold).

    The update makes the task compute its rows anew: a task computes them once per update.
    """

    def call() -> object:
        robot.update(q)
        return task.linearize(robot)

    return call


def random_states(robot: tq.Robot, calls: int) -> list[np.ndarray]:
    """The states a table is timed at: one per block of ``calls`` (seed 0)."""
    rng = np.random.default_rng(0)
    return [robot.random_configuration(rng, 0.1) for _ in range(max(calls // BLOCK, 1))]


Collected = dict[str, tuple[list[float], list[float]]]
"""Per case, each block's median of its two forms [µs], over the rounds."""


def print_table(
    robot: tq.Robot,
    frame: str,
    calls: int,
    rounds: int,
    columns: tuple[tuple[str, int], ...],
    collected: Collected,
    ratio: Callable[[float, float], float],
) -> None:
    """One robot's table: each case's two medians pooled over the rounds, and their ratio.

    ``columns``: each column's header and width; ``ratio(first, second)``.
    """
    print(f"\n{robot.name} (nv = {robot.nv}), frame {frame!r}, {rounds} rounds of {calls} calls")
    (head, width), *values = columns
    print(f"| {head:<{width}} | " + " | ".join(f"{h:>{w}}" for h, w in values) + " |")
    print("|" + "|".join("-" * (w + 2) for _, w in columns) + "|")
    for name, (first, second) in collected.items():
        a, b = float(np.median(first)), float(np.median(second))
        cells = zip((a, b, ratio(a, b)), (w for _, w in values), strict=True)
        print(f"| {name:<{width}} | " + " | ".join(f"{x:{w}.2f}" for x, w in cells) + " |")


def main_over(run: Callable[[tq.Robot, str, int, int], None], description: str) -> None:
    """The command line of these scripts: ``run`` on the LWR4+ and Talos."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--calls", type=int, default=2000, help="calls per form and round")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    print(f"taskqp {tq.__version__}, numpy {np.__version__}")
    run(tq.robots.load("lwr4"), "sensor", args.calls, args.rounds)
    run(tq.robots.load("talos"), "arm_right_7_link", args.calls, args.rounds)


def run(robot: tq.Robot, frame: str, calls: int, rounds: int) -> None:
    """One table: each case's numpy and compiled medians, pooled over the rounds."""
    states = random_states(robot, calls)
    collected: Collected = {}
    for _ in range(rounds):
        for q in states:
            robot.update(q)
            for name, numpy_form, compiled_form in cases(robot, frame):
                numpy_times, compiled_times = collected.setdefault(name, ([], []))
                seams = (point_to_plane.ROWS, gaze.ROWS)
                # the tasks' linearize runs through the seams: set them to the form timed
                point_to_plane.ROWS, gaze.ROWS = point_to_plane.point_plane_rows, gaze.gaze_rows
                numpy_times.append(median_us(numpy_form, BLOCK))
                point_to_plane.ROWS, gaze.ROWS = seams
                compiled_times.append(median_us(compiled_form, BLOCK))
    columns = (("call", 26), ("numpy µs", 9), ("compiled µs", 11), ("ratio", 6))
    print_table(robot, frame, calls, rounds, columns, collected, lambda a, b: a / b)


if __name__ == "__main__":
    main_over(run, __doc__.splitlines()[0])
