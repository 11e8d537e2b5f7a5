"""The paper's assembly done by a humanoid: Talos, in double support, places a held part.

Talos holds the paper's part (a 12 × 6 × 4 cm box) in its right gripper and brings it to 1,
2 and 7 cm of a shelf and two walls in front of it, despite a calibration error of the
structure, in strict priority:

0. both feet held (6-D contacts), the joint and velocity limits, the centre of mass inside
   the feet's polygon (1 cm in), and the right arm and gripper clear of the body;
1. the shelf (3 distances), 2. wall 1 (2 distances), 3. wall 2 (1 distance): the paper's
   plane-to-plane sub-tasks, released at 0, 2 and 4 s as in its Fig. 4;
4. the head's camera looking at the corner (gaze);
5. the posture (half sitting).

The part is first brought to the pose the controller believes right, off by a standoff
(:func:`approach`). The planes are known, as in the arm's kinematic loop: a depth sensor on
Talos's head would need its model in MuJoCo, which this loop does not build. The run reports
what a humanoid adds to the arm's: how far each sole drifted and how far inside its polygon
the centre of mass stayed.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import as_times, check_integer, check_positive
from ..robot import Robot
from ..robots.description import PartGeometry
from ..schemes import solve
from ..stack import Stack
from ..tasks import (
    CollisionAvoidance,
    Contact,
    FramePose,
    Gaze,
    JointLimits,
    PlaneToPlane,
    Posture,
    SupportPolygon,
    VelocityLimits,
)
from .corner import MATES, Corner, calibration_error, part_target
from .kinematic import SUBTASKS, Releases

FEET = ("left_sole_link", "right_sole_link")
FOOTPRINT = np.array(
    [[-0.10, -0.06, 0.0], [0.10, -0.06, 0.0], [0.10, 0.06, 0.0], [-0.10, 0.06, 0.0]]
)
"""A sole's corners in its frame [m]: Talos's foot is about 20 × 12 cm around the ankle."""
HAND = "gripper_right_base_link"
CAMERA = "rgbd_optical_frame"
PART = PartGeometry("part", (0.06, 0.03, 0.02))
"""The paper's part, as the LWR4+ holds it: a 12 × 6 × 4 cm box."""
PART_IN_HAND = pin.SE3(pin.utils.rotate("x", math.pi), np.array([0.0, 0.0, -0.10]))
"""The part frame in the gripper's: 10 cm out of the palm, its z axis along the palm's normal."""
NOMINAL_CORNER = pin.SE3(pin.utils.rotate("z", -math.pi / 2), np.array([0.50, -0.38, 0.82]))
"""The believed corner: the shelf top at z = 0.82 m (table height), wall 1 to the right of
the part (y = −0.38 m), wall 2 in front of it (x = 0.50 m), normals toward the robot."""
ARM = ("arm_right", "gripper_right", "wrist_right")
BODY = ("base_link", "torso", "leg", "head")
"""The geometries of the right arm, and those of the body it must stay clear of."""


def humanoid_robot() -> Robot:
    """Talos (free flyer, ``nv = 38``) with the part's frame in its right gripper.

    The SRDF's pairs are kept as loaded (``self_collision=False`` adds no others).
    """
    from .. import robots

    talos = robots.load("talos")
    model = pin.Model(talos.model)
    hand = model.getFrameId(HAND)
    frame = model.frames[hand]
    placement = frame.placement * PART_IN_HAND
    model.addFrame(
        pin.Frame(PART.frame, frame.parentJoint, hand, placement, pin.FrameType.OP_FRAME)
    )
    return Robot(
        model,
        talos.collision.model,
        name=talos.name,
        home=talos.home,
        self_collision=False,
        source=talos.source,
        references=talos.references,
        part=PART,
    )


def make_humanoid_corner(translation: float, rotation_deg: float, seed: int) -> Corner:
    """The believed corner in front of Talos, and the true one off by a calibration error."""
    return Corner(
        NOMINAL_CORNER, NOMINAL_CORNER * calibration_error(translation, rotation_deg, seed)
    )


