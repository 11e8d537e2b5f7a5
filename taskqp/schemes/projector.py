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
``Pᵢ``, ``Uᵢ``, ``Σᵢ`` and ``Vᵢ`` depend on the rows only, not on ``q̇`` or the damping: a
pass of :func:`recursion` takes the SVDs level by level, then ``g(Σᵢ)`` of every level at
once, then ``q̇ᵢ``.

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
reached, this is the recursion above. The bounds are checked at every level's ``q̇ᵢ`` of a
pass together; the first level at which a row in force (of that level or above) is past
one goes on from its step in the pass, step 1 with no row held, to steps 2–4, and a new
pass runs from the ``(q̇, P)`` it keeps for the levels below.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import accumulate

import numpy as np
from numpy.typing import NDArray

from ..stack import LevelRows, stack_rows
from ..task import Rows
from .base import Outcome, SchemeConfig, variable_damping

_F64 = NDArray[np.float64]


@dataclass(frozen=True)
class DampedInverse:
    """The damped inverse's settings: those of a :class:`SchemeConfig` (checked there).

    Attributes:
        config: ``rank_tol`` (singular values ``σ ≤ rank_tol · max(1, σ_max)`` count as
            zero), ``damping`` (the uniform damping ``μ``), and the variable damping's
            ``singular_threshold`` ``ε`` and ``singular_damping`` ``λ_max``.
    """

    config: SchemeConfig

    @classmethod
    def of(cls, config: SchemeConfig) -> DampedInverse:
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


def kept_svd(M: _F64, settings: DampedInverse) -> tuple[_F64, _F64, _F64]:
    """``(U, Σ, Vᵀ)`` of ``M = U Σ Vᵀ`` over its kept singular values (rank tolerance).

    ``V Vᵀ`` is the projector on the row space of ``M``.
    """
    U, s, Vt = np.linalg.svd(M, full_matrices=False)
    rank = np.count_nonzero(s > settings.rank_tol * max(1.0, s[0]))
    return U[:, :rank], s[:rank], Vt[:rank]


def damped_svd(M: _F64, settings: DampedInverse) -> tuple[_F64, _F64, _F64]:
    """``(U, g, Vᵀ)`` of ``M = U Σ Vᵀ`` over its kept singular values, ``g = g(Σ)``.

    ``Vᵀᵀ diag(g) Uᵀ`` is the damped inverse ``M^#`` and ``V Vᵀ`` the projector on the
    row space of ``M`` (rank by the rank tolerance).
    """
    U, s, Vt = kept_svd(M, settings)
    return U, settings.gains(s), Vt


def pseudo_inverse(M: _F64, settings: DampedInverse) -> _F64:
    """The damped inverse ``M^# = V diag(g(σ)) Uᵀ`` (Moore–Penrose where ``σ ≥ ε``, μ = 0)."""
    if M.shape[0] == 0:
        return np.zeros((M.shape[1], 0))
    U, g, Vt = damped_svd(M, settings)
    return (Vt.T * g) @ U.T


