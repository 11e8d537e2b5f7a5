r"""Null-space projector recursion: damped inverses, inequality rows saturated in the null space.

**Recursion** (paper eq. 10–13, corrected; Siciliano & Slotine 1991). With ``Jᵢ``, ``ėᵢ*``
the equality rows and targets of level ``i``, each row scaled by the square root of its
weight, and ``Jᵢ Pᵢ₋₁ = Uᵢ Σᵢ Vᵢᵀ`` its SVD over the singular values above the rank
tolerance (one SVD per level):

.. math::

    \dot q_0 = 0, \quad P_0 = I, \qquad
    \dot q_i = \dot q_{i-1} + V_i\, g(Σ_i)\, U_i^T (\dot e_i^* − J_i \dot q_{i-1}), \qquad
    P_i = P_{i-1} − V_i V_i^T

``Vᵢ g(Σᵢ) Uᵢᵀ`` is the damped inverse ``(Jᵢ Pᵢ₋₁)^#``; undamped it is ``(Jᵢ Pᵢ₋₁)⁺``.
``Vᵢ Vᵢᵀ = (Jᵢ Pᵢ₋₁)⁺ (Jᵢ Pᵢ₋₁)``: ``Pᵢ`` is the exact projector on the null space of
levels ``1…i`` whether or not they are damped, so a level never disturbs a higher one.

**Damping** (the variable damping factor of Chiaverini 1997, after Maciejewski & Klein
1988, applied to every singular value below the threshold ``ε``). Each kept ``σ`` is
inverted as

.. math::

    g(σ) = \frac{σ}{σ^2 + λ^2(σ)}, \qquad
    λ^2(σ) = μ^2 + λ_{max}^2 \max\!\left(0,\; 1 − (σ/ε)^2\right)

with ``μ`` the uniform damping (``SchemeConfig.damping``, 0 by default), ``ε``
(``singular_threshold``) and ``λ_max`` (``singular_damping``). With ``μ = 0``, ``g(σ) = 1/σ``
for ``σ ≥ ε``: a stack whose levels' singular values are all above ``ε`` is the
Moore–Penrose recursion. With the defaults ``λ_max = ε``, ``g(σ) = σ/ε²`` below ``ε``, so
``g ≤ 1/ε`` everywhere: each level adds at most ``‖ėᵢ* − Jᵢ q̇ᵢ₋₁‖ / ε`` to ``‖q̇‖``.

**Inequality rows** (saturation in the null space, SNS: Flacco, De Luca & Khatib 2012).
An inequality row ``l ≤ a q̇ ≤ u`` of level ``k`` (joint and velocity limits, collision
distances) bounds the solution of level ``k`` and of every level below; the recursion
itself sees equalities only. Each level ``k``, from ``(q̇, P)`` of the levels above and no
row held:

1. takes its step to ``(q̇', P')``: first the held rows at their bounds, ``a q̇ = b`` (one
   block per level they belong to, highest first), then its equality rows;
2. holds at its bound a row past it both at ``q̇`` and at ``q̇'`` (a joint or distance
   pushed back out, or a level's bound that the levels above already exceed), the one
   farthest past, of the highest level, and goes back to 1;
3. otherwise finds ``s``, the fraction of the step at which the first row leaves its
   bounds (1 if none does): SNS's task scaling factor. The step of largest ``s`` so far is
   kept. If ``s < 1``, the row reached first, SNS's most critical one, is *saturated*: held
   at that bound, and back to 1;
4. keeps ``q̇ + s (q̇' − q̇)`` and ``P'`` of the step kept.

Rows count as within their bounds to ``feasibility_tol``. A saturated joint is Flacco et
al.'s: its velocity is fixed at its bound, and the level is met as far as it can be with the
other joints, in the null space of the levels above; a collision distance is saturated the
same way. A row saturated at a level stays so for the levels below, which act in its null
space; each row is held at most once per level, so the loop ends. ``s < 1`` only where the
held rows cannot all be met (they conflict, with each other or with higher levels, or are
damped); the level's step then keeps its direction. A row within its bounds at ``q̇ = 0`` (a
velocity limit, say) is within them (to ``feasibility_tol``) after every level: with the
velocity limits in the stack, ``|q̇| ≤ v_max`` at any configuration. Where no bound is
reached, this is the recursion above.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..stack import LevelRows, stack_rows
from ..task import Rows
from .base import Outcome, SchemeConfig, variable_damping

_F64 = NDArray[np.float64]


@dataclass(frozen=True)
class Damping:
    """The damped inverse's settings: those of a :class:`SchemeConfig` (checked there).

    Attributes:
        config: ``rank_tol`` (singular values ``σ ≤ rank_tol · max(1, σ_max)`` count as
            zero), ``damping`` (the uniform damping ``μ``), and the variable damping's
            ``singular_threshold`` ``ε`` and ``singular_damping`` ``λ_max``.
    """

    config: SchemeConfig

    @classmethod
    def of(cls, config: SchemeConfig) -> Damping:
        """The settings of a :class:`SchemeConfig`."""
        return cls(config)

    @property
    def rank_tol(self) -> float:
        """The rank tolerance."""
        return self.config.rank_tol

    def gains(self, s: _F64) -> _F64:
        """``g(σ) = σ / (σ² + μ² + λ²(σ))`` of kept singular values ``s`` (all > 0).

        ``λ²(σ)`` is :func:`taskqp.schemes.base.variable_damping`, the HQP cascade's too.
        """
        lam2 = self.config.damping**2 + variable_damping(s, self.config)
        return s / (s * s + lam2)


def damped_svd(M: _F64, settings: Damping) -> tuple[_F64, _F64, _F64]:
    """``(U, g, Vᵀ)`` of ``M = U Σ Vᵀ`` over its kept singular values, ``g = g(Σ)``.

    ``Vᵀᵀ diag(g) Uᵀ`` is the damped inverse ``M^#`` and ``V Vᵀ`` the projector on the
    row space of ``M`` (rank by the rank tolerance).
    """
    U, s, Vt = np.linalg.svd(M, full_matrices=False)
    rank = int(np.count_nonzero(s > settings.rank_tol * max(1.0, float(s[0]))))
    return U[:, :rank], settings.gains(s[:rank]), Vt[:rank]


def pseudo_inverse(M: _F64, settings: Damping) -> _F64:
    """The damped inverse ``M^# = V diag(g(σ)) Uᵀ`` (Moore–Penrose where ``σ ≥ ε``, μ = 0)."""
    if M.shape[0] == 0:
        return np.zeros((M.shape[1], 0))
    U, g, Vt = damped_svd(M, settings)
    return (Vt.T * g) @ U.T