@dataclass
class HumanoidConfig:
    """Settings of the humanoid run.

    Attributes:
        scheme: ``"hqp"`` or ``"projector"`` (``"weighted"`` mixes the levels).
        solver: QP back-end (the scheme's default if None).
        duration: Simulated time after the approach [s].
        dt: Control period [s].
        gain: ``λ`` of the plane-to-plane sub-tasks [1/s].
        max_rate: Cap on each distance's rate [m/s].
        activation: Release time of each sub-task [s] (the paper's 0, 2, 4 s).
        calib_trans: Calibration error of the structure, translation [m].
        calib_rot: Calibration error, rotation [deg].
        seed: Draws the directions of the calibration error.
        approach_time: The longest the approach may take [s].
    """

    scheme: str = "hqp"
    solver: str | None = None
    duration: float = 6.0
    dt: float = 1e-3
    gain: float = 5.0
    max_rate: float = 0.15
    activation: tuple[float, float, float] = (0.0, 2.0, 4.0)
    calib_trans: float = 0.10
    calib_rot: float = 10.0
    seed: int = 0
    approach_time: float = 5.0

    def __post_init__(self) -> None:
        for name in ("duration", "dt", "gain", "max_rate", "approach_time"):
            check_positive(name, getattr(self, name))
        check_positive("calib_trans", self.calib_trans, allow_zero=True, unit="m")
        check_positive("calib_rot", self.calib_rot, allow_zero=True, unit="deg")
        self.activation = as_times("activation", self.activation, 3)  # type: ignore[assignment]
        check_integer("seed", self.seed, 0)

    @property
    def standoff(self) -> float:
        """Approach distance added to every target [m]: the calibration translation + 3 cm."""
        return self.calib_trans + 0.03


def level_zero(robot: Robot) -> tuple[list[Contact], SupportPolygon, list]:
    """The feet held where they are, the limits, the centre of mass in the polygon, the arm clear.

    Returns the two contacts, the polygon task and the whole level.
    """
    contacts = [Contact.here(robot, sole) for sole in FEET]
    polygon = SupportPolygon.of_contacts(robot, FEET, FOOTPRINT)
    pairs = [
        (p.name1, p.name2)
        for p in robot.collision.pairs
        if (p.name1.startswith(ARM) and p.name2.startswith(BODY))
        or (p.name2.startswith(ARM) and p.name1.startswith(BODY))
    ]
    arm = CollisionAvoidance(robot, pairs=pairs, influence=0.05, safety_distance=0.01, name="arm")
    limits = [JointLimits(robot), VelocityLimits(robot)]
    return contacts, polygon, [*contacts, *limits, polygon, arm]


def approach(robot: Robot, corner: Corner, config: HumanoidConfig) -> int:
    """Bring the part to the believed target off by the standoff, feet held; the steps taken."""
    _contacts, _polygon, first = level_zero(robot)
    target = part_target(corner.believed, np.asarray(PART.half), config.standoff)
    pose = FramePose(PART.frame, target, gain=5.0)
    stack = Stack([first, [pose], [Posture(robot, robot.home)]])
    steps = round(config.approach_time / config.dt)
    for i in range(steps):
        result = solve(robot, stack, scheme=config.scheme, solver=config.solver)
        robot.update(robot.integrate(result.qdot, config.dt))
        if float(np.linalg.norm(pose.error(robot))) < 1e-4:
            return i + 1
    return steps


