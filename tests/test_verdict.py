"""The run verdict: each check fails when its property breaks, on results built to break it."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from taskqp import Stack, robots, solve
from taskqp.geometry import PlaneFit, PlaneTracker
from taskqp.geometry.plane import Plane
from taskqp.robot import Robot
from taskqp.sims import feedback, sensing
from taskqp.sims.corner import NOMINAL_CORNER, make_corner
from taskqp.sims.record import KinematicResult
from taskqp.sims.scenario import SUBTASKS
from taskqp.sims.sensing import SensingConfig, SensingResult
from taskqp.sims.verdict import (
    ANGLE_MARGIN,
    OFFSET_MARGIN,
    Check,
    Tolerances,
    check_approach_reached,
    check_calibration,
    check_collision,
    check_convergence,
    check_hard_level,
    check_joint_limits,
    check_planes,
    check_velocity_limits,
    evaluate,
    recoverable_calibration,
    worst_of,
)
from taskqp.tasks import JointVelocity, VelocityLimits

STEPS = 11
TARGETS = {"shelf": 0.01, "wall1": 0.02, "wall2": 0.07}
POINTS = {"shelf": 3, "wall1": 2, "wall2": 1}


@pytest.fixture(scope="module")
def robot() -> Robot:
    return robots.load("lwr4")


def _result(robot: Robot, end: float = 5.0) -> KinematicResult:
    """A run of ``STEPS`` steps up to ``end`` [s] that met every target, at rest at home."""
    return KinematicResult(
        times=np.linspace(0.0, end, STEPS),
        q=np.tile(robot.home, (STEPS, 1)),
        qdot=np.zeros((STEPS, robot.nv)),
        distances={n: np.full((STEPS, POINTS[n]), TARGETS[n]) for n in SUBTASKS},
        targets=dict(TARGETS),
        activation={"shelf": 0.0, "wall1": 2.0, "wall2": 4.0},
        part_path=np.zeros((STEPS, 3)),
        step_times=np.full(STEPS, 1e-4),
        corner=make_corner(),
        scheme="hqp",
        solver="daqp_native",
        approach_steps=70,
        hard_violation=np.full(STEPS, -0.1),  # every level 0 row inside its bounds
    )


def _sensing_result(robot: Robot) -> SensingResult:
    base = _result(robot)
    fields = {k: getattr(base, k) for k in base.__dataclass_fields__}
    fields["lost"] = {n: np.zeros(STEPS, dtype=bool) for n in SUBTASKS}
    return SensingResult(
        **fields,
        measured={n: d.copy() for n, d in base.distances.items()},
        frames=3,
        wall_time=1.0,
    )


def test_a_run_that_met_everything_passes(robot: Robot) -> None:
    """A run at its targets, inside its limits, passes; the checks without data are not run."""
    verdict = evaluate(_result(robot), robot)
    assert verdict.passed and verdict.failed == []
    states = {c.name: c.passed for c in verdict.checks}
    assert states == {
        "approach": True,
        "converged": True,
        "planes_held": None,
        "hard_level": True,
        "joint_limits": True,
        "velocity_limits": True,
        "collision": None,
        "calibration": None,
    }
    assert verdict.text().splitlines()[0] == "verdict: passed"


@pytest.mark.parametrize(("offset", "passed"), [(0.9e-3, True), (-0.9e-3, True), (1.1e-3, False)])
def test_convergence_fails_past_the_distance_tolerance(
    robot: Robot, offset: float, passed: bool
) -> None:
    """A final distance more than 1 mm off its target fails ``converged``, naming the task."""
    result = _result(robot)
    result.distances["wall1"][-1, 1] += offset
    check = check_convergence(result, Tolerances().distance)
    assert check.passed is passed
    assert check.value == pytest.approx(abs(offset))
    if not passed:
        assert "off target: wall1 1.100 mm" in check.detail


def test_convergence_looks_at_the_final_step_only(robot: Robot) -> None:
    """An error earlier in the run, gone at the end, does not fail ``converged``."""
    result = _result(robot)
    result.distances["shelf"][-2] += 0.05
    assert check_convergence(result).passed is True


def test_convergence_fails_on_a_sub_task_never_started(robot: Robot) -> None:
    """A sub-task whose activation comes after the end fails, whatever its distance."""
    result = _result(robot, end=3.0)  # wall 2 starts at 4 s
    check = check_convergence(result)
    assert check.passed is False
    assert "not started by the end (3 s): wall2 (at 4 s)" in check.detail
    result = replace(result, activation={"shelf": 0.0, "wall1": 2.0, "wall2": 3.0})
    assert check_convergence(result).passed is True  # the last step is at 3 s


def test_convergence_fails_on_a_nan_distance(robot: Robot) -> None:
    """A NaN final distance fails ``converged``, and no NaN reaches the check's figures."""
    result = _result(robot)
    result.distances["wall2"][-1, 0] = np.nan
    check = check_convergence(result)
    assert check.passed is False and check.value is None
    assert "wall2" in check.detail


