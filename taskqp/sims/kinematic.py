"""Kinematic closed loop of the paper's experiment against known planes (no sensor yet).

``q`` is integrated from the commanded ``q̇`` at the control rate (1 kHz, the LWR4+ FRI
rate). The arm, any of :data:`taskqp.robots.TOOL_ARMS` with the paper's tool, starts at its
home; the part is first brought to the pose the controller believes right (from the
believed corner), then the three plane-to-plane sub-tasks are activated at 0, 2 and 4 s
against the true planes, in strict priority under joint and velocity limits (paper §4).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..exceptions import InvalidInput
from ..robot import Robot
from ..robots.build import assembly_arm
from ..stack import Stack
from ..tasks import Damping, JointLimits, JointVelocity, PlaneToPlane, VelocityLimits
from .corner import MATES, Corner, make_corner
from .loop import Event, control_loop
from .record import KinematicResult, StepLog
from .redundancy import motion_level, subtask_events
from .scenario import APPROACH_TOL, SUBTASKS, ScenarioConfig, approach
from .structure import (
    add_structure,
    check_approach,
    has_structure,
    self_avoidance,
    structure_avoidance,
    true_clearance,
)


@dataclass(kw_only=True)
class KinematicConfig(ScenarioConfig):
    """Settings of the kinematic run (known planes, no sensor).

    Attributes:
        redundancy: Add the paper's 4th sub-task, a speed on one joint.
    """

    redundancy: bool = False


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
    if not has_structure(robot):
        add_structure(robot, corner.true, corner.structure)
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


def run_kinematic(
    config: KinematicConfig | None = None,
    robot: Robot | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> KinematicResult:
    """Run the paper's first (or, with ``redundancy``, second) experiment kinematically.

    Args:
        config: Settings.
        robot: The arm :attr:`ScenarioConfig.robot` names, with its tool (loaded if None).
        progress: Called as ``progress(t, duration)`` every 0.1 s of simulated time
            (:data:`~taskqp.sims.loop.PROGRESS_PERIOD`).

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
    approach_steps = approach(robot, corner, cfg.approach_standoff, tol=APPROACH_TOL, stop=False)
    check_approach(robot, corner)  # refuses to start in contact
    stack, subtasks, motion = paper_stack(robot, corner, cfg)
    releases, fourth = subtask_events(cfg, robot, stack, subtasks, motion)
    events: list[Event] = [releases] if fourth is None else [releases, fourth]
    log = StepLog.over(cfg.duration, cfg.dt, robot, subtasks)
    control_loop(robot, stack, log, cfg.scheme, cfg.solver, events, progress)
    joint_motion = None if fourth is None else fourth.what_ended(robot, cfg.scheme, cfg.solver)
    log.replay(robot, assembly_arm(robot)[1].frame, subtasks)
    clearance = true_clearance(robot, log.q, corner)
    return KinematicResult(
        **log.result_fields(corner, cfg.scheme, cfg.activation_times, approach_steps),
        clearance=clearance,
        activation_mode=cfg.activation_mode,
        joint_motion=joint_motion,
        robot=cfg.robot,
    )
