"""The compiled rows: the tasks' formulas, compiled once, never during a control step."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import SEEDS, random_q

import taskqp as tq
from taskqp import _kernels
from taskqp.sims import KinematicConfig, run_kinematic

FACE = np.array([[0.02, 0.01, 0.1], [-0.03, 0.02, 0.12], [0.01, -0.04, 0.09]])


@pytest.mark.parametrize("seed", SEEDS[:5])
def test_plane_rows_are_the_interaction_matrix_times_the_frame_jacobian(
    lwr4: tq.Robot, seed: int
) -> None:
    """δ = n·M + d in the world and ∂δ/∂q = L · J_F, with L from numpy (k = 1, 2, 3)."""
    rng = np.random.default_rng(seed)
    lwr4.update(random_q(lwr4, seed))
    plane = tq.Plane(*rng.normal(size=3), rng.uniform(-0.5, 0.5))
    J = lwr4.frame_jacobian("sensor", pin.ReferenceFrame.LOCAL)
    for k in (1, 2, 3):
        task = tq.tasks.PlaneToPlane("sensor", FACE[:k], plane, target=0.01)
        world = np.array([lwr4.frame_placement("sensor").act(m) for m in FACE[:k]])
        np.testing.assert_allclose(
            task.distance(lwr4), world @ plane.normal + plane.offset, atol=1e-14
        )
        np.testing.assert_allclose(
            task.jacobian(lwr4), task.interaction_matrix(lwr4) @ J, atol=1e-14
        )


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


def test_no_control_step_compiles() -> None:
    """Import compiles (or loads) each kernel for the arrays the tasks pass: a loop adds none."""
    kernels = (
        _kernels.point_plane_rows,
        _kernels.gaze_rows,
        _kernels.daqp_rows,
        _kernels.worst_violations,
    )
    before = [len(k.signatures) for k in kernels]
    assert before == [1] * len(kernels)
    run_kinematic(KinematicConfig(duration=0.05))
    lwr4 = tq.robots.load("lwr4")
    stack = tq.Stack([[tq.tasks.Gaze("sensor", [0.6, 0.3, 0.2])]])
    assert not tq.solve(lwr4, stack).infeasible_levels
    assert [len(k.signatures) for k in kernels] == before