@dataclass
class HumanoidResult:
    """A humanoid run: the trajectory, the sub-tasks' true distances and the balance.

    Attributes:
        config: The settings.
        times: ``(N,)`` [s] after the approach.
        q: ``(N, nq)`` configurations (the free flyer's quaternion included).
        distances: Per sub-task, ``(N, k)`` signed distances to the true plane [m].
        targets: Per sub-task, its target distance [m].
        com_margin: ``(N,)`` the centre of mass's ground projection's distance inside the
            feet's polygon (its nearest edge) [m].
        feet_drift: Per sole, ``(N,)`` how far its frame moved from its start [m].
        step_times: ``(N,)`` wall time of each control step [s].
        infeasible: Levels found not met at some step.
        approach_steps: Control steps the approach took.
        scheme: The scheme; solver: the back-end it used.
    """

    config: HumanoidConfig
    times: NDArray[np.float64]
    q: NDArray[np.float64]
    distances: dict[str, NDArray[np.float64]]
    targets: dict[str, float]
    com_margin: NDArray[np.float64]
    feet_drift: dict[str, NDArray[np.float64]]
    step_times: NDArray[np.float64]
    infeasible: set[int] = field(default_factory=set)
    approach_steps: int = 0
    scheme: str = "hqp"
    solver: str = ""

    def final_errors(self) -> dict[str, float]:
        """Per sub-task, the largest ``|δ − d*|`` at the end [m]."""
        return {n: float(np.abs(d[-1] - self.targets[n]).max()) for n, d in self.distances.items()}

    def failures(self, tol: float = 1e-3) -> list[str]:
        """What the run failed, one sentence each (none: it passed).

        Each sub-task within ``tol`` [m] of its target at the end, each sole within ``tol`` of
        where it started at every step, and the centre of mass inside its polygon throughout.
        """
        out = [
            f"{name}: ends {error * 1e3:.2f} mm from its target (expected < {tol * 1e3:g} mm)"
            for name, error in self.final_errors().items()
            if not error < tol
        ]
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

    def summary(self) -> dict[str, object]:
        """The run's figures and verdict, for ``summary.json``."""
        return {
            "scenario": "humanoid",
            "robot": "talos",
            "scheme": self.scheme,
            "solver": self.solver,
            "config": asdict(self.config),
            "final_errors_m": self.final_errors(),
            "feet_drift_max_m": {s: float(d.max()) for s, d in self.feet_drift.items()},
            "com_margin_min_m": float(self.com_margin.min()),
            "approach_steps": self.approach_steps,
            "step_time_median_s": float(np.median(self.step_times)),
            "infeasible_levels": sorted(self.infeasible),
            "passed": not self.failures(),
            "failures": self.failures(),
        }

    def table(self) -> str:
        """The run in a few lines: each sub-task's final error, the feet, the balance."""
        lines = ["| sub-task | target | final error |", "|---|---|---|"]
        for name, error in self.final_errors().items():
            lines.append(f"| {name} | {self.targets[name] * 100:.0f} cm | {error * 1e3:.3f} mm |")
        drift = max(float(d.max()) for d in self.feet_drift.values())
        lines.append(
            f"feet drift {drift * 1e3:.4f} mm at most; centre of mass at least "
            f"{self.com_margin.min() * 1e3:.1f} mm inside its polygon; control step "
            f"{np.median(self.step_times) * 1e3:.2f} ms (median, {self.scheme})"
        )
        return "\n".join(lines)