def level_step(qdot: _F64, P: _F64, J: _F64, target: _F64, settings: Damping) -> tuple[_F64, _F64]:
    """One step of the recursion: ``(q̇ᵢ, Pᵢ)`` from ``(q̇ᵢ₋₁, Pᵢ₋₁)`` and rows ``(Jᵢ, ėᵢ*)``."""
    if J.shape[0] == 0:
        return qdot, P
    U, g, Vt = damped_svd(J @ P, settings)
    return qdot + Vt.T @ (g * (U.T @ (target - J @ qdot))), P - Vt.T @ Vt


@dataclass(frozen=True)
class Saturation:
    """What the projector did at one level (its raw status).

    Attributes:
        rows: The rows saturated at this level, in order, each as ``(level, index)``: its
            own level and its index in that level's rows.
        scale: The fraction ``s ∈ [0, 1]`` of the level's step kept (1: all of it).
    """

    rows: tuple[tuple[int, int], ...]
    scale: float


class BoundRows:
    """The inequality rows of a stack with a finite bound and a weight > 0, in level order.

    Each row is scaled, with its bounds, by the square root of its weight.

    Attributes:
        rows: ``(r,)`` their indices in the stacked rows of every level.
        level: ``(r,)`` the level of each row.
        A: ``(r, nv)`` the rows.
        lower: ``(r,)`` their lower bounds.
        upper: ``(r,)`` their upper bounds.
        saturated: ``(r,)`` whether each row was saturated at a level solved so far: the
            levels below act in its null space.
    """

    def __init__(self, stacked: Rows, root: _F64, sizes: Sequence[int], levels: Sequence[int]):
        """Select the bounded rows of a stack.

        Args:
            stacked: Every level's rows, stacked in level order.
            root: ``√weight`` of each stacked row.
            sizes: Each level's number of rows.
            levels: Each level's index.
        """
        bounded = np.isfinite(stacked.lower) | np.isfinite(stacked.upper)
        self.rows = np.flatnonzero(~stacked.is_equality & bounded & (stacked.weight > 0))
        self.level = np.repeat(levels, sizes)[self.rows]
        self.A = stacked.A[self.rows] * root[self.rows, None]
        self.lower = stacked.lower[self.rows] * root[self.rows]
        self.upper = stacked.upper[self.rows] * root[self.rows]
        self.saturated = np.zeros(self.rows.size, dtype=bool)
        self._starts = dict(zip(levels, np.cumsum([0, *sizes[:-1]]).tolist(), strict=True))

    @property
    def size(self) -> int:
        """Number of rows."""
        return int(self.level.size)

    def blocks(self, held: dict[int, float]) -> list[tuple[_F64, _F64]]:
        """Held rows ``{row: bound}`` as ``(A, b)`` blocks, one per level, highest first."""
        rows = np.array(list(held), dtype=np.intp)
        bounds = np.array(list(held.values()))
        levels = self.level[rows]
        return [
            (self.A[rows[levels == lv]], bounds[levels == lv]) for lv in np.unique(levels).tolist()
        ]

    def excess(self, value: _F64) -> _F64:
        """How far each row is past its bounds at ``A q̇ = value`` (negative: within them).

        ``value`` may hold the first rows only.
        """
        n = value.shape[0]
        return np.maximum(self.lower[:n] - value, value - self.upper[:n])

    def farthest_past(self, excess: _F64, candidates: NDArray[np.bool_]) -> int:
        """Among ``candidates``, the row farthest past a bound, of the highest level."""
        highest = self.level[candidates].min()
        return int(np.argmax(np.where(candidates & (self.level == highest), excess, -np.inf)))

    def nearest_bound(self, k: int, value: _F64) -> float:
        """The bound of row ``k`` that ``value`` is past (its lower one if below it)."""
        return float(self.lower[k] if value[k] < self.lower[k] else self.upper[k])

    def crossings(self, before: _F64, after: _F64, crossing: NDArray[np.bool_], tol: float) -> _F64:
        """Per row, the fraction of a step where it leaves its bounds (± ``tol``).

        ``crossing``: the rows within them before the step and past them after it; ``inf``
        for the others.
        """
        change = after - before
        over = crossing & (after > self.upper)
        under = crossing & (after < self.lower)
        fraction = np.full(self.size, np.inf)
        fraction[over] = (self.upper + tol - before)[over] / change[over]
        fraction[under] = (self.lower - tol - before)[under] / change[under]
        return fraction

    def saturation(self, rows: Sequence[int], scale: float) -> Saturation:
        """The record of a level at which ``rows`` were saturated."""
        levels = self.level[rows].tolist()
        index = [
            r - self._starts[lv] for r, lv in zip(self.rows[rows].tolist(), levels, strict=True)
        ]
        return Saturation(tuple(zip(levels, index, strict=True)), scale)


