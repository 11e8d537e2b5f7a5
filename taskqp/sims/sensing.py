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
   itself from the start (:data:`STRUCTURE_SAFETY_DISTANCE`, :data:`SELF_SAFETY_DISTANCE`).
   The approach pose is checked against the true structure and the robot itself
   (:func:`check_approach`), and the true clearance of each pair category is recorded after
   the run (:func:`true_clearance`).

Joints are integrated kinematically at the control rate (1 kHz by default). The capture and
the extraction run in the loop (``pipeline="sequential"``) or in a worker process beside it
(``"parallel"``, the planes one sensor period late; :mod:`taskqp.sims.perception`).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import check_integer, check_positive
from ..exceptions import InvalidInput, TaskQPError
from ..geometry import PlaneTracker
from ..geometry.extraction import check_search_points
from ..geometry.plane import Plane
from ..robot import Robot
from ..robots.build import assembly_arm
from ..schemes import prepare, solve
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
from .kinematic import SUBTASKS, KinematicResult, Releases, ScenarioConfig, StepLog, approach
from .perception import PIPELINES, ParallelPerception, Percept, Perception
from .redundancy import FourthSubTask, motion_level
from .world import Occluder, World, check_occluders, structure_boxes

SCENARIOS = ("shelf", "redundancy")


@dataclass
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
        if self.scheme not in ("hqp", "projector"):
            raise InvalidInput(f"scheme: expected 'hqp' or 'projector', got {self.scheme!r}")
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
        lost: Per sub-task, ``(N,)`` whether its plane was lost at that step (the latest
            frame had no match for it; never before the first frame).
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
    lost: dict[str, NDArray[np.bool_]] = field(default_factory=dict)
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


def corner_from_planes(shelf: Plane, wall1: Plane, wall2: Plane) -> pin.SE3:
    """The corner frame of three measured planes.

    The origin is at their intersection, z is the shelf normal exactly (so the shelf box's
    top is the measured shelf), and x points toward wall 1.

    Raises:
        InvalidInput: The planes do not meet in one point (their normals' triple product
            is under 1e-9; the tracker's planes are near the believed, orthogonal ones).
    """
    a, b, c = shelf.normal.tolist(), wall1.normal.tolist(), wall2.normal.tolist()
    bc, ca, ab = _cross(b, c), _cross(c, a), _cross(a, b)
    det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2]  # a · (b × c)
    if abs(det) < 1e-9:
        raise InvalidInput("planes: expected three planes that meet in one point")
    # Cramer's rule for n_i · o = −d_i
    d1, d2, d3 = -shelf.offset / det, -wall1.offset / det, -wall2.offset / det
    origin = [d1 * bc[k] + d2 * ca[k] + d3 * ab[k] for k in range(3)]
    z = a
    along = b[0] * z[0] + b[1] * z[1] + b[2] * z[2]
    x = [along * z[k] - b[k] for k in range(3)]  # −n₁ without its part along z
    norm = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    x = [v / norm for v in x]
    y = _cross(z, x)
    return pin.SE3(np.array((x, y, z)).T, np.array(origin))


def _cross(u: list[float], v: list[float]) -> list[float]:
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _structure_placements(
    corner_frame: pin.SE3, thickness: float
) -> list[tuple[str, pin.SE3, NDArray[np.float64]]]:
    """``(geometry name, placement in the world, half sizes)`` of each structure box."""
    R, p = corner_frame.rotation, corner_frame.translation
    return [
        (f"structure_{name}", pin.SE3(R, p + R.dot(centre)), half)
        for name, (centre, half) in _boxes(thickness).items()
    ]


@functools.cache
def _boxes(thickness: float) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """:func:`structure_boxes` of a thickness, computed once (read-only)."""
    boxes = structure_boxes(thickness)
    for centre, half in boxes.values():
        centre.setflags(write=False)
        half.setflags(write=False)
    return boxes


def add_structure(robot: Robot, corner_frame: pin.SE3, thickness: float) -> list[str]:
    """Add the shelf and wall boxes at ``corner_frame`` as the robot's obstacles; their names."""
    names = []
    for name, placement, half in _structure_placements(corner_frame, thickness):
        robot.collision.add_box(name, 2 * half, placement)
        names.append(name)
    return names


def _move_structure(robot: Robot, corner_frame: pin.SE3, thickness: float) -> None:
    for name, placement, _half in _structure_placements(corner_frame, thickness):
        robot.collision.move_obstacle(name, placement)


