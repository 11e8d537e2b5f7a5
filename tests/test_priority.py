"""Strict priority on random stacks (hypothesis), on every back-end and the native mode."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import HQP_SOLVERS, RowsTask
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import taskqp as tq

NV = 7


@st.composite
def random_levels(draw: st.DrawFn, min_levels: int = 2, max_levels: int = 4) -> list[RowsTask]:
    """Levels of random rows: equalities, one-sided and two-sided inequalities, unit norm."""
    seed = draw(st.integers(0, 2**31 - 1))
    count = draw(st.integers(min_levels, max_levels))
    rng = np.random.default_rng(seed)
    tasks = []
    for k in range(count):
        m = int(rng.integers(1, 5))
        A = rng.normal(size=(m, NV))
        A /= np.linalg.norm(A, axis=1, keepdims=True)
        centre = rng.normal(size=m)
        kind = rng.integers(0, 3, size=m)  # 0 equality, 1 lower bound only, 2 box
        half = rng.uniform(0.05, 1.0, size=m)
        lower = np.where(kind == 0, centre, centre - half)
        upper = np.where(kind == 0, centre, np.where(kind == 1, np.inf, centre + half))
        tasks.append(RowsTask(A, lower, upper, f"L{k}"))
    return tasks


# derandomized: the same examples on every run, so that CI cannot fail by the draw
SETTINGS = settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
# The back-ends stop at their tolerance. Over 400 random stacks of this kind, adding lower
# levels raised a higher level's residual by at most 1.4e-7 in the cascades and 1.0e-5 in
# DAQP's hierarchical mode.
TOL = {tq.schemes.NATIVE: 5e-5}


@pytest.mark.parametrize("solver", HQP_SOLVERS)
@SETTINGS
@given(levels=random_levels(), extra=random_levels(min_levels=1, max_levels=2))
def test_lower_levels_never_raise_higher_residuals(
    lwr4: tq.Robot, solver: str, levels: list[RowsTask], extra: list[RowsTask]
) -> None:
    """Adding (or changing) lower levels leaves every higher level's optimal residual as it was."""
    base = tq.solve(lwr4, tq.Stack([[t] for t in levels]), solver=solver)
    more = tq.solve(lwr4, tq.Stack([[t] for t in levels + extra]), solver=solver)
    for k in range(len(levels)):
        tol = TOL.get(solver, 1e-6)
        assert more.levels[k].residual <= base.levels[k].residual + tol
        assert more.levels[k].residual >= base.levels[k].residual - tol  # both optimal
    assert np.all(np.isfinite(more.qdot))


@pytest.mark.parametrize("solver", HQP_SOLVERS)
@SETTINGS
@given(levels=random_levels())
def test_feasible_inequalities_are_respected_at_every_level(
    lwr4: tq.Robot, solver: str, levels: list[RowsTask]
) -> None:
    """Inequality rows that contain q̇ = 0 (so are feasible together) are met at any level."""
    boxes = []
    for k, t in enumerate(levels):
        lo = np.minimum(t.lower, -0.01)
        hi = np.maximum(np.where(np.isfinite(t.upper), t.upper, np.inf), 0.01)
        boxes.append(RowsTask(t.A, lo, hi, f"box{k}"))
    pull = RowsTask(np.eye(NV), np.full(NV, 3.0), np.full(NV, 3.0), "pull")
    order = [[b] for b in boxes] + [[pull]]
    res = tq.solve(lwr4, tq.Stack(order), solver=solver)
    for b in boxes:
        value = b.A @ res.qdot
        assert np.all(value >= b.lower - 1e-6) and np.all(value <= b.upper + 1e-6)
    assert res.levels[-1].status == "infeasible" or np.allclose(res.qdot, 3.0, atol=1e-6)
