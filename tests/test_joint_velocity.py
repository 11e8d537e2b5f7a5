"""JointVelocity: the selection row, closed loop motion, validation."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import closed_loop

import taskqp as tq


def test_row_selects_the_joint(lwr4: tq.Robot) -> None:
    """The row is e_jᵀ with bounds equal to the asked speed; q̇_j ∂-selection matches FD."""
    task = tq.tasks.JointVelocity(lwr4, "A3", 0.25)
    rows = task.linearize(lwr4)
    expected = np.zeros((1, 7))
    expected[0, 2] = 1.0
    np.testing.assert_array_equal(rows.A, expected)
    assert rows.lower[0] == rows.upper[0] == 0.25
    assert tq.tasks.JointVelocity(lwr4, 2, 0.25).index == task.index


@pytest.mark.parametrize("scheme", ["hqp", "projector", "weighted"])
def test_joint_moves_at_the_asked_speed(lwr4: tq.Robot, scheme: str) -> None:
    """Alone, the joint follows q_j(t) = q_j(0) + ω t and the others stay still."""
    lwr4.update(lwr4.home)
    q0 = lwr4.q
    task = tq.tasks.JointVelocity(lwr4, "A3", 0.2)
    closed_loop(lwr4, tq.Stack([[task]]), steps=50, dt=0.01, scheme=scheme)
    expected = q0.copy()
    expected[2] += 0.2 * 0.5
    np.testing.assert_allclose(lwr4.q, expected, atol=1e-6 if scheme != "weighted" else 1e-4)


def test_motion_stops_where_higher_levels_forbid(lwr4: tq.Robot) -> None:
    """Below a posture task on that joint, the joint stays put (strict priority)."""
    lwr4.update(lwr4.home)
    hold = tq.tasks.Posture(lwr4, lwr4.home, gain=5.0)
    move = tq.tasks.JointVelocity(lwr4, "A3", 0.3)
    result = closed_loop(lwr4, tq.Stack([[hold], [move]]), steps=20, dt=0.01, scheme="hqp")
    np.testing.assert_allclose(lwr4.q, lwr4.home, atol=1e-9)
    assert result is not None and result.levels[1].status == "infeasible"


def test_bad_input(lwr4: tq.Robot) -> None:
    """Unknown joints list the valid ones; a non-finite speed is refused."""
    with pytest.raises(tq.InvalidJoint, match="A1"):
        tq.tasks.JointVelocity(lwr4, "A9", 0.1)
    with pytest.raises(tq.InvalidJoint):
        tq.tasks.JointVelocity(lwr4, 7, 0.1)
    with pytest.raises(tq.InvalidInput, match="finite"):
        tq.tasks.JointVelocity(lwr4, "A1", np.nan)


@pytest.mark.parametrize("seed", range(10))
def test_row_matches_finite_differences_of_the_joint(arm: tq.Robot, seed: int) -> None:
    """The row equals the finite-difference gradient of the joint's position.

    Moved by the robot's own integration, a unit speed of each joint for ±h seconds.
    """
    from _helpers import random_q

    q = random_q(arm, seed)
    arm.update(q)
    task = tq.tasks.JointVelocity(arm, arm.joint_names[3], 0.1)
    h = 1e-6
    index = arm.joint_velocity_index(arm.joint_names[3])
    fd = np.array([(arm.integrate(e, h) - arm.integrate(-e, h))[index] for e in np.eye(arm.nv)]) / (
        2 * h
    )
    np.testing.assert_allclose(task.jacobian(arm)[0], fd, atol=1e-9)
