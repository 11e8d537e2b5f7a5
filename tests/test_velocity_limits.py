"""VelocityLimits: bounds, never exceeded under an aggressive task, validation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import HQP_SOLVERS

import taskqp as tq


def test_rows_bound_each_joint(lwr4: tq.Robot) -> None:
    """Rows are I with bounds ±s·v_max."""
    rows = tq.tasks.VelocityLimits(lwr4, scale=0.5).linearize(lwr4)
    np.testing.assert_array_equal(rows.A, np.eye(7))
    np.testing.assert_allclose(rows.upper, 0.5 * lwr4.velocity_limits)
    np.testing.assert_allclose(rows.lower, -0.5 * lwr4.velocity_limits)


@pytest.mark.parametrize("scheme_solver", [("hqp", s) for s in HQP_SOLVERS] + [("weighted", None)])
def test_limits_hold_under_a_fast_task(lwr4: tq.Robot, scheme_solver: tuple) -> None:
    """A pose task with a large gain never drives a joint past its velocity limit."""
    scheme, solver = scheme_solver
    lwr4.update(lwr4.home)
    target = lwr4.frame_placement("flange") * pin.SE3(np.eye(3), np.array([0.3, -0.2, 0.1]))
    limits = tq.tasks.VelocityLimits(lwr4, scale=0.3)
    pose = tq.tasks.FramePose("flange", target, gain=50.0)
    saturated = False
    for _ in range(20):
        res = tq.solve(lwr4, tq.Stack([[limits], [pose]]), scheme=scheme, solver=solver)
        assert np.all(np.abs(res.qdot) <= limits.limits + 1e-7)
        saturated |= bool(np.any(np.abs(res.qdot) > limits.limits - 1e-6))
        lwr4.update(lwr4.integrate(res.qdot, 0.01))
    assert saturated  # the limits were active: the bound check is not vacuous


def test_bad_parameters(lwr4: tq.Robot) -> None:
    """Non-positive limits, a scale outside (0, 1] or a wrong shape are refused."""
    with pytest.raises(tq.InvalidInput, match="> 0"):
        tq.tasks.VelocityLimits(lwr4, limits=np.zeros(7))
    with pytest.raises(tq.InvalidInput, match=r"\(0, 1\]"):
        tq.tasks.VelocityLimits(lwr4, scale=2.0)
    with pytest.raises(tq.InvalidShape):
        tq.tasks.VelocityLimits(lwr4, limits=np.ones(3))


@pytest.mark.parametrize("seed", range(10))
def test_rows_are_the_joint_velocity_jacobian(arm: tq.Robot, seed: int) -> None:
    """A is ∂q/∂q (finite differences of the integrated configuration) at random states."""
    from _helpers import random_q

    q = random_q(arm, seed)
    arm.update(q)
    A = tq.tasks.VelocityLimits(arm).linearize(arm).A
    h = 1e-6
    fd = np.column_stack(
        [
            (pin.integrate(arm.model, q, h * e) - pin.integrate(arm.model, q, -h * e)) / (2 * h)
            for e in np.eye(arm.nv)
        ]
    )
    np.testing.assert_allclose(A, fd, atol=1e-9)


def test_an_infinite_limit_leaves_its_velocity_free(lwr4: tq.Robot) -> None:
    """A limit of inf: no row for that joint; the others bounded as given."""
    limits = lwr4.velocity_limits
    limits[[2, 5]] = np.inf
    rows = tq.tasks.VelocityLimits(lwr4, limits=limits).linearize(lwr4)
    np.testing.assert_array_equal(rows.A, np.eye(7)[[0, 1, 3, 4, 6]])
    np.testing.assert_array_equal(rows.upper, limits[[0, 1, 3, 4, 6]])
    assert not rows.box


def test_a_free_flyer_has_no_velocity_limit() -> None:
    """Talos: its model's velocity limits bound the 32 joints, not the 6 of its free flyer."""
    talos = tq.robots.load("talos")
    task = tq.tasks.VelocityLimits(talos)
    rows = task.linearize(talos)
    assert np.all(np.isposinf(task.limits[:6])) and np.all(np.isfinite(task.limits[6:]))
    np.testing.assert_array_equal(rows.A, np.eye(38)[6:])
    np.testing.assert_array_equal(rows.upper, talos.velocity_limits[6:])
