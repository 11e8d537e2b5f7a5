"""FramePose: log6 error, Jacobian, convergence, target copy and validation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import SEEDS, closed_loop, numeric_jacobian, random_q

import taskqp as tq

FRAMES = {"lwr4": "part", "panda": "panda_hand"}


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobian_matches_finite_differences(arm: tq.Robot, seed: int) -> None:
    """Jlog6 · J equals finite differences of log6(T*⁻¹ T(q))."""
    arm.update(random_q(arm, seed + 100))
    target = arm.frame_placement(FRAMES[arm.name])
    q = random_q(arm, seed)
    arm.update(q)
    task = tq.tasks.FramePose(FRAMES[arm.name], target)
    np.testing.assert_allclose(task.jacobian(arm), numeric_jacobian(task, arm, q), atol=1e-5)


def test_error_is_zero_at_target(lwr4: tq.Robot) -> None:
    """At T = T* the error is zero."""
    lwr4.update(random_q(lwr4, 1))
    task = tq.tasks.FramePose("flange", lwr4.frame_placement("flange"))
    np.testing.assert_allclose(task.error(lwr4), 0.0, atol=1e-12)


@pytest.mark.parametrize("scheme", ["hqp", "projector", "weighted"])
def test_closed_loop_converges(arm: tq.Robot, scheme: str) -> None:
    """ė* = −λe drives the frame to a reachable target pose."""
    frame = FRAMES[arm.name]
    arm.update(arm.home)
    target = arm.frame_placement(frame) * pin.SE3(
        pin.rpy.rpyToMatrix(0.2, -0.1, 0.3), np.array([0.05, -0.04, 0.03])
    )
    task = tq.tasks.FramePose(frame, target, gain=5.0)
    closed_loop(arm, tq.Stack([[task]]), steps=200, dt=0.02, scheme=scheme)
    np.testing.assert_allclose(task.error(arm), 0.0, atol=1e-5)


def test_target_is_copied(lwr4: tq.Robot) -> None:
    """Changing the caller's SE3 after construction does not move the target."""
    T = pin.SE3.Identity()
    task = tq.tasks.FramePose("flange", T)
    T.translation = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(task.target.translation, 0.0)


def test_bad_target_raises() -> None:
    """A non-rigid or wrongly-shaped target is refused with InvalidInput."""
    with pytest.raises(tq.InvalidInput, match="4×4"):
        tq.tasks.FramePose("flange", np.eye(3))  # type: ignore[arg-type]
    M = np.eye(4)
    M[0, 0] = 2.0
    with pytest.raises(tq.InvalidInput, match="rotation"):
        tq.tasks.FramePose("flange", M)  # type: ignore[arg-type]
    with pytest.raises(tq.InvalidParameter):
        tq.tasks.FramePose("flange", pin.SE3.Identity(), gain=-2.0)


def test_rows_follow_the_state_and_the_target(lwr4: tq.Robot) -> None:
    """The error and Jacobian, made once per update, are those of the current q and target.

    A task built anew at each state is the reference: the reused one matches it after an
    update, after a new target without an update, and on another robot of the same model.
    """
    lwr4.update(random_q(lwr4, 3))
    task = tq.tasks.FramePose("flange", lwr4.frame_placement("flange"))
    for seed in (4, 5):
        lwr4.update(random_q(lwr4, seed))
        for target in (random_q(lwr4, seed + 10), random_q(lwr4, seed + 20)):
            lwr4_target = tq.robots.load("lwr4")
            lwr4_target.update(target)
            task.target = lwr4_target.frame_placement("flange")  # no update of lwr4 between
            fresh = tq.tasks.FramePose("flange", task.target)
            np.testing.assert_array_equal(task.error(lwr4), fresh.error(lwr4))
            np.testing.assert_array_equal(task.jacobian(lwr4), fresh.jacobian(lwr4))
    other = tq.robots.load("lwr4")
    other.update(random_q(other, 6))
    fresh = tq.tasks.FramePose("flange", task.target)
    np.testing.assert_array_equal(task.error(other), fresh.error(other))
    np.testing.assert_array_equal(task.jacobian(other), fresh.jacobian(other))
