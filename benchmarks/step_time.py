"""Time one full control step (update + linearize + solve), side by side, in one run.

1. The paper stack on the LWR4+ (level 0 joint and velocity limits and the collision level,
   the structure's and the self pairs' distances; levels 1–3 shelf, wall 1, wall 2 with
   3 + 2 + 1 distances; level 4 a speed on joint A3), replayed on the same 2000 states of a
   closed loop, under ``hqp`` (DAQP's native mode and the cascade on every installed
   back-end), ``projector`` (the limits saturated in the null space) and ``weighted``; a
   last row times the native mode on the stack without its collision level.
2. The common Panda stack (frame pose + joint and velocity limits + posture at low weight,
   weighted) against placo on the same stack and the same moving target, and against the
   same step written out by hand (pinocchio calls and one ``daqp.solve``). Moving the target
   (and, for taskqp, integrating q̇) is left out of the timed step. With table 1, the
   ratios the targets are set on follow: the paper stack's native step over the Panda
   stack's, the Panda stack's over the hand-written step.
3. The whole-body stack on Talos (nv = 38, floating base; level 0 both feet ``Contact``,
   joint and velocity limits, the centre of mass over the feet's polygon; level 1 the left
   hand's ``FramePose`` on a moving target; level 2 the head camera's ``Gaze`` at a point;
   level 3 ``Posture`` to half sitting) under ``hqp`` (DAQP's native mode) and ``weighted``,
   against placo on the same tasks and pink on those it has (the feet, the hand, the
   posture and the limits: it has no support polygon and no gaze) and taskqp weighted on
   pink's tasks, each variant in its own closed loop; moving the target and integrating are
   left out of the timed step, as in 2. A last row leaves out the posture (never met: what
   an unmet last level costs the native mode); the scheme's part of taskqp's steps follows.
4. How the HQP (native) step grows: over ``nv`` (the same three levels, limits, a frame pose
   on a moving target and a posture, on the LWR4+, a two-arm Talos, Go2, G1 and Talos), and
   over the number of levels on Talos (level 0 as in 3, then one 3-row task per level).

Usage: ``python benchmarks/step_time.py [--steps N] [--rounds R] [--breakdown]
[--variants NAMES] [--table NAMES] [--body-steps M] [--profile]``. ``--table`` runs only
the named tables, comma-separated, of ``paper``, ``panda``, ``whole-body`` and ``growth``
(default: all four; ``--variants`` without ``--table`` means ``paper``).

Prints median and p95 [µs] and the ratio to the first row of each table; each table pools
``R`` interleaved rounds (the Panda and whole-body tables print each round's median too).
The paper table also prints the scheme's part of each step (after the build).
``--variants`` times only the named variants of the paper table: what runs between two
blocks of a variant (the cascades, say) changes the caches the next one starts from.
Tables 3 and 4 run ``M`` timed steps (default 1000) per variant and round, after 200
untimed ones of the same loop; the variants' loops take turns in blocks of 100 steps.
``--profile`` then runs the Talos HQP loop of table 3 under cProfile and prints the calls
that take the most time.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pinocchio as pin

import taskqp as tq
from taskqp.robots.build import example_robot_data_dir
from taskqp.robots.catalogue import CATALOGUE
from taskqp.robots.panda import HOME as PANDA_HOME
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import KinematicConfig, paper_stack
from taskqp.sims.scenario import approach

sys.path.insert(0, str(Path(__file__).resolve().parent))  # also when loaded from elsewhere
from panda_loop import hand_written, panda_stack, panda_target, timed
from panda_loop import taskqp_loop as taskqp_panda_loop


def peer(module: str, distribution: str | None = None) -> ModuleType:
    """The peer library ``module`` (of pip's ``distribution``) that a table times taskqp against.

    Raises:
        SystemExit: It is not installed; the message says how to install the bench extra.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as error:
        if error.name != module:
            raise  # it is installed, but something it imports is not
        raise SystemExit(
            f"step_time.py: {distribution or module} is not installed: it is a peer of the "
            'bench extra, installed by pip install -e ".[bench]" (or make bench)'
        ) from None


def row(name: str, samples: np.ndarray, reference: float | None) -> str:
    median = np.median(samples) * 1e6
    p95 = np.percentile(samples, 95) * 1e6
    ratio = "" if reference is None else f"{median / reference:6.2f}"
    return f"| {name:<34} | {median:9.1f} | {p95:9.1f} | {ratio:>6} |"


BLOCK = 100
"""States a variant runs back to back in the paper table before the next one takes its turn."""

HEADER = "| {:<34} | {:>9} | {:>9} | {:>6} |\n|{}|{}|{}|{}|".format(
    "variant", "median µs", "p95 µs", "ratio", "-" * 36, "-" * 11, "-" * 11, "-" * 8
)


def table(collected: dict[str, list[float]]) -> None:
    """A table of the samples [s] per variant, each median's ratio to the first variant's."""
    print(HEADER)
    reference = None
    for name, times in collected.items():
        samples = np.array(times)
        print(row(name, samples, reference))
        if reference is None:
            reference = float(np.median(samples) * 1e6)


NO_COLLISION = "hqp daqp_native no-collision"
"""The paper table's variant that times the stack without its collision level."""


def paper(steps: int, rounds: int, only: set[str] | None = None) -> dict[str, float]:
    """The paper table; ``only``: the names of the variants to time (None: all of them).

    Returns each variant's median step [s].
    """
    robot = tq.robots.load("lwr4")
    corner = make_corner(0.10, 10.0, 0)
    approach(robot, corner, standoff=0.13)
    stack, _subtasks, _ = paper_stack(robot, corner, KinematicConfig())
    # level 4 as the stack this table has always timed: an undamped speed on A3 (the
    # redundancy scenario's own level, A1 damped, is left out: its Damping rows send DAQP's
    # native mode to the cascade at every step it is unmet)
    stack = tq.Stack([*stack.levels, [tq.tasks.JointVelocity(robot, "A3", 0.3)]])
    # the states: a closed loop at 1 kHz under HQP (native)
    states = np.empty((steps, robot.nv))
    for i in range(steps):
        states[i] = robot.q
        robot.update(robot.integrate(tq.solve(robot, stack).qdot, 1e-3))
    variants: list[tuple[str, str, str | None]] = [("hqp daqp_native", "hqp", tq.schemes.NATIVE)]
    for name in tq.available_solvers("hqp"):
        if name != tq.schemes.NATIVE:
            variants.append((f"hqp cascade {name}", "hqp", name))
    variants.append(("projector", "projector", None))
    variants.append(("weighted daqp", "weighted", "daqp"))
    # the five strict levels alone: level 0 without the collision level that the trust work
    # added to the paper stack (its structure and self pairs' distances)
    bare = tq.Stack(
        [
            [t for t in stack.levels[0] if not isinstance(t, tq.tasks.CollisionAvoidance)],
            *stack.levels[1:],
        ]
    )
    variants.append((NO_COLLISION, "hqp", tq.schemes.NATIVE))
    if only is not None:
        unknown = only - {name for name, *_ in variants}
        if unknown:
            known = ", ".join(name for name, *_ in variants)
            raise SystemExit(f"--variants: unknown {sorted(unknown)}; known: {known}")
        variants = [v for v in variants if v[0] in only]
    # the variants take turns in blocks of BLOCK consecutive states, each block run back to
    # back as a control loop runs one scheme (its caches are its own last step's), after an
    # untimed step at the state before it; the blocks are short against the machine's drift
    # (a tenth of a second), and each block starts the turn with another variant, so that
    # the drift falls on each alike
    collected: dict[str, list[float]] = {name: [] for name, *_ in variants}
    solves: dict[str, list[float]] = {name: [] for name, *_ in variants}  # the scheme's part
    for round_ in range(rounds + 1):  # a first round to warm up, untimed
        for b, first in enumerate(range(0, steps, BLOCK)):
            turn = variants[b % len(variants) :] + variants[: b % len(variants)]
            for name, scheme, backend in turn:
                timed_stack = bare if name == NO_COLLISION else stack
                robot.update(states[max(first - 1, 0)])
                tq.solve(robot, timed_stack, scheme=scheme, solver=backend)
                for i in range(first, min(first + BLOCK, steps)):
                    start = time.perf_counter()
                    robot.update(states[i])
                    result = tq.solve(robot, timed_stack, scheme=scheme, solver=backend)
                    if round_:
                        collected[name].append(time.perf_counter() - start)
                        solves[name].append(result.timings.solve)
    print(
        f"\nPaper stack, LWR4+, {steps} states of a 1 kHz closed loop (from the approach pose), "
        f"{rounds} rounds, the variants in turn in blocks of {BLOCK} states"
    )
    table(collected)
    print("\nthe scheme's part of those steps (SolveResult.timings.solve, after the build)")
    table(solves)
    return {name: float(np.median(times)) for name, times in collected.items()}


def panda(steps: int, rounds: int) -> float:
    """The Panda table; returns taskqp's median step [s]."""
    robot = tq.robots.load("panda")
    q0 = np.array(PANDA_HOME)
    robot.update(q0)
    T0 = robot.frame_placement("panda_hand")
    dt = 1e-3
    target = panda_target(T0)

    placo = peer("placo")  # the peer, on the same URDF

    share = example_robot_data_dir()
    os.environ.setdefault("ROS_PACKAGE_PATH", str(share))
    urdf = share / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    names = [f"panda_joint{k}" for k in range(1, 8)]

    def placo_round() -> tuple[np.ndarray, float]:
        wrapper = placo.RobotWrapper(str(urdf), placo.Flags.ignore_collisions)
        solver = placo.KinematicsSolver(wrapper)
        solver.mask_fbase(True)
        solver.dt = dt
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(True)
        for name, value in zip(names, q0, strict=True):
            wrapper.set_joint(name, value)
        for finger in ("panda_finger_joint1", "panda_finger_joint2"):
            wrapper.set_joint(finger, 0.04)
        wrapper.update_kinematics()
        frame_task = solver.add_frame_task("panda_hand", T0.homogeneous)
        frame_task.configure("hand", "soft", 1.0, 1.0)
        joints_task = solver.add_joints_task()
        joints_task.set_joints(dict(zip(names, q0, strict=True)))
        joints_task.configure("posture", "soft", 1e-3)
        solver.add_regularization_task(1e-6)

        def retarget(i: int) -> None:  # untimed
            frame_task.T_world_frame = target(i).homogeneous

        def theirs(i: int) -> None:  # timed: solve (linearize + QP + integrate) + update
            solver.solve(True)
            wrapper.update_kinematics()

        samples = timed(theirs, steps, prepare=retarget)
        error = wrapper.get_T_world_frame("panda_hand")[:3, 3] - target(steps - 1).translation
        return samples, float(np.linalg.norm(error))

    # rounds interleaved, so that the machine's drift falls on every variant alike
    collected: dict[str, list[np.ndarray]] = {"ours": [], "placo": [], "floor": []}
    for _ in range(rounds):
        samples, ours_error = taskqp_panda_loop(robot, q0, target, steps)  # the stack anew
        collected["ours"].append(samples)
        samples, placo_error = placo_round()
        collected["placo"].append(samples)
        collected["floor"].append(hand_written(robot, q0, target, steps))
    ours_samples, placo_samples, floor_samples = (
        np.concatenate(collected[k]) for k in ("ours", "placo", "floor")
    )
    medians = [np.median(x) * 1e6 for x in collected["ours"]]
    print(
        f"\nCommon stack, Panda, {rounds} interleaved rounds of {steps} steps at 1 kHz tracking "
        "a moving pose"
    )
    print(HEADER)
    reference = float(np.median(ours_samples) * 1e6)
    print(row("taskqp weighted daqp", ours_samples, None))
    print(row("placo 0.10.2 KinematicsSolver", placo_samples, reference))
    print(row("hand-written pinocchio + daqp", floor_samples, reference))
    print(f"taskqp median per round: {', '.join(f'{m:.1f}' for m in medians)} µs")
    print(
        f"final position error: taskqp {ours_error * 1e3:.2f} mm, placo {placo_error * 1e3:.2f} mm"
    )
    print(
        f"taskqp / hand-written: {np.median(ours_samples) / np.median(floor_samples):.2f} "
        "(target ≤ 1.6)"
    )
    return float(np.median(ours_samples))


def breakdown(steps: int) -> None:
    """Median time of each call of the Panda step, in isolation, at a fixed state."""
    robot = tq.robots.load("panda")
    q0 = np.array(PANDA_HOME)
    stack, pose = panda_stack(robot, q0)
    pose.set_target(pose.target * pin.SE3(np.eye(3), np.array([0.01, 0, 0])))
    limits, speeds, _, posture = stack.levels[0]
    levels = stack.build(robot)
    config = tq.schemes.SchemeConfig()
    from taskqp.schemes.weighted import solve_weighted

    calls: list[tuple[str, Callable[[int], object]]] = [
        ("robot.update", lambda i: robot.update(q0)),
        ("JointLimits.linearize", lambda i: limits.linearize(robot)),
        ("VelocityLimits.linearize", lambda i: speeds.linearize(robot)),
        ("FramePose.linearize", lambda i: pose.linearize(robot)),
        ("Posture.linearize", lambda i: posture.linearize(robot)),
        ("Stack.build", lambda i: stack.build(robot)),
        ("weighted assembly + DAQP", lambda i: solve_weighted(levels, robot.nv, "daqp", config)),
        ("tq.solve in all", lambda i: tq.solve(robot, stack, scheme="weighted", solver="daqp")),
    ]
    print(f"\nPanda step, each call alone, {steps} calls")
    print(HEADER)
    for name, call in calls:
        print(row(name, timed(call, steps), None))


DT = 1e-3
"""The control period of tables 3 and 4 [s] (1 kHz)."""

WARMUP = 200
"""Untimed steps at the start of each closed loop of tables 3 and 4."""

SOLE = [[0.10, 0.06, 0.0], [0.10, -0.06, 0.0], [-0.10, -0.06, 0.0], [-0.10, 0.06, 0.0]]
"""A 20 × 12 cm rectangle about each sole frame's origin (assumed, as in the tests)."""

FEET = ("left_sole_link", "right_sole_link")
HAND = "arm_left_7_link"
CAMERA = "rgbd_optical_frame"


def circle(T0: pin.SE3, radius: float) -> Callable[[int], pin.SE3]:
    """A target that runs a tilted circle of ``radius`` [m] from ``T0``, one turn per second."""

    def target(i: int) -> pin.SE3:
        phase = 2 * np.pi * i * DT
        offset = radius * np.array([np.cos(phase) - 1.0, np.sin(phase), 0.5 * np.sin(phase)])
        return pin.SE3(T0.rotation, T0.translation + offset)

    return target


@dataclass
class Loop:
    """One variant's closed loop at 1 kHz, in four calls.

    Attributes:
        reset: Back to the start (untimed).
        move: ``move(i)``: the target of step ``i`` and the last step's integration (untimed).
        step: The timed control step.
        error: ``error(i)``: the tracked frame's position error [m] once the last step's
            motion, that of step ``i``, is applied.
        met: For a taskqp HQP loop, the share of its steps since ``reset`` at which each
            level was met (status ``"optimal"``); None for the others.
        scheme: For a taskqp loop, the scheme's part [s] (``SolveResult.timings.solve``,
            after the build) of its timed steps, all rounds; None for a peer.
    """

    reset: Callable[[], None]
    move: Callable[[int], None]
    step: Callable[[], None]
    error: Callable[[int], float]
    met: Callable[[], np.ndarray] | None = None
    scheme: Callable[[], list[float]] | None = None


def interleaved(
    loops: dict[str, Loop], steps: int, rounds: int
) -> tuple[dict[str, list[np.ndarray]], dict[str, float]]:
    """Each loop's step times [s] per round, and its last round's final error [m].

    In each round, every loop starts from its reset and runs ``WARMUP`` untimed steps; then
    the loops take turns in blocks of ``BLOCK`` timed steps, as the paper table's variants
    do, each block starting the turn with another loop, so that the machine's drift falls
    on each alike.
    """
    names = list(loops)
    samples: dict[str, list[np.ndarray]] = {name: [] for name in names}
    errors: dict[str, float] = {}
    for _ in range(rounds):
        times = {name: np.empty(steps) for name in names}
        for loop in loops.values():
            loop.reset()
            for i in range(WARMUP):
                loop.move(i)
                loop.step()
        for b, first in enumerate(range(0, steps, BLOCK)):
            for name in names[b % len(names) :] + names[: b % len(names)]:
                loop = loops[name]
                for k in range(first, min(first + BLOCK, steps)):
                    loop.move(WARMUP + k)
                    start = time.perf_counter()
                    loop.step()
                    times[name][k] = time.perf_counter() - start
        for name in names:
            samples[name].append(times[name])
            errors[name] = loops[name].error(WARMUP + steps - 1)
    return samples, errors


def pooled_table(samples: dict[str, list[np.ndarray]]) -> None:
    """A table of the pooled samples [s] per variant, each median's ratio to the first's."""
    table({name: list(np.concatenate(rounds_)) for name, rounds_ in samples.items()})


def round_medians(samples: list[np.ndarray]) -> np.ndarray:
    """Each round's median [µs]."""
    return np.array([np.median(x) * 1e6 for x in samples])


def taskqp_loop(
    robot: tq.Robot,
    stack: tq.Stack,
    scheme: str,
    solver: str | None,
    tracked: tq.tasks.FramePose | tq.tasks.FramePosition,
    target: Callable[[int], pin.SE3],
) -> Loop:
    """A taskqp loop from the robot's home, ``tracked`` on ``target``; timed: update + solve."""
    q0 = robot.home
    q = q0.copy()
    qdot = np.zeros(robot.nv)
    result: tq.SolveResult | None = None
    met = np.zeros(len(stack.levels))  # steps at which each level was met, since reset
    count = 0
    parts: list[float] = []  # the scheme's part of each timed step

    def reset() -> None:
        nonlocal q, qdot, result, count
        q, qdot, result, count = q0.copy(), np.zeros(robot.nv), None, 0
        met[:] = 0.0
        robot.update(q)

    def move(i: int) -> None:  # untimed: the last step's report read, the new target, q
        nonlocal q, count
        if result is not None:
            met[:] += [level.status == "optimal" for level in result.levels]
            count += 1
            if i > WARMUP:  # the last step was timed
                parts.append(result.timings.solve)
        goal = target(i)
        tracked.set_target(goal if isinstance(tracked, tq.tasks.FramePose) else goal.translation)
        q = pin.integrate(robot.model, q, qdot * DT)  # the loop's own q: loops take turns

    def step() -> None:
        nonlocal qdot, result
        robot.update(q)
        result = tq.solve(robot, stack, scheme=scheme, solver=solver)
        qdot = result.qdot

    def error(i: int) -> float:
        robot.update(pin.integrate(robot.model, q, qdot * DT))
        return float(
            np.linalg.norm(robot.frame_placement(tracked.frame).translation - target(i).translation)
        )

    # the weighted scheme meets no level exactly where levels conflict: its statuses say little
    share = (lambda: met / max(count, 1)) if scheme == "hqp" else None
    return Loop(reset, move, step, error, share, lambda: parts)


def print_met(loops: dict[str, Loop]) -> None:
    """For each taskqp HQP loop, the share of its last round's steps at which each level was met."""
    print("share of the last round's steps at which each level was met (status optimal):")
    for name, loop in loops.items():
        if loop.met is not None:
            print(f"  {name}: {', '.join(f'{100 * x:.0f} %' for x in loop.met())}")


@dataclass
class Talos:
    """The whole-body set-up: Talos at half sitting and the places its tasks hold or reach."""

    robot: tq.Robot
    hand: Callable[[int], pin.SE3]  # the hand's moving target
    look: np.ndarray  # the point the camera looks at (world) [m]
    polygon: np.ndarray  # the feet's support polygon at home, counter-clockwise (k, 2) [m]


def talos_setup() -> Talos:
    robot = tq.robots.load("talos")
    robot.update(robot.home)
    hand = circle(robot.frame_placement(HAND), 0.05)
    look = robot.frame_placement(CAMERA).act(np.array([0.05, 0.0, 1.0]))  # 1 m ahead, 5 cm off
    polygon = tq.tasks.SupportPolygon.of_contacts(robot, FEET, SOLE).vertices
    return Talos(robot, hand, look, np.array(polygon))


def talos_level0(robot: tq.Robot, polygon: bool = True) -> list[tq.tasks.Task]:
    """Both feet held (6-D), joint and velocity limits, the centre of mass over the feet."""
    robot.update(robot.home)
    tasks: list[tq.tasks.Task] = [tq.tasks.Contact.here(robot, f, gain=1.0 / DT) for f in FEET]
    tasks += [tq.tasks.JointLimits(robot), tq.tasks.VelocityLimits(robot)]
    if polygon:
        tasks.append(tq.tasks.SupportPolygon.of_contacts(robot, FEET, SOLE))
    return tasks


def talos_stack(
    setup: Talos, gaze: bool = True, polygon: bool = True, posture: bool = True
) -> tuple[tq.Stack, tq.tasks.FramePose]:
    """The whole-body stack and its hand task; without the gaze and the polygon: pink's tasks."""
    robot = setup.robot
    hand = tq.tasks.FramePose(HAND, setup.hand(0), gain=1.0 / DT)
    levels: list[list[tq.tasks.Task]] = [talos_level0(robot, polygon), [hand]]
    if gaze:
        levels.append([tq.tasks.Gaze(CAMERA, setup.look, gain=1.0 / DT)])
    # without the gaze level, the posture's weight keeps its ratio to the hand's (1e-6)
    weight = 1.0 if gaze else 1e-3
    if posture:
        levels.append([tq.tasks.Posture(robot, robot.home, gain=1.0 / DT, weight=weight)])
    return tq.Stack(levels), hand


def talos_urdf() -> str:
    share = example_robot_data_dir()
    os.environ.setdefault("ROS_PACKAGE_PATH", str(share))
    return str(share / "example-robot-data/robots" / CATALOGUE["talos"].urdf)


def placo_loop(setup: Talos) -> Loop:
    """The whole-body tasks on placo's KinematicsSolver, weighted; timed: solve + update.

    The feet are hard frame tasks and the centre of mass a hard polygon constraint (margin
    1 cm, as the polygon task's safety distance); the hand (weight 1), the camera's axis
    (1e-3; an axis-align task whose world axis points at the point, set in the timed step)
    and the joints (1e-6) are soft: the ratios of taskqp's weighted levels 1–3.
    """
    placo = peer("placo")

    robot = setup.robot
    q0 = robot.home
    urdf = talos_urdf()
    names = [name for name in robot.joint_names if name != "root_joint"]
    state: dict[str, Any] = {}  # placo's objects, made anew each round

    def reset() -> None:
        wrapper = placo.RobotWrapper(urdf, placo.Flags.ignore_collisions)
        wrapper.state.q = q0.copy()  # the same model: a free flyer, then the URDF's joints
        wrapper.update_kinematics()
        solver = placo.KinematicsSolver(wrapper)
        solver.mask_fbase(False)
        solver.dt = DT
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(True)
        for foot in FEET:
            solver.add_frame_task(foot, wrapper.get_T_world_frame(foot)).configure(
                foot, "hard", 1.0, 1.0
            )
        clockwise = [np.array(v) for v in setup.polygon[::-1]]  # placo's order
        solver.add_com_polygon_constraint(clockwise, 0.01).configure("com", "hard")
        hand = solver.add_frame_task(HAND, setup.hand(0).homogeneous)
        hand.configure("hand", "soft", 1.0, 1.0)
        axis = solver.add_axisalign_task(
            CAMERA, np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0])
        )
        axis.configure("gaze", "soft", 1e-3)
        joints = solver.add_joints_task()
        joints.set_joints(dict(zip(names, q0[7:], strict=True)))
        joints.configure("posture", "soft", 1e-6)
        solver.add_regularization_task(1e-9)
        state.update(wrapper=wrapper, solver=solver, hand=hand, axis=axis)

    def move(i: int) -> None:
        state["hand"].T_world_frame = setup.hand(i).homogeneous

    def step() -> None:
        wrapper, solver, axis = state["wrapper"], state["solver"], state["axis"]
        ray = setup.look - wrapper.get_T_world_frame(CAMERA)[:3, 3]
        axis.targetAxis_world = ray / np.linalg.norm(ray)
        solver.solve(True)
        wrapper.update_kinematics()

    def error(i: int) -> float:
        here = state["wrapper"].get_T_world_frame(HAND)[:3, 3]
        return float(np.linalg.norm(here - setup.hand(i).translation))

    return Loop(reset, move, step, error)


