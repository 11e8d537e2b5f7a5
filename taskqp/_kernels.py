"""Compiled arithmetic read at every control step (numba), each the twin of a numpy function.

A task's rows are a few dozen multiply-adds on a frame's pose and Jacobian; written with
numpy they cost one call per small product, which is more than the arithmetic
(docs/benchmarks.md, "One task contract"). Each kernel here is the compiled form of a numpy
function that stays the code of record, behind one seam:

| kernel | numpy function | seam |
|---|---|---|
| ``point_plane_rows`` | :func:`taskqp.tasks.point_to_plane.point_plane_rows` | its ``ROWS`` |
| ``gaze_rows`` | :func:`taskqp.tasks.gaze.gaze_rows` | its ``ROWS`` |
| ``projector_solve`` | :func:`taskqp.schemes.projector.solve_rows` | ``solve_projector(solve=)`` |

The tests compare each kernel with its numpy function; ``benchmarks/task_rows.py`` and
``benchmarks/projector_kernels.py`` time them side by side. ``daqp_rows`` and
``worst_violations`` (the native mode's row selection and each level's worst violation)
have their numpy forms in ``tests/test_kernels.py`` only.

``import taskqp`` does not import this module, and importing it imports numba and compiles
nothing. The package reaches each kernel through its handle in :mod:`taskqp._compiled`,
which compiles it (or loads it from the disk cache) for the arrays of
:func:`example_arguments` when the task or the stack that uses it is constructed (the
projector's by :func:`taskqp.schemes.prepare` or at its first solve), so that no control
step of a constructed stack pays for a compilation. The compiled code is cached on disk
(numba's ``cache=True``, next to this file or in the user's cache directory where it is
read-only; where neither is writable a kernel is compiled in each process that uses it
instead). Their callers hand them C-ordered float64 arrays only (the tasks' checked
attributes, :func:`taskqp._compiled.plain` for the stacked rows): other kinds would each
compile a variant of their own.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ._compiled import UNBOUNDED

_F64 = NDArray[np.float64]


def _jit(function: Callable[..., Any]) -> Any:
    """``njit`` with numba's disk cache, or without it where no cache directory is writable.

    numba refuses ``cache=True`` when neither the package's directory nor the user's cache
    directory can be written (a read-only install run by a user without a home, say); the
    kernels are then compiled in each process that makes them ready rather than not at all.
    """
    try:
        return njit(cache=True)(function)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return njit(function)


@_jit
def point_plane_rows(
    plane: NDArray[np.float64],
    T: NDArray[np.float64],
    points: NDArray[np.float64],
    J: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:  # pragma: no cover - compiled
    """``(δ, ∂δ/∂q)`` of points fixed in a frame to a world plane.

    Args:
        plane: ``(n, d)`` of the plane ``n·x + d = 0``, shape ``(4,)``.
        T: ``T_wf`` of the frame, 4×4.
        points: ``(k, 3)`` points in the frame.
        J: The frame's LOCAL Jacobian, ``(6, nv)``.

    With ``(n_F, δ₀) = (n, d)ᵀ T`` (the plane in the frame): ``δ_i = n_F·M_i + δ₀`` and row
    ``i`` of the Jacobian is ``[n_Fᵀ, (M_i × n_F)ᵀ] J``.
    """
    if plane.size != 4 or T.shape != (4, 4) or points.shape[1] != 3 or J.shape[0] != 6:
        raise ValueError("point_plane_rows: expected (4,), 4×4, (k, 3) and (6, nv) arrays")
    f = np.empty(4)
    for c in range(4):
        f[c] = plane[0] * T[0, c] + plane[1] * T[1, c] + plane[2] * T[2, c] + plane[3] * T[3, c]
    nx, ny, nz = f[0], f[1], f[2]
    k = points.shape[0]
    nv = J.shape[1]
    delta = np.empty(k)
    A = np.empty((k, nv))
    for i in range(k):
        mx, my, mz = points[i, 0], points[i, 1], points[i, 2]
        delta[i] = nx * mx + ny * my + nz * mz + f[3]
        l3, l4, l5 = my * nz - mz * ny, mz * nx - mx * nz, mx * ny - my * nx
        for j in range(nv):
            A[i, j] = (
                nx * J[0, j]
                + ny * J[1, j]
                + nz * J[2, j]
                + l3 * J[3, j]
                + l4 * J[4, j]
                + l5 * J[5, j]
            )
    return delta, A


@_jit
def gaze_rows(
    target: NDArray[np.float64],
    T: NDArray[np.float64],
    axis: NDArray[np.float64],
    J: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:  # pragma: no cover - compiled
    """``(e, ∂e/∂q, |w|)`` of the gaze error ``e = a × d`` (see :class:`taskqp.Gaze`).

    With ``w = Rᵀ (target − p)``, ``r = |w|`` and ``d = w / r``: row ``i`` of
    ``M = [a]× (I − d dᵀ) / r`` is ``(s_i − e_i d) / r`` (``s_i`` the rows of ``[a]×``), and
    the Jacobian is ``M [−I, [w]×] J``. If ``r < 1e-9`` (the frame at the target) nothing
    is computed: ``e`` and the Jacobian are zeros and the caller raises.
    """
    if target.size != 3 or axis.size != 3 or T.shape != (4, 4) or J.shape[0] != 6:
        raise ValueError("gaze_rows: expected (3,), 4×4, (3,) and (6, nv) arrays")
    px, py, pz = target[0] - T[0, 3], target[1] - T[1, 3], target[2] - T[2, 3]
    wx = px * T[0, 0] + py * T[1, 0] + pz * T[2, 0]
    wy = px * T[0, 1] + py * T[1, 1] + pz * T[2, 1]
    wz = px * T[0, 2] + py * T[1, 2] + pz * T[2, 2]
    r = math.sqrt(wx * wx + wy * wy + wz * wz)
    nv = J.shape[1]
    e = np.zeros(3)
    A = np.zeros((3, nv))
    if not r >= 1e-9:  # NaN too: no direction to the target
        return e, A, r
    dx, dy, dz = wx / r, wy / r, wz / r
    ax, ay, az = axis[0], axis[1], axis[2]
    e[0], e[1], e[2] = ay * dz - az * dy, az * dx - ax * dz, ax * dy - ay * dx
    skew = np.array(((0.0, -az, ay), (az, 0.0, -ax), (-ay, ax, 0.0)))
    for i in range(3):
        m0 = (skew[i, 0] - e[i] * dx) / r
        m1 = (skew[i, 1] - e[i] * dy) / r
        m2 = (skew[i, 2] - e[i] * dz) / r
        c3, c4, c5 = m1 * wz - m2 * wy, m2 * wx - m0 * wz, m0 * wy - m1 * wx
        for j in range(nv):
            A[i, j] = (
                -m0 * J[0, j]
                - m1 * J[1, j]
                - m2 * J[2, j]
                + c3 * J[3, j]
                + c4 * J[4, j]
                + c5 * J[5, j]
            )
    return e, A, r


@_jit
def daqp_rows(
    A: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    weight: NDArray[np.float64],
    sizes: NDArray[np.intp],
) -> tuple[_F64, _F64, _F64, NDArray[np.intc], NDArray[np.intc]]:  # pragma: no cover - compiled
    """The stacked rows DAQP's hierarchical mode can take: ``(A, bupper, blower, sense, breaks)``.

    A row is kept if it has a finite bound (a NaN bound counts as none), a positive weight
    and a non-zero norm (DAQP scales rows to unit norm). Its bounds are clamped to
    ±``UNBOUNDED``, DAQP's "unbounded" (a NaN stays NaN), and equal bounds are equalities
    (sense 5), as :func:`taskqp.schemes.qp.daqp_bounds` does for the cascade.
    ``sizes`` are the levels' row counts; a level ends where its kept rows end (DAQP's
    break points, one per level with rows kept). The arrays are new (DAQP writes to them).
    """
    m, nv = A.shape
    if lower.size != m or upper.size != m or weight.size != m or sizes.sum() != m:
        raise ValueError("daqp_rows: expected one bound pair and weight per row, in the levels")
    keep = np.zeros(m, np.bool_)
    count = 0
    for i in range(m):
        if (np.isfinite(lower[i]) or np.isfinite(upper[i])) and weight[i] > 0.0:
            norm2 = 0.0
            for j in range(nv):
                norm2 += A[i, j] * A[i, j]
            if norm2 > 1e-24:
                keep[i] = True
                count += 1
    kept = np.empty((count, nv))
    bu = np.empty(count)
    bl = np.empty(count)
    sense = np.zeros(count, np.intc)
    breaks = np.empty(sizes.size, np.intc)
    levels = 0
    r = 0
    start = 0
    for size in sizes:
        first = r
        for i in range(start, start + size):
            if keep[i]:
                kept[r, :] = A[i, :]
                up, lo = upper[i], lower[i]
                if up > UNBOUNDED:
                    up = UNBOUNDED
                if lo < -UNBOUNDED:
                    lo = -UNBOUNDED
                bu[r], bl[r] = up, lo
                if lo == up:
                    sense[r] = 5
                r += 1
        start += size
        if r > first:
            breaks[levels] = r
            levels += 1
    return kept, bu, bl, sense, breaks[:levels]


@_jit
def worst_violations(
    A: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    qdot: NDArray[np.float64],
    sizes: NDArray[np.intp],
) -> NDArray[np.float64]:  # pragma: no cover - compiled
    """Per block of ``sizes`` rows, the largest relative gap of a row out of its bounds.

    :func:`taskqp.schemes.base.relative_gaps` row by row: ``max(lᵢ − aᵢ·q̇, aᵢ·q̇ − uᵢ)``
    over ``max(‖aᵢ‖, |lᵢ|, |uᵢ|)`` (finite bounds), the gap itself where that scale is 0.
    Negative inside the bounds; NaN if any row of the block gives NaN (a NaN row is not
    met). An empty block gives −inf.
    """
    m, nv = A.shape
    if lower.size != m or upper.size != m or sizes.sum() != m or qdot.size != nv:
        raise ValueError("worst_violations: expected one bound pair per row, and (nv,) q̇")
    out = np.full(sizes.size, -np.inf)
    start = 0
    for b in range(sizes.size):
        worst = -np.inf
        for i in range(start, start + sizes[b]):
            value = 0.0
            norm2 = 0.0
            for j in range(nv):
                value += A[i, j] * qdot[j]
                norm2 += A[i, j] * A[i, j]
            below, above = lower[i] - value, value - upper[i]
            if np.isnan(below) or np.isnan(above):
                worst = np.nan
                break
            gap = below if below > above else above
            scale = math.sqrt(norm2)
            if np.isfinite(lower[i]) and abs(lower[i]) > scale:
                scale = abs(lower[i])
            if np.isfinite(upper[i]) and abs(upper[i]) > scale:
                scale = abs(upper[i])
            if scale > 0.0:
                gap /= scale
            elif gap > 0.0:
                gap = 0.0
            if gap > worst:
                worst = gap
        out[b] = worst
        start += sizes[b]
    return out


@_jit
def projector_recursion(
    qdot: NDArray[np.float64],
    P: NDArray[np.float64],
    A: NDArray[np.float64],
    target: NDArray[np.float64],
    ends: NDArray[np.intp],
    rank_tol: float,
    damping: float,
    threshold: float,
    singular_damping: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:  # pragma: no cover - compiled
    """:func:`taskqp.schemes.projector.recursion`, line for line: each level's ``q̇ᵢ`` and ``Pᵢ``.

    Level ``i``'s rows and targets are ``A[ends[i]:ends[i + 1]]`` and
    ``target[ends[i]:ends[i + 1]]``. With ``Jᵢ Pᵢ₋₁ = Uᵢ Σᵢ Vᵢᵀ`` over the singular values
    ``σ > rank_tol · max(1, σ_max)``:

    ``Vᵢ ← Pᵢ₋₁ Vᵢ``, ``Pᵢ = Pᵢ₋₁ − Vᵢ Vᵢᵀ`` and
    ``q̇ᵢ = q̇ᵢ₋₁ + Vᵢ g(Σᵢ) Uᵢᵀ (ėᵢ* − Jᵢ q̇ᵢ₋₁)``, with
    ``g(σ) = σ / (σ² + μ² + λ_max² max(0, 1 − (σ/ε)²))`` (``μ`` the ``damping``, ``ε`` the
    ``threshold``, ``λ_max`` the ``singular_damping``).
    """
    levels = ends.size - 1
    nv = qdot.size
    if P.shape != (nv, nv) or A.shape[1] != nv or target.size != A.shape[0]:
        raise ValueError("projector_recursion: expected (nv,) q̇, (nv, nv) P, (m, nv) A, (m,) ė*")
    velocities = np.empty((levels, nv))
    projectors = np.empty((levels, nv, nv))
    for i in range(levels):
        J = A[ends[i] : ends[i + 1]]
        if J.shape[0]:
            U, s, Vt = np.linalg.svd(J @ P, full_matrices=False)
            rank = np.count_nonzero(s > rank_tol * max(1.0, s[0]))
            U, s, Vt = np.ascontiguousarray(U[:, :rank]), s[:rank], np.ascontiguousarray(Vt[:rank])
            Vt = Vt @ P  # within the levels above's null space
            P = P - Vt.T @ Vt
            ratio = s / threshold
            lam2 = damping**2 + singular_damping**2 * np.maximum(0.0, 1.0 - ratio * ratio)
            g = s / (s * s + lam2)
            qdot = qdot + Vt.T @ (g * (U.T @ (target[ends[i] : ends[i + 1]] - J @ qdot)))
        velocities[i] = qdot
        projectors[i] = P
    return velocities, projectors


@_jit
def projector_rows(
    A: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    weight: NDArray[np.float64],
    sizes: NDArray[np.intp],
) -> tuple[
    _F64,
    _F64,
    NDArray[np.intp],
    NDArray[np.intp],
    _F64,
    _F64,
    _F64,
    NDArray[np.intp],
    NDArray[np.intp],
    NDArray[np.intp],
]:  # pragma: no cover - compiled
    """:func:`taskqp.schemes.projector.split_rows` on the stacked rows' arrays.

    Each row and its bounds are scaled by ``√weight``. Returns the equality rows (``lower =
    upper``) and their targets, the count of them before each level (``sizes`` the levels'
    row counts), the indices of the bounded rows (an inequality with a finite bound and a
    weight > 0), those rows and their bounds, the count of them before each level, and each
    one's level and index in its level's rows.
    """
    m, nv = A.shape
    if lower.size != m or upper.size != m or weight.size != m or sizes.sum() != m:
        raise ValueError(
            "projector_rows: expected one bound pair and weight per row, in the levels"
        )
    equal = lower == upper
    bounded = ~equal & (np.isfinite(lower) | np.isfinite(upper)) & (weight > 0.0)
    equals, bounds = int(equal.sum()), int(bounded.sum())
    equal_A, target = np.empty((equals, nv)), np.empty(equals)
    rows, bound_A = np.empty(bounds, np.intp), np.empty((bounds, nv))
    bound_lower, bound_upper = np.empty(bounds), np.empty(bounds)
    bound_level, bound_index = np.empty(bounds, np.intp), np.empty(bounds, np.intp)
    equal_ends, bound_ends = np.empty(sizes.size + 1, np.intp), np.empty(sizes.size + 1, np.intp)
    e = b = start = 0
    for level in range(sizes.size):
        equal_ends[level], bound_ends[level] = e, b
        for i in range(start, start + sizes[level]):
            root = math.sqrt(weight[i])
            if equal[i]:
                equal_A[e], target[e] = A[i] * root, lower[i] * root
                e += 1
            elif bounded[i]:
                rows[b], bound_A[b] = i, A[i] * root
                bound_lower[b], bound_upper[b] = lower[i] * root, upper[i] * root
                bound_level[b], bound_index[b] = level, i - start
                b += 1
        start += sizes[level]
    equal_ends[-1], bound_ends[-1] = e, b
    return (
        equal_A,
        target,
        equal_ends,
        rows,
        bound_A,
        bound_lower,
        bound_upper,
        bound_ends,
        bound_level,
        bound_index,
    )


@_jit
def projector_first_past(
    values: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    forces: NDArray[np.intp],
    tol: float,
) -> int:  # pragma: no cover - compiled
    """:func:`taskqp.schemes.projector.first_past`, −1 for none.

    The first of ``k`` levels with a row in force past a bound by more than ``tol``: row
    ``r`` is in force at level ``i`` if ``r < forces[i]``; ``values[i]`` are the rows at
    level ``i``'s ``q̇``.
    """
    if values.shape[0] != forces.size or values.shape[1] != lower.size or upper.size != lower.size:
        raise ValueError("projector_first_past: expected (k, r) values, r bounds and k forces")
    for i in range(values.shape[0]):
        for r in range(forces[i]):
            if max(lower[r] - values[i, r], values[i, r] - upper[r]) > tol:
                return i
    return -1


@_jit
def projector_saturated_step(
    qdot: NDArray[np.float64],
    P: NDArray[np.float64],
    value: NDArray[np.float64],
    J: NDArray[np.float64],
    target: NDArray[np.float64],
    plain_qdot: NDArray[np.float64],
    plain_P: NDArray[np.float64],
    plain_value: NDArray[np.float64],
    A: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    level: NDArray[np.intp],
    saturated: NDArray[np.bool_],
    force: int,
    rank_tol: float,
    damping: float,
    threshold: float,
    singular_damping: float,
    tol: float,
) -> tuple[_F64, _F64, _F64, float, NDArray[np.intp]]:  # pragma: no cover - compiled
    """:func:`taskqp.schemes.projector.saturated_step`, line for line.

    The level's rows ``J q̇ = target`` from ``(q̇, P)`` (``value = A q̇``), its plain step
    ``(plain_q̇, plain_P, plain_value)``; the bounded rows ``lower ≤ A q̇ ≤ upper`` with
    their ``level``, those ``saturated`` above, the first ``force`` of them in force.
    Returns the step kept ``(q̇', P', A q̇')``, its fraction ``s`` and the rows held for it,
    in order.
    """
    r = lower.size
    in_force = np.arange(r) < force
    free = in_force & ~saturated  # rows that may be held at this level
    past_before = in_force & (np.maximum(lower - value, value - upper) > tol)
    held = np.empty(r, np.intp)  # the rows held, in order, and the bound each is held at
    held_bound = np.empty(r)
    count = 0
    result_qdot, result_P, result_value = plain_qdot, plain_P, plain_value
    best_scale, best_count = -1.0, 0
    best_qdot, best_P, best_value = plain_qdot, plain_P, plain_value
    while True:
        excess = np.maximum(lower - result_value, result_value - upper)
        past_after = excess > tol
        still_past = free & past_before & past_after
        if still_past.any():  # held at its bound first: no shorter step meets it
            highest = level[still_past].min()
            k = np.argmax(np.where(still_past & (level == highest), excess, -np.inf))
        else:
            crossing = in_force & ~past_before & past_after
            change = result_value - value
            over = crossing & (result_value > upper)
            under = crossing & (result_value < lower)
            fraction = np.where(
                over,
                (np.maximum(upper, value) - value) / change,
                np.where(under, (np.minimum(lower, value) - value) / change, np.inf),
            )
            scale = min(1.0, fraction.min())
            if best_scale < 0.0 or scale > best_scale:
                best_scale, best_count = scale, count
                best_qdot, best_P, best_value = result_qdot, result_P, result_value
            fraction = np.where(free, fraction, np.inf)
            if scale >= 1.0 or not np.isfinite(fraction.min()):
                break
            k = np.argmin(fraction)  # the most critical row, the first the step reaches (SNS)
        held[count] = k
        held_bound[count] = lower[k] if result_value[k] < lower[k] else upper[k]
        count += 1
        free[k] = False
        # the held rows, one level of the recursion per level they belong to, highest first
        order = np.argsort(level[held[:count]], kind="mergesort")
        rows, bounds = held[:count][order], held_bound[:count][order]
        ends = np.empty(count + 2, np.intp)
        ends[0], levels = 0, 1
        for i in range(1, count):
            if level[rows[i]] != level[rows[i - 1]]:
                ends[levels] = i
                levels += 1
        ends[levels], ends[levels + 1] = count, count + J.shape[0]
        stacked_A = np.vstack((A[rows], J))
        stacked_b = np.concatenate((bounds, target))
        velocities, projectors = projector_recursion(
            qdot,
            P,
            stacked_A,
            stacked_b,
            ends[: levels + 2],
            rank_tol,
            damping,
            threshold,
            singular_damping,
        )
        result_qdot, result_P = velocities[-1], projectors[-1]
        result_value = A @ result_qdot
    return best_qdot, best_P, best_value, best_scale, held[:best_count].copy()


@_jit
def projector_solve(
    A: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    weight: NDArray[np.float64],
    sizes: NDArray[np.intp],
    rank_tol: float,
    damping: float,
    threshold: float,
    singular_damping: float,
    tol: float,
) -> tuple[
    _F64, _F64, NDArray[np.intp], NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]
]:  # pragma: no cover - compiled
    """:func:`taskqp.schemes.projector.solve_rows`, line for line, on the stacked rows' arrays.

    Returns ``q̇``; per level, the fraction of its step kept where it saturated rows or
    scaled its step (NaN elsewhere); and per bounded row (as ``projector_rows`` orders
    them) the level that held it (−1: none), its place among the rows that level held, its
    own level and its index in that level's rows.
    """
    equal_A, target, starts, _rows, bound_A, bound_lower, bound_upper, bound_ends, level, index = (
        projector_rows(A, lower, upper, weight, sizes)
    )
    nv = A.shape[1]
    forces = bound_ends[1:]  # how many bounded rows bound each level: its own and above
    qdot, P = np.zeros(nv), np.eye(nv)
    value = np.zeros(bound_lower.size)  # the bounded rows at q̇
    saturated = np.zeros(bound_lower.size, np.bool_)
    scales = np.full(sizes.size, np.nan)
    held_at = np.full(bound_lower.size, -1, np.intp)
    held_place = np.full(bound_lower.size, -1, np.intp)
    first = 0
    while first < sizes.size:
        velocities, projectors = projector_recursion(
            qdot, P, equal_A, target, starts[first:], rank_tol, damping, threshold, singular_damping
        )
        values = velocities @ bound_A.T
        reached = projector_first_past(values, bound_lower, bound_upper, forces[first:], tol)
        if reached < 0:  # no bound reached: the plain recursion
            qdot = velocities[-1]
            break
        if reached:  # the levels above it take their plain steps
            qdot, P, value = velocities[reached - 1], projectors[reached - 1], values[reached - 1]
        k = first + reached
        new_qdot, P, after, scale, held = projector_saturated_step(
            qdot,
            P,
            value,
            np.ascontiguousarray(equal_A[starts[k] : starts[k + 1]]),
            np.ascontiguousarray(target[starts[k] : starts[k + 1]]),
            velocities[reached].copy(),
            projectors[reached].copy(),
            values[reached].copy(),
            bound_A,
            bound_lower,
            bound_upper,
            level,
            saturated,
            forces[k],
            rank_tol,
            damping,
            threshold,
            singular_damping,
            tol,
        )
        if scale < 1.0 or held.size:
            scales[k] = scale
            held_at[held] = k
            held_place[held] = np.arange(held.size)
            saturated[held] = True
            qdot = qdot + scale * (new_qdot - qdot)
            value = value + scale * (after - value)
        else:
            qdot, value = new_qdot, after
        first = k + 1
    return qdot, scales, held_at, held_place, level, index


def example_arguments(name: str) -> tuple[object, ...]:
    """Arguments of the kinds that kernel ``name``'s callers pass, to compile it for.

    The frame's pose and Jacobian are the robot's read-only, C-ordered arrays; the plane,
    the points, the target and the axis are the tasks' own writable ones; the stacked rows
    are plain (:func:`taskqp._compiled.plain` makes them so). The projector's parts compile
    with ``projector_solve``, for the arrays it hands them (the tests that call them alone
    compile them for themselves).
    """
    T, J = np.eye(4), np.zeros((6, 1))
    T.setflags(write=False)
    J.setflags(write=False)
    rows, bounds, weight, sizes = np.ones((1, 1)), np.zeros(1), np.ones(1), np.ones(1, np.intp)
    examples: dict[str, tuple[object, ...]] = {
        "point_plane_rows": (np.array([0.0, 0.0, 1.0, 0.0]), T, np.zeros((1, 3)), J),
        "gaze_rows": (np.ones(3), T, np.array([0.0, 0.0, 1.0]), J),
        "daqp_rows": (rows, bounds, bounds, weight, sizes),
        "worst_violations": (rows, bounds, bounds, np.zeros(1), sizes),
        "projector_solve": (rows, bounds, bounds, weight, sizes, 0.0, 0.0, 1.0, 0.0, 0.0),
    }
    return examples[name]
