"""The paper's assembly done by a humanoid: Talos or G1, in double support, places a part.

The humanoid holds the paper's part (a 12 × 6 × 4 cm box) in its right hand and brings it to
1, 2 and 7 cm of a shelf and two walls in front of it, despite a calibration error of the
structure, in strict priority:

0. both feet held (6-D contacts), the joint and velocity limits, the centre of mass inside
   the feet's polygon (1 cm in), the right arm and gripper 1 cm clear of the body, every
   other pair of the robot's own geometries, the held part's box among them, 1 mm apart,
   and the robot and the part 3 mm clear of the shelf and walls
   (:func:`~taskqp.sims.assembly.assemble` adds that task);
1. the shelf (3 distances);
2. wall 1 (2 distances);
3. wall 2 (1 distance): the paper's plane-to-plane sub-tasks, released at 0, 2 and 4 s as
   in its Fig. 4;
4. the head's camera looking at the corner (gaze);
5. the posture (its home: Talos's half sitting, G1's stance).

The part is first brought to the pose the controller believes right, off by a standoff
(:func:`~taskqp.sims.scenario.approach`). With :attr:`AssemblyConfig.sensor
<taskqp.sims.assembly.AssemblyConfig.sensor>` the head's depth camera measures the planes
(:mod:`taskqp.sims.camera`): the robot is posed in a MuJoCo world of the true structure,
its body hiding what lies behind it, and the gaze keeps the corner in view from the
approach on; otherwise the planes are known, the true ones. The run reports what a
humanoid adds to the arm's: how far each sole drifted and how far inside its polygon the
centre of mass stayed. The robot is chosen by name (:attr:`AssemblyConfig.robot
<taskqp.sims.assembly.AssemblyConfig.robot>`, :data:`HUMANOIDS`): :data:`TALOS` or
:data:`G1`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..robot import Robot
from ..task import Task
from ..tasks import (
    CollisionAvoidance,
    Contact,
    Gaze,
    JointLimits,
    Posture,
    SupportPolygon,
    VelocityLimits,
)
from .assembly import (
    AssemblyConfig,
    AssemblyResult,
    AssemblyRobot,
    assemble,
    fresh_robot,
    named_joints,
    pick,
)
from .camera import Camera, SensorSettings
from .corner import Structure
from .structure import self_avoidance
from .verdict import Check, Tolerances, worst_of


@dataclass(frozen=True, eq=False)
class Humanoid(AssemblyRobot):
    """A humanoid set up for the assembly: the robot's, and its feet and its self-collision.

    Attributes:
        feet: The soles' frames, held in contact.
        footprint: ``(k, 3)`` a sole's corners in its frame [m]: the support polygon's.
        arm: Name prefixes of the holding arm's geometries, kept 1 cm from the ``body``'s;
            every other pair of the robot's own geometries is kept 1 mm apart.
        body: Name prefixes of the body's geometries.
        stance: ``(joint, angle [rad])`` pairs that make the standing configuration from
            the robot's home, the soles' lowest corner then put on z = 0 (:meth:`home`);
            empty: the robot's home as it is.
    """

    feet: tuple[str, str] = ("left_sole_link", "right_sole_link")
    footprint: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    arm: tuple[str, ...] = ()
    body: tuple[str, ...] = ()
    stance: tuple[tuple[str, float], ...] = ()

    def home(self, robot: Robot) -> NDArray[np.float64]:
        """The robot's home, the joints of :attr:`stance` at their angles, the soles on z = 0.

        Without a stance, the robot's home as it is (Talos's half sitting). ``robot`` is
        left as it was.
        """
        if not self.stance:
            return robot.home
        model = robot.model
        q = robot.home.copy()
        for name, angle in self.stance:
            q[model.joints[model.getJointId(name)].idx_q] = angle
        data = model.createData()
        pin.framesForwardKinematics(model, data, q)
        lowest = min(
            float(data.oMf[model.getFrameId(sole)].act(corner)[2])
            for sole in self.feet
            for corner in self.footprint
        )
        q[2] -= lowest  # the free flyer's height: the lowest corner on the floor
        return q

    def level_zero(self, robot: Robot) -> list[Task]:
        """The feet held where they are, the limits, the centre of mass inside, self-collision.

        The arm keeps 1 cm from the body (``"arm"``); every other pair of the robot's own
        geometries keeps 1 mm (``"self"``).
        """
        contacts = [Contact.here(robot, sole) for sole in self.feet]
        polygon = SupportPolygon.of_contacts(robot, self.feet, self.footprint)
        own = set(robot.collision.geometry_names)
        mine = [(p.name1, p.name2) for p in robot.collision.pairs if {p.name1, p.name2} <= own]
        arm, body = self.arm, self.body
        pairs = [
            (a, b)
            for a, b in mine
            if (a.startswith(arm) and b.startswith(body))
            or (b.startswith(arm) and a.startswith(body))
        ]
        near = CollisionAvoidance(
            robot, pairs=pairs, influence=0.05, safety_distance=0.01, name="arm"
        )
        chosen = set(pairs)
        rest = self_avoidance(robot, [pair for pair in mine if pair not in chosen])
        return [*contacts, JointLimits(robot), VelocityLimits(robot), polygon, near, rest]


TALOS = Humanoid(
    "talos",
    title="Talos",
    hand="gripper_right_base_link",
    part_in_hand=pin.SE3(pin.utils.rotate("x", math.pi), np.array([0.0, 0.0, -0.14])),
    camera="rgbd_optical_frame",
    corner=pin.SE3(pin.utils.rotate("z", -math.pi / 2), np.array([0.50, -0.50, 0.82])),
    structure=Structure(width=0.30),
    footprint=np.array(
        [[-0.10, -0.06, 0.0], [0.10, -0.06, 0.0], [0.10, 0.06, 0.0], [-0.10, 0.06, 0.0]]
    ),
    arm=("arm_right", "gripper_right", "wrist_right"),
    body=("base_link", "torso", "leg", "head"),
)
"""Talos (free flyer, ``nv = 38``, at half sitting, its SRDF's), the part in its right gripper.

- The part frame in the gripper's: 14 cm out of the palm, its z axis along the palm's
  normal. The fingertips then end 8 mm short of the part's shelf face and the gripper 9 mm
  short of its wall-1 face; toward wall 2 the gripper's motor passes the part's face by
  5.5 cm, inside the 7 cm the part keeps from that wall.
- The head's RGB-D camera, ``rgbd_optical_frame``.
- The believed corner: the shelf top at z = 0.82 m (table height), wall 1 to the right of
  the part (y = −0.50 m, outside the right hand's place at half sitting, y = −0.43 m),
  wall 2 in front of it (x = 0.50 m), normals toward the robot; the shelf 30 cm from wall
  2 toward the robot, so that its near edge stands 20 cm in front of the hips
  (x = 0.20 m) and wall 1 ends there, in front of the right shoulder (the arms' 50 cm
  would reach the hips).
- A sole's corners: Talos's foot is about 20 × 12 cm around the ankle.
- The right arm, its gripper and wrist keep 1 cm from the base, torso, legs and head.
"""

G1 = Humanoid(
    "g1",
    title="G1",
    hand="right_rubber_hand",
    part_in_hand=pin.SE3(
        np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
        np.array([0.12, 0.0, -0.03]),
    ),
    camera="d435_optical_frame",
    camera_mount=(
        "d435_link",
        pin.SE3(np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]), np.zeros(3)),
    ),
    corner=pin.SE3(pin.utils.rotate("z", -math.pi / 2), np.array([0.45, -0.30, 0.80])),
    structure=Structure(width=0.25),
    feet=("left_ankle_roll_link", "right_ankle_roll_link"),
    footprint=np.array(
        [
            [-0.05, -0.025, -0.035],
            [0.12, -0.03, -0.035],
            [0.12, 0.03, -0.035],
            [-0.05, 0.025, -0.035],
        ]
    ),
    arm=("right_shoulder", "right_elbow", "right_wrist", "right_rubber_hand"),
    body=("pelvis", "torso", "head", "logo", "left_hip", "right_hip", "left_knee", "right_knee"),
    stance=(
        ("left_hip_pitch_joint", -0.2),
        ("left_knee_joint", 0.4),
        ("left_ankle_pitch_joint", -0.2),
        ("right_hip_pitch_joint", -0.2),
        ("right_knee_joint", 0.4),
        ("right_ankle_pitch_joint", -0.2),
        ("left_shoulder_roll_joint", 0.25),
        ("left_elbow_joint", 1.2),
    ),
    hand_cover=(np.array([0.066, 0.0146, 0.0102]), np.array([0.066, 0.0334, 0.0534])),
    sensor=SensorSettings(fov=87.0, resolution=(240, 135)),
)
"""Unitree G1 (29 joints, free flyer, ``nv = 35``), the part in its right hand.

- Standing: the knees bent 0.4 rad (hips and ankles −0.2 rad), the soles on the floor
  (the pelvis at 0.78 m); the left arm lowered beside the body (its elbow at 1.2 rad, the
  shoulder rolled 0.25 rad out). The model gives no standing posture (its neutral one has
  straight legs and the pelvis at the origin).
- The part frame in the hand's (``right_rubber_hand``: x along the forearm, z up): 12 cm
  along x, 3 cm down, its −y face ahead and its +z face down. The hand's mesh reaches
  13.2 cm along x, 1.8 cm short of the part's wall-2 face, 4 cm short of its wall-1 face
  and 7 mm above its shelf face. The model gives the hand no collision geometry: a box over
  its mesh's bounds (13.2 × 6.7 × 10.7 cm) stands for it (:attr:`AssemblyRobot.hand_cover`).
- The head's RealSense D435, ``d435_link`` (x forward, tilted 47.6° down): its optical
  frame, ``d435_optical_frame``, is added there (z along the axis, x right, y down). Its
  depth field of view is 87° × 58° (Intel RealSense D400 series datasheet): the run's
  image is 240 × 135 over 87° (16:9, 56° high), as many pixels a degree as Talos's
  160 × 120 over 58° (:attr:`AssemblyRobot.sensor`).
- The believed corner: the shelf top at z = 0.80 m, wall 2 0.45 m in front of the pelvis,
  wall 1 0.30 m to its right; the shelf 25 cm from wall 2 toward the robot, its near edge
  20 cm in front of the pelvis.
- A sole's corners: the four spheres the model puts under each foot (from 5 cm behind the
  ankle to 12 cm in front of it, 5–6 cm wide), 3.5 cm below the ankle's roll frame.
- The right arm and hand keep 1 cm from the pelvis, torso, head and legs.
- The part overlaps the hand's mesh where the hand closes on it (the rubber hand has no
  joints: the part is fixed in it, as every held part here is).
