"""The paper's fourth sub-task (§4, Fig. 5): a joint speed in what the positioning leaves.

Once the three plane-to-plane sub-tasks hold the part, the arm has one degree of freedom
left (6 distances, 7 joints). The fourth sub-task asks one joint for a constant speed in that
freedom; the motion goes on "until it becomes incompatible with the higher priority
sub-tasks", and the robot "finally stabilizes" with the part still in place.

The joint and its sign: A1 (the first joint, the base's vertical axis, on every arm:
``panda_joint1`` on the Panda) at −0.3 rad/s. Along the self-motion the positioning leaves (the
part held at its target), A1 has an extremum: there the free direction no longer moves A1,
the joint is at the end of its self-motion range and the hierarchy stops it. Turning A1
negative swings the elbow away from wall 2, the surface nearest the arm when the part is
placed. The level is damped (:class:`~taskqp.tasks.Damping`, ``μ = 0.1``): near the
extremum the undamped step grows as ``1/n₁`` (``n₁``, A1's share of the free direction) and
the joints would chatter at their speed limits; damped, the speed fades to zero with ``n₁``.

After the run, :func:`what_ended` tells what stopped the joint: the hierarchy (even without
the limits and collision level the positioning leaves it no motion), or a limit (without
that level it would still move; the limits that block it are named).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..robot import Robot
from ..schemes import solve
from ..stack import Stack
from ..tasks import Damping, JointVelocity, PlaneToPlane
from .scenario import Releases, ScenarioConfig

STOPPED = 0.05
"""A joint moving at less than this fraction of the speed it is asked for is stopped."""


@dataclass(frozen=True)
class JointMotion:
    """What the fourth sub-task did.

    Attributes:
        joint: The joint it moves.
        index: That joint's index in ``q̇``.
        speed: The speed asked for [rad/s].
        start: When it started [s] (None: the three sub-tasks never held the part).
        ended_by: ``"hierarchy"`` (the positioning leaves the joint no motion),
            ``"limit"`` (the limits and collision level blocks a motion the positioning
            would leave), ``"still moving"`` (at the end of the run) or ``"not started"``.
        limits: With ``"limit"``, the tasks of the top level that block it.
        final_speed: The joint's speed at the last step [rad/s].
        free_speed: Its speed at the last state with the top level left out [rad/s]: what
            the hierarchy alone leaves.
    """

    joint: str
    index: int
    speed: float
    start: float | None
    ended_by: str
    limits: tuple[str, ...] = field(default_factory=tuple)
    final_speed: float = 0.0
    free_speed: float = 0.0

    def as_dict(self) -> dict[str, object]:
        """Plain data for ``summary.json``."""
        return {
            "joint": self.joint,
            "speed_rad_s": self.speed,
            "start_s": self.start,
            "ended_by": self.ended_by,
            "limits": list(self.limits),
            "final_speed_rad_s": self.final_speed,
            "free_speed_rad_s": self.free_speed,
        }


def motion_level(
    robot: Robot, joint: str, speed: float, damping: float
) -> tuple[JointVelocity, Damping]:
    """The fourth sub-task's level: the joint speed, damped."""
    return (
        JointVelocity(robot, joint, speed, name="joint motion"),
        Damping(robot, damping, name="joint motion damping"),
    )


class FourthSubTask:
    """The 4th sub-task's level in a scenario loop: out of the stack until the part is held.

    An event of the loop (:data:`taskqp.sims.loop.Event`), after the releases.

    Args:
        stack: The stack that holds the level (:func:`motion_level`), disabled here.
        level: The level's joint speed and damping.
        joint: The joint's name.
        hold_tol: It starts once every sub-task acts and every distance is within this
            of its target [m] (:func:`holds`).
        releases: The three sub-tasks' releases: whether they all act.

    Attributes:
        start: When it started [s] (None: not yet).
    """

    def __init__(
        self,
        stack: Stack,
        level: tuple[JointVelocity, Damping],
        joint: str,
        hold_tol: float,
        releases: Releases,
    ):
        self.stack = stack
        self.level = level
        self.joint = joint
        self.hold_tol = hold_tol
        self.releases = releases
        self.start: float | None = None
        for task in level:
            stack.disable(task)

    def __call__(self, step: int, t: float, robot: Robot) -> None:
        """Start at ``t`` [s] if the sub-tasks all act and hold the part."""
        acting = self.releases.all_acting
        if self.start is None and acting and holds(robot, self.releases.subtasks, self.hold_tol):
            for task in self.level:
                self.stack.enable(task)
            self.start = t

    def what_ended(self, robot: Robot, scheme: str, solver: str | None) -> JointMotion:
        """:func:`what_ended` at the robot's current (last) state."""
        return what_ended(robot, self.stack, self.level[0], self.joint, self.start, scheme, solver)