Step = tuple[_F64, _F64, _F64]  # (q̇, P, A q̇ of the bounded rows)


def saturated_step(
    qdot: _F64,
    P: _F64,
    value: _F64,
    rows: tuple[_F64, _F64],
    bounds: BoundRows,
    force: int,
    settings: Damping,
    tol: float,
) -> tuple[Step, float, list[int]]:
    """One level's step under the bounds of its level and those above (steps 1–3 above).

    Args:
        qdot: ``q̇`` of the levels above.
        P: Their null-space projector.
        value: The bounded rows at ``q̇``.
        rows: The level's equality rows and targets, weighted.
        bounds: The stack's bounded rows.
        force: How many of them bound this level (those of this level and above: the first).
        settings: The damped inverse's settings.
        tol: How far past a bound a row still counts as within it.

    Returns:
        The step ``(q̇', P', A q̇')``, the fraction ``s`` of it to keep, and the rows
        saturated for it, in order.
    """

    def step(held: dict[int, float]) -> Step:
        after = qdot, P
        for block in bounds.blocks(held) if held else ():
            after = level_step(*after, *block, settings)
        after = level_step(*after, *rows, settings)
        return after[0], after[1], bounds.A @ after[0] if bounds.size else value

    held: dict[int, float] = {}
    result = step(held)
    if force == 0 or bounds.excess(result[2][:force]).max() <= tol:
        return result, 1.0, []  # no bound reached: the plain step
    in_force = np.arange(bounds.size) < force
    free = in_force & ~bounds.saturated  # rows that may be held at this level
    past_before = in_force & (bounds.excess(value) > tol)
    best: tuple[float, Step, list[int]] | None = None
    while True:
        past_after = bounds.excess(result[2]) > tol
        still_past = free & past_before & past_after
        if still_past.any():  # held at its bound first: no shorter step meets it
            k = bounds.farthest_past(bounds.excess(result[2]), still_past)
        else:
            fraction = bounds.crossings(value, result[2], in_force & ~past_before & past_after, tol)
            scale = min(1.0, float(fraction.min()))
            if best is None or scale > best[0]:
                best = scale, result, list(held)
            fraction[~free] = np.inf
            if scale >= 1.0 or not np.isfinite(fraction.min()):
                break
            k = int(np.argmin(fraction))  # the most critical row, the first the step reaches (SNS)
        held[k] = bounds.nearest_bound(k, result[2])
        free[k] = False
        result = step(held)
    return best[1], best[0], best[2]