"""

HUMANOIDS: dict[str, Humanoid] = {"talos": TALOS, "g1": G1}
"""The humanoids the scenario runs on, by name (:attr:`AssemblyConfig.robot`)."""

HumanoidConfig = AssemblyConfig
"""The humanoid run's settings (:class:`~taskqp.sims.assembly.AssemblyConfig`)."""


@dataclass
class HumanoidResult(AssemblyResult):
    """A humanoid run: the assembly's figures, and the balance.

    Attributes:
        com_margin: ``(N,)`` the centre of mass's ground projection's distance inside the
            feet's polygon (its nearest edge) [m].
        feet_drift: Per sole, ``(N,)`` how far its frame moved from its start [m].
    """

    com_margin: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    feet_drift: dict[str, NDArray[np.float64]] = field(default_factory=dict)

    @property
    def drift_max(self) -> dict[str, float]:
        """Per sole, the farthest it moved from its start over the run [m]."""
        return {sole: float(d.max()) for sole, d in self.feet_drift.items() if d.size}

    def own_checks(self, tolerances: Tolerances) -> tuple[Check, ...]:
        """The balance: each sole within ``tolerances.drift`` of its start, the CoM inside.

        ``feet_held``: the largest drift of a sole over the run; ``balance``: the centre of
        mass's smallest margin inside the feet's polygon (> 0: inside). Not run where the
        run recorded neither.
        """
        drift, bound = self.drift_max, tolerances.drift
        if not drift:
            feet = Check("feet_held", None, "the run records no sole drift")
        else:
            sole = worst_of(drift)
            held = drift[sole] <= bound  # NaN is not
            detail = (
                f"largest drift {drift[sole] * 1e3:.4f} mm ({sole})"
                if held
                else f"{sole} drifted {drift[sole] * 1e3:.2f} mm (bound {bound * 1e3:g} mm)"
            )
            feet = Check("feet_held", held, detail, drift[sole], bound, "m")
        if self.com_margin.size == 0:
            return feet, Check("balance", None, "the run records no centre of mass margin")
        margin = float(np.min(self.com_margin))  # NaN if one is
        if margin > 0.0:
            detail = f"centre of mass at least {margin * 1e3:.1f} mm inside the feet's polygon"
            return feet, Check("balance", True, detail, margin, 0.0, "m")
        detail = f"centre of mass {-margin * 1e3:.1f} mm outside the feet's polygon"
        return feet, Check("balance", False, detail, margin, 0.0, "m")

    def figures(self) -> dict[str, object]:
        """The feet's largest drift and the centre of mass's smallest margin [m]."""
        return {
            "feet_drift_max_m": self.drift_max,
            "com_margin_min_m": float(self.com_margin.min()),
        }

    def table(self) -> str:
        """The assembly's table, then the feet and the balance."""
        drift = max(self.drift_max.values())
        return (
            f"{super().table()}\nfeet drift {drift * 1e3:.4f} mm at most; centre of mass at "
            f"least {self.com_margin.min() * 1e3:.1f} mm inside its polygon"
        )

    def plots(self, out: Path) -> list[Path]:
        """``balance.png``: the centre of mass's margin and the soles' drift over time."""
        import matplotlib.pyplot as plt

        t = self.times
        fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
        top.plot(t, self.com_margin * 1e3, color="tab:green")
        top.axhline(0.0, color="tab:red", lw=0.8)
        top.set_ylabel("CoM inside polygon [mm]")
        top.set_title("Balance: the centre of mass's margin and the soles' drift")
        top.grid(True, alpha=0.3)
        for sole, drift in self.feet_drift.items():
            bottom.plot(t, drift * 1e6, label=sole)
        bottom.set_ylabel("sole drift [µm]")
        bottom.set_xlabel("time [s]")
        bottom.legend(loc="upper right", fontsize=8)
        bottom.grid(True, alpha=0.3)
        fig.tight_layout()
        path = out / "balance.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return [path]


