"""Hierarchical QP: strict priority with equalities and inequalities at every level.

Level ``k`` solves (DESIGN §2; Kanoun, Lamiraux & Wieber 2011)::

    min ½‖w_k‖² + ½ε‖q̇‖²   s.t.  A_k (q̇_p + Z y) − w_k ∈ [l_k, u_k],
                                 every higher level held at its optimum,

with ``q̇ = q̇_p + Z y``. A level's equality rows are then fixed at the values they reached
(their null space becomes the new ``Z``) and its inequality rows keep their box shifted by
the slack they needed, so no lower level can raise a higher level's residual. An
infeasible level is solved in the least-squares sense and reported. If a back-end fails
on a level, the levels above keep their solution, that level is reported
``"solver_failed"`` and the levels below ``"skipped"``.

Each level first tries the closed-form least-squares step on its equality rows (a
pseudo-inverse on the remaining null space, the smallest ``‖q̇‖`` among its solutions); if
that step meets every inequality in play it is the exact optimum and no QP is needed.
Otherwise the level's QP goes to the chosen back-end. ``solver="daqp_native"`` instead
hands the whole stack to DAQP's own hierarchical mode in one call.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .._kernels import daqp_rows, plain
from .._validation import all_finite
from ..stack import LevelRows, stack_rows
from .base import Outcome, SchemeConfig
from .qp import daqp, solve_qp  # daqp: None where it is not installed

NATIVE = "daqp_native"
# A level's QP is only semi-definite in the null space of its equality rows (ε = 1e-9): DAQP
# then needs its proximal iterations, run to a tight tolerance.
_CASCADE_OPTIONS: dict[str, dict[str, object]] = {"daqp": {"eps_prox": 1e-4, "eta_prox": 1e-10}}
_HELD_SLACK = 1e-10  # held boxes are widened by this, against rounding
_NATIVE_OPTIONS: dict[str, object] = {"rho_soft": 1e-9, "primal_tol": 1e-10}


def _lstsq_step(
    A: NDArray[np.float64], r: NDArray[np.float64], rank_tol: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Minimum-norm least-squares ``y`` of ``A y ≈ r`` and an orthonormal null-space basis of A."""
    n = A.shape[1]
    if A.shape[0] == 0:
        return np.zeros(n), np.eye(n)
    U, s, Vt = np.linalg.svd(A, full_matrices=True)
    rank = int(np.sum(s > rank_tol * max(1.0, s[0] if s.size else 0.0)))
    y = Vt[:rank].T @ ((U[:, :rank].T @ r) / s[:rank])
    return y, Vt[rank:].T


def _keep_held(
    start: NDArray[np.float64],
    end: NDArray[np.float64],
    A: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    tol: float,
) -> NDArray[np.float64]:
    """Shorten the step ``start → end`` so that the held rows stay within their bounds.

    ``start`` meets them; a back-end's tolerance (OSQP's 1e-7, say) can leave ``end``
    outside by more than ``tol``, which would raise a higher level's residual. The rows are
    linear, so the largest feasible fraction of the step is a ratio test.
    """
    if A.shape[0] == 0:
        return end
    v0, v1 = A @ start, A @ end
    dv = v1 - v0
    alpha = 1.0
    over = v1 > upper + tol  # a violation within tolerance is not worth a shorter step
    if np.any(over):
        alpha = min(alpha, float(np.min((upper[over] - v0[over]) / dv[over])))
    under = v1 < lower - tol
    if np.any(under):
        alpha = min(alpha, float(np.min((lower[under] - v0[under]) / dv[under])))
    alpha = max(alpha, 0.0)
    return start + alpha * (end - start)