def pink_loop(setup: Talos) -> Loop:
    """The tasks pink has, through its ``solve_ik`` on qpsolvers' DAQP; timed: update + solve.

    The feet are hard equality constraints (``constraints=``); the hand (cost 1) and the
    posture (cost 1e-3, a weight of 1e-6 on the squared error) are soft; the configuration
    and velocity limits are pink's defaults. pink has no support polygon and no gaze task:
    they are left out. pink gets its own model of the same URDF (it sets attributes on the
    model it is given).
    """
    pink = peer("pink", "pin-pink")

    robot = setup.robot
    q0 = robot.home
    model = pin.buildModelFromUrdf(talos_urdf(), pin.JointModelFreeFlyer())
    configuration = pink.Configuration(model, model.createData(), q0)
    feet = []
    for foot in FEET:
        task = pink.tasks.FrameTask(foot, position_cost=1.0, orientation_cost=1.0)
        task.set_target_from_configuration(configuration)
        feet.append(task)
    hand = pink.tasks.FrameTask(HAND, position_cost=1.0, orientation_cost=1.0)
    posture = pink.tasks.PostureTask(cost=1e-3)
    posture.set_target(q0)
    q = q0.copy()
    v = np.zeros(model.nv)

    def reset() -> None:
        nonlocal q, v
        q, v = q0.copy(), np.zeros(model.nv)
        configuration.update(q)

    def move(i: int) -> None:
        nonlocal q
        hand.set_target(setup.hand(i))
        q = pin.integrate(model, q, v * DT)

    def step() -> None:
        nonlocal v
        configuration.update(q)
        v = pink.solve_ik(configuration, [hand, posture], DT, solver="daqp", constraints=feet)

    def error(i: int) -> float:
        configuration.update(pin.integrate(model, q, v * DT))
        here = configuration.get_transform_frame_to_world(HAND).translation
        return float(np.linalg.norm(here - setup.hand(i).translation))

    return Loop(reset, move, step, error)


