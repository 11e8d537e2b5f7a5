"""Weighted scheme: least squares, weights, hard inequalities, every back-end."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import QP_SOLVERS, RowsTask, equality

import taskqp as tq

NV = 7


@pytest.mark.parametrize("solver", QP_SOLVERS)
def test_single_level_is_regularized_least_squares(lwr4: tq.Robot, solver: str) -> None:
    """One feasible level: the weighted scheme meets it like the projector does."""
    rng = np.random.default_rng(0)
    J, e = rng.normal(size=(4, NV)), rng.normal(size=4)
    res = tq.solve(lwr4, tq.Stack([[equality(J, e)]]), scheme="weighted", solver=solver)
    np.testing.assert_allclose(J @ res.qdot, e, atol=1e-5)


@pytest.mark.parametrize("solver", QP_SOLVERS)
def test_inequalities_are_hard(lwr4: tq.Robot, solver: str) -> None:
    """Box rows hold exactly while an equality pulls outside them."""
    box = RowsTask(np.eye(NV), -0.1 * np.ones(NV), 0.1 * np.ones(NV), "box")
    pull = equality(np.eye(NV), np.ones(NV), "pull")
    res = tq.solve(lwr4, tq.Stack([[box], [pull]]), scheme="weighted", solver=solver)
    np.testing.assert_allclose(res.qdot, 0.1, atol=1e-6)


def test_priority_is_only_approximate(lwr4: tq.Robot) -> None:
    """Conflicting levels: the higher one has a small but non-zero residual (unlike HQP)."""
    e0 = np.eye(NV)[0]
    stack = tq.Stack([[equality(e0, [1.0])], [equality(e0, [2.0])]])
    weighted = tq.solve(lwr4, stack, scheme="weighted")
    hqp = tq.solve(lwr4, stack, scheme="hqp")
    assert 0 < weighted.levels[0].residual < 1e-2
    assert hqp.levels[0].residual < 1e-9


def test_zero_weight_task_is_no_task(lwr4: tq.Robot) -> None:
    """A task of weight 0 changes nothing."""
    lwr4.update(lwr4.home)
    pose = tq.tasks.FramePosition("flange", [0.4, 0.1, 0.5], gain=2.0)
    posture = tq.tasks.Posture(lwr4, np.zeros(7), weight=0.0)
    with_zero = tq.solve(lwr4, tq.Stack([[pose, posture]]), scheme="weighted")
    without = tq.solve(lwr4, tq.Stack([[pose]]), scheme="weighted")
    np.testing.assert_allclose(with_zero.qdot, without.qdot, atol=1e-9)


def test_infeasible_hard_constraints_stop_the_robot(lwr4: tq.Robot) -> None:
    """Contradictory inequalities: q̇ = 0 and every level says solver_failed, no NaN."""
    e0 = np.eye(NV)[0]
    a = RowsTask(e0, [1.0], [np.inf], "up")
    b = RowsTask(e0, [-np.inf], [-1.0], "down")
    res = tq.solve(lwr4, tq.Stack([[a], [b]]), scheme="weighted")
    np.testing.assert_array_equal(res.qdot, 0.0)
    assert all(lv.status == "solver_failed" for lv in res.levels)


def test_level_weights_must_cover_every_level(lwr4: tq.Robot) -> None:
    """Too few level weights raise InvalidInput naming the expected count."""
    stack = tq.Stack([[equality(np.eye(NV)[0], [1.0])], [equality(np.eye(NV)[1], [1.0])]])
    config = tq.schemes.SchemeConfig(level_weights=(1.0,))
    with pytest.raises(tq.InvalidInput, match=r"one weight per level \(2\)"):
        tq.solve(lwr4, stack, scheme="weighted", config=config)


@pytest.mark.parametrize("solver", QP_SOLVERS)
def test_unconstrained_optimum_is_the_weighted_normal_equations(
    lwr4: tq.Robot, solver: str
) -> None:
    """Without active bounds q̇ = −P⁻¹q of the cost Σ c_k w (a q̇ − b)² + ε‖q̇‖².

    The stack mixes a general task, an identity one (a posture, whose cost goes on the
    diagonal) and level weights; the reference sums every row's cost explicitly.
    """
    lwr4.update(lwr4.home)
    frame = lwr4.frame_placement("part")
    goal = frame.translation + np.array([0.02, -0.01, 0.03])
    position = tq.tasks.FramePosition("part", goal, gain=2.0, weight=3.0)
    posture = tq.tasks.Posture(lwr4, lwr4.home + 0.1, gain=1.5, weight=0.5)
    extra = equality(np.random.default_rng(4).normal(size=(2, NV)), np.ones(2), "extra")
    stack = tq.Stack([[position], [posture, extra]])
    config = tq.schemes.SchemeConfig(level_weights=(1.0, 0.01))
    res = tq.solve(lwr4, stack, scheme="weighted", solver=solver, config=config)
    P = config.weighted_regularization * np.eye(NV)
    q = np.zeros(NV)
    for c, task in ((1.0, position), (0.01, posture), (0.01, extra)):
        rows = task.linearize(lwr4)
        for a, b, w in zip(rows.A, rows.lower, rows.weight, strict=True):
            P += c * w * np.outer(a, a)
            q -= c * w * b * a
    np.testing.assert_allclose(res.qdot, np.linalg.solve(P, -q), rtol=1e-6, atol=1e-8)


class _GeneralRows(tq.tasks.InequalityTask):
    """Another task's rows, without their ``columns``: the back-end gets them as rows."""

    def __init__(self, inner: tq.tasks.InequalityTask):
        super().__init__(name=f"{inner.name} as rows")
        self.inner = inner

    def linearize(self, robot: tq.Robot) -> tq.tasks.Rows:
        rows = self.inner.linearize(robot)
        return tq.tasks.Rows(rows.A, rows.lower, rows.upper, rows.weight)


