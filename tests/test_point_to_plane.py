"""PointToPlane: distance, Jacobian sign and values, measured planes, convergence, bad input."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import SEEDS, closed_loop, numeric_jacobian, random_q

import taskqp as tq

FRAMES = {"lwr4": "sensor", "panda": "panda_hand"}
POINT = np.array([0.03, -0.02, 0.12])


def _plane(rng: np.random.Generator) -> tq.Plane:
    n = rng.normal(size=3)
    return tq.Plane(*n, rng.uniform(-0.5, 0.5))


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobian_matches_finite_differences(arm: tq.Robot, seed: int) -> None:
    """∂δ/∂q equals central finite differences of the measured distance δ(q)."""
    rng = np.random.default_rng(seed)
    task = tq.tasks.PointToPlane(FRAMES[arm.name], POINT, _plane(rng), target=0.01)
    q = random_q(arm, seed)
    arm.update(q)
    np.testing.assert_allclose(task.jacobian(arm), numeric_jacobian(task, arm, q), atol=1e-6)


def test_distance_is_positive_on_free_side(lwr4: tq.Robot) -> None:
    """δ = n·M + d: moving the point along the normal by s adds s to δ."""
    lwr4.update(lwr4.home)
    T = lwr4.frame_placement("sensor")
    M_world = T.act(POINT)
    plane = tq.Plane.from_point_normal(M_world - 0.05 * np.array([0, 0, 1.0]), [0, 0, 1.0])
    task = tq.tasks.PointToPlane("sensor", POINT, plane)
    assert task.distance(lwr4)[0] == pytest.approx(0.05, abs=1e-12)
    assert task.error(lwr4)[0] == pytest.approx(0.05, abs=1e-12)
    flipped = tq.tasks.PointToPlane("sensor", POINT, plane.flipped())
    assert flipped.distance(lwr4)[0] == pytest.approx(-0.05, abs=1e-12)


def test_row_sign_follows_normal_convention(lwr4: tq.Robot) -> None:
    """A frame twist along +n (frame coordinates) raises δ: L·(n_F, 0) = 1; a flip negates L."""
    lwr4.update(random_q(lwr4, 3))
    plane = tq.Plane(0.3, -0.2, 0.9, -0.4)
    task = tq.tasks.PointToPlane("sensor", POINT, plane)
    n_f = lwr4.frame_placement("sensor").rotation.T @ plane.normal
    L = task.interaction_matrix(lwr4)
    assert L[0] @ np.r_[n_f, 0, 0, 0] == pytest.approx(1.0)
    flipped = tq.tasks.PointToPlane("sensor", POINT, plane.flipped())
    np.testing.assert_allclose(flipped.interaction_matrix(lwr4), -L, atol=1e-15)


def test_paper_eq6_is_our_row_with_flipped_normal(lwr4: tq.Robot) -> None:
    """The paper's L = n'ᵀ[−I, [A]×] with n' = −n equals our [nᵀ, (M × n)ᵀ] (DESIGN §1)."""
    lwr4.update(random_q(lwr4, 5))
    plane_world = tq.Plane(-0.4, 0.1, 0.8, 0.2)
    T = lwr4.frame_placement("sensor")
    plane_sensor = plane_world.transformed(T.inverse())
    n = plane_sensor.normal
    A = plane_sensor.project(POINT)[0]
    paper = -n @ np.hstack([-np.eye(3), pin.skew(A)])
    task = tq.tasks.PointToPlane("sensor", POINT, plane_world)
    np.testing.assert_allclose(task.interaction_matrix(lwr4)[0], paper, atol=1e-12)


def test_measured_plane_is_anchored_in_the_world(lwr4: tq.Robot) -> None:
    """A plane given in sensor coordinates acts as the same world plane, anchored at set time."""
    q = random_q(lwr4, 7)
    lwr4.update(q)
    world = tq.Plane(0.1, 0.2, 1.0, -0.3)
    measured = world.transformed(lwr4.frame_placement("sensor").inverse())
    t_world = tq.tasks.PointToPlane("sensor", POINT, world)
    t_sensor = tq.tasks.PointToPlane("sensor", POINT, measured, plane_frame="sensor")
    t_sensor.set_plane(measured, lwr4)
    lwr4.update(random_q(lwr4, 8))  # the robot moves after the measurement
    np.testing.assert_allclose(t_sensor.error(lwr4), t_world.error(lwr4), atol=1e-12)
    np.testing.assert_allclose(t_sensor.jacobian(lwr4), t_world.jacobian(lwr4), atol=1e-12)


@pytest.mark.parametrize("scheme", ["hqp", "projector", "weighted"])
def test_closed_loop_converges(lwr4: tq.Robot, scheme: str) -> None:
    """Integrating ė* = −λe alone drives the distance to its target."""
    lwr4.update(lwr4.home)
    M_world = lwr4.frame_placement("sensor").act(POINT)
    plane = tq.Plane.from_point_normal(M_world - [0.0, 0.0, 0.08], [0.1, 0.0, 1.0])
    task = tq.tasks.PointToPlane("sensor", POINT, plane, target=0.02, gain=5.0)
    e0 = abs(task.error(lwr4)[0])
    closed_loop(lwr4, tq.Stack([[task]]), steps=150, dt=0.01, scheme=scheme)
    assert e0 > 0.05
    assert abs(task.error(lwr4)[0]) < 1e-4


