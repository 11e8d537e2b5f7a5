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
``Vᵢ`` spans rows of ``Jᵢ Pᵢ₋₁``, so ``Pᵢ₋₁ Vᵢ = Vᵢ``; the recursion takes ``Pᵢ₋₁ Vᵢ`` all
the same. In floating point the SVD's ``Vᵢ`` of a row nearly dependent on the levels above
(a small kept ``σ``) strays out of their null space by about ``ε_machine / σ``; multiplied
by ``Pᵢ₋₁`` it is brought back, and a higher level's equality row stays met to rounding
instead of to that stray times the gains of the levels below (2e-6 m/s on a mobile base's
sideways speed, ``tests/test_projector.py``).
``Vᵢ Vᵢᵀ = (Jᵢ Pᵢ₋₁)⁺ (Jᵢ Pᵢ₋₁)``: ``Pᵢ`` is the exact projector on the null space of
levels ``1…i`` whether or not they are damped, so a level never disturbs a higher one.
``Pᵢ``, ``Uᵢ``, ``Σᵢ`` and ``Vᵢ`` depend on the rows only, not on ``q̇`` or the damping.
:func:`recursion` runs these lines level by level.

**Compiled** (:func:`compiled_solve_rows`, the default). :func:`solve_rows` is the code of
record: this module's lines, in NumPy. The scheme runs them compiled in one call,
``taskqp._kernels.projector_solve``, each part a kernel that reads as it does here
(``projector_rows`` for :func:`split_rows`, ``projector_recursion``,
``projector_first_past``, ``projector_saturated_step``). The tests hold the two to each
other (``q̇`` to 1e-12 on 1000 random stacks); ``benchmarks/projector_kernels.py`` times
them side by side.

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
3. otherwise finds ``s``, the fraction of the step at which the first row reaches the
   bound it would pass (1 if none does; 0 for a row already past it, within the
   tolerance): SNS's task scaling factor. The step of largest ``s`` so far is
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

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .._compiled import plain as c_ordered
from .._compiled import projector_solve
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
    qdot: _F64, P: _F64, A: _F64, target: _F64, ends: NDArray[np.intp], settings: DampedInverse
) -> tuple[_F64, _F64]:
    """The recursion over levels ``(Jᵢ, ėᵢ*)`` from ``(q̇, P)``: each level's ``q̇ᵢ`` and ``Pᵢ``.

    Level ``i``'s rows ``Jᵢ`` and targets ``ėᵢ*`` are ``A[ends[i]:ends[i + 1]]`` and
    ``target[ends[i]:ends[i + 1]]`` (a level may have none). Each level takes one SVD of
    ``Jᵢ Pᵢ₋₁``. The scheme runs it compiled (``taskqp._kernels.projector_recursion``).

    Returns:
        ``(k, nv)`` each level's ``q̇ᵢ`` and ``(k, nv, nv)`` each level's ``Pᵢ``.
    """
    velocities, projectors = [], []
    for start, end in pairwise(ends):
        J = A[start:end]
        if J.shape[0]:
            U, s, Vt = kept_svd(J @ P, settings)
            Vt = Vt @ P  # within the levels above's null space (see the module's docstring)
            P = P - Vt.T @ Vt
            qdot = qdot + Vt.T @ (settings.gains(s) * (U.T @ (target[start:end] - J @ qdot)))
        velocities.append(qdot)
        projectors.append(P)
    return np.array(velocities).reshape(-1, qdot.size), np.array(projectors)


