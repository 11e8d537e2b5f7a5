"""The paper's assembly on any robot that can hold the part: what the whole-body runs share.

A robot holds the paper's part (:func:`with_part`); the structure is a corner of three
planes whose true pose is off the believed one by a calibration error; the part is brought
to the believed target off by a standoff (:func:`~taskqp.sims.scenario.approach`), then the
three plane-to-plane sub-tasks (:func:`plane_subtasks`) are released in turn
(:func:`assemble`, in :func:`~taskqp.sims.loop.control_loop`), against the true planes or,
with a camera (:attr:`AssemblyConfig.sensor`, :mod:`taskqp.sims.camera`), against the
planes it measures. The runs record the trajectory, and the true distances are computed
from it afterwards (:meth:`Assembly.replay`), outside the timed loop.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import ClassVar, TypeVar

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._joints import is_revolute
from .._validation import check_positive
from ..collision.scene import adjacent
from ..exceptions import InvalidInput
from ..robot import Robot
from ..robots.description import PartGeometry
from ..robots.tool import PART as _TOOL_PART
from ..stack import Stack
from ..task import Task
from ..tasks import PlaneToPlane, Posture
from .camera import Camera, SensingRecord, SensorLoop, SensorSettings
from .corner import MATES, Corner, Structure, calibration_error
from .loop import Event, control_loop
from .record import FinalErrors, StepLog
from .report import PlotData, draw, json_ready, save_trajectory
from .scenario import APPROACH_TOL, SUBTASKS, Releases, RunConfig, approach
from .structure import (
    add_structure,
    check_approach,
    closest_pairs,
    has_structure,
    move_structure,
    structure_avoidance,
)
from .verdict import Check, Tolerances, Verdict

AssemblyRobotT = TypeVar("AssemblyRobotT", bound="AssemblyRobot")

CLEARANCE_PERIOD = 0.02
"""How often a whole-body run's true clearance is computed after it [s] (50 Hz)."""

PART = _TOOL_PART
"""The paper's part, as the arms hold it (:data:`taskqp.robots.tool.PART`): a 12 × 6 × 4 cm box."""


def with_part(
    robot: Robot,
    parent: str,
    placement: pin.SE3,
    part: PartGeometry = PART,
    frames: Sequence[tuple[str, str, pin.SE3]] = (),
    covers: Sequence[tuple[str, pin.SE3, NDArray[np.float64]]] = (),
    home: NDArray[np.float64] | None = None,
) -> Robot:
    """A new robot: ``robot``'s model and geometry (copies), holding ``part`` in ``parent``.

    The part's frame is fixed at ``placement`` in ``parent``, and its box is a collision
    geometry there (``<frame>_box0``, as the arms' part is), paired with every geometry of
    the robot not on the hand's own link or its neighbours, so that the part's clearance
    from the robot and the structure is computed as the links' is. ``frames`` are more
    frames to add, each ``(name, parent frame, placement)`` (a camera's optical frame the
    model lacks); ``covers`` more boxes, each ``(frame, placement, half sizes)``, named
    ``<frame>_cover`` and paired as the part's (a link the model gives no collision
    geometry). ``home``: the new robot's home (None: ``robot``'s). The robot's pairs are
    kept as loaded (``self_collision=False`` adds no others); the MJCF text, the
    description and the record of excluded pairs are not carried over.
    """
    model = pin.Model(robot.model)
    for name, above, at in frames:
        base = model.getFrameId(above)
        mount = model.frames[base]
        model.addFrame(
            pin.Frame(name, mount.parentJoint, base, mount.placement * at, pin.FrameType.OP_FRAME)
        )
    fid = model.getFrameId(parent)
    frame = model.frames[fid]
    at = frame.placement * placement
    part_frame = model.addFrame(
        pin.Frame(part.frame, frame.parentJoint, fid, at, pin.FrameType.OP_FRAME)
    )
    geometry = robot.collision.model.copy()
    boxes = [(f"{part.frame}_box0", part_frame, at, np.asarray(part.half, dtype=float))]
    for name, inside, half in covers:
        mount = model.frames[model.getFrameId(name)]
        boxes.append((f"{name}_cover", model.getFrameId(name), mount.placement * inside, half))
    for name, frame_id, where, half in boxes:
        joint = model.frames[frame_id].parentJoint
        box = coal.Box(*(2.0 * np.asarray(half, dtype=float)))
        added = geometry.addGeometryObject(pin.GeometryObject(name, joint, frame_id, where, box))
        for other in range(added):
            if not adjacent(model, geometry.geometryObjects[other].parentJoint, joint):
                geometry.addCollisionPair(pin.CollisionPair(other, added))
    return Robot(
        model,
        geometry,
        name=robot.name,
        home=robot.home if home is None else home,
        self_collision=False,
        source=robot.source,
        references=robot.references,
        part=part,
    )


