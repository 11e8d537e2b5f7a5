"""The verdict of a scenario run: whether it did what it was asked, or which check failed.

One verdict for every run, an arm's (:class:`~taskqp.sims.record.KinematicResult`,
:class:`~taskqp.sims.sensing.SensingResult`) and a whole-body robot's
(:class:`~taskqp.sims.assembly.AssemblyResult`): :func:`evaluate` reads what both record
(:class:`RunRecord`). A run passes when every check that applies to it passes:

- **approach**: the approach brought the part within
  :data:`~taskqp.sims.scenario.APPROACH_TOL` of its pose;
- **converged**: every sub-task was started, and each of its final true distances is
  within :attr:`Tolerances.distance` (1 mm) of its target;
- **planes held**: no plane is lost at the end (a camera run only);
- **hard level**: level 0 met at every step, each row within :attr:`Tolerances.hard_level`
  of its bounds (relative to its scale);
- **joint limits**: every logged ``q`` lies within the robot's position limits (its
  :attr:`~taskqp.Robot.limited_joints`);
- **velocity limits**: every commanded ``|q̇|`` stays within the robot's velocity limits;
- **collision**: the smallest true clearance stays ≥ 0, when the run records clearances;
- the scenario's own (:meth:`RunRecord.own_checks`): a humanoid's soles held and its centre
  of mass inside their polygon, a mobile base never sliding sideways;
- **calibration**: the calibration error is within what the arm's sensor and its tracker
  can recover (:func:`check_calibration`, passed in by the caller, checked before the run).

A check that does not apply, or has no data, has ``passed = None`` and does not fail the
run; its line says why it was not run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..exceptions import InvalidShape
from ..robot import Robot
from ..sensors import Intrinsics
from .corner import NOMINAL_CORNER, make_corner
from .scenario import APPROACH_TOL, approach
from .sensing import SensingConfig

# The tracker's matching window in the sensor loop (run_sensing): a fit matches a plane if
# its normal is within calib_rot + ANGLE_MARGIN [deg] of the estimate and it passes within
# calib_trans + OFFSET_MARGIN [m] of the estimate's reference point.
ANGLE_MARGIN = 10.0
OFFSET_MARGIN = 0.05
# The world's floor is the plane z = 0 and the believed shelf top the horizontal plane
# through the believed corner: the floor is parallel to the shelf, this far below it [m].
FLOOR_DEPTH = float(NOMINAL_CORNER.translation[2])


@dataclass(frozen=True)
class Tolerances:
    """What a run must meet to pass.

    Attributes:
        distance: Largest final ``|distance − target|`` of every point of every sub-task
            [m]. 1 mm: the paper's targets are 1, 2 and 7 cm, and the sensor loop at its
            default 80 × 60 image ends within 0.3 mm under Kinect noise (20 seeds), so
            1 mm fails a run that stopped short or tracked a wrong plane, not one that
            met the noise floor.
        hard_level: Largest violation of a level 0 row over its scale at any step
            (:attr:`taskqp.SolveResult.violations`). The schemes call a level not met past
            their ``feasibility_tol``, 1e-9; where a level below pushes against level 0,
            DAQP's hierarchical solve meets it to about that (1.4e-9 at worst on the
            Panda's known-plane run), which is rounding: 1e-6 of a row's scale, as for the
            velocity limits, tolerates it and fails a level 0 given up.
        joint: Largest excursion beyond a joint position limit [rad]; the limit task keeps
            ``q`` inside by construction, so only a solver's rounding is tolerated.
        velocity: Largest relative excess of ``|q̇|`` over its limit (``1e-6``: a hard
            level's rows are met to solver tolerance, far below this).
        clearance: Smallest clearance accepted [m] (0: touching, no penetration).
        drift: Largest distance a contact frame (a humanoid's sole) may move from where
            the loop started it [m]; a contact task holds it still, to the solver's
            tolerance.
        sideways: Largest sideways speed of a mobile base [m/s]; its level 0 holds it at 0
            (a differential drive), to the solver's tolerance.
    """

    distance: float = 1e-3
    hard_level: float = 1e-6
    joint: float = 1e-6
    velocity: float = 1e-6
    clearance: float = 0.0
    drift: float = 1e-3
    sideways: float = 1e-6


@dataclass(frozen=True)
class Check:
    """One property of a run and whether it held.

    Attributes:
        name: What is checked (``"approach"``, ``"converged"``, ``"planes_held"``,
            ``"hard_level"``, ``"joint_limits"``, ``"velocity_limits"``, ``"collision"``,
            a scenario's own, ``"calibration"``).
        passed: True or False; None when the check does not apply or has no data.
        detail: One line: the figure checked against its bound, or why it was not run.
        value: The figure checked, in ``unit`` (None when not run, or not a number).
        bound: The bound it is checked against, in ``unit`` (None when not run, or where
            the check has no bound of the value's unit: the approach's count of steps).
        unit: The unit of ``value`` and ``bound``.
    """

    name: str
    passed: bool | None
    detail: str
    value: float | None = None
    bound: float | None = None
    unit: str = ""


@dataclass(frozen=True)
class Verdict:
    """The checks of a run; it passes when none of them failed.

    Attributes:
        checks: Every check, in the order they are printed.
        tolerances: The tolerances they used.
    """

    checks: tuple[Check, ...]
    tolerances: Tolerances

    @property
    def passed(self) -> bool:
        """Whether no check failed (a check not run does not fail)."""
        return not self.failed

    @property
    def failed(self) -> list[str]:
        """The names of the checks that failed."""
        return [c.name for c in self.checks if c.passed is False]

    def as_dict(self) -> dict[str, Any]:
        """Plain data for ``summary.json``: ``passed``, ``failed``, the checks, the tolerances."""
        return {
            "passed": self.passed,
            "failed": self.failed,
            "checks": {
                c.name: {k: v for k, v in asdict(c).items() if k != "name"} for c in self.checks
            },
            "tolerances": asdict(self.tolerances),
        }

    def text(self) -> str:
        """The verdict as printed after the run's table."""
        head = "verdict: passed" if self.passed else f"verdict: FAILED ({', '.join(self.failed)})"
        marks = {True: "ok", False: "FAILED", None: "not run"}
        names = [c.name.replace("_", " ") for c in self.checks]
        width = max(len(n) for n in names)
        lines = [head]
        lines += [
            f"  {n:<{width}}  {marks[c.passed]:<7}  {c.detail}"
            for n, c in zip(names, self.checks, strict=True)
        ]
        return "\n".join(lines)


class RunRecord(Protocol):
    """What a verdict reads of a run, an arm's and a whole-body robot's alike."""

    @property
    def times(self) -> NDArray[np.float64]:
        """``(N,)`` the loop's times [s]."""
        ...

    @property
    def q(self) -> NDArray[np.float64]:
        """``(N, nq)`` the logged configurations."""
        ...

    @property
    def qdot(self) -> NDArray[np.float64]:
        """``(N, nv)`` the commanded joint velocities."""
        ...

    @property
    def distances(self) -> Mapping[str, NDArray[np.float64]]:
        """Per sub-task, ``(N, k)`` true point-to-plane distances [m]."""
        ...

    @property
    def targets(self) -> Mapping[str, float]:
        """Per sub-task, its target distance [m]."""
        ...

    @property
    def activation(self) -> Mapping[str, float]:
        """Per sub-task, its activation time [s]."""
        ...

    @property
    def approach_steps(self) -> int | None:
        """The approach's steps to its pose (None: never reached)."""
        ...

    @property
    def hard_violation(self) -> NDArray[np.float64]:
        """``(N,)`` level 0's largest relative violation at each step."""
        ...

    @property
    def lost(self) -> Mapping[str, NDArray[np.bool_]]:
        """Per sub-task, ``(N,)`` whether its plane was lost (empty: known planes)."""
        ...

    @property
    def clearance(self) -> Mapping[str, NDArray[np.float64]]:
        """Per pair category, the smallest true clearance over time [m] (empty: none)."""
        ...

    def largest_final_errors(self) -> dict[str, float]:
        """Per sub-task, the largest ``|δ − d*|`` at the end [m] (:class:`FinalErrors`)."""
        ...

    def own_checks(self, tolerances: Tolerances) -> tuple[Check, ...]:
        """The scenario's own checks (none for the arms)."""
        ...


def evaluate(
    result: RunRecord,
    robot: Robot,
    calibration: Check | None = None,
    tolerances: Tolerances | None = None,
) -> Verdict:
    """The verdict of a run.

    Args:
        result: What the run recorded (an arm's or a whole-body robot's result).
        robot: The robot it ran (its position and velocity limits).
        calibration: :func:`check_calibration` of an arm's sensor-loop settings; None: not
            checked (known planes have nothing to recover).
        tolerances: What the run must meet (the defaults of :class:`Tolerances`).
    """
    tol = tolerances or Tolerances()
    if calibration is None:
        why = (
            "known planes: no calibration to recover"
            if not result.lost
            else "not checked (check_calibration bounds the arm's sensor)"
        )
        calibration = Check("calibration", None, why)
    checks = (
        check_approach_reached(result.approach_steps),
        check_convergence(result, tol.distance),
        check_planes(result.lost),
        check_hard_level(result.hard_violation, tol.hard_level),
        check_joint_limits(result.q, robot, tol.joint),
        check_velocity_limits(result.qdot, robot, tol.velocity),
        check_collision(result.clearance, tol.clearance),
        *result.own_checks(tol),
        calibration,
    )
    return Verdict(checks, tol)


def worst_of(values: Mapping[str, float], lowest: bool = False) -> str:
    """The name of the worst of ``values``: the largest (``lowest``: the smallest), a NaN first.

    ``max`` and ``min`` alone pass over a NaN that is not the first value: a check that
    judged the worst alone would then miss it.
    """
    nan = [name for name, value in values.items() if math.isnan(value)]
    if nan:
        return nan[0]
    pick = min if lowest else max
    return pick(values, key=lambda name: values[name])


def check_approach_reached(steps: int | None) -> Check:
    """The approach brought the part within :data:`APPROACH_TOL` of its pose."""
    if steps is None:
        detail = (
            f"the part never within {APPROACH_TOL:g} of its approach pose (expected there "
            "before the sub-tasks)"
        )
        return Check("approach", False, detail)
    detail = f"the part within {APPROACH_TOL:g} of its approach pose after {steps} steps"
    return Check("approach", True, detail, float(steps), None, "steps")


def check_convergence(result: RunRecord, tol: float = 1e-3) -> Check:
    """Every sub-task started, and each final true distance within ``tol`` [m] of its target."""
    end = float(result.times[-1])
    errors = result.largest_final_errors()
    not_started = [name for name in errors if result.activation[name] > end]
    started = {name: e for name, e in errors.items() if name not in not_started}
    off = [name for name, e in started.items() if not e <= tol]  # NaN is never <= tol
    problems = []
    if not_started:
        when = ", ".join(f"{name} (at {result.activation[name]:g} s)" for name in not_started)
        problems.append(f"not started by the end ({end:g} s): {when}")
    if off:
        problems.append("off target: " + ", ".join(f"{n} {started[n] * 1e3:.3f} mm" for n in off))
    finite = all(math.isfinite(e) for e in started.values())
    worst = max(started.values()) if started and finite else None
    if problems:
        return Check("converged", False, "; ".join(problems), worst, tol, "m")
    name = max(started, key=lambda n: started[n])
    detail = (
        f"every distance within {tol * 1e3:g} mm of its target "
        f"(worst {started[name] * 1e3:.3f} mm, {name})"
    )
    return Check("converged", True, detail, worst, tol, "m")


def check_planes(lost: Mapping[str, NDArray[np.bool_]]) -> Check:
    """No plane lost at the end of a camera run (known planes, ``lost`` empty, never are)."""
    if not lost:
        return Check("planes_held", None, "the run uses the true planes")
    gone = [name for name, flags in lost.items() if flags[-1]]
    if gone:
        detail = f"lost at the end: {', '.join(gone)}"
        return Check("planes_held", False, detail, len(gone), 0, "planes")
    return Check("planes_held", True, "every plane seen at the end", 0, 0, "planes")


def check_hard_level(violation: NDArray[np.float64], tol: float = 1e-6) -> Check:
    """Level 0 met at every step: its largest relative violation at most ``tol``.

    Args:
        violation: ``(N,)`` level 0's largest violation over its rows' scale at each step
            (``≤ 0``: every row met; −inf: no row; NaN: a NaN row; +inf: not solved, its
            back-end failed on it or skipped it); empty: not recorded.
        tol: The largest violation accepted.
    """
    if violation.size == 0:
        return Check("hard_level", None, "the run records no violation of its levels")
    broken = np.flatnonzero(~(violation <= tol))  # a NaN row is broken
    if broken.size:
        values = violation[broken]
        unsolved = int(np.sum(values == np.inf))
        worst = float(np.max(values))  # NaN if a row was NaN
        what = (
            f"not solved (its back-end failed on it or skipped it) at {unsolved} of them"
            if unsolved
            else f"a row {worst:.3g} of its scale past its bounds"
        )
        detail = (
            f"level 0 broken at {broken.size} steps, first at step {int(broken[0])}: {what} "
            f"(bound {tol:g})"
        )
        return Check("hard_level", False, detail, worst, tol, "relative")
    worst = float(np.max(violation))
    if worst == -np.inf:
        return Check("hard_level", None, "level 0 has no rows")
    detail = (
        "level 0 met at every step, every row inside its bounds"
        if worst <= 0.0
        else f"level 0 met at every step (largest relative violation {worst:.2g})"
    )
    return Check("hard_level", True, detail, worst, tol, "relative")


def check_joint_limits(q: NDArray[np.float64], robot: Robot, tol: float = 1e-6) -> Check:
    """Every logged configuration within ``[lower − tol, upper + tol]`` [rad].

    The robot's :attr:`~taskqp.Robot.limited_joints` are checked; a free flyer, a
    planar base and a continuous joint have no limits.
    """
    if q.ndim != 2 or q.shape[1] != robot.nq:
        raise InvalidShape("q", ("N", robot.nq), q.shape)
    joints = robot.limited_joints
    if not joints:
        return Check("joint_limits", None, "the robot has no joint with position limits")
    columns = np.array([joint.index_q for joint in joints], dtype=np.intp)
    lower, upper = robot.lower[columns], robot.upper[columns]
    margins = np.minimum(q[:, columns] - lower, upper - q[:, columns])
    step, k = np.unravel_index(int(np.argmin(margins)), margins.shape)
    margin = float(margins[step, k])
    joint = joints[int(k)].name
    if not margin >= -tol:
        detail = f"{joint} {-margin:.4g} rad past its limit at step {step}"
        return Check("joint_limits", False, detail, margin, -tol, "rad")
    detail = f"smallest margin {margin:.4g} rad ({joint})"
    return Check("joint_limits", True, detail, margin, -tol, "rad")


def check_velocity_limits(qdot: NDArray[np.float64], robot: Robot, tol: float = 1e-6) -> Check:
    """Every commanded ``|q̇|`` within ``(1 + tol)`` times its limit (``inf``: unbounded)."""
    limits = robot.velocity_limits
    if qdot.ndim != 2 or qdot.shape[1] != limits.size:
        raise InvalidShape("qdot", ("N", limits.size), qdot.shape)
    ratios = np.abs(qdot) / limits
    step, k = np.unravel_index(int(np.argmax(ratios)), ratios.shape)
    ratio = float(ratios[step, k])
    joint = robot.velocity_names[int(k)]
    bound = 1.0 + tol
    if not ratio <= bound:
        detail = f"{joint} at {ratio:.4g} times its limit at step {step}"
        return Check("velocity_limits", False, detail, ratio, bound, "ratio")
    detail = f"at most {ratio:.3f} of a limit ({joint})"
    return Check("velocity_limits", True, detail, ratio, bound, "ratio")


def check_collision(clearance: Mapping[str, NDArray[np.float64]], tol: float = 0.0) -> Check:
    """The smallest clearance of every pair category at least ``tol`` [m] over the run.

    Args:
        clearance: Per category, the smallest true clearance over time [m]; empty: not
            recorded (the check is reported as not run).
        tol: Smallest clearance accepted [m].
    """
    if not clearance:
        return Check("collision", None, "the run records no clearance")
    smallest = {name: float(np.min(values)) for name, values in clearance.items()}
    name = worst_of(smallest, lowest=True)
    value = smallest[name]
    if not value >= tol:  # NaN too
        detail = f"{name} clearance {value * 1e3:.2f} mm, bound {tol * 1e3:g} mm"
        return Check("collision", False, detail, value, tol, "m")
    detail = f"smallest clearance {value * 1e3:.2f} mm ({name})"
    return Check("collision", True, detail, value, tol, "m")


@dataclass(frozen=True)
class CalibrationBound:
    """The largest calibration error the sensor loop can recover, and why.

    Attributes:
        rotation: Rotation bound [deg], exclusive (:func:`recoverable_calibration`).
        translation: Translation bound [m], exclusive.
    """

    rotation: float
    translation: float


def recoverable_calibration() -> CalibrationBound:
    """The calibration error beyond which the tracker can match a wrong surface.

    The tracker's matching window grows with the stated error ``(t, r)``: a fit matches a
    plane if its normal is within ``r + 10°`` of the estimate and it passes within
    ``t + 5 cm`` of the estimate's reference point, which starts at the believed corner.

    - **Rotation.** The true normals are the believed ones turned by ``r``: a plane's own
      true normal is within ``r`` of its believed one, and the corner's other planes'
      normals, 90° from it, at least ``90° − r`` away. The window keeps them out if
      ``r + 10° < 90° − r``, so ``r < 40°``.
    - **Translation.** The floor is parallel to the shelf, so the normal test never keeps
      it out: only the offset does. It lies 30 cm under the believed shelf, and at least
      ``30 cm − t`` under the true one that the reference point follows; the window keeps
      it out if ``t + 5 cm < 30 cm − t``, so ``t < 12.5 cm``.

    Within these bounds no surface of the scene but the right one can be matched; the run
    may still end short of its targets (the verdict's convergence check says so).
    """
    return CalibrationBound(
        rotation=(90.0 - ANGLE_MARGIN) / 2.0,
        translation=(FLOOR_DEPTH - OFFSET_MARGIN) / 2.0,
    )


def view_angles(config: SensingConfig) -> tuple[float, float]:
    """How far off the sensor's axis the true corner may be at the approach pose [deg].

    The approach (model-based) brings the part to the believed targets backed off by the
    calibration translation + 3 cm, the sensor looking toward the believed corner. The
    true corner lies within ``t`` of the believed one, at range ``R`` from the sensor: it
    is at most ``asin(t / R)`` further off the axis than the believed corner.

    Returns:
        The worst angle of the true corner from the optical axis, and the narrower half
        field of view of the image (its inscribed cone) [deg].

    Raises:
        InvalidInput: The resolution or the field of view is out of the sensor's range.
    """
    robot = config.load_robot()
    corner = make_corner(config.calib_trans, 0.0)  # the believed corner and t alone matter
    approach(robot, corner, config.approach_standoff)
    sensor = robot.frame_placement("sensor")
    to_corner = corner.believed.translation - sensor.translation
    distance = float(np.linalg.norm(to_corner))
    axis = sensor.rotation[:, 2]  # the optical axis
    off_axis = math.degrees(math.acos(min(1.0, float(axis @ to_corner) / distance)))
    t = config.calib_trans
    spread = 90.0 if t >= distance else math.degrees(math.asin(t / distance))
    K = Intrinsics.from_fov(*config.resolution, config.fov)
    half = min(math.atan(0.5 * K.width / K.fx), math.atan(0.5 * K.height / K.fy))
    return off_axis + spread, math.degrees(half)


def check_calibration(config: SensingConfig) -> Check:
    """Whether the stated calibration error is one the sensor loop can recover.

    Three conditions, each necessary: the rotation and the translation within
    :func:`recoverable_calibration`, and the true corner inside the sensor's view at the
    approach pose, wherever the error puts it (:func:`view_angles`).
    """
    bound = recoverable_calibration()
    t, r = config.calib_trans, config.calib_rot
    worst, half = view_angles(config)
    problems = []
    if not r < bound.rotation:
        problems.append(
            f"rotation {r:g} deg >= {bound.rotation:g} deg (the tracker's normal window, "
            f"r + {ANGLE_MARGIN:g} deg, would take in another plane of the corner)"
        )
    if not t < bound.translation:
        problems.append(
            f"translation {t * 100:g} cm >= {bound.translation * 100:g} cm (the tracker's "
            f"offset window, t + {OFFSET_MARGIN * 100:g} cm, would take in the floor, "
            f"{FLOOR_DEPTH * 100:g} cm under the shelf)"
        )
    if not worst < half:
        problems.append(
            f"the true corner may be {worst:.1f} deg off the sensor's axis at the approach "
            f"pose, beyond its half field of view of {half:.1f} deg"
        )
    stated = f"{t * 100:g} cm / {r:g} deg"
    if problems:
        return Check("calibration", False, f"{stated} is beyond recovery: {'; '.join(problems)}")
    detail = (
        f"{stated} within {bound.translation * 100:g} cm / {bound.rotation:g} deg; the "
        f"true corner at most {worst:.1f} deg off the sensor's axis (half view {half:.1f} deg)"
    )
    return Check("calibration", True, detail)