def recursion(
    qdot: _F64, P: _F64, levels: Sequence[tuple[_F64, _F64]], settings: DampedInverse
) -> tuple[list[_F64], list[_F64]]:
    """The recursion over levels ``(Jᵢ, ėᵢ*)`` from ``(q̇, P)``: each level's ``q̇ᵢ`` and ``Pᵢ``.

    ``Pᵢ`` and ``Vᵢ`` depend on the rows only: the projectors come first, one SVD of
    ``Jᵢ Pᵢ₋₁`` per level, then the gains ``g(Σᵢ)`` of every level at once, then ``q̇ᵢ``.
    """
    factors, projectors = [], []
    for J, _target in levels:
        if J.shape[0]:
            U, s, Vt = kept_svd(J @ P, settings)
            P = P - Vt.T @ Vt
        else:
            U, s, Vt = np.zeros((0, 0)), np.zeros(0), np.zeros((0, P.shape[0]))
        factors.append((U, s, Vt))
        projectors.append(P)
    gains = settings.gains(np.concatenate([s for _U, s, _Vt in factors]))
    velocities, end = [], 0
    for (J, target), (U, s, Vt) in zip(levels, factors, strict=True):
        g, end = gains[end : end + s.size], end + s.size
        if s.size:
            qdot = qdot + Vt.T @ (g * (U.T @ (target - J @ qdot)))
        velocities.append(qdot)
    return velocities, projectors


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
        scale = root[self.rows]
        self.A = stacked.A[self.rows] * scale[:, None]
        self.lower = stacked.lower[self.rows] * scale
        self.upper = stacked.upper[self.rows] * scale
        self.saturated = np.zeros(self.rows.size, dtype=bool)
        self._sizes, self._levels = sizes, levels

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

        ``value`` is ``(r,)``, or ``(k, r)``: the rows at ``k`` velocities.
        """
        return np.maximum(self.lower - value, value - self.upper)

    def first_past(self, values: _F64, forces: NDArray[np.intp], tol: float) -> int | None:
        """The first of ``k`` levels with a row in force past a bound, if any.

        Args:
            values: ``(k, r)`` the rows at each level's ``q̇``.
            forces: ``(k,)`` how many rows bound each level (the first).
            tol: How far past a bound a row still counts as within it.
        """
        in_force = np.arange(self.size) < forces[:, None]
        past = (in_force & (self.excess(values) > tol)).any(axis=1)
        return int(np.argmax(past)) if past.any() else None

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
        starts = dict(zip(self._levels, np.cumsum([0, *self._sizes[:-1]]).tolist(), strict=True))
        levels = self.level[rows].tolist()
        index = [r - starts[lv] for r, lv in zip(self.rows[rows].tolist(), levels, strict=True)]
        return Saturation(tuple(zip(levels, index, strict=True)), scale)


Step = tuple[_F64, _F64, _F64]  # (q̇, P, A q̇ of the bounded rows)


def saturated_step(
    qdot: _F64,
    P: _F64,
    value: _F64,
    rows: tuple[_F64, _F64],
    plain: Step,
    bounds: BoundRows,
    force: int,
    settings: DampedInverse,
    tol: float,
) -> tuple[Step, float, list[int]]:
    """One level's step under the bounds of its level and those above (steps 1–3 above).

    It starts from the level's plain step, one that reaches a bound, and takes step 1
    again for each row it holds.

    Args:
        qdot: ``q̇`` of the levels above.
        P: Their null-space projector.
        value: The bounded rows at ``q̇``.
        rows: The level's equality rows and targets, weighted.
        plain: The level's step with no row held (step 1), which reaches a bound.
        bounds: The stack's bounded rows.
        force: How many of them bound this level (those of this level and above: the first).
        settings: The damped inverse's settings.
        tol: How far past a bound a row still counts as within it.

    Returns:
        The step ``(q̇', P', A q̇')``, the fraction ``s`` of it to keep, and the rows
        saturated for it, in order.
    """

    def step(held: dict[int, float]) -> Step:
        velocities, projectors = recursion(qdot, P, [*bounds.blocks(held), rows], settings)
        return velocities[-1], projectors[-1], bounds.A @ velocities[-1]

    held: dict[int, float] = {}
    result = plain
    in_force = np.arange(bounds.size) < force
    free = in_force & ~bounds.saturated  # rows that may be held at this level
    past_before = in_force & (bounds.excess(value) > tol)
    best: tuple[float, Step, list[int]] | None = None
    while True:
        excess = bounds.excess(result[2])
        past_after = excess > tol
        still_past = free & past_before & past_after
        if still_past.any():  # held at its bound first: no shorter step meets it
            k = bounds.farthest_past(excess, still_past)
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

    The recursion runs over every level left at once; the bounds are checked at each
    level's ``q̇`` together, and the first level that reaches one is solved again by
    :func:`saturated_step`, the recursion going on below it.

    Raises:
        InvalidGain: A damping setting or ``feasibility_tol`` of ``config`` is out of range.
    """
    settings = DampedInverse.of(config)
    tol = config.feasibility_tol
    stacked = stack_rows(levels, nv)
    root = np.sqrt(stacked.weight)
    equal = stacked.is_equality
    # the equality rows and targets of every level, weighted; level i's are those from
    # ends[i] to ends[i + 1], ends[i] the count of equality rows before its first row
    A = stacked.A[equal] * root[equal, None]
    target = stacked.lower[equal] * root[equal]
    sizes = [lv.size for lv in levels]
    ends = np.searchsorted(np.flatnonzero(equal), [0, *accumulate(sizes)]).tolist()
    bounds = BoundRows(stacked, root, sizes, [lv.index for lv in levels])
    solved = [i for i, size in enumerate(sizes) if size]  # the levels with rows
    rows = [(A[ends[i] : ends[i + 1]], target[ends[i] : ends[i + 1]]) for i in solved]
    # how many bounded rows bound each of them: those of its level and above
    forces = np.searchsorted(bounds.level, [levels[i].index for i in solved], side="right")
    qdot, P = np.zeros(nv), np.eye(nv)
    value = np.zeros(bounds.size)  # the bounded rows at q̇
    records: dict[int, Saturation] = {}
    first = 0
    while first < len(solved):
        velocities, projectors = recursion(qdot, P, rows[first:], settings)
        values = np.array(velocities) @ bounds.A.T
        reached = bounds.first_past(values, forces[first:], tol)
        if reached is None:  # no bound reached: the plain recursion
            qdot = velocities[-1]
            break
        if reached:  # the levels above it take their plain steps
            qdot, P, value = velocities[reached - 1], projectors[reached - 1], values[reached - 1]
        k = first + reached
        plain = velocities[reached], projectors[reached], values[reached]
        (new_qdot, P, after), scale, held = saturated_step(
            qdot, P, value, rows[k], plain, bounds, int(forces[k]), settings, tol
        )
        if scale < 1.0 or held:
            records[levels[solved[k]].index] = bounds.saturation(held, scale)
            bounds.saturated[held] = True
            qdot = qdot + scale * (new_qdot - qdot)
            value = value + scale * (after - value)
        else:
            qdot, value = new_qdot, after
        first = k + 1
    return qdot, Outcome(raw=records or None, stacked=stacked)