@dataclass(frozen=True, eq=False)
class AssemblyRobot:
    """A robot set up for the paper's assembly: the part in its hand, its camera, the corner.

    What a whole-body scenario needs of the robot it runs on; the scenario adds its own
    (:class:`~taskqp.sims.humanoid.Humanoid`: the feet; :class:`~taskqp.sims.mobile.
    MobileBase`: the base's limits).

    Attributes:
        name: The robot's catalogue name (:func:`taskqp.robots.load`).
        title: The robot's name in a run's title (``"Talos"``).
        hand: The frame that holds the part.
        part_in_hand: The part frame's placement in ``hand``.
        camera: The head camera's optical frame (z along its axis, x right, y down).
        corner: The believed corner: where the structure stands before the robot's home.
        structure: The sizes of the shelf and walls.
        camera_mount: ``(parent frame, placement)`` of the camera frame where the model has
            none (it is added there); None: the model's own.
        locked: Prefixes of the joints locked at 0 rad (TIAGo's fingers).
        hand_cover: ``(centre, half sizes)`` in ``hand`` of a box over the hand where the
            model gives it no collision geometry (G1's rubber hand): its clearance is then
            kept and checked as the links' is. None: the model's own.
        sensor: The head camera's settings where its planes are measured, as ``taskqp run``
            and :func:`taskqp.sims.run` take them (the defaults of :class:`SensorSettings`,
            an Xtion-class camera, for Talos and TIAGo; G1's D435 its own).
    """

    name: str
    title: str
    hand: str
    part_in_hand: pin.SE3
    camera: str
    corner: pin.SE3
    structure: Structure = field(default_factory=Structure)
    camera_mount: tuple[str, pin.SE3] | None = None
    locked: tuple[str, ...] = ()
    hand_cover: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
    sensor: SensorSettings = field(default_factory=SensorSettings)

    def load(self) -> Robot:
        """The robot, its joints in :attr:`locked` locked, holding the part (:func:`with_part`)."""
        from .. import robots

        robot = robots.load(self.name)
        if self.locked:
            fixed = {n: 0.0 for n in robot.joint_names if n.startswith(self.locked)}
            robot = robots.load(self.name, locked_joints=fixed)
        frames = () if self.camera_mount is None else ((self.camera, *self.camera_mount),)
        covers: tuple[tuple[str, pin.SE3, NDArray[np.float64]], ...] = ()
        if self.hand_cover is not None:
            centre, half = self.hand_cover
            covers = ((self.hand, pin.SE3(np.eye(3), np.asarray(centre)), np.asarray(half)),)
        return with_part(
            robot,
            self.hand,
            self.part_in_hand,
            frames=frames,
            covers=covers,
            home=self.home(robot),
        )

    def home(self, robot: Robot) -> NDArray[np.float64]:
        """The configuration the run starts from: the robot's home."""
        return robot.home

    def make_corner(self, translation: float, rotation_deg: float, seed: int) -> Corner:
        """The believed corner, and the true one off by a calibration error."""
        true = self.corner * calibration_error(translation, rotation_deg, seed)
        return Corner(self.corner, true, self.structure)


def pick(robots: Mapping[str, AssemblyRobotT], name: str | None, scenario: str) -> AssemblyRobotT:
    """The robot of ``robots`` named ``name`` (None: the first), or a named error.

    Raises:
        InvalidInput: ``name`` is none of them (the error lists them).
    """
    if name is None:
        return next(iter(robots.values()))
    if name not in robots:
        names = ", ".join(repr(known) for known in robots)
        expected = f"one of {names}" if len(robots) > 1 else names
        raise InvalidInput(f"robot: expected {expected} for the {scenario} run, got {name!r}")
    return robots[name]