def _beliefs(
    subtasks: dict[str, PlaneToPlane],
    held: dict[str, list[tuple[int, Plane]]],
    out: dict[str, NDArray[np.float64]],
) -> Callable[[int, Robot], None]:
    """A replay step that records the distances each sub-task believed at step ``i``.

    Its plane then (the last of ``held`` from a step ≤ ``i``), at the robot's state.
    """
    probes = {
        name: PlaneToPlane(task.frame, task.points, held[name][0][1], task.target)
        for name, task in subtasks.items()
    }
    # the step at which each sub-task's next plane takes over
    changes = {name: iter(held[name][1:]) for name in subtasks}
    upcoming = {name: next(changes[name], None) for name in subtasks}

    def record(i: int, robot: Robot) -> None:
        for name, probe in probes.items():
            while (change := upcoming[name]) is not None and change[0] <= i:
                probe.set_plane(change[1])
                upcoming[name] = next(changes[name], None)
            out[name][i] = probe.distance(robot)

    return record


def run_sensing(
    config: SensingConfig | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> SensingResult:
    """Run a scenario with the depth sensor in the loop.

    Args:
        config: Settings.
        progress: Called as ``progress(t, duration)`` every 0.5 s of simulated time.
    """
    cfg = config or SensingConfig()
    robot = cfg.load_robot()
    description, part = assembly_arm(robot)
    corner: Corner = make_corner(cfg.calib_trans, cfg.calib_rot, cfg.seed)
    thickness = THICKNESS
    world = World(description, corner, thickness, cfg.occluders)
    approach(robot, corner, cfg.approach_standoff)
    check_approach(robot, corner)  # refuses to start in contact
    width, height = cfg.resolution
    sensor = DepthSensor(
        world.model,
        world.data,
        intrinsics=Intrinsics.from_fov(width, height, cfg.fov),
        noise=Noise(cfg.noise, cfg.dropout, cfg.outliers),
        seed=cfg.seed,
    )
    believed = corner.planes("believed")
    true_planes = corner.planes("true")
    tracker = PlaneTracker(
        believed,
        max_angle=cfg.calib_rot + 10.0,
        max_offset=cfg.calib_trans + 0.05,
        min_inliers=cfg.min_inliers,
        reference=tuple(corner.believed.translation),
        smoothing=cfg.plane_smoothing,
        # what the structure's planes hold frame after frame (the corner is static, its
        # faces orthogonal, each seen over more than 5 cm and meeting the other two along
        # an edge), with margins over the sensor's noise: a surface that breaks one of
        # them is no structure plane, whatever its place within the calibration window
        max_turn=4.0,
        max_jump=0.015,
        min_extent=0.05,
        max_skew=6.0,
        max_gap=0.05,
        acquire_together=True,
    )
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
        add_structure(robot, corner.believed, thickness)
        # The links, the gripper, the sensor and the held part against the structure,
        # STRUCTURE_SAFETY_DISTANCE clear. Off until the sensor has seen the three planes: the
        # believed pose is wrong.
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
    activation = dict(zip(SUBTASKS, cfg.activation, strict=True))
    releases = Releases(stack, subtasks, activation, cfg.activation_mode, cfg.gain)
    fourth = None
    if motion is not None:
        fourth = FourthSubTask(stack, motion, cfg.motion_joint(robot), cfg.hold_tol)

    log = StepLog(round(cfg.duration / cfg.dt) + 1, cfg.dt, robot, subtasks)
    steps = log.times.size
    meas_d = {n: np.zeros((steps, t.points.shape[0])) for n, t in subtasks.items()}
    lost = {n: np.zeros(steps, dtype=bool) for n in subtasks}
    truth = {
        n: PlaneToPlane(part.frame, t.points, true_planes[n], t.target) for n, t in subtasks.items()
    }
    split = {"sensing": 0.0, "extraction": 0.0, "control": 0.0, "logging": 0.0}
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
        split["waiting"] = 0.0
    else:
        perception.rehearse(robot.q)
    loop_start = time.perf_counter()
    startup_time = loop_start - startup
    period = 1.0 / cfg.sensor_rate
    next_frame = 0.0
    frames = 0
    next_report = 0.0

    # what the controller believes, replayed after the loop: the plane each sub-task held
    # from a step on, and whether it was lost
    held: dict[str, list[tuple[int, Plane]]] = {n: [(0, t.plane)] for n, t in subtasks.items()}
    # whether each sub-task's plane is lost, from a step on (the steps between are filled in
    # after the loop); before the first frame arrives (one period, in parallel) no frame has
    # missed it yet, and the sub-task runs on the believed plane
    lost_from: dict[str, list[tuple[int, bool]]] = {n: [(0, False)] for n in subtasks}
    clouds: list[tuple[float, NDArray[np.float32]]] = []  # with cloud_points only

    def apply(percept: Percept, step: int) -> None:
        """The planes of a frame reach the controller at ``step``."""
        split["sensing"] += percept.sensing
        split["extraction"] += percept.extraction
        if percept.points is not None:
            clouds.append((percept.time, percept.points))
        tracked = tracker.update(percept.fits)
        for name, task in subtasks.items():
            releases.hold(name, tracked[name].lost)  # do not chase a plane that is not there
            if not tracked[name].lost:
                task.set_plane(tracked[name].plane)
            lost_from[name].append((step, tracked[name].lost))
            held[name].append((step, task.plane))  # the plane it holds from this step on
        if not any(p.lost for p in tracked.values()):
            seen = corner_from_planes(*(tracked[n].plane for n in SUBTASKS))
            gaze.set_target(seen.translation)
            if avoidance is not None:
                _move_structure(robot, seen, thickness)
                stack.enable(avoidance)

    prepare(cfg.scheme)  # the scheme's kernels now: no control step compiles one
    try:
        for i, t in enumerate(log.times.tolist()):
            if t >= next_frame - 1e-12:
                if worker is None:
                    apply(perception(robot.q, float(t)), i)
                else:  # the previous frame arrives as this one is taken
                    # asked for first: the worker starts on it while the previous frame
                    # is read and applied here (the same request, the same planes)
                    worker.submit(robot.q, float(t))
                    if frames:
                        t0 = time.perf_counter()
                        percept = worker.collect()
                        split["waiting"] += time.perf_counter() - t0
                        apply(percept, i)
                frames += 1
                next_frame += period
            releases.at(t)
            if fourth is not None:  # it starts once the three hold the part, as measured
                fourth.update(robot, subtasks, releases.all_acting, t)
            start = time.perf_counter()
            result = solve(robot, stack, scheme=cfg.scheme, solver=cfg.solver)
            elapsed = time.perf_counter() - start
            split["control"] += elapsed
            log.record(i, robot, result, elapsed)
            robot.update(robot.integrate(result.qdot, cfg.dt))
            if progress is not None and t >= next_report:
                progress(float(t), cfg.duration)
                next_report += 0.5
        wall = time.perf_counter() - loop_start  # the worker's stop is not the loop's
    finally:
        if worker is not None:
            worker.close()
    joint_motion = None if fourth is None else fourth.what_ended(robot, cfg.scheme, cfg.solver)
    # the rest of the loop: recording, the measured distances, the integration
    inside = ("control", "waiting") if worker is not None else ("sensing", "extraction", "control")
    split["logging"] = wall - sum(split[k] for k in inside)
    for name, changes in lost_from.items():
        ends = [start for start, _flag in changes[1:]] + [steps]
        for (start, flag), end in zip(changes, ends, strict=True):
            lost[name][start:end] = flag
    # the true and the believed distances, from the trajectory
    log.replay(robot, part.frame, truth, each=_beliefs(subtasks, held, meas_d))
    clearance = true_clearance(robot, log.q, corner)
    return SensingResult(
        **log.result_fields(corner, cfg.scheme, activation),
        measured=meas_d,
        lost=lost,
        frames=frames,
        time_split=split,
        wall_time=wall,
        startup_time=startup_time,
        planes={n: [(float(log.times[i]), plane) for i, plane in h] for n, h in held.items()},
        clouds=clouds,
        clearance=clearance,
        activation_mode=cfg.activation_mode,
        joint_motion=joint_motion,
        robot=cfg.robot,
    )


CLEARANCE_RANGE = 0.1
"""Clearances are resolved up to this distance [m]; a larger one is recorded as this value."""

THICKNESS = 0.03
"""Thickness of the scenarios' shelf and walls [m]."""

STRUCTURE_SAFETY_DISTANCE = 0.003
"""Security distance of the robot, its tool and the held part from the structure [m].

Below the part's nearest target (1 cm), so that the damper never pushes the part back from
a plane it approaches. The sensor loop avoids the structure where it measures it, and the
margin covers part of that measurement's error.
"""

SELF_SAFETY_DISTANCE = 0.001
"""Security distance of the robot and its tool from themselves [m].

Smaller than :data:`STRUCTURE_SAFETY_DISTANCE`: the robot's own geometry is known exactly (it moves
with the kinematics the controller uses), where the structure's is measured. At 3 mm the
target of seed 1 (10 cm / 10°) leaves no elbow swing in which the sensor box clears the
link-5 capsule (1.3 mm at best, ``tests/test_scenario_collision.py``), and the part stops
short of wall 2.
"""


def structure_avoidance(robot: Robot) -> CollisionAvoidance:
    """The scenarios' collision task against the structure, :data:`STRUCTURE_SAFETY_DISTANCE` clear.

    It pairs the robot, its tool and the held part with the structure's boxes, which must
    be added first.
    """
    return CollisionAvoidance(
        robot,
        pairs="environment",
        influence=0.02,
        safety_distance=STRUCTURE_SAFETY_DISTANCE,
        gain=0.3,
    )


def self_avoidance(robot: Robot) -> CollisionAvoidance:
    """The scenarios' collision task of the robot against itself, ``SELF_SAFETY_DISTANCE`` clear.

    Named ``"self"``. The pairs of adjacent links and those touching at home are not in the
    robot's list.
    """
    return CollisionAvoidance(
        robot,
        pairs="self",
        influence=0.02,
        safety_distance=SELF_SAFETY_DISTANCE,
        gain=0.3,
        name="self",
    )


def pair_categories(robot: Robot) -> dict[str, list[int]]:
    """The robot's collision pairs by category, as indices into its pair list.

    ``"self"``: two geometries of the robot (with its tool and part); ``"links_structure"``:
    a link, the gripper or the sensor with a ``structure_*`` obstacle; ``"part_structure"``:
    the held part (geometries named after its frame) with one. Pairs with other obstacles
    (occluders the robot is given) are in no category.
    """
    part = assembly_arm(robot)[1].frame
    own = set(robot.collision.geometry_names)
    out: dict[str, list[int]] = {"self": [], "links_structure": [], "part_structure": []}
    for k, (first, second) in enumerate(robot.collision.pair_names):
        if first in own and second in own:
            out["self"].append(k)
            continue
        mine, other = (first, second) if first in own else (second, first)
        if other.startswith("structure_"):
            held = mine.startswith(f"{part}_")
            out["part_structure" if held else "links_structure"].append(k)
    return out


def with_structure(robot: Robot, corner_frame: pin.SE3, thickness: float = THICKNESS) -> Robot:
    """A second robot of the same model and geometry, with the structure at ``corner_frame``.

    It has the robot's own geometries and self pairs (the pairs filtered out of the robot's
    list stay out) and none of its obstacles; the structure boxes are paired with every
    moving geometry. The robot itself is not changed.
    """
    source = robot.collision.model
    geometry = pin.GeometryModel()
    ids = {}
    for name in robot.collision.geometry_names:
        ids[name] = geometry.addGeometryObject(
            source.geometryObjects[source.getGeometryId(name)].copy()
        )
    for first, second in robot.collision.pair_names:
        if first in ids and second in ids:
            geometry.addCollisionPair(pin.CollisionPair(ids[first], ids[second]))
    twin = Robot(
        robot.model,
        geometry,
        name=robot.name,
        home=robot.home,
        self_collision=False,
        description=robot.description,
    )
    add_structure(twin, corner_frame, thickness)
    return twin


def true_clearance(robot: Robot, q: NDArray[np.float64], corner: Corner) -> dict[str, NDArray]:
    """Per pair category (:func:`pair_categories`), the smallest true clearance at each step.

    Computed from the logged configurations ``q`` ``(N, nq)`` against the TRUE structure
    (not the one the controller measured), after the run: ``(N,)`` signed distances [m],
    negative where two geometries penetrate, capped at :data:`CLEARANCE_RANGE`.
    """
    truth = with_structure(robot, corner.true)
    categories = pair_categories(truth)
    of_pair = {k: name for name, pairs in categories.items() for k in pairs}
    out = {name: np.full(len(q), CLEARANCE_RANGE) for name in categories}
    for i, qi in enumerate(q):
        truth.update(qi)
        for d in truth.collision.distances(max_distance=CLEARANCE_RANGE):
            values = out[of_pair[d.pair]]
            values[i] = min(values[i], d.distance)
    return out


class ApproachInCollision(TaskQPError):
    """The approach pose puts two geometries in contact: the run does not start.

    Attributes:
        names: The two geometry names.
        distance: Their signed distance [m] (< 0: penetration).
    """

    def __init__(self, names: tuple[str, str], distance: float):
        self.names = names
        self.distance = distance
        super().__init__(
            f"approach pose in collision: {names[0]} and {names[1]} at "
            f"{distance * 1e3:.1f} mm (the calibration error exceeds the standoff, or the "
            "arm folds onto itself); refusing to start"
        )


def check_approach(robot: Robot, corner: Corner, clearance: float = 0.0) -> None:
    """Refuse an approach pose closer than ``clearance`` [m] to itself or the true structure.

    Raises:
        ApproachInCollision: A pair is closer (the closest such pair is named).
    """
    truth = with_structure(robot, corner.true)
    truth.update(robot.q)
    closest = min(truth.collision.distances(), key=lambda d: d.distance)
    if closest.distance < clearance:
        raise ApproachInCollision(closest.names, closest.distance)
