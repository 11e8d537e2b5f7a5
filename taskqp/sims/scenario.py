"""The paper's scenario, whatever the arm and however the planes are known.

Its settings (:class:`ScenarioConfig`), its three plane-to-plane sub-tasks
(:data:`SUBTASKS`, released in turn by :class:`Releases`) and the model-based approach that
brings the part near its target first (:func:`approach`). The known-planes run
(:mod:`taskqp.sims.kinematic`) and the sensor-in-the-loop run (:mod:`taskqp.sims.sensing`)
build on them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._validation import as_times, check_integer, check_name, check_number, check_positive
from ..exceptions import InvalidInput, ToolNotSupported, UnknownSolver
from ..robot import Robot
from ..robots import TOOL_ARMS
from ..robots.build import assembly_arm
from ..schemes import SCHEMES, available_solvers, solve
from ..stack import Stack
from ..task import Task
from ..tasks import FramePose, JointLimits, PlaneToPlane, VelocityLimits
from .corner import Corner, part_target

SUBTASKS = ("shelf", "wall1", "wall2")
ACTIVATION_MODES = ("held", "enabled")
APPROACH_TOL = 1e-4
"""How close the part must come to its approach pose (``log6``'s norm of its error, m and
rad together): :func:`approach` counts its steps until then, and a run's verdict fails if it
never does (:func:`taskqp.sims.verdict.check_approach_reached`)."""


@dataclass(kw_only=True)
class RunConfig:
    """Settings every run of the paper's assembly shares, on an arm or a whole-body robot.

    Attributes:
        robot: The robot, by name, among the scenario's (None: the scenario's first).
        scheme: The scheme, one of :attr:`schemes` (the run's: ``"hqp"`` and
            ``"projector"``, and ``"weighted"`` on known planes).
        solver: QP back-end (the scheme's default if None), one the scheme can use here
            (:func:`taskqp.available_solvers`; the projector ignores it).
        duration: Simulated time after the approach [s].
        dt: Control period [s].
        gain: ``λ`` of the plane-to-plane sub-tasks [1/s].
        max_rate: Cap on each distance's rate [m/s]: a large error is closed at a bounded
            speed, which keeps the joints below their limits and the higher sub-tasks still
            (None: no cap).
        activation: Activation time of each sub-task [s] (paper: 0, 2, 4 s).
        calib_trans: Calibration error, translation [m].
        calib_rot: Calibration error, rotation [deg].
        seed: Draws the directions of the calibration error.
        standoff: Approach pose distance added to every target [m] (None: the
            calibration translation plus 3 cm).

    Raises:
        InvalidParameter: A number out of its range (the error names it and the range).
        InvalidInput: A name that is no string, activation times that are not three, or a
            scheme the run does not take (the error lists those it does).
    """

    schemes: ClassVar[tuple[str, ...]] = SCHEMES
    """The schemes the run takes."""

    robot: str | None = None
    scheme: str = "hqp"
    solver: str | None = None
    duration: float = 6.0
    dt: float = 1e-3
    gain: float = 5.0
    max_rate: float | None = 0.3
    activation: tuple[float, float, float] = (0.0, 2.0, 4.0)
    calib_trans: float = 0.10
    calib_rot: float = 10.0
    seed: int = 0
    standoff: float | None = None

    def __post_init__(self) -> None:
        if self.robot is not None:
            check_name("robot", self.robot)
        if self.scheme not in self.schemes:
            expected = ", ".join(repr(name) for name in self.schemes)
            raise InvalidInput(f"scheme: expected one of {expected}, got {self.scheme!r}")
        if self.solver is not None and self.scheme != "projector":  # the projector has none
            check_name("solver", self.solver)
            if self.solver not in available_solvers(self.scheme):  # refused before the run
                raise UnknownSolver(self.solver, available_solvers(self.scheme))
        for name in ("duration", "dt", "gain"):
            check_positive(name, getattr(self, name))
        if self.max_rate is not None:
            check_positive("max_rate", self.max_rate, unit="m/s")
        self.activation = as_times("activation", self.activation, 3)  # type: ignore[assignment]
        check_positive("calib_trans", self.calib_trans, allow_zero=True, unit="m")
        check_positive("calib_rot", self.calib_rot, allow_zero=True, unit="deg")
        check_integer("seed", self.seed, 0)
        if self.standoff is not None:
            check_positive("standoff", self.standoff, allow_zero=True)

    @property
    def activation_times(self) -> dict[str, float]:
        """Per sub-task (:data:`SUBTASKS`), its activation time [s]."""
        return dict(zip(SUBTASKS, self.activation, strict=True))

    @property
    def approach_standoff(self) -> float:
        """Approach distance added to every target [m] (calibration translation + 3 cm)."""
        return self.calib_trans + 0.03 if self.standoff is None else self.standoff


@dataclass(kw_only=True)
class ScenarioConfig(RunConfig):
    """Settings shared by the paper's scenarios on an arm, with or without the sensor.

    The run's own (:class:`RunConfig`), and:

    Attributes:
        robot: The arm that carries the paper's tool, one of :data:`taskqp.robots.TOOL_ARMS`
            (``"lwr4"``, ``"iiwa14"``, ``"panda"``; loaded with ``tool=True``). It starts
            at its home, and the structure stands where the scenario puts it
            (:data:`taskqp.sims.corner.NOMINAL_CORNER`) whatever the arm.
        activation_mode: How a sub-task waits for its activation time: ``"held"`` (the
            paper's reading, §4: "activated by releasing the distance error"; in the stack
            from the start with its distance held, ``ė* = 0``, until its release) or
            ``"enabled"`` (out of the stack until its time).
        joint: Joint of the redundancy sub-task (the 4th; :mod:`taskqp.sims.redundancy`);
            None: the arm's first joint (its base's vertical axis: ``A1`` on the KUKA
            arms, ``panda_joint1`` on the Panda).
        joint_speed: Its speed [rad/s].
        joint_damping: Damping ``μ`` of its level (:class:`~taskqp.tasks.Damping`).
        hold_tol: The 4th sub-task starts once the three are released and every distance
            (as the controller measures it) is within this of its target [m].
    """

    robot: str = "lwr4"
    activation_mode: str = "held"
    joint: str | None = None
    joint_speed: float = -0.3
    joint_damping: float = 0.1
    hold_tol: float = 5e-4

    def __post_init__(self) -> None:
        check_name("robot", self.robot)
        super().__post_init__()
        if self.robot not in TOOL_ARMS:
            raise ToolNotSupported(self.robot, TOOL_ARMS)
        if self.joint is not None:
            check_name("joint", self.joint)
        if self.activation_mode not in ACTIVATION_MODES:
            raise InvalidInput(
                f"activation_mode: expected one of {', '.join(ACTIVATION_MODES)}, "
                f"got {self.activation_mode!r}"
            )
        check_number("joint_speed", self.joint_speed, unit="rad/s")
        check_positive("joint_damping", self.joint_damping)
        check_positive("hold_tol", self.hold_tol, unit="m")

    def motion_joint(self, robot: Robot) -> str:
        """The 4th sub-task's joint on ``robot``: :attr:`joint`, or the robot's first."""
        return robot.joint_names[0] if self.joint is None else self.joint

    def load_robot(self) -> Robot:
        """The scenario's arm, :attr:`robot` with the paper's tool, at its home."""
        from .. import robots

        return robots.load(self.robot, tool=True)


def approach(
    robot: Robot,
    corner: Corner,
    standoff: float,
    first: Sequence[Task] | None = None,
    below: Sequence[Sequence[Task]] = (),
    *,
    solver: str | None = None,
    dt: float = 0.02,
    steps: int = 400,
    tol: float | None = None,
    stop: bool = True,
) -> int | None:
    """Bring the part to its approach pose, defined in the believed corner (model-based).

    The approach pose is the believed target backed off by ``standoff`` [m] from each plane,
    so that a calibration error of up to that size does not put the part in the structure.
    The stack: level ``first`` (None: the joint and velocity limits, the arms' level), the
    part's pose, then the levels ``below`` (a whole-body run's gaze and posture), solved by
    the HQP (on ``solver``, its default if None) and integrated over ``dt`` [s] for at most
    ``steps`` steps, whatever the scheme of the run that follows.

    Returns:
        Without ``tol``, ``steps``. With it, the steps taken until the part is first within
        ``tol`` of its pose (``log6``'s norm; :data:`APPROACH_TOL` in the scenarios), or
        None if it never was; with ``stop`` the approach ends there, without it it runs
        every step (the arms' approach: 8 s at 50 Hz by default).

    The scenario runs check the pose reached before they start
    (:func:`taskqp.sims.structure.check_approach`).
    """
    part = robot.part if robot.part is not None else assembly_arm(robot)[1]
    target = part_target(corner.believed, np.asarray(part.half), standoff)
    pose = FramePose(part.frame, target, gain=5.0)
    level = [JointLimits(robot), VelocityLimits(robot)] if first is None else list(first)
    stack = Stack([level, [pose], *(list(tasks) for tasks in below)])
    reached: int | None = None
    for i in range(steps):
        result = solve(robot, stack, solver=solver)
        robot.update(robot.integrate(result.qdot, dt))
        if tol is not None and reached is None and float(np.linalg.norm(pose.error(robot))) < tol:
            reached = i + 1
            if stop:
                break
    return steps if tol is None else reached


class Releases:
    """When the sub-tasks act: their activation times, in either mode.

    ``"held"``: every sub-task is in the stack from the start with gain 0, so that its
    distance is held (``ė* = 0``), and gets its gain at its time (the paper's "releasing
    the distance error"). ``"enabled"``: a sub-task is out of the stack until its time. A
    sub-task whose plane is lost (:meth:`hold`) has gain 0 whatever its state.
    """

    def __init__(
        self,
        stack: Stack,
        subtasks: dict[str, PlaneToPlane],
        activation: dict[str, float],
        mode: str,
        gain: float,
    ):
        self.stack = stack
        self.subtasks = subtasks
        self.pending = dict(activation)  # the sub-tasks still to release, and when [s]
        self.held = mode == "held"
        self.gain = gain
        self.lost = dict.fromkeys(subtasks, False)
        for task in subtasks.values():
            if self.held:
                task.gain = 0.0
            else:
                stack.disable(task)

    @property
    def all_released(self) -> bool:
        """Whether every sub-task has reached its time."""
        return not self.pending

    @property
    def all_acting(self) -> bool:
        """Whether every sub-task has reached its time and none has its plane lost."""
        return self.all_released and not any(self.lost.values())

    def released(self, name: str) -> bool:
        """Whether sub-task ``name`` has reached its time."""
        return name not in self.pending

    def at(self, t: float) -> None:
        """Release the sub-tasks whose time is ``t`` [s] or earlier."""
        for name in [n for n, start in self.pending.items() if t >= start - 1e-12]:
            del self.pending[name]
            if not self.held:
                self.stack.enable(self.subtasks[name])
            self._set_gain(name)

    def __call__(self, step: int, t: float, robot: Robot) -> None:
        """As an event of the loop (:data:`taskqp.sims.loop.Event`): :meth:`at` ``t``."""
        self.at(t)

    def hold(self, name: str, lost: bool) -> None:
        """Whether sub-task ``name``'s plane is lost: then it holds (gain 0)."""
        self.lost[name] = lost
        self._set_gain(name)

    def _set_gain(self, name: str) -> None:
        acting = self.released(name) and not self.lost[name]
        self.subtasks[name].gain = self.gain if acting else 0.0
