"""The paper's assembly done by a mobile manipulator: TIAGo drives and places a held part.

TIAGo holds the paper's part in its gripper and brings it to 1, 2 and 7 cm of a shelf and
two walls about 1.8 m in front of it, beyond its arm's reach: its base and its arm move in
one stack, in strict priority:

0. the joint and velocity limits (the base at most 0.5 m/s and 1 rad/s), no sideways
   motion of the base (a differential drive: the planar joint's lateral speed is 0), the
   robot's own geometries 1 mm apart, and the robot and the part 3 mm clear of the shelf
   and walls
   (:func:`~taskqp.sims.assembly.assemble` adds that task);
1. the shelf (3 distances);
2. wall 1 (2 distances);
3. wall 2 (1 distance): the sub-tasks, released at 0, 2 and 4 s as in the paper's Fig. 4;
4. with the camera, its gaze at the corner;
5. the posture (home).

The part is first brought to the pose the controller believes right, off by a standoff.
With :attr:`AssemblyConfig.sensor <taskqp.sims.assembly.AssemblyConfig.sensor>` the head's
depth camera (``xtion_depth_optical_frame``) measures the planes, as Talos's does
(:mod:`taskqp.sims.camera`: TIAGo posed in a MuJoCo world of the true structure, its body
hiding what lies behind it); without it, the planes are known. The hand's fingers are
locked at 0 rad (where the model's neutral pose holds them, on the lower limit of most).
The run reports how far the base drove, its top speed and its largest sideways speed.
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
from ..tasks import Gaze, JointLimits, JointVelocity, Posture, VelocityLimits
from .assembly import (
    AssemblyConfig,
    AssemblyResult,
    AssemblyRobot,
    assemble,
    fresh_robot,
    named_joints,
    pick,
)
from .camera import Camera
from .structure import self_avoidance
from .verdict import Check, Tolerances


@dataclass(frozen=True, eq=False)
class MobileBase(AssemblyRobot):
    """A mobile manipulator set up for the assembly: the robot's, and its base's limits.

    Attributes:
        base_limits: The base's speed limits ``(v_x, v_y, ω)`` [m/s, m/s, rad/s].
        lateral: The index in ``q̇`` of the base's sideways speed, held at 0 (a
            differential drive's).
    """

    base_limits: tuple[float, float, float] = (0.5, 0.5, 1.0)
    lateral: int = 1

    def level_zero(self, robot: Robot) -> list[Task]:
        """The joint and velocity limits, no sideways base motion, self-collision.

        The base's speeds are within :attr:`base_limits`; the robot's own geometries (the
        part's box among them) keep 1 mm apart.
        """
        limits = robot.velocity_limits
        limits[:3] = self.base_limits
        return [
            JointLimits(robot),
            VelocityLimits(robot, limits=limits),
            JointVelocity(robot, self.lateral, 0.0, name="no sideways"),
            self_avoidance(robot),
        ]


TIAGO = MobileBase(
    "tiago",
    title="TIAGo",
    hand="arm_tool_link",
    part_in_hand=pin.SE3(pin.utils.rotate("x", math.pi / 2), np.array([0.25, -0.04, 0.0])),
    camera="xtion_depth_optical_frame",
    corner=pin.SE3(pin.utils.rotate("z", -math.pi / 2), np.array([1.80, -0.30, 0.70])),
    locked=("hand_",),
)
"""TIAGo (planar base, its fingers locked at 0 rad), the part in its gripper.

- The part frame in the tool's: 25 cm along the tool's x axis and 4 cm along −y, its y
  axis along the tool's z. The hand then ends 2.2 cm short of the part's shelf face and
  6.5 cm short of its wall-1 face; toward wall 2 the little finger passes the part's face
  by 5.4 cm, inside the 7 cm the part keeps from that wall.
- The head's depth camera (an Xtion's optical frame).
- The believed corner: the shelf top at z = 0.70 m, wall 1 to the right of the part
  (y = −0.30 m), wall 2 in front of it (x = 1.80 m, beyond the arm's reach from the start).
- The base at most 0.5 m/s and 1 rad/s (the model gives no limits); ``q̇[1]``, the planar
  joint's lateral speed in the base's frame, held at 0.
"""

MOBILES: dict[str, MobileBase] = {"tiago": TIAGO}
"""The mobile manipulators the scenario runs on, by name (:attr:`AssemblyConfig.robot`)."""

MobileConfig = AssemblyConfig
"""The mobile run's settings (:class:`~taskqp.sims.assembly.AssemblyConfig`)."""


@dataclass
class MobileResult(AssemblyResult):
    """A mobile run: the assembly's figures, and the base's motion.

    Attributes:
        base_path: ``(N, 2)`` the base's position on the ground [m], after the approach.
        base_start: ``(2,)`` where the base stood before the approach [m].
        lateral: The index in ``q̇`` of the base's sideways speed
            (:attr:`MobileBase.lateral`).
    """

    base_path: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    base_start: NDArray[np.float64] = field(default_factory=lambda: np.zeros(2))
    lateral: int = 1

    @property
    def displacement(self) -> float:
        """How far the base ends from where it stood before the approach [m]."""
        return float(np.linalg.norm(self.base_path[-1] - self.base_start))

    @property
    def travel(self) -> float:
        """How far the base drove after the approach [m] (its path's length)."""
        return float(np.linalg.norm(np.diff(self.base_path, axis=0), axis=1).sum())

    @property
    def top_speed(self) -> float:
        """The base's largest forward speed ``|v_x|`` [m/s]."""
        return float(np.abs(self.log.qdot[:, 0]).max())

    @property
    def sideways(self) -> float:
        """The base's largest sideways speed ``|v_y|`` [m/s] (a differential drive's is 0)."""
        return float(np.abs(self.log.qdot[:, self.lateral]).max())

    def own_checks(self, tolerances: Tolerances) -> tuple[Check, ...]:
        """``no_sideways``: the base never slides sideways (``|v_y| ≤ tolerances.sideways``)."""
        bound = tolerances.sideways
        if self.sideways <= bound:  # NaN is not
            detail = f"the base's sideways speed at most {self.sideways:.1e} m/s"
            return (Check("no_sideways", True, detail, self.sideways, bound, "m/s"),)
        detail = f"the base slid sideways at {self.sideways:.2g} m/s (bound {bound:g} m/s)"
        return (Check("no_sideways", False, detail, self.sideways, bound, "m/s"),)

    def figures(self) -> dict[str, object]:
        """The base's displacement and travel [m], top speed and largest sideways speed [m/s]."""
        return {
            "base_displacement_m": self.displacement,
            "base_travel_m": self.travel,
            "base_top_speed_m_s": self.top_speed,
            "base_sideways_max_m_s": self.sideways,
        }

    def table(self) -> str:
        """The assembly's table, then the base's motion."""
        return (
            f"{super().table()}\nbase {self.displacement:.2f} m from its start "
            f"({self.travel:.2f} m after the approach) at up to {self.top_speed:.2f} m/s, "
            f"sideways at most {self.sideways:.1e} m/s"
        )

    def plots(self, out: Path) -> list[Path]:
        """``base.png``: the base's path on the ground and its speed over time."""
        import matplotlib.pyplot as plt

        fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
        left.plot(self.base_path[:, 0], self.base_path[:, 1], color="tab:blue")
        left.plot(*self.base_start, "o", color="0.5", label="before the approach")
        left.plot(*self.base_path[0], "o", color="tab:blue", label="after the approach")
        left.plot(*self.base_path[-1], "s", color="tab:blue", label="end")
        left.set_xlabel("x [m]")
        left.set_ylabel("y [m]")
        left.set_aspect("equal", adjustable="datalim")
        left.set_title("the base's path")
        left.legend(fontsize=8)
        left.grid(True, alpha=0.3)
        right.plot(self.times, self.log.qdot[:, 0], label="forward v_x")
        right.plot(self.times, self.log.qdot[:, self.lateral], label="sideways v_y")
        right.plot(self.times, self.log.qdot[:, 2], label="turn ω [rad/s]")
        right.set_xlabel("time [s]")
        right.set_ylabel("base speed [m/s]")
        right.legend(fontsize=8)
        right.grid(True, alpha=0.3)
        fig.tight_layout()
        path = out / "base.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return [path]


def run_mobile(
    config: AssemblyConfig | None = None,
    progress: Callable[[float, float], None] | None = None,
    robot: Robot | None = None,
) -> MobileResult:
    """Run the mobile assembly: approach, then the three sub-tasks released in turn.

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
    setup = pick(MOBILES, cfg.robot, "mobile")
    robot = fresh_robot(setup, robot)
    corner = setup.make_corner(cfg.calib_trans, cfg.calib_rot, cfg.seed)
    base_start = robot.q[:2]
    posture = Posture(robot, robot.home, gain=0.5, name="posture")
    if cfg.sensor is None:  # known planes: nothing to look at
        run = assemble(robot, corner, setup.level_zero, [[posture]], cfg, progress)
    else:
        gaze = Gaze(setup.camera, corner.believed.translation, gain=1.0, name="gaze")
        camera = Camera(setup.camera, gaze)
        below: list[list[Task]] = [[gaze], [posture]]
        run = assemble(robot, corner, setup.level_zero, below, cfg, progress, camera)
    log = run.log
    sensing = run.replay(robot)
    clearance, closest = run.clearance(robot, corner)
    return MobileResult(
        "mobile",
        robot.name,
        cfg,
        log,
        run.approach_steps,
        sensing,
        clearance,
        closest,
        named_joints(robot),
        base_path=log.q[:, :2].copy(),
        base_start=base_start,
        lateral=setup.lateral,
    )