def pink_version() -> str | None:
    """The version of pin-pink, or None where it is not installed."""
    try:
        return metadata.version("pin-pink")
    except metadata.PackageNotFoundError:
        return None


def whole_body(steps: int, rounds: int) -> None:
    """Table 3: the whole-body stack on Talos, taskqp against placo and pink."""
    setup = talos_setup()
    robot = setup.robot
    stack, hand = talos_stack(setup)
    hqp, weighted = "taskqp hqp daqp_native", "taskqp weighted daqp"
    placo = f"placo {metadata.version('placo')} KinematicsSolver"
    loops = {
        hqp: taskqp_loop(robot, stack, "hqp", tq.schemes.NATIVE, hand, setup.hand),
        weighted: taskqp_loop(robot, stack, "weighted", "daqp", hand, setup.hand),
        placo: placo_loop(setup),
    }
    pairs = [(hqp, placo, "≤ 5")]
    version = pink_version()
    if version is not None:
        small, small_hand = talos_stack(setup, gaze=False, polygon=False)
        pinks, pink = "taskqp weighted daqp, pink's tasks", f"pink {version} solve_ik (daqp)"
        loops[pinks] = taskqp_loop(robot, small, "weighted", "daqp", small_hand, setup.hand)
        loops[pink] = pink_loop(setup)
        pairs += [(weighted, pink, "≤ 0.5"), (pinks, pink, "")]
    # the posture level is never met (it conflicts with the levels above): what that costs
    bare, bare_hand = talos_stack(setup, posture=False)
    loops["taskqp hqp daqp_native, no posture"] = taskqp_loop(
        robot, bare, "hqp", tq.schemes.NATIVE, bare_hand, setup.hand
    )
    robot.update(robot.home)
    rows = [level.rows for level in tq.solve(robot, stack).levels]
    samples, errors = interleaved(loops, steps, rounds)
    print(
        f"\nWhole-body stack, Talos (nv = {robot.nv}), {rounds} rounds of {steps} steps at 1 kHz "
        f"(after {WARMUP} untimed), in turn in blocks of {BLOCK}, the left hand on a 5 cm "
        f"circle; taskqp's rows per level {', '.join(map(str, rows))}"
        + ("" if version is not None else '; pink is left out: pip install -e ".[bench]" brings it')
    )
    pooled_table(samples)
    medians = {name: round_medians(samples[name]) for name in loops}
    for name in loops:
        print(f"{name} median per round: {', '.join(f'{m:.1f}' for m in medians[name])} µs")
    for ours, theirs, goal in pairs:
        pooled = np.median(np.concatenate(samples[ours])) / np.median(
            np.concatenate(samples[theirs])
        )
        per_round = medians[ours] / medians[theirs]
        print(
            f"{ours} / {theirs}: {pooled:.2f} pooled, {per_round.min():.2f}–{per_round.max():.2f} "
            f"over the rounds" + (f" (target {goal})" if goal else "")
        )
    print_met(loops)
    print(
        "final hand position error [mm]: "
        + ", ".join(f"{name} {error * 1e3:.2f}" for name, error in errors.items())
    )
    print("\nthe scheme's part of taskqp's steps (SolveResult.timings.solve, after the build)")
    table({name: loop.scheme() for name, loop in loops.items() if loop.scheme is not None})


