"""Weighted scheme: one QP, the levels' equality rows as weighted costs (as pink, mink, placo).

::

    min ½ Σ_k c_k Σ_i w_i (a_i q̇ − b_i)² + ½ε‖q̇‖²   s.t.  every inequality row, hard,

with level weights ``c_k`` (default ``1e-3**k``) and task weights ``w_i``. Priorities hold
only approximately: a lower level trades against a higher one in proportion to ``c_k``.
Rows that bound each joint velocity (``Rows.box``: joint and velocity limits) go to the
back-end as variable bounds; a task of weight 0 is left out.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..exceptions import InvalidInput
from ..stack import LevelRows
from .base import Outcome, SchemeConfig
from .qp import solve_qp


def solve_weighted(
    levels: Sequence[LevelRows], nv: int, solver: str, config: SchemeConfig
) -> tuple[NDArray[np.float64], Outcome]:
    """Solve the single weighted QP; on failure return ``q̇ = 0`` and say so per level.

    Rows that bound each joint velocity (``Rows.box``) go to the back-end as variable bounds.
    """
    P = np.eye(nv) * config.weighted_regularization
    q = np.zeros(nv)
    lb = ub = None
    C_parts, l_parts, u_parts = [], [], []
    weights = config.level_weights
    if weights is not None and len(weights) < len(levels):
        raise InvalidInput(
            f"level_weights: expected one weight per level ({len(levels)}), got {len(weights)}"
        )
    for level in levels:
        c = weights[level.index] if weights is not None else 1e-3**level.index
        for task, part in zip(level.tasks, level.parts, strict=True):
            if task.weight == 0.0:  # weight 0: the task is off, as in the other schemes
                continue
            if part.box:
                lb = part.lower if lb is None else np.maximum(lb, part.lower)
                ub = part.upper if ub is None else np.minimum(ub, part.upper)
                continue
            eq = None if not task.inequality else part.lower == part.upper
            if eq is None or eq.all():  # an equality task's rows are all equalities
                A, b, w = part.A, part.lower, part.weight
            else:
                C_parts.append(part.A[~eq])
                l_parts.append(part.lower[~eq])
                u_parts.append(part.upper[~eq])
                A, b, w = part.A[eq], part.lower[eq], part.weight[eq]
            Aw = A.T * (w if c == 1.0 else c * w)
            P += Aw @ A
            q -= Aw @ b
    if len(C_parts) == 1:
        C, lower, upper = C_parts[0], l_parts[0], u_parts[0]
    elif C_parts:
        C, lower, upper = np.vstack(C_parts), np.concatenate(l_parts), np.concatenate(u_parts)
    else:
        C, lower, upper = np.zeros((0, nv)), np.zeros(0), np.zeros(0)
    x, raw = solve_qp(P, q, C, lower, upper, solver, config.solver_options, lb, ub)
    if x is None:
        return np.zeros(nv), Outcome(raw, {lv.index: "solver_failed" for lv in levels})
    return x, Outcome(raw)
