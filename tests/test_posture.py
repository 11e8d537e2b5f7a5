"""Posture: error, Jacobian, convergence, validation."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import SEEDS, closed_loop, numeric_jacobian, random_q

import taskqp as tq


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobian_matches_finite_differences(arm: tq.Robot, seed: int) -> None:
    """∂(q ⊖ q*)/∂q equals finite differences."""
    task = tq.tasks.Posture(arm, random_q(arm, seed + 50))
    q = random_q(arm, seed)
    arm.update(q)
    np.testing.assert_allclose(task.jacobian(arm), numeric_jacobian(task, arm, q), atol=1e-6)


@pytest.mark.parametrize("scheme", ["hqp", "projector", "weighted"])
def test_closed_loop_converges(arm: tq.Robot, scheme: str) -> None:
    """ė* = −λe brings every joint to the reference."""
    target = random_q(arm, 11, margin=0.5)
    arm.update(random_q(arm, 12, margin=0.5))
    task = tq.tasks.Posture(arm, target, gain=5.0)
    closed_loop(arm, tq.Stack([[task]]), steps=200, dt=0.02, scheme=scheme)
    np.testing.assert_allclose(arm.q, target, atol=1e-5)


def test_default_target_is_home(lwr4: tq.Robot) -> None:
    """Without a target the task holds the robot's home configuration."""
    lwr4.update(lwr4.home)
    np.testing.assert_allclose(tq.tasks.Posture(lwr4).error(lwr4), 0.0)


def test_bad_target_raises(lwr4: tq.Robot) -> None:
    """A reference of the wrong size names the expected shape."""
    with pytest.raises(tq.InvalidShape, match=r"\(7,\)"):
        tq.tasks.Posture(lwr4, np.zeros(6))


@pytest.mark.parametrize("seed", SEEDS[:3])
def test_rows_equal_error_and_jacobian(arm: tq.Robot, seed: int) -> None:
    """The rows (identity shortcut for revolute joints) are J q̇ = −λ (q ⊖ q*), flagged box."""
    task = tq.tasks.Posture(arm, random_q(arm, seed + 50), gain=3.0)
    arm.update(random_q(arm, seed))
    rows = task.linearize(arm)
    np.testing.assert_allclose(rows.A, task.jacobian(arm), atol=1e-12)
    np.testing.assert_allclose(rows.lower, -3.0 * task.error(arm), atol=1e-12)
    np.testing.assert_array_equal(rows.lower, rows.upper)
    assert rows.box == (arm.nq == arm.nv)
