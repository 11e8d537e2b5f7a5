"""Strict priority against an independent exact reference, on every back-end.

1000 seeded random stacks per back-end (2–5 levels of equalities, one- and two-sided
inequalities and boxes; rows of norms from 1e-3 to 1e3, nearly parallel rows, targets up to
1e3, levels in conflict), each compared with :func:`_reference.lexicographic`, an exact
lexicographic solve written apart from the schemes.
"""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import HQP_SOLVERS, RowsTask, as_stack, random_stack
from _reference import Level, lexicographic, violation

import taskqp as tq
from taskqp.schemes.base import relative_gaps

NV = 7
STACKS = 1000
TOL = tq.schemes.SchemeConfig().feasibility_tol
# DAQP's hierarchical mode finds its own least-squares compromise on an infeasible level
# (rows scaled to unit norm, a proximal term per level): it is compared with the reference
# on the levels the reference meets, down to the first infeasible one (its residual can
# differ from the weighted least-squares one from there on), and so is its truncation.
# ProxQP stops at its tolerance (1e-9 absolute, in its own scaling): its residuals differ
# from the exact ones by up to 3e-6. Every other back-end agrees to 1e-6.
PRIORITY_TOL = {"proxqp": 1e-5}
# On the harsh stacks (row norms 1e-3 to 1e3) a feasible level 0 is met to 4.3e-9 of a
# row's scale at worst, on every back-end: the rounding of rows a million times apart.
HARSH_TOL = 1e-8


@pytest.fixture(scope="module")
def references() -> list[tuple[list[Level], np.ndarray, list[float]]]:
    out = []
    for seed in range(STACKS):
        levels = random_stack(seed)
        qdot, residuals = lexicographic(levels, NV)
        out.append((levels, qdot, residuals))
    return out


def test_the_reference_is_lexicographic(references) -> None:
    """The reference itself: no perturbation of its q̇ lowers a level's residual first.

    Moving q̇ along random directions, the first level whose residual changes gets worse.
    Guards the reference against a swapped or skipped level.
    """
    rng = np.random.default_rng(0)
    for levels, qdot, residuals in references[:300]:
        for _ in range(5):
            other = qdot + 1e-3 * rng.normal(size=NV)
            for level, best in zip(levels, residuals, strict=True):
                here = float(np.linalg.norm(violation(level, other)))
                if abs(here - best) > 1e-7 * max(1.0, best):
                    assert here > best
                    break


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_strict_priority_against_the_exact_reference(
    lwr4: tq.Robot, solver: str, references
) -> None:
    """On 1000 random stacks, the levels' residuals are the reference's, lexicographically.

    Level by level (for DAQP's hierarchical mode, down to the first infeasible level),
    each residual equals the reference's (1e-6 relative); at the first level where they
    differ, the scheme's is the lower one (the reference stops at its solvers'
    tolerance too: where the scheme does better, the levels below compare no more). Rows
    of the levels the reference meets are met within ``feasibility_tol`` of their scale;
    q̇ is finite; the statuses follow the rows; and a level's residual is the same with
    the levels below it removed.
    """
    differ = failed = 0
    for seed, (levels, exact, residuals) in enumerate(references):
        res = tq.solve(lwr4, as_stack(levels), solver=solver)
        assert np.all(np.isfinite(res.qdot)), seed
        for k, (level, report, best) in enumerate(zip(levels, res.levels, residuals, strict=True)):
            gaps = relative_gaps(level.A, level.lower, level.upper, res.qdot)
            if report.status == "solver_failed":  # said so, and nothing below moved
                failed += 1
                break
            assert report.status == ("optimal" if np.max(gaps) <= TOL else "infeasible"), seed
            met = np.max(relative_gaps(level.A, level.lower, level.upper, exact)) <= 1e-12
            if met:
                assert np.max(gaps) <= TOL, (seed, k, np.max(gaps), res.recoveries)
            elif solver == tq.schemes.NATIVE:
                break
            if abs(report.residual - best) > 1e-6 * max(1.0, best):
                worse = (report.residual - best) / max(1.0, best)
                assert worse < PRIORITY_TOL.get(solver, 0.0), (seed, k, report.residual, best)
                differ += 1
                break
        k = seed % len(levels)  # one truncation per stack
        if solver == tq.schemes.NATIVE and not all(
            np.max(relative_gaps(lv.A, lv.lower, lv.upper, exact)) <= 1e-12 for lv in levels[:k]
        ):
            continue  # an infeasible level above: DAQP's own compromise, see the top
        upper = tq.solve(lwr4, as_stack(levels[: k + 1]), solver=solver)
        assert upper.levels[k].residual == pytest.approx(
            res.levels[k].residual, rel=1e-6, abs=1e-6
        ), (seed, k)
    assert failed <= STACKS // 200  # a level no back-end solves: rare, and reported
    if solver != tq.schemes.NATIVE:
        assert differ <= STACKS // 50  # the reference is exact but in a few stacks


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_hard_rows_and_statuses_on_harsh_stacks(lwr4: tq.Robot, solver: str) -> None:
    """On 1000 ill-conditioned stacks: q̇ finite, hard rows, statuses that follow the rows.

    A feasible level 0 is met within ``HARSH_TOL`` of each row's scale; a level that no
    back-end solves, reported ``"solver_failed"``, happens in at most 1 % of them.
    """
    failed = 0
    for seed in range(STACKS):
        levels = random_stack(10_000 + seed, harsh=True)
        res = tq.solve(lwr4, as_stack(levels), solver=solver)
        assert np.all(np.isfinite(res.qdot)), seed
        top = levels[0]
        _q, (alone,) = lexicographic([top], NV)
        gaps = [relative_gaps(lv.A, lv.lower, lv.upper, res.qdot) for lv in levels]
        if alone == 0.0 or np.max(relative_gaps(top.A, top.lower, top.upper, _q)) <= 1e-12:
            assert np.max(gaps[0]) <= HARSH_TOL, (seed, np.max(gaps[0]), res.recoveries)
        for report, gap in zip(res.levels, gaps, strict=True):
            if report.status in ("solver_failed", "skipped"):
                failed += report.status == "solver_failed"
                continue
            assert report.status == ("optimal" if np.max(gap) <= TOL else "infeasible"), seed
    assert failed <= STACKS // 100  # every back-end failing one level: rare, and reported


@pytest.mark.parametrize("solver", HQP_SOLVERS)
@pytest.mark.parametrize("seed", range(50))
def test_equals_the_projector_on_feasible_equality_stacks(
    lwr4: tq.Robot, solver: str, seed: int
) -> None:
    """Feasible equality-only stacks: HQP and the projector give the same q̇ (1e-6)."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 4, size=rng.integers(2, 5))
    while sizes.sum() > NV:
        sizes = sizes[:-1]
    levels = [
        RowsTask(rng.normal(size=(m, NV)), b := rng.normal(size=m), b, f"L{k}")
        for k, m in enumerate(sizes)
    ]
    stack = tq.Stack([[t] for t in levels])
    hqp = tq.solve(lwr4, stack, solver=solver)
    ref = tq.solve(lwr4, stack, scheme="projector")
    np.testing.assert_allclose(hqp.qdot, ref.qdot, atol=1e-6)
    assert all(lv.status == "optimal" for lv in hqp.levels)