def run_humanoid(
    config: AssemblyConfig | None = None,
    progress: Callable[[float, float], None] | None = None,
    robot: Robot | None = None,
) -> HumanoidResult:
    """Run the humanoid assembly: approach, then the three sub-tasks released in turn.

    Args:
        config: The settings (defaults if None).
        progress: Optional ``progress(t, duration)`` callback, called every 0.1 s.
        robot: The robot the config names, as its profile loads it and no run has used
            (:func:`~taskqp.sims.assembly.fresh_robot`; loaded if None): the caller keeps it for
            the run's verdict (:func:`taskqp.sims.verdict.evaluate`).

    Raises:
        InvalidInput: ``robot`` is not such a robot.
    """
    cfg = config or AssemblyConfig()
    setup = pick(HUMANOIDS, cfg.robot, "humanoid")
    robot = fresh_robot(setup, robot)
    corner = setup.make_corner(cfg.calib_trans, cfg.calib_rot, cfg.seed)
    gaze = Gaze(setup.camera, corner.believed.translation, gain=1.0, name="gaze")
    posture = Posture(robot, robot.home, gain=0.5, name="posture")
    camera = Camera(setup.camera, gaze)
    run = assemble(robot, corner, setup.level_zero, [[gaze], [posture]], cfg, progress, camera)
    log = run.log
    polygon = next(t for t in run.first if isinstance(t, SupportPolygon))
    steps = log.q.shape[0]
    com_margin = np.zeros(steps)
    feet_drift = {sole: np.zeros(steps) for sole in setup.feet}
    starts: dict[str, NDArray[np.float64]] = {}

    def balance(i: int, at: Robot) -> None:
        com_margin[i] = float(polygon.distances(at).min())
        for sole in setup.feet:
            position = at.frame_placement(sole).translation
            start = starts.setdefault(sole, position)  # at q[0], where the approach ended
            feet_drift[sole][i] = float(np.linalg.norm(position - start))

    sensing = run.replay(robot, balance)
    clearance, closest = run.clearance(robot, corner)
    return HumanoidResult(
        "humanoid",
        robot.name,
        cfg,
        log,
        run.approach_steps,
        sensing,
        clearance,
        closest,
        named_joints(robot),
        com_margin=com_margin,
        feet_drift=feet_drift,
    )
