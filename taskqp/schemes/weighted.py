"""Weighted scheme: one QP, the levels' equality rows as weighted costs (as pink, mink, placo).

::

    min ½ Σ_k c_k Σ_i w_i (a_i q̇ − b_i)² + ½ε‖q̇‖²   s.t.  every inequality row, hard,

with level weights ``c_k`` (default ``1e-3**k``) and task weights ``w_i``. Priorities hold
only approximately: a lower level trades against a higher one in proportion to ``c_k``.
Rows on single velocities (``Rows.columns``: joint and velocity limits, on a floating base
too, a posture of Euclidean joints) go to the back-end as variable bounds (inequalities) or
onto the diagonal of the cost (equalities); a task of weight 0 is left out.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..exceptions import InvalidInput
from ..stack import LevelRows
from ..task import Rows
from .base import LevelStatus, Outcome, SchemeConfig, least_squares_cost
from .qp import QP, solve_qp

_NO_BOUNDS = np.zeros(0)


_REGULARIZATION: dict[tuple[int, float], NDArray[np.float64]] = {}


def _regularization(nv: int, epsilon: float) -> NDArray[np.float64]:
    """``ε I`` (read-only: copied before use), made once per size and ε."""
    P = _REGULARIZATION.get((nv, epsilon))
    if P is None:
        P = np.eye(nv) * epsilon
        P.setflags(write=False)
        _REGULARIZATION[(nv, epsilon)] = P
    return P


def variable_bounds(
    parts: Sequence[Rows], nv: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(lb, ub)``, ``(nv,)`` each: the tightest bounds the unit rows put on each velocity.

    ``lb[j] = max{lowerᵢ : columnsᵢ = j}`` and ``ub[j] = min{upperᵢ : columnsᵢ = j}`` over
    the rows of every part, ``∓inf`` where no row bounds ``q̇[j]``. Each part's bounds are
    first spread over all ``nv`` velocities (a part whose columns are every velocity in
    order, a fixed-base arm's limits, is so already), then met elementwise.
    """
    lb: NDArray[np.float64] | None = None
    ub: NDArray[np.float64] | None = None
    for part in parts:
        lower, upper = part.lower, part.upper
        if not part.box:
            lower, upper = np.full(nv, -np.inf), np.full(nv, np.inf)
            lower[part.columns] = part.lower
            upper[part.columns] = part.upper
        lb = lower if lb is None else np.maximum(lb, lower)
        ub = upper if ub is None else np.minimum(ub, upper)
    if lb is None or ub is None:
        raise InvalidInput("variable_bounds: expected at least one part of unit rows, got none")
    return lb, ub


def solve_weighted(
    levels: Sequence[LevelRows], nv: int, solver: str, config: SchemeConfig
) -> tuple[NDArray[np.float64], Outcome]:
    """Solve the single weighted QP; on failure return ``q̇ = 0`` and say so per level.

    The cost is assembled in one product ``Aᵀ W A`` over every non-identity equality row.
    """
    weights = config.level_weights
    if weights is not None and len(weights) < len(levels):
        raise InvalidInput(
            f"level_weights: expected one weight per level ({len(levels)}), got {len(weights)}"
        )
    P = _regularization(nv, config.weighted_regularization).copy()
    diagonal = P.ravel()[:: nv + 1]  # a view of P's diagonal (P is a new C-ordered array)
    q = np.zeros(nv)
    bound_parts: list[Rows] = []
    A_parts, b_parts, w_parts = [], [], []
    C_parts, l_parts, u_parts = [], [], []
    for level in levels:
        c = weights[level.index] if weights is not None else 1e-3**level.index
        for task, part in zip(level.tasks, level.parts, strict=True):  # weight > 0 each
            A, b, w = part.A, part.lower, part.weight
            columns = part.columns
            if task.inequality:
                if columns is not None:  # rows on single velocities: variable bounds
                    bound_parts.append(part)
                    continue
                eq = part.lower == part.upper
                if not eq.any():  # inequality rows only: the constraints as they are
                    C_parts.append(A)
                    l_parts.append(part.lower)
                    u_parts.append(part.upper)
                    continue
                if not eq.all():  # its equality rows are costs like a task's
                    C_parts.append(A[~eq])
                    l_parts.append(part.lower[~eq])
                    u_parts.append(part.upper[~eq])
                A, b, w = A[eq], b[eq], w[eq]
            elif columns is not None:  # unit rows: ½ c w ‖q̇[columns] − b‖² lies on the diagonal
                cw = w if c == 1.0 else c * w
                diagonal[columns] += cw
                q[columns] -= cw * b
                continue
            A_parts.append(A)
            b_parts.append(b)
            w_parts.append(w if c == 1.0 else c * w)
    if A_parts:
        if len(A_parts) == 1:
            A, b, w = A_parts[0], b_parts[0], w_parts[0]
        else:
            A, b, w = np.concatenate(A_parts), np.concatenate(b_parts), np.concatenate(w_parts)
        H, g = least_squares_cost(A, b, w)
        P += H
        q += g
    if len(C_parts) == 1:
        C, lower, upper = C_parts[0], l_parts[0], u_parts[0]
    elif C_parts:
        C, lower, upper = np.concatenate(C_parts), np.concatenate(l_parts), np.concatenate(u_parts)
    else:
        C, lower, upper = np.zeros((0, nv)), _NO_BOUNDS, _NO_BOUNDS
    lb, ub = variable_bounds(bound_parts, nv) if bound_parts else (None, None)
    solution = solve_qp(QP(P, q, C, lower, upper, lb, ub), solver, config.solver_options)
    if solution.x is None:
        failed = {lv.index: LevelStatus.SOLVER_FAILED for lv in levels}
        return np.zeros(nv), Outcome(solution.status, failed)
    return solution.x, Outcome(solution.status)
