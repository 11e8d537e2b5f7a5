"""FramePosition: error, Jacobian, convergence, validation."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import SEEDS, closed_loop, numeric_jacobian, random_q

import taskqp as tq

FRAMES = {"lwr4": "sensor", "panda": "panda_hand"}


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobian_matches_finite_differences(arm: tq.Robot, seed: int) -> None:
    """The linear LOCAL_WORLD_ALIGNED rows equal finite differences of p(q)."""
    task = tq.tasks.FramePosition(FRAMES[arm.name], [0.4, 0.1, 0.5])
    q = random_q(arm, seed)
    arm.update(q)
    np.testing.assert_allclose(task.jacobian(arm), numeric_jacobian(task, arm, q), atol=1e-6)


@pytest.mark.parametrize("scheme", ["hqp", "projector", "weighted"])
def test_closed_loop_converges(arm: tq.Robot, scheme: str) -> None:
    """ė* = −λe brings the frame origin to a reachable point."""
    frame = FRAMES[arm.name]
    arm.update(arm.home)
    target = arm.frame_placement(frame).translation + [0.06, -0.05, -0.04]
    task = tq.tasks.FramePosition(frame, target, gain=5.0)
    closed_loop(arm, tq.Stack([[task]]), steps=150, dt=0.02, scheme=scheme)
    np.testing.assert_allclose(task.error(arm), 0.0, atol=1e-5)


def test_bad_target_raises() -> None:
    """A target of the wrong shape or with NaN is refused."""
    with pytest.raises(tq.InvalidShape):
        tq.tasks.FramePosition("flange", [0.0, 1.0])
    with pytest.raises(tq.NonFiniteValue):
        tq.tasks.FramePosition("flange", [0.0, np.nan, 1.0])
