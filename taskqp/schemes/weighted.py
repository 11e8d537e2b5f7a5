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

from ..stack import LevelRows
from .base import LevelReport, SchemeConfig, report, reports_at
from .qp import solve_qp


def solve_weighted(
    levels: Sequence[LevelRows], nv: int, solver: str, config: SchemeConfig
) -> tuple[NDArray[np.float64], list[LevelReport]]:
    """Solve the single weighted QP; on failure return ``q̇ = 0`` and say so per level."""
    P = config.weighted_regularization * np.eye(nv)
    q = np.zeros(nv)
    C_parts, l_parts, u_parts = [], [], []
    weights = config.level_weights
    for level in levels:
        rows = level.rows
        if rows.size == 0:
            continue
        c = weights[level.index] if weights is not None else 1e-3**level.index
        eq = rows.is_equality
        w = c * rows.weight[eq]
        A = rows.A[eq]
        P += (A.T * w) @ A
        q -= (A.T * w) @ rows.lower[eq]
        if np.any(~eq):
            C_parts.append(rows.A[~eq])
            l_parts.append(rows.lower[~eq])
            u_parts.append(rows.upper[~eq])
    C = np.vstack(C_parts) if C_parts else np.zeros((0, nv))
    lower = np.concatenate(l_parts) if l_parts else np.zeros(0)
    upper = np.concatenate(u_parts) if u_parts else np.zeros(0)
    x, raw = solve_qp(P, q, C, lower, upper, solver, config.solver_options)
    tol = config.feasibility_tol
    if x is None:
        qdot = np.zeros(nv)
        failed = []
        for level in levels:
            rep = report(level, qdot, tol, raw)
            if rep.status != "empty":
                rep.status = "solver_failed"
            failed.append(rep)
        return qdot, failed
    return x, reports_at(levels, x, tol, raw)