def test_max_rate_caps_the_desired_rate_and_keeps_its_sign(lwr4: tq.Robot) -> None:
    """With max_rate, ė* = −λe while |λe| is under the cap, ±cap beyond; none is refused.

    The plane is placed so that the error is ±5 cm or ±1 mm: at λ = 2, 0.1 m/s is capped
    at 0.03 m/s and 2 mm/s is not. A max_rate of 0 or below raises InvalidParameter.
    """
    lwr4.update(lwr4.home)
    M_world = lwr4.frame_placement("sensor").act(POINT)
    for error, expected in ((0.05, -0.03), (-0.05, 0.03), (0.001, -0.002), (-0.001, 0.002)):
        plane = tq.Plane.from_point_normal(M_world - [0.0, 0.0, 0.02 + error], [0.0, 0.0, 1.0])
        task = tq.tasks.PointToPlane("sensor", POINT, plane, target=0.02, gain=2.0, max_rate=0.03)
        rows = task.linearize(lwr4)
        assert task.error(lwr4)[0] == pytest.approx(error, abs=1e-12)
        assert rows.lower[0] == rows.upper[0] == pytest.approx(expected, abs=1e-12)
    for bad in (0.0, -1.0):
        with pytest.raises(tq.InvalidParameter, match="max_rate"):
            tq.tasks.PointToPlane("sensor", POINT, plane, max_rate=bad)


def test_reference_rate_is_minus_gain_times_error_capped() -> None:
    """``ė* = −λ e`` entry by entry, clipped to ``±max_rate`` where one is set; NaN stays NaN."""
    plane = tq.Plane(0, 0, 1, 0)
    errors = np.array([0.2, -0.2, 0.001, -0.0004, 0.0, np.inf, -np.inf, np.nan])
    for cap in (None, 0.05):
        task = tq.tasks.PointToPlane("sensor", POINT, plane, gain=3.0, max_rate=cap)
        with np.errstate(invalid="ignore"):
            got = task.reference_rate(errors.copy())
            expected = -3.0 * errors
            if cap is not None:
                expected = np.where(np.isnan(expected), np.nan, np.clip(expected, -cap, cap))
        np.testing.assert_array_equal(got, expected)


def test_a_subclass_rate_rule_reaches_the_rows(lwr4: tq.Robot) -> None:
    """The rows of linearize follow an overriding reference_rate: their target is the subclass's."""

    class Halved(tq.tasks.PointToPlane):
        def reference_rate(self, e: np.ndarray) -> np.ndarray:
            return -0.5 * e

    lwr4.update(lwr4.home)
    M_world = lwr4.frame_placement("sensor").act(POINT)
    plane = tq.Plane.from_point_normal(M_world - [0.0, 0.0, 0.05], [0.0, 0.0, 1.0])
    rows = Halved("sensor", POINT, plane, gain=3.0).linearize(lwr4)
    assert rows.lower[0] == pytest.approx(-0.025, abs=1e-12)


def test_bad_input_raises_named_errors() -> None:
    """Wrong shapes, NaN, a non-Plane, a negative gain or a non-finite target are refused."""
    plane = tq.Plane(0, 0, 1, 0)
    with pytest.raises(tq.InvalidShape):
        tq.tasks.PointToPlane("sensor", [0.0, 0.0], plane)
    with pytest.raises(tq.InvalidInput, match="one point"):
        tq.tasks.PointToPlane("sensor", np.zeros((2, 3)), plane)
    with pytest.raises(tq.NonFiniteValue):
        tq.tasks.PointToPlane("sensor", [0.0, np.nan, 0.0], plane)
    with pytest.raises(tq.InvalidParameter, match="gain"):
        tq.tasks.PointToPlane("sensor", POINT, plane, gain=-1.0)
    with pytest.raises(tq.InvalidInput, match="target"):
        tq.tasks.PointToPlane("sensor", POINT, plane, target=np.inf)
    with pytest.raises(tq.InvalidInput, match="Plane"):
        tq.tasks.PointToPlane("sensor", POINT, (0, 0, 1, 0))  # type: ignore[arg-type]


def test_unknown_frame_lists_valid_frames(lwr4: tq.Robot) -> None:
    """A task on a frame the model lacks raises InvalidFrame naming the valid frames."""
    task = tq.tasks.PointToPlane("camera", POINT, tq.Plane(0, 0, 1, 0))
    with pytest.raises(tq.InvalidFrame) as info:
        task.error(lwr4)
    assert info.value.frame == "camera"
    assert "sensor" in info.value.valid and "sensor" in str(info.value)


def test_the_rows_follow_the_points_and_refuse_an_in_place_write(lwr4: tq.Robot) -> None:
    """The rows are computed once per update, and anew when the points are set again.

    The ``points`` read back are read-only: an in-place write, which the rows would not see
    until the next update, raises instead.
    """
    lwr4.update(lwr4.home)
    task = tq.tasks.PointToPlane("sensor", POINT, tq.Plane(0, 0, 1, -0.1))
    before = task.error(lwr4)[0]
    with pytest.raises(ValueError, match="read-only"):
        task.points[0, 2] = 1.0
    moved = task.points.copy()
    moved[0, 2] += 0.05
    task.points = moved
    assert task.error(lwr4)[0] != before
