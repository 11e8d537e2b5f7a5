"""Kinematic closed loop of the paper's experiment against known planes (no sensor yet).

``q`` is integrated from the commanded ``q̇`` at the control rate (1 kHz, the LWR4+ FRI
rate). The arm, any of :data:`taskqp.robots.TOOL_ARMS` with the paper's tool, starts at its
home; the part is first brought to the pose the controller believes right (from the
believed corner), then the three plane-to-plane sub-tasks are activated at 0, 2 and 4 s
against the true planes, in strict priority under joint and velocity limits (paper §4).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validation import as_times, check_integer, check_name, check_number, check_positive
from ..exceptions import InvalidInput, ToolNotSupported
from ..robot import Robot
from ..robots import TOOL_ARMS
from ..robots.build import assembly_arm
from ..schemes import SchemeConfig, SolveResult, prepare, solve
from ..stack import Stack
from ..tasks import (
    Damping,
    FramePose,
    JointLimits,
    JointVelocity,
    PlaneToPlane,
    VelocityLimits,
)
from .corner import MATES, Corner, make_corner, part_target
from .redundancy import FourthSubTask, JointMotion, motion_level

SUBTASKS = ("shelf", "wall1", "wall2")
ACTIVATION_MODES = ("held", "enabled")


@dataclass
class ScenarioConfig:
    """Settings shared by the paper's scenarios, with or without the sensor.

    Attributes:
        robot: The arm that carries the paper's tool, one of :data:`taskqp.robots.TOOL_ARMS`
            (``"lwr4"``, ``"iiwa14"``, ``"panda"``; loaded with ``tool=True``). It starts
            at its home, and the structure stands where the scenario puts it
            (:data:`taskqp.sims.corner.NOMINAL_CORNER`) whatever the arm.
        scheme: The scheme (``"hqp"``, ``"projector"``; ``"weighted"`` without sensor).
        solver: QP back-end (the scheme's default if None).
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
        standoff: Approach pose distance added to every target [m] (None: the
            calibration translation plus 3 cm).
    """

    robot: str = "lwr4"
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
    activation_mode: str = "held"
    joint: str | None = None
    joint_speed: float = -0.3
    joint_damping: float = 0.1
    hold_tol: float = 5e-4
    standoff: float | None = None

    def __post_init__(self) -> None:
        check_name("robot", self.robot)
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
        if self.standoff is not None:
            check_positive("standoff", self.standoff, allow_zero=True)
        check_positive("duration", self.duration)
        check_positive("dt", self.dt)
        self.activation = as_times("activation", self.activation, 3)  # type: ignore[assignment]
        check_integer("seed", self.seed, 0)

    @property
    def approach_standoff(self) -> float:
        """Approach distance added to every target [m] (calibration translation + 3 cm)."""
        return self.calib_trans + 0.03 if self.standoff is None else self.standoff

    def motion_joint(self, robot: Robot) -> str:
        """The 4th sub-task's joint on ``robot``: :attr:`joint`, or the robot's first."""
        return robot.joint_names[0] if self.joint is None else self.joint

    def load_robot(self) -> Robot:
        """The scenario's arm, :attr:`robot` with the paper's tool, at its home."""
        from .. import robots

        return robots.load(self.robot, tool=True)


@dataclass
class KinematicConfig(ScenarioConfig):
    """Settings of the kinematic run (known planes, no sensor).

    Attributes:
        redundancy: Add the paper's 4th sub-task, a speed on one joint.
    """

    redundancy: bool = False


@dataclass
class KinematicResult:
    """What the run recorded.

    Attributes:
        times: ``(N,)`` times [s] from the activation of the first sub-task.
        q: ``(N, nv)`` configurations [rad].
        qdot: ``(N, nv)`` commanded joint velocities [rad/s].
        distances: Per sub-task, ``(N, k)`` true point-to-plane distances [m].
        targets: Per sub-task, its target distance [m].
        activation: Per sub-task, its activation time [s].
        part_path: ``(N, 3)`` position of the part [m].
        step_times: ``(N,)`` wall time of each control step [s].
        corner: The believed and true corner.
        scheme: Scheme used.
        solver: Back-end used.
        infeasible: Levels reported infeasible at some step.
        clearance: Per pair category (``"self"``, ``"links_structure"``,
            ``"part_structure"``), the ``(N,)`` smallest true clearance at each step [m],
            against the true structure (:func:`taskqp.sims.sensing.true_clearance`).
        activation_mode: ``"held"`` or ``"enabled"`` (:class:`ScenarioConfig`).
        joint_motion: What the 4th sub-task did (None: no 4th sub-task).
        robot: The arm's name (:attr:`ScenarioConfig.robot`).
    """

    times: NDArray[np.float64]
    q: NDArray[np.float64]
    qdot: NDArray[np.float64]
    distances: dict[str, NDArray[np.float64]]
    targets: dict[str, float]
    activation: dict[str, float]
    part_path: NDArray[np.float64]
    step_times: NDArray[np.float64]
    corner: Corner
    scheme: str
    solver: str
    infeasible: list[int] = field(default_factory=list)
    clearance: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    activation_mode: str = "held"
    joint_motion: JointMotion | None = None
    robot: str = "lwr4"

    def moved_after(self, name: str, start: float) -> float:
        """Largest change of a sub-task's distances from time ``start`` [s] to the end [m]."""
        first = int(np.searchsorted(self.times, start - 1e-12))
        d = self.distances[name][first:]
        return float(np.max(np.abs(d - d[0]))) if d.size else 0.0

    def final_errors(self) -> dict[str, NDArray[np.float64]]:
        """Final distance minus target [m], per sub-task and point."""
        return {k: d[-1] - self.targets[k] for k, d in self.distances.items()}

    def decoupling(self) -> float:
        """Largest change of the shelf distances after the later sub-tasks start [m].

        Measured from the activation of wall 1 to the end: under strict priority the lower
        sub-tasks cannot move the higher one (paper Fig. 4c).
        """
        return self.moved_after("shelf", self.activation["wall1"])

    def convergence_time(self, name: str, tol: float = 5e-4) -> float:
        """Time after activation when a sub-task's error last leaves ``tol`` [s] (nan: never in)."""
        err = np.max(np.abs(self.distances[name] - self.targets[name]), axis=1)
        outside = np.flatnonzero(err > tol)
        if outside.size == 0:
            return 0.0
        if outside[-1] == err.size - 1:
            return float("nan")
        return float(self.times[outside[-1] + 1] - self.activation[name])


def approach(
    robot: Robot, corner: Corner, standoff: float, steps: int = 400, dt: float = 0.02
) -> None:
    """Bring the part to its approach pose, defined in the believed corner (model-based).

    The approach pose is the believed target backed off by ``standoff`` [m] from each plane,
    so that a calibration error of up to that size does not put the part in the structure.

    The scenario runs check the pose reached before they start
    (:func:`taskqp.sims.sensing.check_approach`).
    """
    part = assembly_arm(robot)[1]
    target = part_target(corner.believed, np.asarray(part.half), standoff)
    pose = FramePose(part.frame, target, gain=5.0)
    stack = Stack([[JointLimits(robot), VelocityLimits(robot)], [pose]])
    for _ in range(steps):
        robot.update(robot.integrate(solve(robot, stack).qdot, dt))


def paper_stack(
    robot: Robot, corner: Corner, config: KinematicConfig
) -> tuple[Stack, dict[str, PlaneToPlane], tuple[JointVelocity, Damping] | None]:
    """Levels: limits and collision (structure, self); shelf, wall 1, wall 2; a 4th sub-task.

    The planes are the true ones (the kinematic loop measures them perfectly). The 4th
    sub-task's level (:func:`taskqp.sims.redundancy.motion_level`) is returned apart.
    """
    part = assembly_arm(robot)[1]
    planes = corner.planes("true")
    subtasks = {}
    for name in SUBTASKS:
        face, k, target = MATES[name]
        subtasks[name] = PlaneToPlane(
            part.frame,
            part.face_points(face, k),
            planes[name],
            target,
            config.gain,
            name=name,
            max_rate=config.max_rate,
        )
    # level 0: the limits; the robot, its tool and the part 3 mm clear of the true structure
    # (known here, as the planes are) and 1 mm clear of themselves, as in the sensor loop
    from .sensing import THICKNESS, add_structure, self_avoidance, structure_avoidance

    if not any(name.startswith("structure_") for name in robot.collision.obstacles):
        add_structure(robot, corner.true, THICKNESS)
    levels: list[list] = [
        [
            JointLimits(robot),
            VelocityLimits(robot),
            structure_avoidance(robot),
            self_avoidance(robot),
        ]
    ]
    levels += [[subtasks[name]] for name in SUBTASKS]
    extra = None
    if config.redundancy:
        joint = config.motion_joint(robot)
        extra = motion_level(robot, joint, config.joint_speed, config.joint_damping)
        levels.append(list(extra))
    return Stack(levels), subtasks, extra


class StepLog:
    """What a closed loop records at every control step, shared by the scenario loops."""

    def __init__(
        self, steps: int, dt: float, robot: Robot, subtasks: dict[str, PlaneToPlane]
    ) -> None:
        self.times = np.arange(steps, dtype=float) * dt
        self.q = np.zeros((steps, robot.nq))  # nq ≠ nv on a floating base
        self.qdot = np.zeros((steps, robot.nv))
        self.part_path = np.zeros((steps, 3))
        self.step_times = np.zeros(steps)
        self.distances = {n: np.zeros((steps, t.points.shape[0])) for n, t in subtasks.items()}
        self.infeasible: set[int] = set()
        self.solver = ""

    def record(self, i: int, robot: Robot, result: SolveResult, elapsed: float) -> None:
        """Log step ``i``: state, command, timing, and the levels not met."""
        self.step_times[i] = elapsed
        self.solver = result.solver
        self.infeasible.update(result.infeasible_levels)
        self.q[i] = robot.q
        self.qdot[i] = result.qdot

    def replay(
        self,
        robot: Robot,
        part_frame: str,
        planes: dict[str, PlaneToPlane],
        each: Callable[[int, Robot], None] | None = None,
    ) -> None:
        """After the loop: the part's path and ``planes``' distances at every logged ``q``.

        Ground truth is no part of the controller: it is computed from the trajectory,
        outside the timed loop. ``each(i, robot)``, if given, runs at every step too, with
        the robot at ``q[i]``. The robot is left where it was.
        """
        final = robot.q
        for i, q in enumerate(self.q):
            robot.update(q)
            self.part_path[i] = robot.frame_placement(part_frame).translation
            for name, task in planes.items():
                self.distances[name][i] = task.distance(robot)
            if each is not None:
                each(i, robot)
        robot.update(final)

    def result_fields(
        self, corner: Corner, scheme: str, activation: dict[str, float]
    ) -> dict[str, Any]:
        """The fields of :class:`KinematicResult` this log fills."""
        return {
            "times": self.times,
            "q": self.q,
            "qdot": self.qdot,
            "distances": self.distances,
            "targets": {name: MATES[name][2] for name in SUBTASKS},
            "activation": activation,
            "part_path": self.part_path,
            "step_times": self.step_times,
            "corner": corner,
            "scheme": scheme,
            "solver": self.solver,
            "infeasible": sorted(self.infeasible),
        }


def run_kinematic(
    config: KinematicConfig | None = None,
    robot: Robot | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> KinematicResult:
    """Run the paper's first (or, with ``redundancy``, second) experiment kinematically.

    Args:
        config: Settings.
        robot: The arm :attr:`ScenarioConfig.robot` names, with its tool (loaded if None).
        progress: Called as ``progress(t, duration)`` every 0.5 s of simulated time.

    Raises:
        InvalidInput: ``robot`` is not the arm the config names, or holds no tool.
    """
    cfg = config or KinematicConfig()
    robot = robot or cfg.load_robot()
    if robot.name != cfg.robot:
        raise InvalidInput(
            f"robot: expected the config's arm, {cfg.robot!r}, got robot {robot.name!r}"
        )
    assembly_arm(robot)  # it holds the tool
    corner = make_corner(cfg.calib_trans, cfg.calib_rot, cfg.seed)
    robot.update(robot.home)
    approach(robot, corner, cfg.approach_standoff)
    from .sensing import check_approach

    check_approach(robot, corner)  # refuses to start in contact
    stack, subtasks, motion = paper_stack(robot, corner, cfg)
    activation = dict(zip(SUBTASKS, cfg.activation, strict=True))
    releases = Releases(stack, subtasks, activation, cfg.activation_mode, cfg.gain)
    fourth = None
    if motion is not None:
        fourth = FourthSubTask(stack, motion, cfg.motion_joint(robot), cfg.hold_tol)
    log = StepLog(round(cfg.duration / cfg.dt) + 1, cfg.dt, robot, subtasks)
    settings = SchemeConfig()
    part_frame = assembly_arm(robot)[1].frame
    prepare(cfg.scheme)  # the scheme's kernels now: no control step compiles one
    next_report = 0.0
    for i, t in enumerate(log.times):
        releases.at(float(t))
        if fourth is not None:
            fourth.update(robot, subtasks, releases.all_acting, float(t))
        start = time.perf_counter()
        result = solve(robot, stack, scheme=cfg.scheme, solver=cfg.solver, config=settings)
        log.record(i, robot, result, time.perf_counter() - start)
        robot.update(robot.integrate(result.qdot, cfg.dt))
        if progress is not None and t >= next_report:
            progress(float(t), cfg.duration)
            next_report += 0.5
    joint_motion = None if fourth is None else fourth.what_ended(robot, cfg.scheme, cfg.solver)
    log.replay(robot, part_frame, subtasks)
    from .sensing import true_clearance

    clearance = true_clearance(robot, log.q, corner)
    return KinematicResult(
        **log.result_fields(corner, cfg.scheme, activation),
        clearance=clearance,
        activation_mode=cfg.activation_mode,
        joint_motion=joint_motion,
        robot=cfg.robot,
    )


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

    def hold(self, name: str, lost: bool) -> None:
        """Whether sub-task ``name``'s plane is lost: then it holds (gain 0)."""
        self.lost[name] = lost
        self._set_gain(name)

    def _set_gain(self, name: str) -> None:
        acting = self.released(name) and not self.lost[name]
        self.subtasks[name].gain = self.gain if acting else 0.0
