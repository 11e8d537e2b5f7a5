"""Gaze: error, Jacobian, convergence, validation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import SEEDS, closed_loop, numeric_jacobian, random_q

import taskqp as tq

FRAMES = {"lwr4": "sensor", "panda": "panda_hand"}


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobian_matches_finite_differences(arm: tq.Robot, seed: int) -> None:
    """[a]×(I − ddᵀ)/|w| [−I, [w]×] J equals finite differences of a × d."""
    task = tq.tasks.Gaze(FRAMES[arm.name], [0.6, 0.3, 0.2], axis=[0.2, -0.1, 1.0])
    q = random_q(arm, seed)
    arm.update(q)
    np.testing.assert_allclose(task.jacobian(arm), numeric_jacobian(task, arm, q), atol=1e-6)


def test_error_is_zero_when_looking_at_the_target(lwr4: tq.Robot) -> None:
    """A target on the optical axis gives zero error; off the axis, |e| = sin(angle)."""
    lwr4.update(random_q(lwr4, 1))
    T = lwr4.frame_placement("sensor")
    on_axis = T.act(np.array([0.0, 0.0, 0.5]))
    np.testing.assert_allclose(tq.tasks.Gaze("sensor", on_axis).error(lwr4), 0.0, atol=1e-12)
    off = T.act(np.array([0.5, 0.0, 0.5]))  # 45° off the axis
    assert np.linalg.norm(tq.tasks.Gaze("sensor", off).error(lwr4)) == pytest.approx(
        np.sin(np.pi / 4)
    )


@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_closed_loop_points_the_axis_at_the_target(lwr4: tq.Robot, scheme: str) -> None:
    """ė* = −λe turns the optical axis onto a point 30° off it."""
    lwr4.update(lwr4.home)
    T = lwr4.frame_placement("sensor")
    target = T.act(np.array([0.3, 0.1, 0.5]))
    task = tq.tasks.Gaze("sensor", target, gain=5.0)
    closed_loop(lwr4, tq.Stack([[task]]), steps=200, dt=0.02, scheme=scheme)
    np.testing.assert_allclose(task.error(lwr4), 0.0, atol=1e-6)


def test_bad_input() -> None:
    """A zero axis or a malformed target is refused."""
    with pytest.raises(tq.InvalidInput, match="non-zero"):
        tq.tasks.Gaze("sensor", [1.0, 0.0, 0.0], axis=[0.0, 0.0, 0.0])
    with pytest.raises(tq.InvalidShape):
        tq.tasks.Gaze("sensor", [1.0, 0.0])


@pytest.mark.parametrize("seed", SEEDS[:5])
def test_fast_rows_equal_error_and_jacobian(lwr4: tq.Robot, seed: int) -> None:
    """Linearize gives exactly the rows J q̇ = −λ e of error() and jacobian()."""
    task = tq.tasks.Gaze("sensor", [0.6, 0.3, 0.2], axis=[0.1, 0.2, 1.0], gain=3.0)
    lwr4.update(random_q(lwr4, seed))
    rows = task.linearize(lwr4)
    np.testing.assert_allclose(rows.A, task.jacobian(lwr4), atol=1e-12)
    np.testing.assert_allclose(rows.lower, -3.0 * task.error(lwr4), atol=1e-12)
    capped = tq.tasks.Gaze("sensor", [0.6, 0.3, 0.2], axis=[0.1, 0.2, 1.0], gain=3.0)
    capped.max_rate = 0.05
    np.testing.assert_allclose(
        capped.linearize(lwr4).lower, np.clip(-3.0 * task.error(lwr4), -0.05, 0.05), atol=1e-12
    )


def test_a_new_target_is_what_the_rows_look_at(lwr4: tq.Robot) -> None:
    """Setting target (or set_target) changes the rows; a malformed one is refused."""
    lwr4.update(random_q(lwr4, 2))
    T = lwr4.frame_placement("sensor")
    task = tq.tasks.Gaze("sensor", T.act(np.array([0.5, 0.0, 0.5])))
    assert np.linalg.norm(task.linearize(lwr4).lower) > 0.1
    task.target = T.act(np.array([0.0, 0.0, 0.7]))  # on the axis
    np.testing.assert_allclose(task.linearize(lwr4).lower, 0.0, atol=1e-12)
    task.set_target(T.act(np.array([0.0, 0.4, 0.4])))
    np.testing.assert_allclose(task.linearize(lwr4).lower, -task.error(lwr4), atol=1e-12)
    assert np.linalg.norm(task.error(lwr4)) == pytest.approx(np.sin(np.pi / 4), abs=1e-9)
    with pytest.raises(tq.InvalidShape):
        task.set_target([1.0, 0.0])


def test_a_frame_at_its_target_is_refused(lwr4: tq.Robot) -> None:
    """No direction to look along: a named error, not a NaN row."""
    lwr4.update(random_q(lwr4, 3))
    task = tq.tasks.Gaze("sensor", lwr4.frame_placement("sensor").translation)
    for method in (task.error, task.jacobian, task.linearize):
        with pytest.raises(tq.InvalidInput, match="at the target point"):
            method(lwr4)


def test_gaze_rows_match_the_matrix_formula(lwr4: tq.Robot) -> None:
    """The error a × d and its Jacobian [a]× (I − ddᵀ)/|w| [−I, [w]×] J_F, with numpy."""
    lwr4.update(random_q(lwr4, 4))
    target, axis = np.array([0.6, 0.3, 0.2]), np.array([0.1, 0.2, 1.0]) / np.sqrt(1.05)
    task = tq.tasks.Gaze("sensor", target, axis=axis)
    T = lwr4.frame_placement("sensor")
    w = T.rotation.T @ (target - T.translation)
    d = w / np.linalg.norm(w)
    S = pin.skew(axis)
    M = S @ (np.eye(3) - np.outer(d, d)) / np.linalg.norm(w)
    J = lwr4.frame_jacobian("sensor", pin.ReferenceFrame.LOCAL)
    np.testing.assert_allclose(task.error(lwr4), S @ d, atol=1e-15)
    np.testing.assert_allclose(
        task.jacobian(lwr4), M @ np.hstack([-np.eye(3), pin.skew(w)]) @ J, atol=1e-13
    )


def test_a_bad_target_or_axis_set_by_attribute_is_named() -> None:
    """The gaze's target and axis go through the constructor's checks when set later."""
    gaze = tq.tasks.Gaze("sensor", [0.6, 0.3, 0.2])
    with pytest.raises(tq.NonFiniteValue):
        gaze.target = [np.nan, 0.0, 0.0]
    with pytest.raises(tq.InvalidShape):
        gaze.target = np.zeros((1, 3))
    with pytest.raises(tq.InvalidInput, match="non-zero"):
        gaze.axis = [0.0, 0.0, 0.0]
    np.testing.assert_array_equal(gaze.target, [0.6, 0.3, 0.2])  # unchanged by the refusals


def test_the_target_and_axis_read_back_are_read_only(lwr4: tq.Robot) -> None:
    """An in-place write raises; setting the target anew changes the next rows at once."""
    lwr4.update(lwr4.home)
    gaze = tq.tasks.Gaze("sensor", [0.6, 0.3, 0.2])
    before = gaze.error(lwr4).copy()
    for array in (gaze.target, gaze.axis):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 2.0
    gaze.target = [0.6, 0.9, 0.2]
    assert np.abs(gaze.error(lwr4) - before).max() > 1e-3
