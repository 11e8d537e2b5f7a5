"""Time one full control step (update + linearize + solve), side by side, in one run.

1. The paper stack on the LWR4+ (level 0 joint and velocity limits; levels 1–3 shelf,
   wall 1, wall 2 with 3 + 2 + 1 distances; level 4 a speed on joint A3), replayed on the
   same 2000 states of a closed loop, under ``hqp`` (DAQP's native mode and the cascade on
   every installed back-end), ``projector`` (the limits saturated in the null space) and
   ``weighted``.
2. The common Panda stack (frame pose + joint and velocity limits + posture at low weight,
   weighted) against placo on the same stack and the same moving target. Moving the target
   (and, for taskqp, integrating q̇) is left out of the timed step.

Usage: ``python benchmarks/step_time.py [--steps N] [--rounds R] [--breakdown]
[--variants NAMES]``. Prints median and p95 [µs] and the ratio to the first row of each
table; each table pools ``R`` interleaved rounds (the Panda table prints each round's median
too). The paper table also prints the scheme's part of each step (after the build).
``--variants`` times only the named variants of the paper table: what runs between two
blocks of a variant (the cascades, say) changes the caches the next one starts from.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import taskqp as tq
from taskqp.robots.build import example_robot_data_dir
from taskqp.robots.panda import HOME as PANDA_HOME
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import KinematicConfig, approach, paper_stack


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


def paper(steps: int, rounds: int, only: set[str] | None = None) -> None:
    """The paper table; ``only``: the names of the variants to time (None: all of them)."""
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
                robot.update(states[max(first - 1, 0)])
                tq.solve(robot, stack, scheme=scheme, solver=backend)
                for i in range(first, min(first + BLOCK, steps)):
                    start = time.perf_counter()
                    robot.update(states[i])
                    result = tq.solve(robot, stack, scheme=scheme, solver=backend)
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


def panda(steps: int, rounds: int) -> None:
    robot = tq.robots.load("panda")
    q0 = np.array(PANDA_HOME)
    robot.update(q0)
    T0 = robot.frame_placement("panda_hand")
    dt = 1e-3

    def target(i: int) -> pin.SE3:
        phase = 2 * np.pi * i / 1000.0
        offset = 0.1 * np.array([np.cos(phase) - 1.0, np.sin(phase), 0.5 * np.sin(phase)])
        return pin.SE3(T0.rotation, T0.translation + offset)

    # gain 1/dt: the whole pose error is asked for in one step, as placo's solve does
    pose = tq.tasks.FramePose("panda_hand", T0, gain=1.0 / dt)
    posture = tq.tasks.Posture(robot, q0, gain=1.0 / dt, weight=1e-3)
    stack = tq.Stack([[tq.tasks.JointLimits(robot), tq.tasks.VelocityLimits(robot), pose, posture]])

    q = q0.copy()
    qdot = np.zeros(robot.nv)

    def move(i: int) -> None:  # untimed: the new target and the integration of the last q̇
        nonlocal q
        pose.set_target(target(i))
        q = pin.integrate(robot.model, q, qdot * dt)

    def ours(i: int) -> None:  # timed: update + linearize + solve
        nonlocal qdot
        robot.update(q)
        qdot = tq.solve(robot, stack, scheme="weighted", solver="daqp").qdot

    def ours_round() -> tuple[np.ndarray, float]:
        nonlocal q, qdot
        q, qdot = q0.copy(), np.zeros(robot.nv)
        robot.update(q0)
        samples = timed(ours, steps, prepare=move)
        robot.update(pin.integrate(robot.model, q, qdot * dt))  # the last step's motion
        error = robot.frame_placement("panda_hand").translation - target(steps - 1).translation
        return samples, float(np.linalg.norm(error))

    import placo  # the peer, on the same URDF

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
        samples, ours_error = ours_round()
        collected["ours"].append(samples)
        samples, placo_error = placo_round()
        collected["placo"].append(samples)
        collected["floor"].append(hand_written(robot, q0, target, steps, dt))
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


def hand_written(
    robot: tq.Robot, q0: np.ndarray, target: Callable[[int], pin.SE3], steps: int, dt: float
) -> np.ndarray:
    """The same step written out by hand: the floor of pinocchio + DAQP calls from Python.

    Frame pose (gain 1/dt), posture at 1e-3, velocity limits and a joint-limit bound
    ``(q_lim − q)/dt`` as variable bounds, one ``daqp.solve``.
    """
    import daqp

    model, data = robot.model, robot.data
    fid = robot.frame_id("panda_hand")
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
        q = pin.integrate(model, q, qdot * dt)

    def step(i: int) -> None:
        nonlocal qdot
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        T = goal.actInv(data.oMf[fid])
        J = pin.Jlog6(T) @ pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL)
        H = J.T @ J + 1e-3 * eye
        f = (J.T @ pin.log6(T).vector + 1e-3 * (q - q0)) / dt
        ub = np.minimum(vmax, (upper - q) / dt)
        lb = np.maximum(-vmax, (lower - q) / dt)
        qdot = daqp.solve(H, f, no_rows, ub, lb, sense)[0]

    return timed(step, steps, prepare=move)


def breakdown(steps: int) -> None:
    """Median time of each call of the Panda step, in isolation, at a fixed state."""
    robot = tq.robots.load("panda")
    q0 = np.array(PANDA_HOME)
    robot.update(q0)
    dt = 1e-3
    goal = robot.frame_placement("panda_hand") * pin.SE3(np.eye(3), np.array([0.01, 0, 0]))
    limits = tq.tasks.JointLimits(robot)
    speeds = tq.tasks.VelocityLimits(robot)
    pose = tq.tasks.FramePose("panda_hand", goal, gain=1.0 / dt)
    posture = tq.tasks.Posture(robot, q0, gain=1.0 / dt, weight=1e-3)
    stack = tq.Stack([[limits, speeds, pose, posture]])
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
        '"hqp daqp_native,projector"; the Panda table is then left out',
    )
    args = parser.parse_args()
    print(f"taskqp {tq.__version__}, numpy {np.__version__}, pinocchio {pin.__version__}")
    only = None if args.variants is None else {v.strip() for v in args.variants.split(",")}
    paper(args.steps, args.rounds, only)
    if only is not None:
        return
    panda(args.steps, args.rounds)
    if args.breakdown:
        breakdown(args.steps)


if __name__ == "__main__":
    main()