def fresh_robot(setup: AssemblyRobot, robot: Robot | None) -> Robot:
    """The run's robot: ``robot`` at its home, or ``setup``'s, loaded, if None.

    ``robot`` must be one :meth:`AssemblyRobot.load` gave and no run has used: a run adds
    the structure to its collision scene.

    Raises:
        InvalidInput: ``robot`` is another robot, holds no part, or a run has used it.
    """
    if robot is None:
        return setup.load()
    problems = []
    if robot.name != setup.name:
        problems.append(f"robot {robot.name!r}")
    if robot.part is None:
        problems.append("no part held")
    if has_structure(robot):
        problems.append("a robot a run has used (the structure in its collision scene)")
    if problems:
        raise InvalidInput(
            f"robot: expected {setup.name!r} as AssemblyRobot.load gives it, got "
            + ", ".join(problems)
        )
    robot.update(robot.home)
    return robot


@dataclass(kw_only=True)
class AssemblyConfig(RunConfig):
    """Settings of a whole-body assembly run.

    The run's own (:class:`~taskqp.sims.scenario.RunConfig`: :attr:`robot` among the
    scenario's robots), and:

    Attributes:
        scheme: ``"hqp"`` or ``"projector"``.
        max_rate: Cap on each distance's rate [m/s] (15 cm/s; None: no cap).
        approach_time: The longest the approach may take [s].
        sensor: The robot's depth camera measures the planes (None: they are known, the
            true ones).
    """

    schemes: ClassVar[tuple[str, ...]] = ("hqp", "projector")

    max_rate: float | None = 0.15
    approach_time: float = 10.0
    sensor: SensorSettings | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive("approach_time", self.approach_time)
        if self.sensor is not None and not isinstance(self.sensor, SensorSettings):
            raise InvalidInput(
                f"sensor: expected None or a SensorSettings, got {type(self.sensor).__name__}"
            )


def named_joints(robot: Robot) -> tuple[tuple[str, int, int], ...]:
    """``(name, index in q, index in q̇)`` of each one-angle revolute joint.

    What ``joints.png`` draws, in degrees: not a base's coordinates, nor a prismatic joint
    (TIAGo's torso lift), whose coordinate is a length.
    """
    model = robot.model
    return tuple(
        (model.names[j], model.joints[j].idx_q, model.joints[j].idx_v)
        for j in range(1, model.njoints)
        if is_revolute(model.joints[j])
    )


def plane_subtasks(
    corner: Corner, config: AssemblyConfig, part: PartGeometry = PART, planes: str = "true"
) -> dict[str, PlaneToPlane]:
    """The paper's three sub-tasks on the ``"true"`` or ``"believed"`` planes: 3, 2, 1 points."""
    held = corner.planes(planes)
    return {
        name: PlaneToPlane(
            part.frame,
            part.face_points(MATES[name][0], MATES[name][1]),
            held[name],
            MATES[name][2],
            gain=config.gain,
            max_rate=config.max_rate,
            name=name,
        )
        for name in SUBTASKS
    }


