"""The common Panda stack's step against the same step written by hand, on any tree.

The stack of ``step_time.py``'s Panda table (one weighted level: ``FramePose`` on the hand
tracking a 10 cm circle, ``JointLimits``, ``VelocityLimits``, ``Posture`` at 1e-3), timed in
its 1 kHz closed loop (``robot.update`` + ``tq.solve``), then the hand-written step of the
same tasks (the pinocchio calls and one ``daqp.solve``), in alternate rounds. It uses only
the calls every tree since the Panda table's first has (``tq.robots.load("panda")``, the
four tasks, ``tq.Stack``, ``tq.solve``), so it times an older tree as well: run it with that
tree's package first on the path, as ``git bisect run`` would.

Usage::

    git archive <commit> taskqp | tar -x -C /tmp/<tree>
    PYTHONPATH=/tmp/<tree> .venv/bin/python benchmarks/panda_loop.py [--rounds R] [--steps N]
        [--build]

Prints taskqp's median step, the hand-written one's and their ratio (the target: ≤ 1.6);
with ``--build``, also the median of ``robot.update`` + ``Stack.build`` alone (the tasks'
rows, before any scheme) in the same loop, against the whole hand-written step.
``step_time.py`` takes its Panda target, stack and hand-written step from here.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import taskqp as tq
from taskqp.robots.panda import HOME as PANDA_HOME

DT = 1e-3
"""The Panda loop's control period [s] (1 kHz)."""

HAND = "panda_hand"


def timed(
    step: Callable[[int], object],
    count: int,
    prepare: Callable[[int], None] | None = None,
    warmup: int = 200,
) -> np.ndarray:
    """Wall time of ``step(i)`` for i in range(count), after ``warmup`` untimed calls.

    ``prepare(i)``, if given, runs untimed before each step (moving the target, say).
    """
    for i in range(warmup):
        if prepare is not None:
            prepare(i % count)
        step(i % count)
    out = np.empty(count)
    for i in range(count):
        if prepare is not None:
            prepare(i)
        start = time.perf_counter()
        step(i)
        out[i] = time.perf_counter() - start
    return out


def panda_target(T0: pin.SE3) -> Callable[[int], pin.SE3]:
    """The hand's target at step ``i``: a tilted 10 cm circle from ``T0``, one turn a second."""

    def target(i: int) -> pin.SE3:
        phase = 2 * np.pi * i * DT
        offset = 0.1 * np.array([np.cos(phase) - 1.0, np.sin(phase), 0.5 * np.sin(phase)])
        return pin.SE3(T0.rotation, T0.translation + offset)

    return target


def panda_stack(robot: tq.Robot, q0: np.ndarray) -> tuple[tq.Stack, tq.tasks.FramePose]:
    """The one weighted level and its hand task, gains 1/dt (the whole error in one step)."""
    robot.update(q0)
    pose = tq.tasks.FramePose(HAND, robot.frame_placement(HAND), gain=1.0 / DT)
    posture = tq.tasks.Posture(robot, q0, gain=1.0 / DT, weight=1e-3)
    limits = [tq.tasks.JointLimits(robot), tq.tasks.VelocityLimits(robot)]
    return tq.Stack([[*limits, pose, posture]]), pose


