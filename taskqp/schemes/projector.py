"""Null-space projector recursion (paper eq. 10–13, corrected; Siciliano & Slotine 1991).

::

    q̇₁ = J₁⁺ ė₁*,                              P₁ = I − J₁⁺ J₁
    q̇ᵢ = q̇ᵢ₋₁ + (Jᵢ Pᵢ₋₁)⁺ (ėᵢ* − Jᵢ q̇ᵢ₋₁),    Pᵢ = Pᵢ₋₁ − (Jᵢ Pᵢ₋₁)⁺ (Jᵢ Pᵢ₋₁)

The pseudo-inverse drops singular values below the rank tolerance; with a damping
``μ > 0`` it is the damped least-squares inverse ``σ / (σ² + μ²)``. Equality tasks only.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..exceptions import InequalityNotSupported
from ..stack import LevelRows
from .base import Outcome, SchemeConfig


def pseudo_inverse(
    M: NDArray[np.float64], rank_tol: float, damping: float = 0.0
) -> NDArray[np.float64]:
    """Moore–Penrose (or damped) pseudo-inverse with the schemes' rank rule."""
    if M.shape[0] == 0:
        return np.zeros((M.shape[1], 0))
    U, s, Vt = np.linalg.svd(M, full_matrices=False)
    keep = s > rank_tol * max(1.0, float(s[0]))
    inv = np.where(keep, s / (s**2 + damping**2) if damping > 0 else 1.0 / np.where(keep, s, 1), 0)
    return (Vt.T * inv) @ U.T


def check_equality_only(levels: Sequence[LevelRows]) -> None:
    """Raise :class:`InequalityNotSupported` if any enabled row is an inequality."""
    for level in levels:
        for task, rows in zip(level.tasks, level.slices, strict=True):
            if task.inequality or not np.all(level.rows.is_equality[rows]):
                raise InequalityNotSupported("projector", task.name, level.index)


def solve_projector(
    levels: Sequence[LevelRows], nv: int, config: SchemeConfig
) -> tuple[NDArray[np.float64], Outcome]:
    """Run the recursion over the levels, highest priority first."""
    check_equality_only(levels)
    qdot = np.zeros(nv)
    P = np.eye(nv)
    for level in levels:
        rows = level.rows
        if rows.size:
            sw = np.sqrt(rows.weight)
            J = rows.A * sw[:, None]
            target = rows.lower * sw
            JP = J @ P
            JP_pinv = pseudo_inverse(JP, config.rank_tol, config.damping)
            qdot = qdot + JP_pinv @ (target - J @ qdot)
            P = P - JP_pinv @ JP
    return qdot, Outcome()