def solve_projector(
    levels: Sequence[LevelRows], nv: int, config: SchemeConfig
) -> tuple[NDArray[np.float64], Outcome]:
    """Run the recursion over the levels, highest first, saturating the bounds it reaches.

    Raises:
        InvalidGain: A damping setting or ``feasibility_tol`` of ``config`` is out of range.
    """
    settings = Damping.of(config)
    tol = config.feasibility_tol
    stacked = stack_rows(levels, nv)
    root = np.sqrt(stacked.weight)
    equal = stacked.is_equality
    A = stacked.A * root[:, None]
    target = np.where(equal, stacked.lower, 0.0) * root
    sizes = [lv.size for lv in levels]
    # each level's count of inequality rows, from the running count over the stacked rows
    running = np.concatenate(([0], np.cumsum(~equal)))
    unequal = np.diff(running[np.cumsum([0, *sizes])]).tolist()
    bounds = BoundRows(stacked, root, sizes, [lv.index for lv in levels])
    forces = np.searchsorted(bounds.level, [lv.index for lv in levels], side="right").tolist()
    qdot, P = np.zeros(nv), np.eye(nv)
    value = np.zeros(bounds.size)  # the bounded rows at q̇
    records: dict[int, Saturation] = {}
    end = 0
    for level, size, force, inequalities in zip(levels, sizes, forces, unequal, strict=True):
        start, end = end, end + size
        if size == 0:
            continue
        equalities = (A[start:end], target[start:end])
        if inequalities:  # the level's equality rows only
            mask = equal[start:end]
            equalities = (equalities[0][mask], equalities[1][mask])
        (new_qdot, P, after), scale, held = saturated_step(
            qdot, P, value, equalities, bounds, force, settings, tol
        )
        if scale < 1.0 or held:
            records[level.index] = bounds.saturation(held, scale)
            bounds.saturated[held] = True
            qdot = qdot + scale * (new_qdot - qdot)
            value = value + scale * (after - value)
        else:
            qdot, value = new_qdot, after
    return qdot, Outcome(raw=records or None, stacked=stacked)
