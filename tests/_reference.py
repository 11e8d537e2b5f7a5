"""An exact lexicographic least-squares solve, written apart from taskqp's schemes.

The reference for the strict-priority tests. Level ``k`` minimizes, from scratch,

    ½ Σ_i (violation of row i of level k)² + ½ε‖q̇‖²

subject to every higher level's rows held at the violation they reached (equality rows and
rows left violated fixed at their value, the inequality rows met held in their box). The
rows fixed so far are eliminated by an SVD (``q̇ = x_p + N z``); what remains is one
strictly convex QP in ``(z, s)`` with the level's slacks ``s``, solved by quadprog's dual
active-set method (Goldfarb & Idnani), which is exact up to rounding. None of taskqp's
code is used: no closed-form shortcut, no held-row ratio test, no fallback.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import quadprog

EPSILON = 1e-9  # the ridge ½ε‖q̇‖² of each level: the schemes' default regularization
RANK_TOL = 1e-10


@dataclass
class Level:
    """Rows ``lower ≤ A q̇ ≤ upper`` (an equality where the bounds are equal)."""

    A: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


def violation(level: Level, qdot: np.ndarray) -> np.ndarray:
    """``A q̇`` minus its projection on the box."""
    value = level.A @ qdot
    return value - np.clip(value, level.lower, level.upper)


def _null_space(E: np.ndarray, e: np.ndarray, nv: int) -> tuple[np.ndarray, np.ndarray]:
    """A particular solution of ``E x = e`` (least squares) and an orthonormal basis of ker E."""
    if E.shape[0] == 0:
        return np.zeros(nv), np.eye(nv)
    U, s, Vt = np.linalg.svd(E)
    rank = int(np.sum(s > RANK_TOL * max(1.0, s[0])))
    x = Vt[:rank].T @ ((U[:, :rank].T @ e) / s[:rank])
    return x, Vt[rank:].T


def lexicographic(levels: list[Level], nv: int) -> tuple[np.ndarray, list[float]]:
    """The lexicographic optimum: ``(q̇, residual norm of each level)``.

    The held rows get a margin of rounding, ``1e-11`` of their scale; should quadprog
    still find them inconsistent (rounding in nearly parallel rows), the margin grows
    tenfold, up to ``1e-8``.
    """
    for margin in (1e-11, 1e-10, 1e-9, 1e-8):
        try:
            return _lexicographic(levels, nv, margin)
        except ValueError:
            continue
    raise ValueError("reference: held rows inconsistent even with a margin of 1e-8")


def _solve_qp(G: np.ndarray, a: np.ndarray, C: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``max aᵀx − ½xᵀGx  s.t.  C x ≥ b``, by quadprog.

    Where quadprog's dual active set breaks down on nearly dependent held rows (it then
    calls them inconsistent), ProxQP solves it to 1e-9 (1e-7 if it must) instead.
    """
    if C.shape[0] == 0:
        return np.linalg.solve(G, a)
    try:
        return quadprog.solve_qp(G, a, C.T, b)[0]
    except ValueError:
        pass
    from proxsuite import proxqp

    for eps in (1e-9, 1e-7):
        result = proxqp.dense.solve(
            G,
            -a,
            None,
            None,
            C,
            b,
            np.full(b.size, 1e20),
            eps_abs=eps,
            eps_rel=0.0,
            max_iter=100000,
        )
        if result.info.status == proxqp.QPSolverOutput.PROXQP_SOLVED:
            return np.asarray(result.x)
    raise ValueError(f"reference: ProxQP {result.info.status}")


def _lexicographic(levels: list[Level], nv: int, margin: float) -> tuple[np.ndarray, list[float]]:
    E = np.zeros((0, nv))
    e = np.zeros(0)
    H = np.zeros((0, nv))
    h_lo = np.zeros(0)
    h_up = np.zeros(0)
    qdot = np.zeros(nv)
    residuals = []
    for level in levels:
        x_p, N = _null_space(E, e, nv)
        eq = level.lower == level.upper
        A_eq, b_eq = level.A[eq], level.lower[eq]
        A_in, l_in, u_in = level.A[~eq], level.lower[~eq], level.upper[~eq]
        n, m = N.shape[1], A_in.shape[0]
        if n == 0:
            qdot = x_p
        else:
            G = np.zeros((n + m, n + m))
            G[:n, :n] = (A_eq @ N).T @ (A_eq @ N) + EPSILON * np.eye(n)
            G[n:, n:] = np.eye(m)
            a = np.zeros(n + m)  # quadprog maximizes aᵀx − ½xᵀGx
            a[:n] = -(A_eq @ N).T @ (A_eq @ x_p - b_eq) - EPSILON * N.T @ x_p
            rows, bounds = [], []
            # the held rows, with a margin of rounding
            for sign, bound in ((1.0, h_lo), (-1.0, -h_up)):
                finite = np.isfinite(bound)
                block = np.zeros((int(finite.sum()), n + m))
                block[:, :n] = sign * (H[finite] @ N)
                rows.append(block)
                slack = margin * (1.0 + float(np.abs(qdot).max()) + np.abs(bound[finite]))
                bounds.append(bound[finite] - sign * (H[finite] @ x_p) - slack)
            # the level's inequality rows with their slack: l ≤ A q̇ − s ≤ u
            for sign, bound in ((1.0, l_in), (-1.0, -u_in)):
                finite = np.isfinite(bound)
                block = np.zeros((int(finite.sum()), n + m))
                block[:, :n] = sign * (A_in[finite] @ N)
                block[:, n:] = -sign * np.eye(m)[finite]
                rows.append(block)
                bounds.append(bound[finite] - sign * (A_in[finite] @ x_p))
            C = np.vstack(rows)
            b = np.concatenate(bounds)
            sol = _solve_qp(G, a, C, b)
            qdot = x_p + N @ sol[:n]
        r = violation(level, qdot)
        residuals.append(float(np.linalg.norm(r)))
        # A row left violated is pinned at its value: a lower level may not raise its
        # violation, and could not lower it without lowering this level's optimum. So it
        # joins the fixed rows, with the equalities; the rows met are held in their box.
        # Both are scaled to unit norm (which changes no constraint) for conditioning.
        norm = np.linalg.norm(level.A, axis=1)
        pinned = eq | (np.abs(r) > 1e-6 * np.maximum(norm, 1.0))
        unit = level.A / np.where(norm > 0, norm, 1.0)[:, None]
        E = np.vstack([E, unit[pinned]])
        e = np.concatenate([e, unit[pinned] @ qdot])
        keep = ~pinned & (norm > 0)
        H = np.vstack([H, unit[keep]])
        h_lo = np.concatenate([h_lo, (level.lower[keep] + r[keep]) / norm[keep]])
        h_up = np.concatenate([h_up, (level.upper[keep] + r[keep]) / norm[keep]])
    return qdot, residuals
