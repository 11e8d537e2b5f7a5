"""Projector recursion: strict priority, rank tolerance, damping, the paper's corrected eq. 13."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import equality

import taskqp as tq
from taskqp.schemes.projector import pseudo_inverse

NV = 7


def test_matches_the_two_level_formula(lwr4: tq.Robot) -> None:
    """q̇ = J₁⁺ė₁ + (J₂P₁)⁺(ė₂ − J₂J₁⁺ė₁) (corrected eq. 13) for two random levels."""
    rng = np.random.default_rng(0)
    J1, e1 = rng.normal(size=(3, NV)), rng.normal(size=3)
    J2, e2 = rng.normal(size=(3, NV)), rng.normal(size=3)
    res = tq.solve(lwr4, tq.Stack([[equality(J1, e1)], [equality(J2, e2)]]), scheme="projector")
    J1p = np.linalg.pinv(J1)
    q1 = J1p @ e1
    P1 = np.eye(NV) - J1p @ J1
    expected = q1 + np.linalg.pinv(J2 @ P1) @ (e2 - J2 @ q1)
    np.testing.assert_allclose(res.qdot, expected, atol=1e-10)


def test_lower_level_does_not_disturb_higher(lwr4: tq.Robot) -> None:
    """The first level is met exactly whatever the second asks (conflicting rows)."""
    rng = np.random.default_rng(1)
    J1, e1 = rng.normal(size=(4, NV)), rng.normal(size=4)
    J2, e2 = rng.normal(size=(6, NV)), rng.normal(size=6)  # 4 + 6 > 7: conflict
    res = tq.solve(lwr4, tq.Stack([[equality(J1, e1)], [equality(J2, e2)]]), scheme="projector")
    np.testing.assert_allclose(J1 @ res.qdot, e1, atol=1e-10)
    assert res.levels[1].status == "infeasible"


def test_redundant_rows_are_handled_by_the_rank_tolerance(lwr4: tq.Robot) -> None:
    """Repeating a level's rows (rank-deficient stack) changes nothing and stays finite."""
    rng = np.random.default_rng(2)
    J, e = rng.normal(size=(3, NV)), rng.normal(size=3)
    once = tq.solve(lwr4, tq.Stack([[equality(J, e)]]), scheme="projector")
    twice = tq.solve(lwr4, tq.Stack([[equality(J, e)], [equality(J, e)]]), scheme="projector")
    np.testing.assert_allclose(once.qdot, twice.qdot, atol=1e-10)
    assert twice.levels[1].status == "optimal"


def test_damping_bounds_the_velocity_near_a_singularity(lwr4: tq.Robot) -> None:
    """Near a singular Jacobian, damping keeps ‖q̇‖ bounded while the plain inverse explodes."""
    q = np.zeros(NV)
    q[3] = 0.01  # arm almost straight up: moving the flange up is nearly impossible
    lwr4.update(q)
    target = lwr4.frame_placement("flange").translation + np.array([0.0, 0.0, 0.05])
    stack = tq.Stack([[tq.tasks.FramePosition("flange", target, gain=1.0)]])
    plain = tq.solve(lwr4, stack, scheme="projector", config=tq.schemes.SchemeConfig(rank_tol=0))
    damped = tq.solve(lwr4, stack, scheme="projector", config=tq.schemes.SchemeConfig(damping=0.05))
    assert np.linalg.norm(damped.qdot) < 5.0
    assert np.linalg.norm(plain.qdot) > 10 * np.linalg.norm(damped.qdot)


def test_pseudo_inverse_properties() -> None:
    """The rank-tolerant inverse satisfies the Penrose conditions on a rank-2 matrix."""
    rng = np.random.default_rng(3)
    M = rng.normal(size=(4, 2)) @ rng.normal(size=(2, 6))
    Mp = pseudo_inverse(M, 1e-9)
    np.testing.assert_allclose(M @ Mp @ M, M, atol=1e-10)
    np.testing.assert_allclose(Mp @ M @ Mp, Mp, atol=1e-10)
    np.testing.assert_allclose(Mp, np.linalg.pinv(M), atol=1e-10)


def test_zero_gain_task_holds_its_error(lwr4: tq.Robot) -> None:
    """A zero-gain task asks ė = 0: the motion keeps its error constant to first order."""
    lwr4.update(lwr4.home)
    hold = tq.tasks.FramePosition("flange", [0.3, 0.2, 0.5], gain=0.0)
    move = tq.tasks.JointVelocity(lwr4, "A1", 0.5)
    res = tq.solve(lwr4, tq.Stack([[hold], [move]]), scheme="projector")
    np.testing.assert_allclose(hold.jacobian(lwr4) @ res.qdot, 0.0, atol=1e-12)
    assert np.linalg.norm(res.qdot) > 0.1
    with pytest.raises(tq.InvalidGain):
        tq.tasks.FramePosition("flange", [0, 0, 0], gain=-0.1)