def test_final_errors_are_signed_per_point_and_the_largest_is_their_magnitude(
    robot: Robot,
) -> None:
    """``final_errors`` keeps each point's sign; ``largest_final_errors`` the worst |error|."""
    result = _result(robot)
    result.distances["shelf"][-1] += [-2e-4, 1e-4, 0.0]
    errors = result.final_errors()
    np.testing.assert_allclose(errors["shelf"], [-2e-4, 1e-4, 0.0], atol=1e-15)
    assert errors["wall1"].shape == (POINTS["wall1"],)
    largest = result.largest_final_errors()
    assert largest["shelf"] == pytest.approx(2e-4) and largest["wall2"] == 0.0
    result.distances["wall1"][-1, 1] = np.nan
    assert np.isnan(result.largest_final_errors()["wall1"])


def test_planes_held_fails_on_a_plane_lost_at_the_end(robot: Robot) -> None:
    """A plane lost at the last step fails ``planes_held``; one lost and found again does not."""
    result = _sensing_result(robot)
    result.lost["wall1"][3:6] = True
    assert check_planes(result.lost).passed is True
    result.lost["wall1"][-1] = True
    check = check_planes(result.lost)
    assert check.passed is False and check.detail == "lost at the end: wall1"
    assert check_planes(_result(robot).lost).passed is None  # known planes: not run


@pytest.mark.parametrize(("excess", "passed"), [(0.0, True), (0.5e-6, True), (1e-3, False)])
def test_joint_limits_fail_past_a_limit(robot: Robot, excess: float, passed: bool) -> None:
    """A logged q beyond a position limit (either side) fails ``joint_limits``, naming it."""
    for side in ("upper", "lower"):
        result = _result(robot)
        limit = getattr(robot, side)[3]
        result.q[5, 3] = limit + excess if side == "upper" else limit - excess
        check = check_joint_limits(result.q, robot, Tolerances().joint)
        assert check.passed is passed
        assert check.value == pytest.approx(-excess, abs=1e-12)
        if not passed:
            assert check.detail == "A4 0.001 rad past its limit at step 5"


@pytest.mark.parametrize(
    ("ratio", "passed"), [(1.0, True), (-1.0, True), (1.001, False), (-1.001, False)]
)
def test_velocity_limits_fail_past_a_limit(robot: Robot, ratio: float, passed: bool) -> None:
    """A commanded |q̇| over its limit, either sign, fails ``velocity_limits``, naming it."""
    result = _result(robot)
    result.qdot[2, 5] = ratio * robot.velocity_limits[5]
    check = check_velocity_limits(result.qdot, robot, Tolerances().velocity)
    assert check.passed is passed
    assert check.value == pytest.approx(abs(ratio))
    if not passed:
        assert check.detail == "A6 at 1.001 times its limit at step 2"


def test_limits_checks_refuse_a_trajectory_of_another_robot(robot: Robot) -> None:
    """A q or q̇ of another joint count is an error, not a silent partial check."""
    with pytest.raises(ValueError, match=r"q: expected shape \('N', 7\), got \(4, 9\)"):
        check_joint_limits(np.zeros((4, 9)), robot)
    with pytest.raises(ValueError, match=r"qdot: expected shape"):
        check_velocity_limits(np.zeros(7), robot)