def growth_over_nv(steps: int, rounds: int) -> None:
    """Table 4a: the HQP (native) step of one 3-level stack on robots of growing ``nv``."""
    talos = tq.robots.load("talos")
    home = talos.home
    fixed = {  # all of Talos's joints but its arms', locked at half sitting
        name: float(home[talos.model.joints[talos.model.getJointId(name)].idx_q])
        for name in talos.joint_names
        if name != "root_joint" and not name.startswith("arm_")
    }
    two_arms = tq.robots.load("talos", floating_base=False, locked_joints=fixed)
    robots = [
        ("LWR4+", tq.robots.load("lwr4"), "flange"),
        ("Talos's two arms, fixed", two_arms, HAND),
        ("Go2", tq.robots.load("go2"), "FL_foot"),
        ("G1", tq.robots.load("g1"), "left_rubber_hand"),
        ("Talos", talos, HAND),
    ]
    loops = {}
    for name, robot, frame in robots:
        robot.update(robot.home)
        # 2 cm: on a 5 cm circle the two fixed arms' hand leaves its reach (level 1 unmet)
        target = circle(robot.frame_placement(frame), 0.02)
        pose = tq.tasks.FramePose(frame, target(0), gain=1.0 / DT)
        stack = tq.Stack(
            [
                [tq.tasks.JointLimits(robot), tq.tasks.VelocityLimits(robot)],
                [pose],
                [tq.tasks.Posture(robot, robot.home, gain=1.0 / DT)],
            ]
        )
        loops[f"{name} (nv = {robot.nv})"] = taskqp_loop(
            robot, stack, "hqp", tq.schemes.NATIVE, pose, target
        )
    samples, _ = interleaved(loops, steps, rounds)
    print(
        f"\nHQP (DAQP native) over nv: level 0 joint and velocity limits, level 1 a frame pose "
        f"on a 2 cm circle, level 2 posture; {rounds} rounds of {steps} steps, in turn in "
        f"blocks of {BLOCK}"
    )
    pooled_table(samples)
    print_met(loops)


