"""The paper's assembly done by a humanoid: Talos, in double support, places a held part.

Talos holds the paper's part (a 12 × 6 × 4 cm box) in its right gripper and brings it to 1,
2 and 7 cm of a shelf and two walls in front of it, despite a calibration error of the
structure, in strict priority:

0. both feet held (6-D contacts), the joint and velocity limits, the centre of mass inside
   the feet's polygon (1 cm in), the right arm and gripper 1 cm clear of the body, every
   other pair of the robot's own geometries, the held part's box among them, 1 mm apart,
   and the robot and the part 3 mm clear of the shelf and walls
   (:func:`~taskqp.sims.assembly.assemble` adds that task);
1. the shelf (3 distances), 2. wall 1 (2 distances), 3. wall 2 (1 distance): the paper's
   plane-to-plane sub-tasks, released at 0, 2 and 4 s as in its Fig. 4;
4. the head's camera looking at the corner (gaze);
5. the posture (half sitting).

The part is first brought to the pose the controller believes right, off by a standoff
(:func:`~taskqp.sims.scenario.approach`). With :attr:`AssemblyConfig.sensor
<taskqp.sims.assembly.AssemblyConfig.sensor>` the head's RGB-D camera (``rgbd_optical_frame``)
measures the planes (:mod:`taskqp.sims.camera`): Talos is posed in a MuJoCo world of the
true structure, its body hiding what lies behind it, and the gaze keeps the corner in view
from the approach on; otherwise the planes are known, the true ones. The run reports what a
humanoid adds to the arm's: how far each sole drifted and how far inside its polygon the
centre of mass stayed.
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
from .assembly import AssemblyConfig, AssemblyResult, assemble, named_joints, with_part
from .camera import Camera
from .corner import Corner, Structure, calibration_error
from .structure import self_avoidance

FEET = ("left_sole_link", "right_sole_link")
FOOTPRINT = np.array(
    [[-0.10, -0.06, 0.0], [0.10, -0.06, 0.0], [0.10, 0.06, 0.0], [-0.10, 0.06, 0.0]]
)
"""A sole's corners in its frame [m]: Talos's foot is about 20 × 12 cm around the ankle."""
HAND = "gripper_right_base_link"
CAMERA = "rgbd_optical_frame"
PART_IN_HAND = pin.SE3(pin.utils.rotate("x", math.pi), np.array([0.0, 0.0, -0.14]))
"""The part frame in the gripper's: 14 cm out of the palm, its z axis along the palm's
normal. The fingertips then end 8 mm short of the part's shelf face and the gripper 9 mm
short of its wall-1 face; toward wall 2 the gripper's motor passes the part's face by
5.5 cm, inside the 7 cm the part keeps from that wall."""
NOMINAL_CORNER = pin.SE3(pin.utils.rotate("z", -math.pi / 2), np.array([0.50, -0.50, 0.82]))
"""The believed corner: the shelf top at z = 0.82 m (table height), wall 1 to the right of
the part (y = −0.50 m, outside the right hand's place at half sitting, y = −0.43 m), wall 2
in front of it (x = 0.50 m), normals toward the robot."""
STRUCTURE = Structure(width=0.30)
"""The shelf and walls in front of Talos: the shelf 30 cm from wall 2 toward the robot, so
that its near edge stands 20 cm in front of the hips (x = 0.20 m) and wall 1 ends there,
in front of the right shoulder; the arms' 50 cm would reach the hips."""
ARM = ("arm_right", "gripper_right", "wrist_right")
BODY = ("base_link", "torso", "leg", "head")
"""The geometries of the right arm, and those of the body it must stay clear of by 1 cm;
every other pair of the robot's own geometries (the part's box among them) is kept 1 mm
apart (:data:`~taskqp.sims.structure.SELF_SAFETY_DISTANCE`)."""

HumanoidConfig = AssemblyConfig
"""The humanoid run's settings (:class:`~taskqp.sims.assembly.AssemblyConfig`)."""


def humanoid_robot() -> Robot:
    """Talos (free flyer, ``nv = 38``) with the part's frame in its right gripper."""
    from .. import robots

    return with_part(robots.load("talos"), HAND, PART_IN_HAND)


def make_humanoid_corner(translation: float, rotation_deg: float, seed: int) -> Corner:
    """The believed corner in front of Talos, and the true one off by a calibration error."""
    return Corner(
        NOMINAL_CORNER,
        NOMINAL_CORNER * calibration_error(translation, rotation_deg, seed),
        STRUCTURE,
    )


def level_zero(robot: Robot) -> list[Task]:
    """The feet held where they are, the limits, the centre of mass inside, self-collision.

    The right arm, its gripper and wrist keep 1 cm from the body (``"arm"``); every other
    pair of the robot's own geometries keeps 1 mm (``"self"``).
    """
    contacts = [Contact.here(robot, sole) for sole in FEET]
    polygon = SupportPolygon.of_contacts(robot, FEET, FOOTPRINT)
    own = set(robot.collision.geometry_names)
    mine = [(p.name1, p.name2) for p in robot.collision.pairs if {p.name1, p.name2} <= own]
    pairs = [
        (a, b)
        for a, b in mine
        if (a.startswith(ARM) and b.startswith(BODY)) or (b.startswith(ARM) and a.startswith(BODY))
    ]
    arm = CollisionAvoidance(robot, pairs=pairs, influence=0.05, safety_distance=0.01, name="arm")
    chosen = set(pairs)
    body = self_avoidance(robot, [pair for pair in mine if pair not in chosen])
    return [*contacts, JointLimits(robot), VelocityLimits(robot), polygon, arm, body]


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

    def failures(self, tol: float = 1e-3) -> list[str]:
        """The assembly's, and: each sole within ``tol`` [m] of its start, the CoM inside."""
        out = super().failures(tol)
        for sole, drift in self.feet_drift.items():
            if not float(drift.max()) < tol:
                out.append(
                    f"{sole}: drifted {drift.max() * 1e3:.2f} mm (expected < {tol * 1e3:g} mm)"
                )
        if not float(self.com_margin.min()) > 0.0:
            out.append(
                f"centre of mass: {-self.com_margin.min() * 1e3:.1f} mm outside its polygon "
                "(expected inside)"
            )
        return out

    def figures(self) -> dict[str, object]:
        """The feet's largest drift and the centre of mass's smallest margin [m]."""
        return {
            "feet_drift_max_m": {s: float(d.max()) for s, d in self.feet_drift.items()},
            "com_margin_min_m": float(self.com_margin.min()),
        }

    def table(self) -> str:
        """The assembly's table, then the feet and the balance."""
        drift = max(float(d.max()) for d in self.feet_drift.values())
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
    config: AssemblyConfig | None = None, progress: Callable[[float, float], None] | None = None
) -> HumanoidResult:
    """Run the humanoid assembly: approach, then the three sub-tasks released in turn.

    Args:
        config: The settings (defaults if None).
        progress: Optional ``progress(t, duration)`` callback, called every 0.1 s.
    """
    cfg = config or AssemblyConfig()
    robot = humanoid_robot()
    corner = make_humanoid_corner(cfg.calib_trans, cfg.calib_rot, cfg.seed)
    gaze = Gaze(CAMERA, corner.believed.translation, gain=1.0, name="gaze")
    posture = Posture(robot, robot.home, gain=0.5, name="posture")
    run = assemble(
        robot, corner, level_zero, [[gaze], [posture]], cfg, progress, Camera(CAMERA, gaze)
    )
    log = run.log
    polygon = next(t for t in run.first if isinstance(t, SupportPolygon))
    steps = log.q.shape[0]
    com_margin = np.zeros(steps)
    feet_drift = {sole: np.zeros(steps) for sole in FEET}
    starts: dict[str, NDArray[np.float64]] = {}

    def balance(i: int, at: Robot) -> None:
        com_margin[i] = float(polygon.distances(at).min())
        for sole in FEET:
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
