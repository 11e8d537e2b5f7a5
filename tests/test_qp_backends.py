"""One QP on every installed back-end: each adapter's typed answer, found or not."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import QP_SOLVERS

from taskqp.schemes.qp import QP, QPSolution, solve_qp


def _problem(bounds: bool) -> tuple[QP, np.ndarray]:
    """``min ½‖x − c‖²``, ``c = (2, −3, 0.5, 0)``, and its solution.

    The rows: ``x₀ + x₁ = 0``, ``−1 ≤ x₂ − x₃ ≤ 0.2`` and ``x₂ + x₃`` unbounded; with
    ``bounds``, ``|x| ≤ 1`` as variable bounds. ``(x₀, x₁)`` is ``(2, −3)`` projected on
    ``x₀ + x₁ = 0``, ``(2.5, −2.5)``, clipped to ``(1, −1)`` by the bounds; ``(x₂, x₃)`` is
    ``(0.5, 0)`` projected on ``x₂ − x₃ ≤ 0.2``, ``(0.35, 0.15)``.
    """
    c = np.array([2.0, -3.0, 0.5, 0.0])
    C = np.array([[1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0], [0.0, 0.0, 1.0, 1.0]])
    lower = np.array([0.0, -1.0, -np.inf])
    upper = np.array([0.0, 0.2, np.inf])
    lb = ub = None
    if bounds:
        lb, ub = -np.ones(4), np.ones(4)
    x0 = 1.0 if bounds else 2.5
    expected = np.array([x0, -x0, 0.35, 0.15])
    return QP(np.eye(4), -c, C, lower, upper, lb, ub), expected


@pytest.mark.parametrize("solver", QP_SOLVERS)
@pytest.mark.parametrize("bounds", [False, True])
def test_every_back_end_gives_the_solution(solver: str, bounds: bool) -> None:
    qp, expected = _problem(bounds)
    solution = solve_qp(qp, solver)
    assert isinstance(solution, QPSolution) and solution.found
    assert solution.x is not None
    np.testing.assert_allclose(solution.x, expected, atol=1e-5)


@pytest.mark.parametrize("solver", QP_SOLVERS)
def test_an_infeasible_qp_is_no_solution_with_the_back_ends_status(solver: str) -> None:
    """``x₀ ≥ 1`` and ``x₀ ≤ −1``: no x, and the back-end's own status says why."""
    qp = QP(
        np.eye(2),
        np.zeros(2),
        np.array([[1.0, 0.0], [1.0, 0.0]]),
        np.array([1.0, -np.inf]),
        np.array([np.inf, -1.0]),
    )
    solution = solve_qp(qp, solver)
    assert not solution.found and solution.x is None
    assert solution.status not in (None, "", "found")


@pytest.mark.parametrize("solver", QP_SOLVERS)
def test_a_row_of_nan_bounds_is_left_out_by_every_back_end(solver: str) -> None:
    """A row whose bounds are NaN (a broken task's) constrains nothing: the same solution.

    The bounds reach each back-end through one clamp (``qp.clamped``), which keeps a NaN;
    the scheme's report then says the row is not met (``tests/test_hqp.py``).
    """
    qp, expected = _problem(bounds=True)
    C = np.vstack([qp.C, [1.0, 0.0, 0.0, 0.0]])
    lower, upper = np.append(qp.lower, np.nan), np.append(qp.upper, np.nan)
    solution = solve_qp(QP(qp.P, qp.q, C, lower, upper, qp.lb, qp.ub), solver)
    assert solution.x is not None
    np.testing.assert_allclose(solution.x, expected, atol=1e-5)
