"""The paper's experiments with the depth sensor in the loop, in MuJoCo.

The controller believes the corner is at its nominal pose; the MuJoCo world holds the true
one. The part goes to the approach pose computed from the believed corner (model-based,
backed off by the size of the calibration error); from then on the planes come from the
sensor only:

1. every sensor period (30 Hz by default) the depth sensor casts its rays, planes are
   extracted (RANSAC + SVD refit, normals toward the sensor), taken to the world with the
   sensor pose at capture (robot kinematics) and matched to the expected planes by normal;
2. each plane-to-plane sub-task gets its plane; between frames the plane stays fixed in the
   world and the distance is predicted from the kinematics; a lost plane holds its task
   (zero desired rate) until it is seen again;
3. below the sub-tasks, a gaze task keeps the sensor's optical axis on the (measured)
   corner, so that the three planes stay in view, and a posture task takes what is left;
4. when all three planes are seen, the structure's collision boxes move to the measured
   corner, so that collision avoidance (top level, with the joint and velocity limits) acts
   on what the sensor sees; it keeps the links, the gripper, the sensor and the held part
   3 mm clear of it (below the part's nearest target, 1 cm), and the robot 1 mm clear of
   itself from the start (:data:`~taskqp.sims.structure.STRUCTURE_SAFETY_DISTANCE`,
   :data:`~taskqp.sims.structure.SELF_SAFETY_DISTANCE`).
   The approach pose is checked against the true structure and the robot itself
   (:func:`~taskqp.sims.structure.check_approach`), and the true clearance of each pair
   category is recorded after the run (:func:`~taskqp.sims.structure.true_clearance`).

Joints are integrated kinematically at the control rate (1 kHz by default). The capture and
the extraction run in the loop (``pipeline="sequential"``) or in a worker process beside it
(``"parallel"``, the planes one sensor period late; :mod:`taskqp.sims.perception`).

The pieces: the scenario (:mod:`~taskqp.sims.scenario`), the structure as obstacles and its
clearances (:mod:`~taskqp.sims.structure`), the MuJoCo world (:mod:`~taskqp.sims.world`),
the perception (:mod:`~taskqp.sims.perception`), the planes fed back to the controller
(:mod:`~taskqp.sims.feedback`), the record (:mod:`~taskqp.sims.record`), the loop
(:mod:`~taskqp.sims.loop`); the stack and the wiring are here.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from .._validation import check_integer, check_positive
from ..exceptions import InvalidInput
from ..geometry.extraction import check_search_points
from ..geometry.plane import Plane
from ..robot import Robot
from ..robots.build import assembly_arm
from ..sensors import DepthSensor, Intrinsics, Noise
from ..sensors.depth import check_resolution
from ..stack import Stack
from ..tasks import (
    CollisionAvoidance,
    Gaze,
    JointLimits,
    PlaneToPlane,
    Posture,
    VelocityLimits,
)
from .corner import MATES, Corner, make_corner
from .feedback import PlaneFeedback, structure_tracker
from .loop import Event, Frames, control_loop
from .perception import PIPELINES, ParallelPerception, Perception
from .record import KinematicResult, StepLog
from .redundancy import motion_level, subtask_events
from .scenario import APPROACH_TOL, SUBTASKS, ScenarioConfig, approach
from .structure import (
    add_structure,
    check_approach,
    self_avoidance,
    structure_avoidance,
    true_clearance,
)
from .world import Occluder, World, check_occluders

SCENARIOS = ("shelf", "redundancy")


@dataclass(kw_only=True)
class SensingConfig(ScenarioConfig):
    """Settings of a sensor-in-the-loop run (the shared ones: :class:`ScenarioConfig`).

    Attributes:
        scenario: ``"shelf"`` (paper Fig. 4) or ``"redundancy"`` (Fig. 5: a 4th sub-task,
            a speed on one joint once the three hold the part; :mod:`taskqp.sims.redundancy`).
        noise: ``"none"`` or ``"kinect"``.
        dropout: Fraction of missing depth pixels.
        outliers: Fraction of wild depth pixels.
        resolution: Depth image ``(width, height)`` [px], up to 320×240.
        fov: Horizontal field of view [deg] (87°, a short-range depth camera's: at 15–30 cm
            the sensor must see the three planes around the part).
        sensor_rate: Depth frames per second [Hz].
        threshold: RANSAC inlier distance [m].
        min_inliers: Fewest points for a plane to count as seen.
        search_points: The planes are searched for on at most this many points of a frame
            (evenly strided), then refitted on all of them (None: search them all); see
            :func:`taskqp.geometry.extract_planes`.
        predict_planes: Each frame's plane search starts from the previous frame's planes,
            taken to the sensor's new pose (RANSAC then looks only for the ones they miss);
            False: each frame is searched from scratch.
        plane_smoothing: Weight of a new frame in each plane's estimate (1: no smoothing);
            the structure is static, so its planes in the world can be averaged.
        collision: Collision avoidance against the measured structure.
        occluders: Boxes in the world that the sensor sees but the robot does not.
        pipeline: ``"sequential"`` (each frame's planes reach the controller at capture)
            or ``"parallel"`` (capture and extraction in a worker process on another core,
            the planes arriving one sensor period after capture; see
            :mod:`taskqp.sims.perception`).
        cloud_points: Keep at most this many points of each depth frame, evenly spread,
            in :attr:`SensingResult.clouds` (for a replay, :mod:`taskqp.replay`; 0: none).
            A frame's points take 12 bytes each in memory.

    ``scheme`` is ``"hqp"`` or ``"projector"``; both run the same stack (the projector
    saturates the inequality rows, see :mod:`taskqp.schemes.projector`).
    """

    schemes: ClassVar[tuple[str, ...]] = ("hqp", "projector")

    scenario: str = "shelf"
    noise: str = "kinect"
    dropout: float = 0.0
    outliers: float = 0.0
    resolution: tuple[int, int] = (80, 60)
    fov: float = 87.0
    sensor_rate: float = 30.0
    threshold: float = 0.006
    min_inliers: int = 40
    search_points: int | None = 4800
    predict_planes: bool = True
    plane_smoothing: float = 0.3
    collision: bool = True
    occluders: tuple[Occluder, ...] = ()
    pipeline: str = "sequential"
    cloud_points: int = 0

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.pipeline not in PIPELINES:
            raise InvalidInput(
                f"pipeline: expected one of {', '.join(PIPELINES)}, got {self.pipeline!r}"
            )
        if self.scenario not in SCENARIOS:
            raise InvalidInput(
                f"scenario: expected one of {', '.join(SCENARIOS)}, got {self.scenario!r}"
            )
        check_positive("sensor_rate", self.sensor_rate)
        check_search_points(self.search_points)
        check_integer("cloud_points", self.cloud_points, 0)
        self.resolution = check_resolution("resolution", self.resolution)
        self.occluders = check_occluders("occluders", self.occluders)
        Noise(self.noise, self.dropout, self.outliers)  # the noise settings, checked there
        Intrinsics.from_fov(*self.resolution, self.fov)  # and the field of view


@dataclass
class SensingResult(KinematicResult):
    """A kinematic result plus what the sensor loop measured.

    Attributes:
        measured: Per sub-task, ``(N, k)`` distances the controller believed [m].
        frames: Number of depth frames captured.
        time_split: Wall time [s] of sensing (ray casting), extraction, control
            (:func:`taskqp.solve`), logging (the rest of the loop: recording, progress,
            integration) and, with the parallel pipeline, waiting for the worker. In
            parallel, sensing and extraction run beside the loop and are not part of it.
        wall_time: Wall time of the whole loop [s], from its first step to its last (the
            worker's stop after it is not counted).
        startup_time: Wall time [s] of starting the perception before the loop: in
            parallel the worker's fork, and in both pipelines a rehearsal of two frames
            (:meth:`Perception.rehearse`), as a sensor driver runs before the controller
            engages. Not part of :attr:`wall_time`.
        planes: Per sub-task, ``(time [s], plane)``: the plane it held from that time on,
            in the world frame; the believed plane from 0, then one entry per depth frame
            that reached the controller (a lost plane's entry repeats the plane held).
        clouds: ``(capture time [s], (k, 3) points [m])`` of each depth frame that reached
            the controller, in the world frame; empty unless
            :attr:`SensingConfig.cloud_points` is set.
    """

    measured: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    frames: int = 0
    time_split: dict[str, float] = field(default_factory=dict)
    wall_time: float = 0.0
    startup_time: float = 0.0
    planes: dict[str, list[tuple[float, Plane]]] = field(default_factory=dict)
    clouds: list[tuple[float, NDArray[np.float32]]] = field(default_factory=list)

    @property
    def real_time_factor(self) -> float:
        """Simulated time over the loop's wall time."""
        return float(self.times[-1] / self.wall_time) if self.wall_time > 0 else float("nan")


@dataclass
class SensingStack:
    """The sensor loop's stack and the tasks the loop drives.

    Attributes:
        stack: Level 0 the joint and velocity limits, collision against the structure
            (off until the three planes are seen: the believed pose is wrong) and against
            the robot itself; then shelf, wall 1, wall 2; the 4th sub-task's level in the
            redundancy scenario; the gaze at the corner beside a tighter speed box; the
            posture.
        subtasks: The plane-to-plane sub-tasks, on the believed planes.
        gaze: The sensor's gaze at the (believed, then measured) corner.
        avoidance: The collision task against the structure, or None without collision.
        motion: The 4th sub-task's level (:func:`~taskqp.sims.redundancy.motion_level`),
            or None.
    """

    stack: Stack
    subtasks: dict[str, PlaneToPlane]
    gaze: Gaze
    avoidance: CollisionAvoidance | None
    motion: tuple | None


def sensing_stack(robot: Robot, corner: Corner, cfg: SensingConfig) -> SensingStack:
    """The stack of the sensor loop on ``robot``, which holds the paper's tool.

    With :attr:`SensingConfig.collision`, the structure's boxes are added to the robot's
    collision scene at the believed corner.
    """
    part = assembly_arm(robot)[1]
    believed = corner.planes("believed")
    subtasks = {
        name: PlaneToPlane(
            part.frame,
            part.face_points(MATES[name][0], MATES[name][1]),
            believed[name],
            MATES[name][2],
            cfg.gain,
            name=name,
            max_rate=cfg.max_rate,
        )
        for name in SUBTASKS
    }
    avoidance: CollisionAvoidance | None = None
    top: list = [JointLimits(robot), VelocityLimits(robot)]
    if cfg.collision:
        add_structure(robot, corner.believed, corner.structure)
        avoidance = structure_avoidance(robot)
        top.append(avoidance)
    top.append(self_avoidance(robot))  # the robot's own geometry: true, on from the start
    levels: list[list] = [top]
    levels += [[subtasks[name]] for name in SUBTASKS]
    motion = None
    if cfg.scenario == "redundancy":  # the 4th sub-task, damped (taskqp.sims.redundancy)
        motion = motion_level(robot, cfg.motion_joint(robot), cfg.joint_speed, cfg.joint_damping)
        levels.append(list(motion))
    # below the sub-tasks: the sensor keeps looking at the corner (all three planes in view),
    # and the configuration stays near the approach one with whatever freedom is left
    gaze = Gaze("sensor", corner.believed.translation, gain=2.0, name="gaze")
    gaze.max_rate = 0.3  # turn the view gently [1/s]
    # in the same level, a tighter speed box: the view is worth slow joint motion only
    gentle = VelocityLimits(robot, scale=0.15, name="gentle")
    levels.append([gaze, gentle])
    levels.append([Posture(robot, robot.q, gain=1.0, name="posture")])
    stack = Stack(levels)
    if avoidance is not None:
        stack.disable(avoidance)
    return SensingStack(stack, subtasks, gaze, avoidance, motion)


def run_sensing(
    config: SensingConfig | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> SensingResult:
    """Run a scenario with the depth sensor in the loop.

    Args:
        config: Settings.
        progress: Called as ``progress(t, duration)`` every 0.1 s of simulated time
            (:data:`~taskqp.sims.loop.PROGRESS_PERIOD`).
    """
    cfg = config or SensingConfig()
    robot = cfg.load_robot()
    description, part = assembly_arm(robot)
    corner: Corner = make_corner(cfg.calib_trans, cfg.calib_rot, cfg.seed)
    world = World(description, corner, cfg.occluders)
    approach_steps = approach(robot, corner, cfg.approach_standoff, tol=APPROACH_TOL, stop=False)
    check_approach(robot, corner)  # refuses to start in contact
    width, height = cfg.resolution
    sensor = DepthSensor(
        world.model,
        world.data,
        intrinsics=Intrinsics.from_fov(width, height, cfg.fov),
        noise=Noise(cfg.noise, cfg.dropout, cfg.outliers),
        seed=cfg.seed,
    )
    built = sensing_stack(robot, corner, cfg)
    stack, subtasks = built.stack, built.subtasks
    releases, fourth = subtask_events(cfg, robot, stack, subtasks, built.motion)
    tracker = structure_tracker(
        corner, cfg.calib_trans, cfg.calib_rot, cfg.min_inliers, cfg.plane_smoothing
    )
    feedback = PlaneFeedback(
        tracker, subtasks, releases, built.gaze, robot, stack, built.avoidance, corner.structure
    )
    log = StepLog.over(cfg.duration, cfg.dt, robot, subtasks)
    steps = log.times.size
    startup = time.perf_counter()
    rng = np.random.default_rng(cfg.seed + 1)  # the extraction's
    perception = Perception(
        world,
        sensor,
        cfg.threshold,
        cfg.min_inliers,
        rng,
        search_points=cfg.search_points,
        predict=cfg.predict_planes,
        keep_points=cfg.cloud_points,
    )
    # the perception is started, and rehearsed, before the loop: a sensor driver runs
    # before the controller engages (the random streams the rehearsal draws from are
    # restored); the time it takes is reported apart, as startup_time
    worker = None
    if cfg.pipeline == "parallel":
        worker = ParallelPerception(perception, rehearse=robot.q)
    else:
        perception.rehearse(robot.q)
    # a frame's planes reach the sub-tasks at capture, or, from the worker, one period late
    frames = Frames(perception if worker is None else worker.exchange, feedback, cfg.sensor_rate)
    events: list[Event] = [frames, releases]
    if fourth is not None:  # it starts once the three hold the part, as measured
        events.append(fourth)
    loop_start = time.perf_counter()
    startup_time = loop_start - startup
    try:
        control_loop(robot, stack, log, cfg.scheme, cfg.solver, events, progress)
        wall = time.perf_counter() - loop_start  # the worker's stop is not the loop's
    finally:
        if worker is not None:
            worker.close()
    joint_motion = None if fourth is None else fourth.what_ended(robot, cfg.scheme, cfg.solver)
    split = {
        "sensing": feedback.sensing,
        "extraction": feedback.extraction,
        "control": float(log.step_times.sum()),
    }
    if worker is not None:
        split["waiting"] = worker.waiting
    # the rest of the loop: recording, the measured distances, the integration
    inside = ("control", "waiting") if worker is not None else ("sensing", "extraction", "control")
    split["logging"] = wall - sum(split[k] for k in inside)
    # the true and the believed distances, from the trajectory
    true_planes = corner.planes("true")
    truth = {
        n: PlaneToPlane(part.frame, t.points, true_planes[n], t.target) for n, t in subtasks.items()
    }
    measured = {n: np.zeros((steps, t.points.shape[0])) for n, t in subtasks.items()}
    log.replay(robot, part.frame, truth, each=feedback.beliefs(measured))
    clearance = true_clearance(robot, log.q, corner)
    return SensingResult(
        **log.result_fields(corner, cfg.scheme, cfg.activation_times, approach_steps),
        measured=measured,
        lost=feedback.lost(steps),
        frames=frames.frames,
        time_split=split,
        wall_time=wall,
        startup_time=startup_time,
        planes=feedback.planes(log.times),
        clouds=feedback.clouds,
        clearance=clearance,
        activation_mode=cfg.activation_mode,
        joint_motion=joint_motion,
        robot=cfg.robot,
    )