def solve_cascade(
    levels: Sequence[LevelRows], nv: int, solver: str, config: SchemeConfig
) -> tuple[NDArray[np.float64], Outcome]:
    """The generic cascade: one QP per level (when needed) on a ``qpsolvers`` back-end."""
    qdot = np.zeros(nv)
    Z = np.eye(nv)
    held_A: list[NDArray[np.float64]] = []
    held_l: list[NDArray[np.float64]] = []
    held_u: list[NDArray[np.float64]] = []
    raws: dict[int, object] = {}
    failed: dict[int, object] = {}
    tol = config.feasibility_tol
    for level in levels:
        rows = level.rows
        raw: object = None
        if rows.size == 0:
            continue
        keep = rows.weight > 0.0
        eq = rows.is_equality & keep
        ineq = ~rows.is_equality & keep
        sw = np.sqrt(rows.weight[eq])
        A_eq = rows.A[eq]
        AZ_eq = (A_eq @ Z) * sw[:, None]
        r_eq = (rows.lower[eq] - A_eq @ qdot) * sw
        r = Z.shape[1]
        y, null = _lstsq_step(AZ_eq, r_eq, config.rank_tol)
        # tie-break: the smallest ‖q̇‖, not the smallest step (they differ after a QP level)
        y -= null @ (null.T @ (Z.T @ qdot))
        candidate = qdot + Z @ y
        A_in, l_in, u_in = rows.A[ineq], rows.lower[ineq], rows.upper[ineq]
        HA = np.vstack(held_A) if held_A else np.zeros((0, nv))
        Hl = np.concatenate(held_l) if held_l else np.zeros(0)
        Hu = np.concatenate(held_u) if held_u else np.zeros(0)
        need_qp = False
        if r > 0 and A_in.shape[0]:
            v = A_in @ candidate
            need_qp = bool(np.any(v > u_in + tol) or np.any(v < l_in - tol))
        if r > 0 and not need_qp and HA.shape[0]:
            v = HA @ candidate
            need_qp = bool(np.any(v > Hu + tol) or np.any(v < Hl - tol))
        if need_qp:
            m_in = A_in.shape[0]
            w_in = rows.weight[ineq]
            P = np.zeros((r + m_in, r + m_in))
            P[:r, :r] = AZ_eq.T @ AZ_eq + config.regularization * np.eye(r)
            P[r:, r:] = np.diag(w_in)
            q = np.zeros(r + m_in)
            q[:r] = -AZ_eq.T @ r_eq + config.regularization * (Z.T @ qdot)
            C = np.zeros((m_in + HA.shape[0], r + m_in))
            C[:m_in, :r] = A_in @ Z
            C[:m_in, r:] = -np.eye(m_in)
            C[m_in:, :r] = HA @ Z
            held_value = HA @ qdot  # y = 0 must stay feasible despite the solvers' tolerance
            held_lo = np.minimum(Hl, held_value) - _HELD_SLACK
            held_up = np.maximum(Hu, held_value) + _HELD_SLACK
            base = np.concatenate([A_in @ qdot, held_value])
            lower = np.concatenate([l_in, held_lo]) - base
            upper = np.concatenate([u_in, held_up]) - base
            options = {**_CASCADE_OPTIONS.get(solver, {}), **config.solver_options}
            x, raw = solve_qp(P, q, C, lower, upper, solver, options)
            if x is None:  # keep the higher levels' q̇ and solve nothing below: lower levels
                failed[level.index] = raw  # would otherwise move freely over this level
                break
            candidate = _keep_held(qdot, qdot + Z @ x[:r], HA, held_lo, held_up, tol)
        qdot = candidate
        raws[level.index] = raw
        if A_in.shape[0]:
            shift = A_in @ qdot - np.clip(A_in @ qdot, l_in, u_in)
            held_A.append(A_in)
            held_l.append(l_in + shift)
            held_u.append(u_in + shift)
        Z = Z @ null
    stop = min(failed, default=None)
    status: dict[int, str] = {}
    if stop is not None:
        status = {lv.index: "skipped" for lv in levels if lv.index > stop}
        status[stop] = "solver_failed"
    return qdot, Outcome({**raws, **failed}, status)


def solve_native(
    levels: Sequence[LevelRows], nv: int, config: SchemeConfig
) -> tuple[NDArray[np.float64] | None, Outcome]:
    """DAQP's hierarchical mode: the whole stack in one call.

    DAQP scales each row to unit norm internally, so within an infeasible level the
    least-squares compromise weighs rows by ``1/‖a_i‖`` and ignores task weights; on
    feasible levels the result is the same as the cascade's.

    Returns:
        ``(q̇, outcome)``; ``q̇`` is None if DAQP failed (its exit flag in ``outcome.raw``).
    """
    sizes = [lv.size for lv in levels]  # from the parts: no per-level stacking
    if sum(sizes) == 0:
        return np.zeros(nv), Outcome(1)
    rows = stack_rows(levels, nv)
    # the rows DAQP can take (a finite bound, a positive weight, a non-zero norm), their
    # bounds and the levels' break points, in one compiled pass
    A, bu, bl, sense, breaks = daqp_rows(
        plain(rows.A),
        plain(rows.lower),
        plain(rows.upper),
        plain(rows.weight),
        np.array(sizes, np.intp),
    )
    if not breaks.size:
        return np.zeros(nv), Outcome(1, stacked=rows)
    options = config.solver_options
    opts = {**_NATIVE_OPTIONS, **options} if options else _NATIVE_OPTIONS
    x, _f, flag, _info = daqp.solve(None, None, A, bu, bl, sense, breaks, **opts)
    if flag not in (1, 2) or not all_finite(x):
        return None, Outcome(int(flag))
    return x, Outcome(int(flag), stacked=rows)