@dataclass
class Assembly:
    """What :func:`assemble` ran.

    Attributes:
        first: Level 0's tasks.
        log: The trajectory (its distances filled by :meth:`replay`).
        subtasks: The sub-tasks as the loop left them.
        truth: The same sub-tasks on the true planes: the ground truth of the replay.
        approach_steps: The approach's control steps (None: it did not converge).
        part_frame: The held part's frame.
        sensing: The camera's loop, or None (known planes).
    """

    first: list[Task]
    log: StepLog
    subtasks: dict[str, PlaneToPlane]
    truth: dict[str, PlaneToPlane]
    approach_steps: int | None
    part_frame: str
    sensing: SensorLoop | None = None

    def clearance(
        self, robot: Robot, corner: Corner, period: float = CLEARANCE_PERIOD
    ) -> tuple[dict[str, NDArray[np.float64]], dict[str, tuple[str, str]]]:
        """The true clearance of each pair category, every ``period`` [s] of the loop.

        Against the TRUE structure (:func:`~taskqp.sims.structure.closest_pairs`): per
        category (``"self"``, ``"links_structure"``, ``"part_structure"``), the smallest
        signed distance at each sampled step [m], and the pair closest over the run.
        """
        times = self.log.times
        step = float(times[1] - times[0]) if times.size > 1 else period
        stride = max(1, round(period / step))
        return closest_pairs(robot, self.log.q[::stride], corner)

    def replay(
        self, robot: Robot, each: Callable[[int, Robot], None] | None = None
    ) -> SensingRecord | None:
        """After the loop: the true distances and the part's path into the log.

        ``each(i, robot)``, if given, runs at every step with the robot at ``q[i]``. With
        the camera, the distances the controller believed are replayed too, into the
        record returned (None without the camera).
        """
        record = None if self.sensing is None else self.sensing.record(self.log.times)
        beliefs = None if self.sensing is None or record is None else self.sensing.beliefs(record)

        def step(i: int, at: Robot) -> None:
            if beliefs is not None:
                beliefs(i, at)
            if each is not None:
                each(i, at)

        self.log.replay(robot, self.part_frame, self.truth, step)
        return record


def assemble(
    robot: Robot,
    corner: Corner,
    level_zero: Callable[[Robot], list[Task]],
    below: Sequence[Sequence[Task]],
    config: AssemblyConfig,
    progress: Callable[[float, float], None] | None = None,
    camera: Camera | None = None,
) -> Assembly:
    """The run: the approach under ``level_zero``, then the sub-tasks and ``below``.

    Level 0 is built anew after the approach (contacts held where it left them), with the
    structure's collision task (:func:`~taskqp.sims.structure.structure_avoidance`: the
    robot and the part 3 mm clear of the shelf and walls); then come the three sub-tasks,
    one level each, then the levels ``below``. The approach is solved by the HQP whatever
    ``config.scheme``, as the arms' is, so that the schemes compared start their loop from
    the same pose (under the projector, TIAGo's approach took 4.7 s where the HQP's took
    2.7 s, and ended where its camera lost wall 2). It is planned on the believed corner,
    its structure's boxes the obstacles of its level 0, whatever the planes.
    With :attr:`AssemblyConfig.sensor`, the sub-tasks start on the believed planes and the
    ``camera`` measures them (its gaze, one of the levels ``below``, also turns the camera
    to the corner during the approach); once the camera sees the three planes the boxes
    move to the measured corner and the collision task is switched on, as in the arm's
    sensor loop. Otherwise the sub-tasks hold the true planes, and the boxes stand at the
    true corner from the loop's start.

    Raises:
        InvalidInput: ``config.sensor`` is set and the run gives no ``camera``.
        ApproachInCollision: The approach pose puts the robot in contact with itself or
            with the true structure (:func:`~taskqp.sims.structure.check_approach`).
    """
    if config.sensor is not None and camera is None:
        raise InvalidInput("sensor: expected a run with a camera (this robot's run has none)")
    measured = config.sensor is not None
    look = [[camera.gaze]] if measured and camera is not None else []
    add_structure(robot, corner.believed, corner.structure)
    avoidance = structure_avoidance(robot)
    approach_steps = approach(
        robot,
        corner,
        config.approach_standoff,
        [*level_zero(robot), avoidance],
        [*look, [Posture(robot, robot.home)]],
        solver=config.solver if config.scheme == "hqp" else None,
        dt=config.dt,
        steps=round(config.approach_time / config.dt),
        tol=APPROACH_TOL,
    )
    check_approach(robot, corner)  # refuses to start in contact, as the arms' runs do
    first = [*level_zero(robot), avoidance]
    part = robot.part if robot.part is not None else PART
    subtasks = plane_subtasks(corner, config, part, "believed" if measured else "true")
    stack = Stack([first, *([t] for t in subtasks.values()), *(list(lv) for lv in below)])
    if measured:
        stack.disable(avoidance)  # until the camera has measured where the structure is
    else:
        move_structure(robot, corner.true, corner.structure)  # known: where it truly is
    releases = Releases(stack, subtasks, config.activation_times, "held", config.gain)
    sensing = None
    if config.sensor is not None and camera is not None:
        sensing = SensorLoop(
            robot,
            corner,
            camera,
            part,
            config.sensor,
            subtasks,
            releases,
            stack,
            (config.calib_trans, config.calib_rot),
            config.seed,
            avoidance,
        )
    log = StepLog.over(config.duration, config.dt, robot, subtasks)
    events: list[Event] = [releases] if sensing is None else [sensing.frames, releases]
    control_loop(robot, stack, log, config.scheme, config.solver, events, progress)
    truth = plane_subtasks(corner, config, part, "true")
    return Assembly(first, log, subtasks, truth, approach_steps, part.frame, sensing)