def test_collision_fails_on_a_negative_clearance() -> None:
    """A penetration in any pair category fails ``collision``; no data is ``not run``."""
    clear = {"self": np.array([0.02, 0.01, 0.015]), "part-structure": np.array([0.03, 0.002])}
    assert check_collision(clear).passed is True
    assert check_collision(clear).value == pytest.approx(0.002)
    clear["part-structure"][1] = -0.0005
    check = check_collision(clear)
    assert check.passed is False and check.value == pytest.approx(-0.0005)
    assert check.detail.startswith("part-structure clearance -0.50 mm")
    assert check_collision({}).passed is None
    assert check_collision(clear, tol=-0.001).passed is True


def test_verdict_fails_with_any_failed_check_and_is_strict_json(robot: Robot) -> None:
    """One failed check fails the verdict and is named; ``as_dict`` is strict JSON."""
    result = _result(robot)
    result.qdot[4, 0] = 2.0 * robot.velocity_limits[0]
    bad_calibration = Check("calibration", False, "beyond recovery")
    verdict = evaluate(result, robot, calibration=bad_calibration)
    assert not verdict.passed
    assert verdict.failed == ["velocity_limits", "calibration"]
    assert verdict.text().splitlines()[0] == "verdict: FAILED (velocity_limits, calibration)"
    text = json.dumps(verdict.as_dict(), allow_nan=False)
    data = json.loads(text)
    assert data["passed"] is False and data["checks"]["collision"]["passed"] is None
    clearance = {"self": np.array([-0.01])}
    assert evaluate(replace(_result(robot), clearance=clearance), robot).failed == ["collision"]


def test_the_approach_fails_when_it_never_reached_its_pose(robot: Robot) -> None:
    """An approach that never brought the part within APPROACH_TOL fails ``approach``."""
    assert check_approach_reached(70).passed is True
    check = check_approach_reached(None)
    assert check.passed is False and "never within 0.0001" in check.detail
    verdict = evaluate(replace(_result(robot), approach_steps=None), robot)
    assert verdict.failed == ["approach"]


@pytest.mark.parametrize(
    ("worst", "passed"), [(-0.2, True), (0.0, True), (1.4e-9, True), (1e-6, True), (2e-6, False)]
)
def test_the_hard_level_fails_past_its_tolerance(worst: float, passed: bool) -> None:
    """A level 0 row past its bounds by more than 1e-6 of its scale fails ``hard_level``.

    Rounding (DAQP meets a row to about 1e-9 where a lower level pushes on it) passes.
    """
    violation = np.full(STEPS, -0.5)
    violation[6] = worst
    check = check_hard_level(violation, Tolerances().hard_level)
    assert check.passed is passed and check.value == pytest.approx(max(worst, -0.5))
    if not passed:
        assert check.detail.startswith("level 0 broken at 1 steps, first at step 6")


def test_the_hard_level_fails_on_a_nan_row_and_is_not_run_without_data() -> None:
    """A NaN violation (a NaN row) fails; no record, or no row at any step, is ``not run``."""
    violation = np.full(STEPS, -0.5)
    violation[3] = np.nan
    assert check_hard_level(violation).passed is False
    assert check_hard_level(np.zeros(0)).passed is None
    assert check_hard_level(np.full(STEPS, -np.inf)).passed is None