class SplitRows(NamedTuple):
    """A stack's rows as the projector takes them, each row and its bounds scaled by ``√weight``.

    ``L`` levels; level ``j``'s equality rows are ``A[equal_ends[j]:equal_ends[j + 1]]`` and
    its bounded rows ``bound_A[bound_ends[j]:bound_ends[j + 1]]``.

    Attributes:
        A: ``(e, nv)`` the equality rows (``lower = upper``), in level order.
        target: ``(e,)`` their targets.
        equal_ends: ``(L + 1,)`` how many equality rows come before each level (and all).
        rows: ``(r,)`` the indices, in the stacked rows, of the bounded rows: the inequality
            rows with a finite bound and a weight > 0.
        bound_A: ``(r, nv)`` those rows.
        lower: ``(r,)`` their lower bounds.
        upper: ``(r,)`` their upper bounds.
        bound_ends: ``(L + 1,)`` how many bounded rows come before each level (and all).
        bound_level: ``(r,)`` the level of each bounded row (``0 … L − 1``).
        bound_index: ``(r,)`` its index in its level's rows.
    """

    A: _F64
    target: _F64
    equal_ends: NDArray[np.intp]
    rows: NDArray[np.intp]
    bound_A: _F64
    lower: _F64
    upper: _F64
    bound_ends: NDArray[np.intp]
    bound_level: NDArray[np.intp]
    bound_index: NDArray[np.intp]


def split_rows(stacked: Rows, sizes: NDArray[np.intp]) -> SplitRows:
    """The equality and the bounded rows of a stack's stacked rows (``sizes``: per level)."""
    root = np.sqrt(stacked.weight)
    equal = stacked.is_equality
    finite = np.isfinite(stacked.lower) | np.isfinite(stacked.upper)
    bounded = ~equal & finite & (stacked.weight > 0)
    offsets = np.concatenate([[0], np.cumsum(sizes)])  # each level's first row, and the end
    level = np.repeat(np.arange(sizes.size), sizes)  # of each row
    rows = np.flatnonzero(bounded)
    return SplitRows(
        A=stacked.A[equal] * root[equal, None],
        target=stacked.lower[equal] * root[equal],
        equal_ends=np.concatenate([[0], np.cumsum(equal)])[offsets],
        rows=rows,
        bound_A=stacked.A[rows] * root[rows, None],
        lower=stacked.lower[rows] * root[rows],
        upper=stacked.upper[rows] * root[rows],
        bound_ends=np.concatenate([[0], np.cumsum(bounded)])[offsets],
        bound_level=level[rows],
        bound_index=rows - offsets[level[rows]],
    )


def first_past(
    values: _F64, lower: _F64, upper: _F64, forces: NDArray[np.intp], tol: float
) -> int | None:
    """The first of ``k`` levels with a row in force past a bound, if any.

    Args:
        values: ``(k, r)`` the bounded rows at each level's ``q̇``.
        lower: ``(r,)`` their lower bounds.
        upper: ``(r,)`` their upper bounds.
        forces: ``(k,)`` how many rows bound each level (the first ones: row ``r`` is in
            force at level ``i`` if ``r < forces[i]``).
        tol: How far past a bound a row still counts as within it.
    """
    in_force = np.arange(lower.size) < forces[:, None]
    past = (in_force & (np.maximum(lower - values, values - upper) > tol)).any(axis=1)
    return int(np.argmax(past)) if past.any() else None