def run_humanoid(
    config: HumanoidConfig | None = None, progress: Callable[[float, float], None] | None = None
) -> HumanoidResult:
    """Run the humanoid assembly: approach, then the three sub-tasks released in turn.

    Args:
        config: The settings (defaults if None).
        progress: Optional ``progress(t, duration)`` callback, called every 0.1 s.
    """
    cfg = config or HumanoidConfig()
    robot = humanoid_robot()
    corner = make_humanoid_corner(cfg.calib_trans, cfg.calib_rot, cfg.seed)
    approach_steps = approach(robot, corner, cfg)
    _contacts, polygon, first = level_zero(robot)  # the feet held where the approach left them
    starts = {sole: robot.frame_placement(sole).translation for sole in FEET}
    planes = corner.planes("true")
    subtasks = {
        name: PlaneToPlane(
            PART.frame,
            PART.face_points(MATES[name][0], MATES[name][1]),
            planes[name],
            MATES[name][2],
            gain=cfg.gain,
            max_rate=cfg.max_rate,
            name=name,
        )
        for name in SUBTASKS
    }
    gaze = Gaze(CAMERA, corner.believed.translation, gain=1.0, name="gaze")
    posture = Posture(robot, robot.home, gain=0.5, name="posture")
    stack = Stack([first, *([t] for t in subtasks.values()), [gaze], [posture]])
    releases = Releases(
        stack, subtasks, dict(zip(SUBTASKS, cfg.activation, strict=True)), "held", cfg.gain
    )
    steps = round(cfg.duration / cfg.dt) + 1
    times = np.arange(steps, dtype=np.float64) * cfg.dt
    q = np.zeros((steps, robot.nq))
    step_times = np.zeros(steps)
    infeasible: set[int] = set()
    solver = ""
    next_report = 0.0
    for i, t in enumerate(times):
        releases.at(float(t))
        start = time.perf_counter()
        result = solve(robot, stack, scheme=cfg.scheme, solver=cfg.solver)
        step_times[i] = time.perf_counter() - start
        q[i] = robot.q
        infeasible.update(result.infeasible_levels)
        solver = result.solver
        robot.update(robot.integrate(result.qdot, cfg.dt))
        if progress is not None and t >= next_report:
            progress(float(t), cfg.duration)
            next_report += 0.1
    # ground truth from the trajectory, outside the timed loop
    distances = {n: np.zeros((steps, t.points.shape[0])) for n, t in subtasks.items()}
    com_margin = np.zeros(steps)
    feet_drift = {sole: np.zeros(steps) for sole in FEET}
    for i, qi in enumerate(q):
        robot.update(qi)
        for name, task in subtasks.items():
            distances[name][i] = task.distance(robot)
        com_margin[i] = float(polygon.distances(robot).min())
        for sole in FEET:
            drift = robot.frame_placement(sole).translation - starts[sole]
            feet_drift[sole][i] = float(np.linalg.norm(drift))
    return HumanoidResult(
        config=cfg,
        times=times,
        q=q,
        distances=distances,
        targets={n: MATES[n][2] for n in SUBTASKS},
        com_margin=com_margin,
        feet_drift=feet_drift,
        step_times=step_times,
        infeasible=infeasible,
        approach_steps=approach_steps,
        scheme=cfg.scheme,
        solver=solver,
    )


def write(result: HumanoidResult, out: Path, plots: bool = True) -> list[Path]:
    """``summary.json`` and, with ``plots``, ``distances.png`` and ``balance.png`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "summary.json"]
    files[0].write_text(json.dumps(result.summary(), indent=2) + "\n")
    if plots:
        files += _plots(result, out)
    return files


def _plots(result: HumanoidResult, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result.times
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, d in result.distances.items():
        error = np.abs(d - result.targets[name]).max(axis=1)
        ax.semilogy(
            t,
            np.maximum(error, 1e-7) * 1e3,
            label=f"{name} (target {result.targets[name] * 100:.0f} cm)",
        )
    for name, start in zip(SUBTASKS, result.config.activation, strict=True):
        ax.axvline(start, color="0.7", lw=0.8, ls="--")
        ax.annotate(
            f"{name} released",
            (start, 1.0),
            xycoords=("data", "axes fraction"),
            rotation=90,
            va="top",
            ha="right",
            fontsize=8,
            color="0.4",
        )
    ax.set_xlabel("time [s]")
    ax.set_ylabel("|distance − target|, worst point [mm]")
    ax.set_title("Talos places the part: each sub-task's error (true planes)")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    distances = out / "distances.png"
    fig.savefig(distances, dpi=120)
    plt.close(fig)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    top.plot(t, result.com_margin * 1e3, color="tab:green")
    top.axhline(0.0, color="tab:red", lw=0.8)
    top.set_ylabel("CoM inside polygon [mm]")
    top.set_title("Balance: the centre of mass's margin and the soles' drift")
    top.grid(True, alpha=0.3)
    for sole, drift in result.feet_drift.items():
        bottom.plot(t, drift * 1e6, label=sole)
    bottom.set_ylabel("sole drift [µm]")
    bottom.set_xlabel("time [s]")
    bottom.legend(loc="upper left", fontsize=8)
    bottom.grid(True, alpha=0.3)
    fig.tight_layout()
    balance = out / "balance.png"
    fig.savefig(balance, dpi=120)
    plt.close(fig)
    return [distances, balance]
