"""FrameOrientation: log3 error, Jacobian, convergence, validation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import SEEDS, closed_loop, numeric_jacobian, random_q

import taskqp as tq

FRAMES = {"lwr4": "sensor", "panda": "panda_hand"}


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobian_matches_finite_differences(arm: tq.Robot, seed: int) -> None:
    """Jlog3 · J_ang equals finite differences of log3(R*ᵀ R(q))."""
    target = pin.rpy.rpyToMatrix(*np.random.default_rng(seed).uniform(-1, 1, 3))
    task = tq.tasks.FrameOrientation(FRAMES[arm.name], target)
    q = random_q(arm, seed)
    arm.update(q)
    np.testing.assert_allclose(task.jacobian(arm), numeric_jacobian(task, arm, q), atol=1e-5)


@pytest.mark.parametrize("scheme", ["hqp", "projector", "weighted"])
def test_closed_loop_converges(arm: tq.Robot, scheme: str) -> None:
    """ė* = −λe brings the frame to a target rotation."""
    frame = FRAMES[arm.name]
    arm.update(arm.home)
    target = arm.frame_placement(frame).rotation @ pin.rpy.rpyToMatrix(0.3, -0.2, 0.4)
    task = tq.tasks.FrameOrientation(frame, target, gain=5.0)
    closed_loop(arm, tq.Stack([[task]]), steps=150, dt=0.02, scheme=scheme)
    np.testing.assert_allclose(task.error(arm), 0.0, atol=1e-5)


def test_bad_target_raises() -> None:
    """A non-rotation target is refused."""
    with pytest.raises(tq.InvalidInput, match="3×3"):
        tq.tasks.FrameOrientation("flange", np.eye(4))
    with pytest.raises(tq.InvalidInput, match="rotation"):
        tq.tasks.FrameOrientation("flange", 2 * np.eye(3))
