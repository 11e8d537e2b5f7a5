"""JointLimits: damper bounds, limits never crossed, recovery from a start outside, validation."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import HQP_SOLVERS, closed_loop

import taskqp as tq


def test_rows_are_the_joint_distances_jacobian(lwr4: tq.Robot) -> None:
    """A = ∂(q − q_min)/∂q = I; far from the limits both bounds are infinite."""
    lwr4.update(np.zeros(7))
    rows = tq.tasks.JointLimits(lwr4).linearize(lwr4)
    np.testing.assert_array_equal(rows.A, np.eye(7))
    assert np.all(np.isneginf(rows.lower)) and np.all(np.isposinf(rows.upper))


def test_damper_bound_values(lwr4: tq.Robot) -> None:
    """Inside d_i the lower bound is −ξ (d − d_s)/(d_i − d_s); at d_s it is zero."""
    task = tq.tasks.JointLimits(lwr4, gain=0.5, influence=0.2, safety_distance=0.02)
    q = np.zeros(7)
    q[1] = lwr4.lower[1] + 0.11  # d = 0.11
    q[3] = lwr4.upper[3] - 0.02  # at the safety distance of the upper limit
    lwr4.update(q)
    rows = task.linearize(lwr4)
    assert rows.lower[1] == pytest.approx(-0.5 * (0.11 - 0.02) / (0.2 - 0.02))
    assert rows.upper[3] == pytest.approx(0.0, abs=1e-12)
    assert np.isposinf(rows.upper[1]) and np.isneginf(rows.lower[3])


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_limit_is_never_crossed(lwr4: tq.Robot, solver: str) -> None:
    """A lower-priority push toward the limit stops before q_max − d_s (HQP)."""
    q = lwr4.home.copy()
    q[2] = lwr4.upper[2] - 0.3
    lwr4.update(q)
    limits = tq.tasks.JointLimits(lwr4, gain=0.5, influence=0.15, safety_distance=0.01)
    push = tq.tasks.JointVelocity(lwr4, "A3", 1.0)
    highest = -np.inf
    for _ in range(150):
        result = tq.solve(lwr4, tq.Stack([[limits], [push]]), solver=solver)
        lwr4.update(lwr4.integrate(result.qdot, 0.01))
        highest = max(highest, lwr4.q[2])
    assert highest <= lwr4.upper[2] - 0.01 + 1e-6
    assert lwr4.q[2] > lwr4.upper[2] - 0.02  # it did get close: the check is not vacuous


@pytest.mark.parametrize("scheme", ["hqp", "weighted"])
def test_start_outside_returns_inside(lwr4: tq.Robot, scheme: str) -> None:
    """Starting 0.02 rad beyond a limit, the joint comes back within the limits."""
    q = lwr4.home.copy()
    q[0] = lwr4.upper[0] + 0.02
    lwr4.update(q)
    limits = tq.tasks.JointLimits(lwr4)
    closed_loop(lwr4, tq.Stack([[limits, tq.tasks.VelocityLimits(lwr4)]]), 100, 0.01, scheme=scheme)
    assert lwr4.q[0] <= lwr4.upper[0]


def test_bad_parameters(lwr4: tq.Robot) -> None:
    """Negative gain, influence ≤ safety_distance are refused with the expected value."""
    with pytest.raises(tq.InvalidParameter, match="gain"):
        tq.tasks.JointLimits(lwr4, gain=-1.0)
    with pytest.raises(tq.InvalidInput, match="safety_distance"):
        tq.tasks.JointLimits(lwr4, influence=0.01, safety_distance=0.02)


@pytest.mark.parametrize("seed", range(10))
def test_rows_match_finite_differences_of_the_limit_distances(arm: tq.Robot, seed: int) -> None:
    """A equals the finite-difference Jacobian of the distances q − q_min (and q_max − q).

    The configuration is moved by the robot's own integration, a unit joint speed for ±h
    seconds: the distance each row bounds, as the loop moves it.
    """
    from _helpers import random_q

    task = tq.tasks.JointLimits(arm)
    q = random_q(arm, seed)
    arm.update(q)
    A = task.linearize(arm).A
    h = 1e-6
    fd = np.zeros_like(A)
    for i in range(arm.nv):
        e = np.eye(arm.nv)[i]
        ahead, behind = arm.integrate(e, h), arm.integrate(-e, h)
        fd[:, i] = ((ahead - arm.lower) - (behind - arm.lower)) / (2 * h)
    np.testing.assert_allclose(A, fd, atol=1e-9)


@pytest.mark.parametrize("seed", range(10))
def test_rows_equal_the_damper_formula(lwr4: tq.Robot, seed: int) -> None:
    """The affine form of the rows equals damper_bound on both sides, inside and outside."""
    from taskqp.tasks.damper import damper_bound

    rng = np.random.default_rng(seed)
    task = tq.tasks.JointLimits(lwr4, gain=0.7, influence=0.3, safety_distance=0.02)
    # near the limits, on both sides of them: every branch of the damper
    side = rng.choice([-1.0, 1.0], size=7)
    edge = np.where(side > 0, lwr4.upper, lwr4.lower)
    q = edge - side * rng.uniform(-0.05, 0.4, size=7)
    lwr4.update(q)
    rows = task.linearize(lwr4)
    np.testing.assert_allclose(rows.lower, damper_bound(q - lwr4.lower, 0.7, 0.3, 0.02))
    np.testing.assert_allclose(rows.upper, -damper_bound(lwr4.upper - q, 0.7, 0.3, 0.02))
    assert np.isfinite(rows.lower).any() or np.isfinite(rows.upper).any()


def test_changed_settings_take_effect(lwr4: tq.Robot) -> None:
    """Setting gain, influence or safety_distance after construction changes the next rows."""
    task = tq.tasks.JointLimits(lwr4, gain=0.5, influence=0.2, safety_distance=0.02)
    q = lwr4.home.copy()
    q[1] = lwr4.lower[1] + 0.11
    lwr4.update(q)
    before = task.linearize(lwr4).lower[1]
    task.gain = 1.0
    assert task.linearize(lwr4).lower[1] == pytest.approx(2.0 * before)
    task.influence = 0.1  # now d = 0.11 is outside the influence distance
    assert np.isneginf(task.linearize(lwr4).lower[1])
    with pytest.raises(tq.InvalidInput, match="safety_distance"):
        task.influence = 0.01  # below safety_distance: refused when set, the setting kept
    assert task.influence == 0.1
    assert np.isneginf(task.linearize(lwr4).lower[1])


@pytest.mark.parametrize("solver", HQP_SOLVERS)
@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_a_closed_loop_driven_into_a_limit_stops_at_its_safety_distance(
    lwr4: tq.Robot, solver: str, direction: float
) -> None:
    """A3 driven at 1 rad/s toward its upper (lower) limit under the limit levels, 1 kHz.

    It gets to the limit minus the safety distance ``d_s`` (within 1 mrad) and never past
    it, nor past its speed limit; the joint motion is then reported infeasible.
    """
    limits = tq.tasks.JointLimits(lwr4)
    speed = tq.tasks.VelocityLimits(lwr4)
    drive = tq.tasks.JointVelocity(lwr4, "A3", direction * 1.0)
    stack = tq.Stack([[limits, speed], [drive]])
    q = lwr4.home.copy()
    q[2] = lwr4.upper[2] - 0.5 if direction > 0 else lwr4.lower[2] + 0.5
    lwr4.update(q)
    stop = (
        lwr4.upper[2] - limits.safety_distance
        if direction > 0
        else lwr4.lower[2] + limits.safety_distance
    )
    result = None
    for _ in range(3000):
        result = tq.solve(lwr4, stack, solver=solver)
        assert np.all(np.abs(result.qdot) <= lwr4.velocity_limits * (1 + 1e-9))
        lwr4.update(lwr4.integrate(result.qdot, 1e-3))
        assert direction * (lwr4.q[2] - stop) <= 1e-9  # never past d_s from the limit
    assert abs(lwr4.q[2] - stop) < 1e-3
    assert result is not None and result.levels[1].status == "infeasible"


def test_a_floating_base_bounds_its_joints_and_leaves_the_base_free() -> None:
    """On Talos's free flyer: the rows of the 32 joints, each at its velocity column.

    The same robot with its pelvis fixed (nq = nv = 32, no index shift) is the reference:
    at the same joint angles, the floating model's rows are its rows, shifted past the free
    flyer's 6 velocity columns (zero there), with the same bounds.
    """
    floating = tq.robots.load("talos")
    fixed = tq.robots.load("talos", floating_base=False)
    q = floating.home
    q[7:] = np.clip(q[7:] + 0.3, fixed.lower, fixed.upper - 0.05)  # some joints near a limit
    floating.update(q)
    fixed.update(q[7:])
    rows = tq.tasks.JointLimits(floating).linearize(floating)
    reference = tq.tasks.JointLimits(fixed).linearize(fixed)
    assert rows.A.shape == (32, 38) and not rows.box
    # each row is the unit row of the velocity it names
    np.testing.assert_array_equal(rows.A, np.eye(38)[rows.columns])
    np.testing.assert_array_equal(rows.A[:, :6], 0.0)
    np.testing.assert_array_equal(rows.A[:, 6:], reference.A)
    np.testing.assert_array_equal(rows.lower, reference.lower)
    np.testing.assert_array_equal(rows.upper, reference.upper)
    assert np.isfinite(reference.upper).any()  # the shift was checked near a limit too


SHORT_JOINT = """<robot name="short">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="short" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-0.004" upper="0.004" effort="1" velocity="1"/></joint>
  <joint name="long" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.mark.parametrize(
    ("scheme", "solver"),
    [*(("hqp", s) for s in HQP_SOLVERS), ("projector", None), ("weighted", None)],
)
def test_a_joint_shorter_than_twice_the_safety_distance_keeps_room_and_its_limits(
    tmp_path, scheme: str, solver: str | None
) -> None:
    """A joint shorter than ``2 d_s`` keeps room between its bounds and stays in its limits.

    A range of 8 mrad under ``d_s`` = 10 mrad: its ``d_s`` and ``d_i`` are a quarter and a
    half of the range, so its bounds never cross, and a speed pushed on it stops at ``R/4``
    from the limit under every scheme (with ``d_s`` as given the bounds crossed, and the
    projector drove the joint 1.8 mrad past its limit).
    """
    path = tmp_path / "short.urdf"
    path.write_text(SHORT_JOINT)
    robot = tq.robots.load(path)
    limits = tq.tasks.JointLimits(robot)
    for value in np.linspace(-0.004, 0.004, 9):
        robot.update(np.array([value, 0.0]))
        rows = limits.linearize(robot)
        assert np.all(rows.lower <= rows.upper), value
    robot.update(np.zeros(2))
    push = tq.tasks.JointVelocity(robot, "short", 0.3)
    stack = tq.Stack([[limits], [push, tq.tasks.JointVelocity(robot, "long", 0.3)]])
    reached = 0.0
    for _ in range(600):
        result = tq.solve(robot, stack, scheme=scheme, solver=solver)
        robot.update(robot.integrate(result.qdot, 1e-3))
        reached = max(reached, float(robot.q[0]))
        assert result.levels[0].worst <= 1e-6  # met, to the cascade's rounding at d_s
    assert reached <= 0.004 - 0.002 + 1e-9  # R/4 = 2 mrad from the limit, as d_s
    assert reached > 0.0019  # and there: the damper is the formula's, with d_s = R/4


def test_the_clamp_is_each_joint_s_own_and_a_joint_without_range_is_refused(tmp_path) -> None:
    """A long joint beside a short one keeps ``d_s`` and ``d_i`` as given; no range: refused."""
    path = tmp_path / "short.urdf"
    path.write_text(SHORT_JOINT)
    robot = tq.robots.load(path)
    limits = tq.tasks.JointLimits(robot, gain=0.5, influence=0.15, safety_distance=0.01)
    robot.update(np.array([0.001, 2.0 - 0.05]))  # each 3 mrad and 50 mrad from its upper limit
    upper = limits.linearize(robot).upper
    assert upper[1] == pytest.approx(0.5 * (0.05 - 0.01) / (0.15 - 0.01), rel=1e-12)
    assert upper[0] == pytest.approx(0.5 * (0.003 - 0.002) / (0.004 - 0.002), rel=1e-9)
    closed = tmp_path / "closed.urdf"
    closed.write_text(
        SHORT_JOINT.replace('lower="-0.004" upper="0.004"', 'lower="0.1" upper="0.1"')
    )
    with pytest.raises(tq.InvalidInput, match=r"upper limit is above the lower, got short \(lock"):
        tq.tasks.JointLimits(tq.robots.load(closed))