Step = tuple[_F64, _F64, _F64]  # (q̇, P, A q̇ of the bounded rows)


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
    """The bounded rows of a stack (:class:`SplitRows`), in level order, and their state.

    Attributes:
        A: ``(r, nv)`` the rows, scaled by ``√weight``.
        lower: ``(r,)`` their lower bounds, scaled.
        upper: ``(r,)`` their upper bounds, scaled.
        level: ``(r,)`` the level of each row, as a position in the levels solved.
        saturated: ``(r,)`` whether each row was saturated at a level solved so far: the
            levels below act in its null space.
    """

    def __init__(self, split: SplitRows, levels: Sequence[int]):
        """The bounded rows of ``split``, whose levels have the indices ``levels``."""
        self.A = split.bound_A
        self.lower, self.upper = split.lower, split.upper
        self.level = split.bound_level
        self.saturated = np.zeros(self.lower.size, dtype=bool)
        self._index, self._levels = split.bound_index, levels

    @property
    def size(self) -> int:
        """Number of rows."""
        return int(self.lower.size)

    def held_rows(self, held: dict[int, float]) -> tuple[_F64, _F64, NDArray[np.intp]]:
        """Held rows ``{row: bound}`` as levels of the recursion: ``(A, b, ends)``.

        One level per level the rows belong to, highest first, each ``a q̇ = b`` in the
        order held: level ``i`` is ``A[ends[i]:ends[i + 1]]``.
        """
        rows = np.array(list(held), dtype=np.intp)
        bounds = np.array(list(held.values()))
        order = np.argsort(self.level[rows], kind="stable")
        rows, bounds = rows[order], bounds[order]
        breaks = np.flatnonzero(np.diff(self.level[rows])) + 1
        return self.A[rows], bounds, np.concatenate([[0], breaks, [rows.size]])

    def excess(self, value: _F64) -> _F64:
        """How far each row is past its bounds at ``A q̇ = value`` (negative: within them).

        ``value`` is ``(r,)``, or ``(k, r)``: the rows at ``k`` velocities.
        """
        return np.maximum(self.lower - value, value - self.upper)

    def farthest_past(self, excess: _F64, candidates: NDArray[np.bool_]) -> int:
        """Among ``candidates``, the row farthest past a bound, of the highest level."""
        highest = self.level[candidates].min()
        return int(np.argmax(np.where(candidates & (self.level == highest), excess, -np.inf)))

    def nearest_bound(self, k: int, value: _F64) -> float:
        """The bound of row ``k`` that ``value`` is past (its lower one if below it)."""
        return float(self.lower[k] if value[k] < self.lower[k] else self.upper[k])

    def crossings(self, before: _F64, after: _F64, crossing: NDArray[np.bool_]) -> _F64:
        """Per row, the fraction of a step at which it reaches the bound it goes past.

        ``crossing``: the rows within their bounds (to the tolerance) before the step and
        past them after it; ``inf`` for the others. A row the tolerance lets stand just past
        its bound stops where it stands (fraction 0). The step stops at the bound itself,
        not at the tolerance's edge, which rounding would cross.
        """
        change = after - before
        over = crossing & (after > self.upper)
        under = crossing & (after < self.lower)
        fraction = np.full(self.size, np.inf)
        fraction[over] = (np.maximum(self.upper, before) - before)[over] / change[over]
        fraction[under] = (np.minimum(self.lower, before) - before)[under] / change[under]
        return fraction

    def saturation(self, rows: Sequence[int], scale: float) -> Saturation:
        """The record of a level at which ``rows`` were saturated."""
        levels = [self._levels[p] for p in self.level[rows].tolist()]
        index = self._index[rows].tolist()
        return Saturation(tuple(zip(levels, index, strict=True)), scale)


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
    J, target = rows

    def step(held: dict[int, float]) -> Step:
        A, b, ends = bounds.held_rows(held)
        A, b = np.vstack([A, J]), np.concatenate([b, target])
        velocities, projectors = recursion(qdot, P, A, b, np.append(ends, b.size), settings)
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
            fraction = bounds.crossings(value, result[2], in_force & ~past_before & past_after)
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