def growth_over_levels(steps: int, rounds: int) -> None:
    """Table 4b: the HQP (native) step on Talos, level 0 of table 3, then 3-row levels."""
    setup = talos_setup()
    robot = setup.robot
    robot.update(robot.home)
    left = tq.tasks.FramePosition(HAND, setup.hand(0).translation, gain=1.0 / DT)
    added: list[tuple[str, tq.tasks.Task]] = [
        ("left hand position", left),
        (
            "right hand position",
            tq.tasks.FramePosition(
                "arm_right_7_link",
                robot.frame_placement("arm_right_7_link").translation,
                gain=1.0 / DT,
            ),
        ),
        ("camera gaze", tq.tasks.Gaze(CAMERA, setup.look, gain=1.0 / DT)),
        ("centre of mass", tq.tasks.CenterOfMass(robot.center_of_mass(), gain=1.0 / DT)),
        (
            "torso orientation",
            tq.tasks.FrameOrientation(
                "torso_2_link", robot.frame_placement("torso_2_link").rotation, gain=1.0 / DT
            ),
        ),
    ]
    loops = {}
    for count in range(1, len(added) + 1):
        stack = tq.Stack([talos_level0(robot), *([task] for _, task in added[:count])])
        loops[f"{count + 1} levels (+ {added[count - 1][0]})"] = taskqp_loop(
            robot, stack, "hqp", tq.schemes.NATIVE, left, setup.hand
        )
    samples, _ = interleaved(loops, steps, rounds)
    print(
        f"\nHQP (DAQP native) over levels, Talos: level 0 as in the whole-body table (80 rows), "
        f"then one 3-row task per level, each row's name the level it adds; {rounds} "
        f"rounds of {steps} steps, in turn in blocks of {BLOCK}"
    )
    pooled_table(samples)
    print_met(loops)