def taskqp_loop(
    robot: tq.Robot,
    q0: np.ndarray,
    target: Callable[[int], pin.SE3],
    steps: int,
    build_only: bool = False,
) -> tuple[np.ndarray, float]:
    """The timed taskqp steps (update + solve) and the hand's last position error [m].

    ``build_only``: the same closed loop, but only ``robot.update`` and ``Stack.build`` are
    timed; the scheme's solve of those rows runs untimed, before the next step.
    """
    stack, pose = panda_stack(robot, q0)
    q, qdot = q0.copy(), np.zeros(robot.nv)
    built = False  # build_only: a step's rows are built, their solve not yet run

    def solve() -> np.ndarray:
        return tq.solve(robot, stack, scheme="weighted", solver="daqp").qdot

    def move(i: int) -> None:  # untimed: the new target and the integration of the last q̇
        nonlocal q, qdot, built
        if built:  # the last step's solve, the robot still at its q and target
            qdot, built = solve(), False
        pose.set_target(target(i))
        q = pin.integrate(robot.model, q, qdot * DT)

    def step(i: int) -> None:
        nonlocal qdot, built
        robot.update(q)
        if build_only:
            stack.build(robot)
            built = True
        else:
            qdot = solve()

    samples = timed(step, steps, prepare=move)
    if built:
        qdot = solve()
    robot.update(pin.integrate(robot.model, q, qdot * DT))  # the last step's motion
    error = robot.frame_placement(HAND).translation - target(steps - 1).translation
    return samples, float(np.linalg.norm(error))


def hand_written(
    robot: tq.Robot, q0: np.ndarray, target: Callable[[int], pin.SE3], steps: int
) -> np.ndarray:
    """The same step written out by hand: the floor of pinocchio + DAQP calls from Python.

    Frame pose (gain 1/dt), posture at 1e-3, velocity limits and a joint-limit bound
    ``(q_lim − q)/dt`` as variable bounds, one ``daqp.solve``.
    """
    import daqp

    model, data = robot.model, robot.data
    fid = robot.frame_id(HAND)
    lower, upper, vmax = robot.lower, robot.upper, robot.velocity_limits
    eye = np.eye(robot.nv)
    no_rows = np.zeros((0, robot.nv))
    sense = np.zeros(robot.nv, dtype=np.intc)
    q = q0.copy()
    qdot = np.zeros(robot.nv)
    goal = target(0)

    def move(i: int) -> None:
        nonlocal q, goal
        goal = target(i)
        q = pin.integrate(model, q, qdot * DT)

    def step(i: int) -> None:
        nonlocal qdot
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        T = goal.actInv(data.oMf[fid])
        J = pin.Jlog6(T) @ pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL)
        H = J.T @ J + 1e-3 * eye
        f = (J.T @ pin.log6(T).vector + 1e-3 * (q - q0)) / DT
        ub = np.minimum(vmax, (upper - q) / DT)
        lb = np.maximum(-vmax, (lower - q) / DT)
        qdot = daqp.solve(H, f, no_rows, ub, lb, sense)[0]

    return timed(step, steps, prepare=move)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="timed steps a round")
    parser.add_argument("--rounds", type=int, default=3, help="alternate rounds of each")
    parser.add_argument(
        "--build",
        action="store_true",
        help="also time robot.update + Stack.build alone, in the same closed loop",
    )
    args = parser.parse_args()
    robot = tq.robots.load("panda")
    q0 = np.array(PANDA_HOME)
    robot.update(q0)
    target = panda_target(robot.frame_placement(HAND))
    ours, floor, builds = [], [], []
    for _ in range(args.rounds):
        ours.append(taskqp_loop(robot, q0, target, args.steps)[0])
        floor.append(hand_written(robot, q0, target, args.steps))
        if args.build:
            builds.append(taskqp_loop(robot, q0, target, args.steps, build_only=True)[0])
    a, b = np.median(np.concatenate(ours)) * 1e6, np.median(np.concatenate(floor)) * 1e6
    print(
        f"taskqp {tq.__version__} ({tq.__file__}): Panda stack {a:.1f} µs, hand-written "
        f"{b:.1f} µs, ratio {a / b:.2f} (target ≤ 1.6); {args.rounds} rounds of {args.steps}"
    )
    if builds:
        c = np.median(np.concatenate(builds)) * 1e6
        print(
            f"robot.update + Stack.build alone: {c:.1f} µs, {c / b:.2f}× the whole "
            f"hand-written step; the scheme's part: {a - c:.1f} µs"
        )


if __name__ == "__main__":
    main()