def solve_rows(
    stacked: Rows,
    sizes: NDArray[np.intp],
    indices: Sequence[int],
    settings: DampedInverse,
    tol: float,
) -> tuple[_F64, dict[int, Saturation]]:
    """The projector's ``q̇`` from a stack's rows, highest level first (the code of record).

    The recursion runs over every level left at once; the bounds are checked at each
    level's ``q̇`` together, and the first level that reaches one is solved again by
    :func:`saturated_step`, the recursion going on below it.

    Args:
        stacked: The rows of every level, stacked.
        sizes: Each level's number of rows (each > 0).
        indices: Each level's index.
        settings: The damped inverse's settings.
        tol: How far past a bound a row still counts as within it.

    Returns:
        ``q̇`` and the record of each level that saturated rows or scaled its step.
    """
    split = split_rows(stacked, sizes)
    bounds = BoundRows(split, indices)
    starts = split.equal_ends  # level k's equality rows: from starts[k] to starts[k + 1]
    forces = split.bound_ends[1:]  # how many bounded rows bound each level: its and above
    A, target = split.A, split.target
    qdot, P = np.zeros(A.shape[1]), np.eye(A.shape[1])
    value = np.zeros(bounds.size)  # the bounded rows at q̇
    records: dict[int, Saturation] = {}
    first = 0
    while first < sizes.size:
        velocities, projectors = recursion(qdot, P, A, target, starts[first:], settings)
        values = velocities @ bounds.A.T
        reached = first_past(values, bounds.lower, bounds.upper, forces[first:], tol)
        if reached is None:  # no bound reached: the plain recursion
            qdot = velocities[-1]
            break
        if reached:  # the levels above it take their plain steps
            qdot, P, value = velocities[reached - 1], projectors[reached - 1], values[reached - 1]
        k = first + reached
        plain = velocities[reached], projectors[reached], values[reached]
        rows = A[starts[k] : starts[k + 1]], target[starts[k] : starts[k + 1]]
        (new_qdot, P, after), scale, held = saturated_step(
            qdot, P, value, rows, plain, bounds, int(forces[k]), settings, tol
        )
        if scale < 1.0 or held:
            records[indices[k]] = bounds.saturation(held, scale)
            bounds.saturated[held] = True
            qdot = qdot + scale * (new_qdot - qdot)
            value = value + scale * (after - value)
        else:
            qdot, value = new_qdot, after
        first = k + 1
    return qdot, records


def compiled_solve_rows(
    stacked: Rows,
    sizes: NDArray[np.intp],
    indices: Sequence[int],
    settings: DampedInverse,
    tol: float,
) -> tuple[_F64, dict[int, Saturation]]:
    """:func:`solve_rows` as one compiled call (:func:`taskqp._kernels.projector_solve`).

    The same lines, each of its parts (:func:`split_rows`, :func:`recursion`,
    :func:`first_past`, :func:`saturated_step`) compiled: :func:`solve_rows` makes dozens
    of small NumPy calls per step, each a few µs, and takes 3.6× the native HQP's solve on
    the paper stack, this one call 0.81× (``benchmarks/projector_kernels.py``). The tests
    hold the two to each other.
    """
    c = settings.config
    qdot, scales, held_at, held_place, level, index = projector_solve(
        c_ordered(stacked.A),
        c_ordered(stacked.lower),
        c_ordered(stacked.upper),
        c_ordered(stacked.weight),
        sizes,
        c.rank_tol,
        c.damping,
        c.singular_threshold,
        c.singular_damping,
        tol,
    )
    records: dict[int, Saturation] = {}
    for k, scale in enumerate(scales.tolist()):
        if math.isnan(scale):  # the level saturated nothing and kept its whole step
            continue
        held = np.flatnonzero(held_at == k)
        held = held[np.argsort(held_place[held])]
        rows = zip([indices[p] for p in level[held].tolist()], index[held].tolist(), strict=True)
        records[indices[k]] = Saturation(tuple(rows), scale)
    return qdot, records


RowsSolver = Callable[
    [Rows, NDArray[np.intp], Sequence[int], DampedInverse, float],
    tuple[_F64, dict[int, Saturation]],
]


def solve_projector(
    levels: Sequence[LevelRows],
    nv: int,
    config: SchemeConfig,
    solve: RowsSolver = compiled_solve_rows,
) -> tuple[NDArray[np.float64], Outcome]:
    """The projector's ``q̇`` for the levels, highest first, saturating the bounds it reaches.

    ``solve``: :func:`compiled_solve_rows` (the default) or :func:`solve_rows`, the same
    lines in NumPy.

    Raises:
        InvalidParameter: A damping setting or ``feasibility_tol`` of ``config`` is out of range.
    """
    settings = DampedInverse.of(config)
    stacked = stack_rows(levels, nv)
    levels = [lv for lv in levels if lv.size]  # a level without rows changes nothing
    if not levels:
        return np.zeros(nv), Outcome(raw=None, stacked=stacked)
    sizes = np.array([lv.size for lv in levels], dtype=np.intp)
    qdot, records = solve(
        stacked, sizes, [lv.index for lv in levels], settings, config.feasibility_tol
    )
    return qdot, Outcome(raw=records or None, stacked=stacked)