def profile(steps: int) -> None:
    """Profile the whole-body HQP step on Talos (the timed step only): the top calls."""
    import cProfile
    import pstats

    setup = talos_setup()
    stack, hand = talos_stack(setup)
    loop = taskqp_loop(setup.robot, stack, "hqp", tq.schemes.NATIVE, hand, setup.hand)
    loop.reset()
    profiler = cProfile.Profile()
    for i in range(WARMUP + steps):
        loop.move(i)
        if i >= WARMUP:
            profiler.enable()
        loop.step()
        profiler.disable()
    print(f"\ncProfile of {steps} whole-body HQP steps on Talos (after {WARMUP} unprofiled)")
    stats = pstats.Stats(profiler).strip_dirs()
    stats.sort_stats("tottime").print_stats(20)
    stats.sort_stats("cumulative").print_stats(20)


TABLES = ("paper", "panda", "whole-body", "growth")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds")
    parser.add_argument(
        "--breakdown", action="store_true", help="also time each part of the Panda step"
    )
    parser.add_argument(
        "--variants",
        help="the paper table's variants to time, comma-separated (default: all), e.g. "
        '"hqp daqp_native,projector"; without --table, the other tables are then left out',
    )
    parser.add_argument(
        "--table",
        help=f"the tables to run, comma-separated, of {', '.join(TABLES)} (default: all)",
    )
    parser.add_argument(
        "--body-steps",
        type=int,
        default=1000,
        help="timed steps per variant and round of the whole-body and growth tables",
    )
    parser.add_argument(
        "--profile", action="store_true", help="then cProfile the whole-body HQP step on Talos"
    )
    args = parser.parse_args()
    only = None if args.variants is None else {v.strip() for v in args.variants.split(",")}
    if args.table is not None:
        tables = [t.strip() for t in args.table.split(",")]
        unknown = sorted(set(tables) - set(TABLES))
        if unknown:
            raise SystemExit(f"--table: unknown {unknown}; known: {', '.join(TABLES)}")
    else:
        tables = ["paper"] if only is not None else list(TABLES)
    if {"panda", "whole-body"} & set(tables):
        peer("placo")  # before the first table, not after it
    print(f"taskqp {tq.__version__}, numpy {np.__version__}, pinocchio {pin.__version__}")
    medians = paper(args.steps, args.rounds, only) if "paper" in tables else {}
    if "panda" in tables:
        common = panda(args.steps, args.rounds)
        for name in ("hqp daqp_native", NO_COLLISION):
            if name in medians:
                goal = " (target ≤ 1.2)" if name != NO_COLLISION else ""
                print(
                    f"paper stack {name} / the Panda stack's weighted step: "
                    f"{medians[name] / common:.2f}{goal}"
                )
        if args.breakdown:
            breakdown(args.steps)
    if "whole-body" in tables:
        whole_body(args.body_steps, args.rounds)
    if "growth" in tables:
        growth_over_nv(args.body_steps, args.rounds)
        growth_over_levels(args.body_steps, args.rounds)
    if args.profile:
        profile(args.body_steps)


if __name__ == "__main__":
    main()