@pytest.mark.parametrize("solver", QP_SOLVERS)
def test_limits_as_bounds_on_a_floating_base(talos: tq.Robot, solver: str) -> None:
    """Talos's limits (32 rows on 38 velocities) go as variable bounds: the same answer as rows.

    The joints start near their limits and a hand pulls them on, so the bounds are active.
    """
    q = talos.home
    q[7:] = np.clip(q[7:] + 0.3, talos.lower[7:], talos.upper[7:] - 0.05)
    talos.update(q)
    limits = [tq.tasks.JointLimits(talos), tq.tasks.VelocityLimits(talos, scale=0.2)]
    for task in limits:
        rows = task.linearize(talos)
        assert rows.columns is not None and rows.columns.size == 32
    hand = talos.frame_placement("arm_left_7_link").translation + [0.3, 0.2, 0.4]
    reach = tq.tasks.FramePosition("arm_left_7_link", hand, gain=20.0)
    posture = tq.tasks.Posture(talos, q, gain=1.0)  # the base held, loosely
    as_bounds = tq.Stack([limits, [reach, posture]])
    as_rows = tq.Stack([[_GeneralRows(t) for t in limits], [reach, posture]])
    bounds = tq.solve(talos, as_bounds, scheme="weighted", solver=solver)
    rows = tq.solve(talos, as_rows, scheme="weighted", solver=solver)
    assert bounds.levels[0].status == rows.levels[0].status == "optimal"
    speeds = limits[1].linearize(talos)
    active = np.isclose(np.abs(speeds.A @ bounds.qdot), speeds.upper, rtol=0.0, atol=1e-7)
    assert active.any()  # the pull saturates a bound: the bounds are at work
    np.testing.assert_allclose(bounds.qdot, rows.qdot, atol=1e-6)
    assert np.linalg.norm(bounds.qdot[6:]) > 0.1  # the joints move, not the base alone


@pytest.mark.parametrize("seed", range(20))
def test_variable_bounds_are_the_tightest_per_velocity(seed: int) -> None:
    """variable_bounds gives, per velocity, the max of the lower and the min of the upper bounds.

    Parts of random columns (every velocity in order, a box, or a random increasing subset)
    against the plain loop over every row; ±inf where no row bounds a velocity.
    """
    from taskqp.schemes.weighted import variable_bounds

    rng = np.random.default_rng(seed)
    nv = int(rng.integers(3, 12))
    parts = []
    for _ in range(int(rng.integers(1, 4))):
        if rng.random() < 0.5:
            columns = tq.tasks.all_columns(nv)
        else:
            columns = np.flatnonzero(rng.random(nv) < 0.5)
        m = columns.size
        A = np.zeros((m, nv))
        A[np.arange(m), columns] = 1.0
        lower = -rng.random(m)
        upper = rng.random(m)
        lower[rng.random(m) < 0.2] = -np.inf
        parts.append(tq.tasks.Rows(A, lower, upper, np.ones(m), columns))
    lb, ub = variable_bounds(parts, nv)
    expected_lb, expected_ub = np.full(nv, -np.inf), np.full(nv, np.inf)
    for part in parts:
        assert part.columns is not None
        for i, j in enumerate(part.columns):
            expected_lb[j] = max(expected_lb[j], part.lower[i])
            expected_ub[j] = min(expected_ub[j], part.upper[i])
    np.testing.assert_array_equal(lb, expected_lb)
    np.testing.assert_array_equal(ub, expected_ub)