@dataclass
class AssemblyResult(FinalErrors):
    """A whole-body assembly run: the trajectory and the sub-tasks' true distances.

    Attributes:
        scenario: The scenario's name; robot: the robot's.
        config: The settings.
        log: What the loop recorded, the true distances replayed into it.
        approach_steps: Control steps the approach took (None: it did not converge).
        sensing: What the depth camera gave (None: known planes).
        clearance: Per pair category (``"self"``, ``"links_structure"``,
            ``"part_structure"``), the smallest true clearance every
            :data:`CLEARANCE_PERIOD` of the loop [m] (:meth:`Assembly.clearance`; empty:
            not computed).
        closest: Per category, the two geometries closest over the run.
        joints: ``(name, index in q, index in q̇)`` of each revolute joint
            (:func:`named_joints`): what ``joints.png`` draws.
    """

    scenario: str
    robot: str
    config: AssemblyConfig
    log: StepLog
    approach_steps: int | None
    sensing: SensingRecord | None = None
    clearance: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    closest: dict[str, tuple[str, str]] = field(default_factory=dict)
    joints: tuple[tuple[str, int, int], ...] = ()

    @property
    def times(self) -> NDArray[np.float64]:
        """``(N,)`` [s] after the approach."""
        return self.log.times

    @property
    def q(self) -> NDArray[np.float64]:
        """``(N, nq)`` the logged configurations."""
        return self.log.q

    @property
    def qdot(self) -> NDArray[np.float64]:
        """``(N, nv)`` the commanded joint velocities."""
        return self.log.qdot

    @property
    def distances(self) -> dict[str, NDArray[np.float64]]:
        """Per sub-task, ``(N, k)`` signed distances to the true plane [m]."""
        return self.log.distances

    @property
    def targets(self) -> dict[str, float]:
        """Per sub-task, its target distance [m]."""
        return {n: MATES[n][2] for n in self.distances}

    @property
    def activation(self) -> dict[str, float]:
        """Per sub-task, its activation time [s]."""
        return self.config.activation_times

    @property
    def hard_violation(self) -> NDArray[np.float64]:
        """``(N,)`` level 0's largest relative violation at each step (``≤ 0``: met)."""
        return self.log.hard_violation

    @property
    def lost(self) -> dict[str, NDArray[np.bool_]]:
        """Per sub-task, ``(N,)`` whether its plane was lost (empty: known planes)."""
        return {} if self.sensing is None else dict(self.sensing.lost)

    def own_checks(self, tolerances: Tolerances) -> tuple[Check, ...]:
        """The scenario's own checks of its verdict (none here; a humanoid's balance)."""
        return ()

    def smallest_clearance(self) -> dict[str, float]:
        """Per pair category, the smallest true clearance over the run [m]."""
        return {name: float(values.min()) for name, values in self.clearance.items()}

    def figures(self) -> dict[str, object]:
        """The scenario's own figures for ``summary.json`` (none here)."""
        return {}

    def summary(self, verdict: Verdict | None = None) -> dict[str, object]:
        """The run's figures and, if given, its verdict, for ``summary.json``."""
        return {
            "scenario": self.scenario,
            "robot": self.robot,
            "scheme": self.config.scheme,
            "solver": self.log.solver,
            "config": asdict(self.config),
            "subtasks": {
                name: {"target_m": self.targets[name], "activation_s": start}
                for name, start in self.config.activation_times.items()
            },
            "final_errors_m": self.largest_final_errors(),
            **self.figures(),
            "approach_steps": self.approach_steps,
            "planes": "known" if self.sensing is None else "sensor",
            **({} if self.sensing is None else self._sensing_summary(self.sensing)),
            "step_time_median_s": float(np.median(self.log.step_times)),
            "clearance_min_m": self.smallest_clearance(),
            "closest_pairs": {name: list(pair) for name, pair in self.closest.items()},
            "infeasible_levels": sorted(self.log.infeasible),
            **({} if verdict is None else {"verdict": verdict.as_dict()}),
        }

    @staticmethod
    def _sensing_summary(record: SensingRecord) -> dict[str, object]:
        """The camera's figures: frames, the steps each plane was lost, the believed errors."""
        return {
            "frames": record.frames,
            "lost_steps": {name: int(lost.sum()) for name, lost in record.lost.items()},
            "lost_at_end": record.lost_at_end(),
            "final_measured_errors_m": {
                name: float(np.abs(d[-1] - MATES[name][2]).max())
                for name, d in record.measured.items()
            },
        }

    def table(self) -> str:
        """Each sub-task's final error, and the control step's median."""
        lines = ["| sub-task | target | final error |", "|---|---|---|"]
        for name, error in self.largest_final_errors().items():
            lines.append(f"| {name} | {self.targets[name] * 100:.0f} cm | {error * 1e3:.3f} mm |")
        lines.append(
            f"control step {np.median(self.log.step_times) * 1e3:.2f} ms (median, "
            f"{self.config.scheme})"
        )
        if self.sensing is not None:
            lost = {name: int(flags.sum()) for name, flags in self.sensing.lost.items()}
            lines.append(
                f"depth frames {self.sensing.frames}; steps with the plane lost: "
                + ", ".join(f"{name} {count}" for name, count in lost.items())
            )
        if self.clearance:
            lines.append(
                f"true clearance (every {CLEARANCE_PERIOD * 1e3:g} ms): "
                + "; ".join(
                    f"{name.replace('_', '–')} {value * 1e3:.2f} mm"
                    + (f" ({' and '.join(self.closest[name])})" if name in self.closest else "")
                    for name, value in self.smallest_clearance().items()
                )
            )
        return "\n".join(lines)

    def _joint_columns(self) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """The named joints' columns in ``q`` and in ``q̇``."""
        return (
            np.array([iq for _name, iq, _iv in self.joints], dtype=np.intp),
            np.array([iv for _name, _iq, iv in self.joints], dtype=np.intp),
        )

    def plot_data(self) -> PlotData:
        """What the arm's plots draw (:mod:`taskqp.sims.report`), from this run."""
        q_columns, v_columns = self._joint_columns()
        record = self.sensing
        return PlotData(
            times=self.times,
            q=self.log.q[:, q_columns],
            qdot=self.log.qdot[:, v_columns],
            part_path=self.log.part_path,
            distances=dict(self.distances),
            measured={} if record is None else dict(record.measured),
            lost={} if record is None else dict(record.lost),
            targets=dict(self.targets),
            activation=self.config.activation_times,
            scheme=self.config.scheme,
            joint_names=tuple(name for name, _iq, _iv in self.joints),
        )

    def write(self, out: Path, plots: bool = True, verdict: Verdict | None = None) -> list[Path]:
        """``summary.json``, ``trajectory.npz`` and, with ``plots``, the PNG plots.

        ``verdict`` (:func:`taskqp.sims.verdict.evaluate`), if given, goes in
        ``summary.json`` under ``"verdict"``, as an arm run's does.

        The arm runs' plots (``distances.png``, ``part_path.png``, ``joints.png``:
        :func:`~taskqp.sims.report.draw`, which ``taskqp plot`` redraws from the first two
        files), then the scenario's own.
        """
        out.mkdir(parents=True, exist_ok=True)
        files = [out / "summary.json"]
        summary = json_ready(self.summary(verdict))  # a NaN of a broken run as null
        files[0].write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")
        data = self.plot_data()
        files.append(
            save_trajectory(
                out / "trajectory.npz", data, self.log.q, self.log.qdot, self._joint_columns()
            )
        )
        if plots:
            import matplotlib

            matplotlib.use("Agg")
            files += draw(data, out)
            files += self.plots(out)
        return files

    def plots(self, out: Path) -> list[Path]:
        """The scenario's own plots (none here)."""
        return []
