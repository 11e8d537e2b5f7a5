"""Compiled arithmetic of the tasks read at every control step (numba).

A task's rows are a few dozen multiply-adds on a frame's pose and Jacobian; written with
numpy they cost one call (about half a microsecond) per small product, which made them most
of a control step. Here each task's rows are one compiled call. The formulas are those of
the tasks' docstrings; the tests compare the rows with finite differences.

The kernels are compiled once and cached on disk (numba's ``cache=True``, next to this file
or in the user's cache directory where it is read-only; where neither is writable they are
compiled at each import instead); importing this module loads them and runs each once, so
that no control step pays for a compilation. Their callers hand them C-ordered float64
arrays only (the tasks' checked attributes, :func:`plain` for the stacked rows): other
kinds would each compile a variant of their own.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

_F64 = NDArray[np.float64]

# a bound this large is none, for DAQP (and the other back-ends): ±inf are clamped to it
UNBOUNDED = 1e30


def _compiled(function: Callable[..., Any]) -> Any:
    """``njit`` with numba's disk cache, or without it where no cache directory is writable.

    numba refuses ``cache=True`` when neither the package's directory nor the user's cache
    directory can be written (a read-only install run by a user without a home, say); the
    kernels are then compiled at each import rather than not at all.
    """
    try:
        return njit(cache=True)(function)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return njit(function)


@_compiled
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


@_compiled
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


@_compiled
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


@_compiled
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


def plain(array: NDArray[np.float64]) -> NDArray[np.float64]:
    """``array`` as the kernels are compiled for: C-ordered, float64 and writable.

    A copy otherwise (a task's shared, read-only rows; a custom task's strided or float32
    ones), so that one compiled variant serves every call and no step compiles another.
    """
    flags = array.flags
    if array.dtype == np.float64 and flags.c_contiguous and flags.writeable:
        return array
    return np.array(array, dtype=np.float64, order="C")


def _warm_up() -> None:
    """Compile (or load) each kernel for the array kinds the tasks pass to it.

    The frame's pose and Jacobian are the robot's read-only, C-ordered arrays; the plane,
    the points, the target and the axis are the tasks' own writable ones; the stacked rows
    are plain (:func:`plain` makes them so).
    """
    T = np.eye(4)
    J = np.zeros((6, 1))
    T.setflags(write=False)
    J.setflags(write=False)
    point_plane_rows(np.array([0.0, 0.0, 1.0, 0.0]), T, np.zeros((1, 3)), J)
    gaze_rows(np.ones(3), T, np.array([0.0, 0.0, 1.0]), J)
    rows, bounds, sizes = np.ones((1, 1)), np.zeros(1), np.ones(1, np.intp)
    daqp_rows(rows, bounds, bounds, np.ones(1), sizes)
    worst_violations(rows, bounds, bounds, np.zeros(1), sizes)


_warm_up()
