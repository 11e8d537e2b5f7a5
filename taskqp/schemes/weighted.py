"""Weighted scheme: one QP, the levels' equality rows as weighted costs (as pink, mink, placo).

::

    min ½ Σ_k c_k Σ_i w_i (a_i q̇ − b_i)² + ½ε‖q̇‖²   s.t.  every inequality row, hard,

with level weights ``c_k`` (default ``1e-3**k``) and task weights ``w_i``. Priorities hold
only approximately: a lower level trades against a higher one in proportion to ``c_k``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..stack import LevelRows, stack_rows
from .base import Outcome, SchemeConfig
from .qp import solve_qp


def solve_weighted(
    levels: Sequence[LevelRows], nv: int, solver: str, config: SchemeConfig
) -> tuple[NDArray[np.float64], Outcome]:
    """Solve the single weighted QP; on failure return ``q̇ = 0`` and say so per level."""
    rows = stack_rows(levels, nv)
    weights = config.level_weights
    eq = rows.lower == rows.upper
    w = rows.weight[eq]
    if len(levels) > 1 or weights is not None:
        scale = np.concatenate(
            [
                np.full(lv.rows.size, weights[lv.index] if weights is not None else 1e-3**lv.index)
                for lv in levels
            ]
        )
        w = w * scale[eq]
    A = rows.A[eq]
    Aw = A.T * w
    P = Aw @ A
    P[np.diag_indices(nv)] += config.weighted_regularization
    q = -(Aw @ rows.lower[eq])
    ineq = ~eq
    x, raw = solve_qp(
        P, q, rows.A[ineq], rows.lower[ineq], rows.upper[ineq], solver, config.solver_options
    )
    if x is None:
        return np.zeros(nv), Outcome(raw, {lv.index: "solver_failed" for lv in levels}, rows)
    return x, Outcome(raw, stacked=rows)