def test_the_limits_checks_read_a_floating_base_by_joint() -> None:
    """On Talos the free flyer is not checked; a joint past its limit is named.

    Its position past its upper limit, its velocity past its limit: each by its name.
    """
    talos = robots.load("talos")
    q = np.tile(talos.home, (3, 1))
    q[:, :3] = [1e3, -1e3, 5.0]  # the free flyer's position: no limits
    assert check_joint_limits(q, talos).passed is True
    joint = talos.limited_joints[4]
    q[1, joint.index_q] = talos.upper[joint.index_q] + 1e-3
    check = check_joint_limits(q, talos)
    assert check.passed is False and check.detail.startswith(f"{joint.name} 0.001 rad past")
    qdot = np.zeros((3, talos.nv))
    qdot[:, :6] = 50.0  # the free flyer's velocity: no limits
    assert check_velocity_limits(qdot, talos).passed is True
    qdot[2, joint.index_v] = 2.0 * talos.velocity_limits[joint.index_v]
    check = check_velocity_limits(qdot, talos)
    assert check.detail == f"{joint.name} at 2 times its limit at step 2"


# ---------------------------------------------------------------- the calibration bound


def test_recoverable_bound_comes_from_the_tracker_window() -> None:
    """40° and 12.5 cm: where the window first takes in another plane, or the floor."""
    bound = recoverable_calibration()
    assert bound.rotation == pytest.approx((90.0 - ANGLE_MARGIN) / 2) == pytest.approx(40.0)
    depth = NOMINAL_CORNER.translation[2]
    assert bound.translation == pytest.approx((depth - OFFSET_MARGIN) / 2)
    assert bound.translation == pytest.approx(0.125)