def subtask_events(
    config: ScenarioConfig,
    robot: Robot,
    stack: Stack,
    subtasks: dict[str, PlaneToPlane],
    motion: tuple[JointVelocity, Damping] | None,
) -> tuple[Releases, FourthSubTask | None]:
    """An arm run's events: its sub-tasks' releases, then the 4th sub-task's start.

    As ``config`` sets them (activation times and mode, gain; the 4th sub-task's joint and
    hold tolerance). The second is None where the stack has no 4th sub-task's level
    (``motion``, :func:`motion_level`).
    """
    releases = Releases(
        stack, subtasks, config.activation_times, config.activation_mode, config.gain
    )
    if motion is None:
        return releases, None
    joint = config.motion_joint(robot)
    return releases, FourthSubTask(stack, motion, joint, config.hold_tol, releases)


def holds(robot: Robot, subtasks: dict[str, PlaneToPlane], tol: float) -> bool:
    """Whether every distance of every sub-task is within ``tol`` [m] of its target."""
    return all(
        float(np.max(np.abs(task.distance(robot) - task.target))) <= tol
        for task in subtasks.values()
    )


def self_motion(
    robot: Robot,
    subtasks: dict[str, PlaneToPlane],
    start: NDArray[np.float64],
    sign: float,
    step: float,
    steps: int,
) -> Iterator[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Walk the one direction the sub-tasks leave free, the part kept at its target.

    From ``start`` ``(nq,)``, ``steps`` steps of arc length ``step`` [rad] along the unit
    null direction ``n`` of the sub-tasks' stacked Jacobian ``J`` (turned by ``sign`` at the
    start, then kept continuous), each with the correction ``J⁺(−50 e)`` of the distance
    errors ``e``. Yields every configuration, the start and the one after each step
    (``steps + 1`` in all), with its ``n``; the robot is left at the last one.
    """
    q = np.array(start, dtype=float)
    previous: NDArray[np.float64] | None = None
    for k in range(steps + 1):
        robot.update(q)
        J = np.vstack([task.jacobian(robot) for task in subtasks.values()])
        e = np.concatenate([task.distance(robot) - task.target for task in subtasks.values()])
        n = np.linalg.svd(J)[2][-1]
        n = sign * n if previous is None else (n if n @ previous > 0 else -n)
        previous = n
        yield q, n
        if k < steps:
            q = robot.integrate((n + np.linalg.pinv(J) @ (-50.0 * e)) * step, 1.0)


def what_ended(
    robot: Robot,
    stack: Stack,
    motion: JointVelocity,
    joint: str,
    start: float | None,
    scheme: str,
    solver: str | None,
) -> JointMotion:
    """What stopped the joint, at the robot's current (last) state.

    The joint is stopped if it moves at less than :data:`STOPPED` of its asked speed. Then
    the stack is solved again without its top level (limits and collision): if the joint
    is stopped still, the hierarchy ended the motion; otherwise each top-level task is left
    out alone, and those without which the joint moves are the limits that ended it (all of
    them, if none does alone). The stack is left as it was.
    """
    if start is None:
        return JointMotion(joint, motion.index, motion.velocity, None, "not started")
    threshold = STOPPED * abs(motion.velocity)

    def speed() -> float:
        return float(solve(robot, stack, scheme=scheme, solver=solver).qdot[motion.index])

    final = speed()
    if abs(final) >= threshold:
        return JointMotion(
            joint, motion.index, motion.velocity, start, "still moving", final_speed=final
        )
    top = [task for task in stack.levels[0] if stack.is_enabled(task)]
    for task in top:
        stack.disable(task)
    try:
        free = speed()
    finally:
        for task in top:
            stack.enable(task)
    if abs(free) < threshold:
        return JointMotion(
            joint, motion.index, motion.velocity, start, "hierarchy", (), final, free
        )
    blocking = []
    for task in top:
        stack.disable(task)
        try:
            if abs(speed()) >= threshold:
                blocking.append(task.name)
        finally:
            stack.enable(task)
    names = tuple(blocking) or tuple(task.name for task in top)
    return JointMotion(joint, motion.index, motion.velocity, start, "limit", names, final, free)