def test_run_sensing_builds_its_tracker_with_the_verdict_margins(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The bound's margins are those of the sensor loop's tracker (the window it derives from)."""
    seen = []

    class Spy(PlaneTracker):
        def __post_init__(self) -> None:
            seen.append((self.max_angle, self.max_offset))
            super().__post_init__()

    monkeypatch.setattr(feedback, "PlaneTracker", Spy)
    config = SensingConfig(
        calib_trans=0.07, calib_rot=7.0, duration=0.005, noise="none", resolution=(20, 15)
    )
    sensing.run_sensing(config)
    assert seen == [(pytest.approx(7.0 + ANGLE_MARGIN), pytest.approx(0.07 + OFFSET_MARGIN))]


def _fit(plane: Plane) -> PlaneFit:
    return PlaneFit(plane, np.arange(500), 0.001)


@pytest.mark.parametrize(("margin", "wrong_match"), [(-0.5, False), (0.5, True)])
def test_past_the_rotation_bound_the_tracker_takes_another_plane(
    margin: float, wrong_match: bool
) -> None:
    """Turned by the bound ± 0.5°, wall 1 falls outside / inside the shelf's normal window.

    The shelf's own fit is missing (occluded); the true wall 1, turned toward the shelf about
    the corner, is in view: beyond the bound the tracker takes it for the shelf.
    """
    rotation = recoverable_calibration().rotation + margin
    believed = make_corner(0.0, 0.0).planes("believed")
    corner = NOMINAL_CORNER.translation
    up, toward_wall1 = np.array([0.0, 0.0, 1.0]), np.array([-1.0, 0.0, 0.0])
    axis = np.cross(toward_wall1, up)  # turns wall 1's normal toward the shelf's
    R = pin.exp3(np.radians(rotation) * axis)
    wall1 = Plane.from_point_normal(corner, R @ toward_wall1)
    tracker = PlaneTracker(
        {"shelf": believed["shelf"]},
        max_angle=rotation + ANGLE_MARGIN,
        max_offset=OFFSET_MARGIN,
        reference=tuple(corner),
    )
    shelf = tracker.update([_fit(wall1)])["shelf"]
    assert shelf.lost is not wrong_match


@pytest.mark.parametrize(("margin", "wrong_match"), [(-0.005, False), (0.005, True)])
def test_past_the_translation_bound_the_tracker_takes_the_floor(
    margin: float, wrong_match: bool
) -> None:
    """Lowered by the bound ± 5 mm, the true shelf brings the floor inside its offset window.

    The tracker first matches the true shelf (t under the believed one), then loses it and
    sees only the floor: beyond the bound it takes the floor for the shelf.
    """
    t = recoverable_calibration().translation + margin
    believed = make_corner(0.0, 0.0).planes("believed")
    corner = NOMINAL_CORNER.translation
    up = np.array([0.0, 0.0, 1.0])
    tracker = PlaneTracker(
        {"shelf": believed["shelf"]},
        max_angle=ANGLE_MARGIN,
        max_offset=t + OFFSET_MARGIN,
        reference=tuple(corner),
    )
    true_shelf = Plane.from_point_normal(corner - t * up, up)
    assert not tracker.update([_fit(true_shelf)])["shelf"].lost
    floor = Plane.from_point_normal(np.zeros(3), up)
    assert tracker.update([_fit(floor)])["shelf"].lost is not wrong_match


@pytest.mark.parametrize(
    ("trans", "rot", "passed", "fragment"),
    [
        (0.10, 10.0, True, "10 cm / 10 deg within 12.5 cm / 40 deg"),
        (0.12, 39.0, True, "within"),
        (0.10, 40.0, False, "rotation 40 deg >= 40 deg"),
        (0.125, 10.0, False, "translation 12.5 cm >= 12.5 cm"),
        (1.0, 90.0, False, "the true corner may be"),
    ],
)
def test_calibration_check_against_the_bound(
    trans: float, rot: float, passed: bool, fragment: str
) -> None:
    """Inside the bound the calibration passes; at or beyond it, it fails and says why."""
    check = check_calibration(SensingConfig(calib_trans=trans, calib_rot=rot))
    assert check.passed is passed
    assert fragment in check.detail


def test_calibration_check_fails_when_the_corner_may_leave_a_narrow_view() -> None:
    """A flat image (80 × 8) has a 5.4° half view: the true corner may fall outside it."""
    config = SensingConfig(resolution=(80, 8))
    check = check_calibration(config)
    assert check.passed is False
    half = np.degrees(np.arctan(np.tan(np.radians(config.fov / 2)) * 8 / 80))
    assert f"beyond its half field of view of {half:.1f} deg" in check.detail
    assert check_calibration(SensingConfig(resolution=(80, 60))).passed is True


def test_a_level_0_no_back_end_solved_breaks_the_hard_level(
    robot: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A level 0 every back-end failed on is recorded unsolved (inf) and fails, named so.

    Whatever its rows give at the q̇ returned (the closed-form step shortened to the limits):
    the level was not solved. A step solved in the least-squares sense is recorded as its
    rows' violation.
    """
    import taskqp.schemes.hqp as hqp
    from taskqp.schemes.qp import QPSolution
    from taskqp.sims.record import StepLog

    log = StepLog(2, 0.01, robot, {})
    first = [VelocityLimits(robot), JointVelocity(robot, "A1", 5.0)]  # past the limit: a QP
    stack = Stack([first, [JointVelocity(robot, "A2", 0.3)]])
    solved = solve(robot, stack, solver="daqp")  # least squares: A1 held at its limit
    log.record(0, robot, solved, 1e-4)
    monkeypatch.setattr(hqp, "solve_qp", lambda *args, **kwargs: QPSolution(None, "refused"))
    failed = solve(robot, stack, solver="daqp")
    assert failed.levels[0].status == "solver_failed"
    log.record(1, robot, failed, 1e-4)
    assert log.hard_violation[0] == solved.violations[0] and 0.0 < solved.violations[0] < 1.0
    assert log.hard_violation[1] == np.inf
    check = check_hard_level(log.hard_violation)
    assert check.passed is False and check.value == np.inf
    expected = "level 0 broken at 2 steps, first at step 0: not solved (its back-end failed"
    assert check.detail.startswith(expected) and "at 1 of them" in check.detail


def test_a_nan_is_never_passed_over_by_the_worst_of_several() -> None:
    """A NaN clearance in any category fails ``collision``, not only in the first one."""
    assert worst_of({"a": 0.2, "b": float("nan"), "c": 0.5}) == "b"
    assert worst_of({"a": 0.2, "c": 0.5}) == "c" and worst_of({"a": 0.2, "c": 0.5}, True) == "a"
    check = check_collision({"links_structure": np.array([0.01]), "self": np.array([np.nan])})
    assert check.passed is False and check.detail.startswith("self clearance nan")
