"""Hierarchical QP: strict priority with equalities and inequalities at every level.

Level ``k`` solves (DESIGN §2; Kanoun, Lamiraux & Wieber 2011)::

    min ½‖w_k‖² + ½ε‖q̇‖²   s.t.  A_k (q̇_p + Z y) − w_k ∈ [l_k, u_k],
                                 every higher level held at its optimum,

with ``q̇ = q̇_p + Z y``. A level's equality rows are then fixed at the values they reached
(their null space becomes the new ``Z``) and its inequality rows keep their box shifted by
the slack they needed, so no lower level can raise a higher level's residual. An
infeasible level is solved in the least-squares sense and reported.

Each level first tries the closed-form least-squares step on its equality rows (a
pseudo-inverse on the remaining null space, the smallest ``‖q̇‖`` among its solutions); if
that step meets every inequality in play it is the exact optimum and no QP is needed.
Otherwise the level's QP goes to the chosen back-end. An answer is kept only if it does at
least as well, on the level's cost, as the closed-form step shortened to the held rows (a
feasible point); a back-end that fails or does worse hands the level to the next one of
:data:`FALLBACKS`, and the result's ``recoveries`` say so. If none does, the levels above
keep their solution, q̇ moves to that feasible point, the level is reported
``"solver_failed"`` and the levels below ``"skipped"``.

``solver="daqp_native"`` hands the whole stack to DAQP's own hierarchical mode in one call,
and the cascade solves again the levels from the first one DAQP leaves unmet
(:func:`solve_native`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .._compiled import daqp_rows, plain, worst_violations
from .._validation import all_finite
from ..stack import SQUARABLE, LevelRows, faulty_rows, stack_rows
from ..task import Rows, out_of_bounds
from .base import (
    LevelStatus,
    Outcome,
    SchemeConfig,
    least_squares_cost,
    relative_gaps,
    row_scales,
    variable_damping,
)
from .qp import QP, daqp, installed_solvers, solve_qp  # daqp: None where not installed

NATIVE = "daqp_native"
# A level's QP is only semi-definite in the null space of its equality rows (ε = 1e-9): DAQP
# then needs its proximal iterations, run to a tight tolerance.
# OSQP is asked for 1e-9 here: a level held at a 1e-7 optimum lets lower levels move it; where
# it cannot get there in its iterations, the level goes to the next back-end.
_CASCADE_OPTIONS: dict[str, dict[str, object]] = {
    "daqp": {"eps_prox": 1e-4, "eta_prox": 1e-10},
    "osqp": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iter": 20000},
}
_HELD_SLACK = 1e-10
"""Held boxes are widened by this much of each row's scale (:func:`row_scales`), against
rounding: relative, as the feasibility tolerance is, so that a row of small scale (a
distance row of a finger's link, ‖a‖ ≈ 0.01) stays within it below several levels."""
_NATIVE_OPTIONS: dict[str, object] = {"rho_soft": 1e-9, "primal_tol": 1e-10}


def _lstsq_step(
    A: NDArray[np.float64], r: NDArray[np.float64], config: SchemeConfig
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The damped least-squares ``y`` of ``A y ≈ r``, its damping, and the null space of A.

    With ``A = U Σ Vᵀ`` over the singular values above ``rank_tol · max(1, σ_max)``:
    ``y = V g(Σ) Uᵀ r`` with ``g(σ) = σ / (σ² + λ²(σ))`` (:func:`variable_damping`), the
    minimizer of ``‖A y − r‖² + Σ λ²(σᵢ) (vᵢ·y)²``. Returns ``y``, the damping as the matrix
    ``R = V diag(λ²) Vᵀ`` of that cost, and an orthonormal basis of the null space of ``A``
    (the exact one, damped or not: no lower level moves a fixed row).
    """
    n = A.shape[1]
    if A.shape[0] == 0:
        return np.zeros(n), np.zeros((n, n)), np.eye(n)
    U, s, Vt = np.linalg.svd(A, full_matrices=True)
    rank = int(np.sum(s > config.rank_tol * max(1.0, s[0] if s.size else 0.0)))
    kept = s[:rank]
    lam2 = variable_damping(kept, config)
    y = Vt[:rank].T @ ((U[:, :rank].T @ r) * (kept / (kept * kept + lam2)))
    R = (Vt[:rank].T * lam2) @ Vt[:rank]
    return y, R, Vt[rank:].T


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
    outside by more than ``tol`` of a row's scale, which would raise a higher level's
    residual. The rows are linear, so the largest feasible fraction of the step is a ratio
    test over the rows out of tolerance.
    """
    if A.shape[0] == 0:
        return end
    out = relative_gaps(A, lower, upper, end) > tol
    if not np.any(out):
        return end
    v0, v1 = A[out] @ start, A[out] @ end
    lo, up = lower[out], upper[out]
    with np.errstate(divide="ignore", invalid="ignore"):
        fractions = np.where(v1 > up, (up - v0) / (v1 - v0), (lo - v0) / (v1 - v0))
    alpha = float(np.clip(np.min(fractions), 0.0, 1.0))
    return start + alpha * (end - start)


# the back-ends a failed level is handed to, in this order: the two exact active-set
# methods first, then the augmented-Lagrangian and the ADMM ones
FALLBACKS = ("daqp", "quadprog", "proxqp", "osqp")
# Back-ends whose answer is kept as it is. An ADMM answer (OSQP) can be far from a level's
# optimum on the nearly semi-definite QPs of a cascade and still say solved: it is kept
# only if the next back-end does no better.
EXACT = ("daqp", "quadprog", "proxqp")


def _within(
    A: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    qdot: NDArray[np.float64],
    tol: float,
) -> bool:
    """Whether every row meets its bounds within ``tol`` of its scale (a NaN row does not)."""
    if A.shape[0] == 0:
        return True
    return bool(np.all(relative_gaps(A, lower, upper, qdot) <= tol))


def _no_worse(
    rows: Rows,
    keep: NDArray[np.bool_],
    end: NDArray[np.float64],
    start: NDArray[np.float64],
    regularization: float,
    damping: NDArray[np.float64],
    origin: NDArray[np.float64],
) -> bool:
    """Whether the level's cost at ``end`` is at most its cost at ``start`` (to rounding).

    The cost is the one the level's QP minimizes, ``½ Σ wᵢ rᵢ² + ½ sᵀ D s + ½ε‖q̇‖²`` over
    the rows' violations ``rᵢ`` (an inequality's slack at its best), with ``D`` the
    damping of the step ``s = q̇ − origin`` (:func:`_lstsq_step`). The change of its first
    term is computed as ``½ Σ wᵢ (r_end − r_start)(r_end + r_start)``, each difference
    taken as ``aᵢ·(end − start)`` where both points lie on the same side of the row's box,
    so that it is exact even when the violations are far larger than the step (a target
    of 1e29, say).
    """
    A, lower, upper, w = rows.A[keep], rows.lower[keep], rows.upper[keep], rows.weight[keep]
    v_end, v_start = A @ end, A @ start
    r_end = out_of_bounds(v_end, lower, upper)
    r_start = out_of_bounds(v_start, lower, upper)
    same_side = ((v_end > upper) & (v_start > upper)) | ((v_end < lower) & (v_start < lower))
    difference = np.where(same_side, A @ (end - start), r_end - r_start)
    terms = w * difference * (r_end + r_start)
    ridge = regularization * float((end - start) @ (end + start))
    s_end, s_start = end - origin, start - origin
    damped = float(s_end @ damping @ s_end - s_start @ damping @ s_start)
    change = 0.5 * (float(np.sum(terms)) + ridge + damped)
    scale = 0.5 * (float(np.sum(np.abs(terms))) + abs(ridge) + abs(damped))
    return change <= 1e-9 * scale + 1e-15


class _Cascade:
    """The state the cascade carries down the levels.

    Attributes:
        qdot: The joint velocity reached so far.
        Z: Orthonormal basis of the directions that leave every fixed equality row unchanged.
        held_A, held_lower, held_upper: The inequality rows of the levels above, with their
            boxes shifted by the slack each needed: no lower level may make them worse.
        held_scale: Their scales (:func:`row_scales` of their own bounds).
    """

    def __init__(self, nv: int, solvers: Sequence[str], config: SchemeConfig):
        self.qdot = np.zeros(nv)
        self.Z = np.eye(nv)
        self.held_A = np.zeros((0, nv))
        self.held_lower = np.zeros(0)
        self.held_upper = np.zeros(0)
        self.held_scale = np.zeros(0)
        self.solvers = list(solvers)
        self.config = config
        self.recoveries: list[str] = []

    def _split(self, rows: Rows) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """The level's equality and inequality rows of positive weight and no NaN bound.

        A NaN bound is none to solve for, as in DAQP's hierarchical mode; the row is never
        met, and its level is reported so.
        """
        keep = (rows.weight > 0.0) & ~np.isnan(rows.lower) & ~np.isnan(rows.upper)
        return rows.is_equality & keep, ~rows.is_equality & keep

    def _hold(self, rows: Rows, ineq: NDArray[np.bool_]) -> None:
        """Hold the level's inequality rows in their box shifted by the slack they need."""
        if np.any(ineq):
            A_in, l_in, u_in = rows.A[ineq], rows.lower[ineq], rows.upper[ineq]
            value = A_in @ self.qdot
            shift = out_of_bounds(value, l_in, u_in)
            self.held_A = np.vstack([self.held_A, A_in])
            self.held_lower = np.concatenate([self.held_lower, l_in + shift])
            self.held_upper = np.concatenate([self.held_upper, u_in + shift])
            self.held_scale = np.concatenate([self.held_scale, row_scales(A_in, l_in, u_in)])

    def adopt(self, levels: Sequence[LevelRows], qdot: NDArray[np.float64]) -> None:
        """Take ``qdot``, which meets these levels within tolerance, as their solution.

        Their equality rows are fixed together (one SVD for their common null space) and
        their inequality rows held.
        """
        self.qdot = qdot
        fixed = []
        for level in levels:
            rows = level.rows
            eq, ineq = self._split(rows)
            fixed.append(rows.A[eq])
            self._hold(rows, ineq)
        A_eq = np.vstack(fixed) if fixed else np.zeros((0, self.Z.shape[0]))
        _y, _R, null = _lstsq_step(A_eq @ self.Z, np.zeros(A_eq.shape[0]), self.config)
        self.Z = self.Z @ null

    def solve(self, level: LevelRows) -> tuple[object, object]:
        """Solve one level; ``(raw status, failure)``, the failure None if it was solved."""
        config = self.config
        tol = config.feasibility_tol
        rows = level.rows
        eq, ineq = self._split(rows)
        Z, qdot = self.Z, self.qdot
        sw = np.sqrt(rows.weight[eq])
        A_eq = rows.A[eq]
        AZ_eq = (A_eq @ Z) * sw[:, None]
        r_eq = (rows.lower[eq] - A_eq @ qdot) * sw
        r = Z.shape[1]
        y, R, null = _lstsq_step(AZ_eq, r_eq, config)
        # tie-break: the smallest ‖q̇‖, not the smallest step (they differ after a QP level)
        y -= null @ (null.T @ (Z.T @ qdot))
        candidate = qdot + Z @ y
        A_in, l_in, u_in = rows.A[ineq], rows.lower[ineq], rows.upper[ineq]
        HA, Hl, Hu = self.held_A, self.held_lower, self.held_upper
        raw: object = None
        if r > 0 and not (
            _within(A_in, l_in, u_in, candidate, tol) and _within(HA, Hl, Hu, candidate, tol)
        ):
            m_in = A_in.shape[0]
            P = np.zeros((r + m_in, r + m_in))
            P[:r, :r] = AZ_eq.T @ AZ_eq + R + config.regularization * np.eye(r)
            P[r:, r:] = np.diag(rows.weight[ineq])
            q = np.zeros(r + m_in)
            q[:r] = -AZ_eq.T @ r_eq + config.regularization * (Z.T @ qdot)
            C = np.zeros((m_in + HA.shape[0], r + m_in))
            C[:m_in, :r] = A_in @ Z
            C[:m_in, r:] = -np.eye(m_in)
            C[m_in:, :r] = HA @ Z
            held_value = HA @ qdot  # y = 0 must stay feasible despite the solvers' tolerance
            slack = _HELD_SLACK * self.held_scale
            held_lo = np.minimum(Hl, held_value) - slack
            held_up = np.maximum(Hu, held_value) + slack
            base = np.concatenate([A_in @ qdot, held_value])
            lower = np.concatenate([l_in, held_lo]) - base
            upper = np.concatenate([u_in, held_up]) - base
            # a point every back-end's answer must do at least as well as: the closed-form
            # step, shortened to the held rows (it is feasible, if not optimal)
            floor = _keep_held(qdot, candidate, HA, held_lo, held_up, tol)
            D = Z @ R @ Z.T  # the damping of the level's step, in q̇
            if not np.abs(candidate).max(initial=0.0) <= SQUARABLE:  # NaN too
                fault = faulty_rows([level], qdot.size)  # rows no back-end can solve
                if fault is not None:  # named now: ProxQP would grind on them for seconds
                    raise fault
            best, chosen, notes = floor, "", []
            for solver in self.solvers:
                options = {**_CASCADE_OPTIONS.get(solver, {})}
                if solver == self.solvers[0]:
                    options.update(config.solver_options)
                solution = solve_qp(QP(P, q, C, lower, upper), solver, options)
                raw = solution.status
                if solution.x is None:
                    notes.append(f"{solver} found no solution ({raw})")
                    continue
                kept = _keep_held(qdot, qdot + Z @ solution.x[:r], HA, held_lo, held_up, tol)
                if _no_worse(rows, eq | ineq, kept, best, config.regularization, D, qdot):
                    best, chosen = kept, solver
                else:
                    notes.append(f"{solver} did worse than {chosen or 'the closed-form step'}")
                if solver in EXACT and chosen:  # an exact answer, or one it could not better
                    break
                if chosen == solver:
                    notes.append(f"{solver} is a first-order method: the next back-end checks it")
            if not chosen:  # the feasible closed-form point, and nothing solved below
                self.qdot = floor
                return raw, "; ".join(notes)
            if chosen != self.solvers[0]:
                self.recoveries.append(f"level {level.index}: {'; '.join(notes)}; {chosen} kept")
            candidate = best
        self.qdot = candidate
        self._hold(rows, ineq)
        self.Z = Z @ null  # the level's equality rows fixed: no level below moves them
        return raw, None


def solve_cascade(
    levels: Sequence[LevelRows],
    nv: int,
    solver: str,
    config: SchemeConfig,
    start: tuple[int, NDArray[np.float64]] | None = None,
) -> tuple[NDArray[np.float64], Outcome]:
    """The generic cascade: one QP per level (when needed) on a ``qpsolvers`` back-end.

    A level whose QP the back-end cannot solve goes to the other installed back-ends
    (:data:`FALLBACKS`, in order) before it is reported ``"solver_failed"``.

    Args:
        levels: The levels.
        nv: Number of joint velocities.
        solver: The back-end of choice.
        config: Numerical settings.
        start: ``(k, q̇)``: the levels above ``k`` are met by ``q̇`` (within tolerance)
            and are taken as solved by it; the cascade solves levels ``k`` and below.
    """
    installed = installed_solvers()
    order = [solver] + [s for s in FALLBACKS if s != solver and s in installed]
    cascade = _Cascade(nv, order, config)
    raws: dict[int, object] = {}
    failed: dict[int, object] = {}
    if start is not None:
        first, known = start
        cascade.adopt([lv for lv in levels if lv.index < first and lv.rows.size], known)
    first = start[0] if start is not None else 0
    for level in levels:
        if level.rows.size == 0 or level.index < first:
            continue
        raw, failure = cascade.solve(level)
        if failure is not None:
            failed[level.index] = raw
            cascade.recoveries.append(
                f"level {level.index}: {failure}; no back-end solved it, q̇ is the "
                "closed-form step shortened to the rows held above, and no level below moves"
            )
            break
        raws[level.index] = raw
    stop = min(failed, default=None)
    status: dict[int, LevelStatus] = {}
    if stop is not None:
        status = {lv.index: LevelStatus.SKIPPED for lv in levels if lv.index > stop}
        status[stop] = LevelStatus.SOLVER_FAILED
    return cascade.qdot, Outcome({**raws, **failed}, status, recoveries=cascade.recoveries)


def _prefix_answer(
    prefix: Sequence[LevelRows],
    rows: Rows,
    options: dict[str, object],
    tol: float,
    all_met: bool = False,
) -> NDArray[np.float64] | None:
    """DAQP's answer for the levels of ``prefix`` alone, if it meets all but the last.

    ``all_met``: if it meets them all, the last one included.
    """
    if not prefix:
        return None
    sizes = np.array([lv.size for lv in prefix], np.intp)
    m = int(sizes.sum())
    A_p, lower_p, upper_p = plain(rows.A[:m]), plain(rows.lower[:m]), plain(rows.upper[:m])
    A, bu, bl, sense, breaks = daqp_rows(A_p, lower_p, upper_p, plain(rows.weight[:m]), sizes)
    alone, _f, flag, _info = daqp.solve(None, None, A, bu, bl, sense, breaks, **options)
    if flag not in (1, 2) or not all_finite(alone):
        return None
    worst = worst_violations(A_p, lower_p, upper_p, alone, sizes)
    met = worst if all_met else worst[:-1]
    return alone if bool(np.all(met <= tol)) else None


def _residual(rows: Rows, part: slice, qdot: NDArray[np.float64]) -> float:
    """The norm of the violation of ``rows[part]`` at ``q̇``."""
    value = rows.A[part] @ qdot
    return float(np.linalg.norm(out_of_bounds(value, rows.lower[part], rows.upper[part])))


def _damped_bound(rows: Rows, config: SchemeConfig) -> float:
    """A bound on ``‖q̇‖`` where the variable damping has nothing to damp: ``Σ |bᵢ| / ε``.

    ``bᵢ`` is each row's larger finite bound in magnitude, ``ε`` the singular threshold. A
    level whose singular values are all above ``ε`` adds at most its targets over ``ε`` to
    ``‖q̇‖``; DAQP's hierarchical mode, which does not damp, leaves ``‖q̇‖`` above this only
    where a level is nearly singular. Infinite without damping (``singular_damping = 0``).
    """
    if config.singular_damping == 0.0:
        return float("inf")
    lower = np.where(np.isfinite(rows.lower), np.abs(rows.lower), 0.0)
    upper = np.where(np.isfinite(rows.upper), np.abs(rows.upper), 0.0)
    return float(np.sum(np.maximum(lower, upper))) / config.singular_threshold


# the last level is DAQP's objective only where each pivot of its Cholesky factor is above
# this, relative to the largest diagonal entry: no direction is left to ``ε`` alone
_OBJECTIVE_PIVOT = 1e-8


def _objective(
    level: LevelRows, nv: int, config: SchemeConfig
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """The last level as a least-squares cost ``(H, f)``, where it is one with a unique optimum.

    A level of equality rows ``A q̇ = b`` (finite ``b``, weights ``W``) whose Gram matrix
    has full rank (a posture, say) has for its optimum over the levels above the cascade's
    own cost for it, ``½‖W^½(A q̇ − b)‖² + ½ε‖q̇‖²``: ``H = AᵀWA + εI``, ``f = −AᵀWb``.
    DAQP's hierarchical mode takes it as its QP objective, in the one call; as a soft level
    it would add a slack per row, and weigh every row alike.

    None where the level holds an inequality, has fewer rows than ``nv``, or a pivot of
    ``H``'s Cholesky factor is at most ``1e-8`` of ``H``'s largest diagonal entry: a
    rank-deficient level leaves a pivot of the order of ``ε``, and its optimum to ``ε``.
    """
    rows = level.rows
    if rows.size < nv or not (np.array_equal(rows.lower, rows.upper) and all_finite(rows.lower)):
        return None
    H, f = least_squares_cost(rows.A, rows.lower, rows.weight)
    H.ravel()[:: nv + 1] += config.regularization  # a view of the diagonal
    pivots = np.square(np.diagonal(np.linalg.cholesky(H)))
    if not pivots.min() > _OBJECTIVE_PIVOT * np.diagonal(H).max():
        return None
    return H, f


def _weighs_rows(level: LevelRows) -> bool:
    """Whether the level's tasks give its rows different weights (DAQP ignores weights)."""
    weights = [w for part in level.parts for w in part.weight.tolist() if w > 0.0]
    return bool(weights) and max(weights) > min(weights)


def _cascade_from(
    levels: Sequence[LevelRows],
    above: Sequence[LevelRows],
    first: int,
    rows: Rows,
    nv: int,
    config: SchemeConfig,
    options: dict[str, object],
    weighed: int,
    flag: int,
) -> tuple[NDArray[np.float64], Outcome, str]:
    """The cascade on ``"daqp"`` from level ``first``, the first DAQP left unmet.

    ``weighed`` is the first unmet level whose rows have different weights (``first`` or
    one below it: the levels below a compromise start from it). The levels ``above`` are held
    as DAQP solves them alone (the levels below, softened, can leave them off within the
    tolerance), and keep DAQP's exit ``flag`` as their raw status; should DAQP not meet
    them alone, the cascade solves the whole stack.
    """
    alone = _prefix_answer(above, rows, options, config.feasibility_tol, all_met=True)
    start = (first, alone) if above and alone is not None else None
    qdot, outcome = solve_cascade(levels, nv, "daqp", config, start=start)
    outcome.stacked = rows
    if start is not None and isinstance(outcome.raw, dict):
        outcome.raw.update({lv.index: flag for lv in above})
    held = "the levels above held as DAQP solves them alone" if start else "from the top"
    outcome.recoveries.insert(
        0,
        f"level {weighed}: its tasks weigh their rows differently, which {NATIVE} ignores, "
        f"and it is not met: the cascade on daqp solved the stack from level {first}, "
        f"{held}",
    )
    return qdot, outcome, f"{NATIVE}+daqp"


def solve_native(
    levels: Sequence[LevelRows], nv: int, config: SchemeConfig
) -> tuple[NDArray[np.float64], Outcome, str]:
    """DAQP's hierarchical mode, checked at the first level it leaves unmet.

    DAQP solves the whole stack in one call. A last level of equality rows with a unique
    least-squares optimum (a posture, say: :func:`_objective`), below two levels or more, is
    DAQP's QP objective rather than a soft level: the same optimum, the rows weighed, in a
    fraction of the time (benchmarks/native_objective.py). If its answer
    leaves a level other than the last unmet (a row off by more than ``feasibility_tol`` of
    its scale), DAQP solves again the levels down to that one alone. The whole stack's
    answer is kept if it does as well on that level (its residual within 1e-6 relative).
    Otherwise the levels below broke it: DAQP softens each level by ``rho_soft``, and the
    levels below can then leave one above them off (benchmarks/native_softening.py); the
    check takes no threshold on the gap, it runs at every such level. The answer is then
    that of the levels down to it alone, with the levels below solved by the cascade on
    ``"daqp"``; should DAQP fail on them alone, the cascade solves that level too, from
    DAQP's ``q̇`` (which meets every level above it). A level's residual is thus the same
    with the levels below it removed.

    DAQP does not damp: an answer with ``‖q̇‖`` above :func:`_damped_bound` (a nearly
    singular level) is solved again by the cascade on ``"daqp"``, which damps.

    An infeasible soft level gets DAQP's own least-squares compromise: DAQP scales rows to
    unit norm and ignores task weights (see docs/schemes.md). Where a level its answer
    leaves unmet holds rows of different weights (a :class:`~taskqp.tasks.Damping` beside
    a task, say), that compromise is not the level's: the cascade on ``"daqp"`` solves the
    stack from the first unmet level, the levels above it held as DAQP solves them alone
    (:func:`_cascade_from`), and gives the weighted least-squares answer.

    Returns:
        ``(q̇, outcome, solver)``: ``solver`` is ``"daqp_native"`` when DAQP's answer was
        kept whole, ``"daqp_native+daqp"`` when the cascade solved the lower levels and
        ``"daqp_native->daqp"`` when DAQP failed and the cascade solved them all.
    """
    sizes = [lv.size for lv in levels]  # from the parts: no per-level stacking
    if sum(sizes) == 0:
        return np.zeros(nv), Outcome(1), NATIVE
    rows = stack_rows(levels, nv)
    A_all, lower, upper = plain(rows.A), plain(rows.lower), plain(rows.upper)
    # the rows DAQP can take (a finite bound, a positive weight, a non-zero norm), their
    # bounds and the levels' break points, in one compiled pass
    A, bu, bl, sense, breaks = daqp_rows(
        A_all, lower, upper, plain(rows.weight), np.array(sizes, np.intp)
    )
    if not breaks.size:
        return np.zeros(nv), Outcome(1, stacked=rows), NATIVE
    options = config.solver_options
    opts = {**_NATIVE_OPTIONS, **options} if options else _NATIVE_OPTIONS
    nonempty = [lv for lv in levels if lv.size]
    # the last level as the objective, below two levels or more, every level with rows kept
    whole = breaks.size == len(nonempty) > 2
    objective = _objective(nonempty[-1], nv, config) if whole else None
    if objective is not None:
        end = int(breaks[-2])  # the rows above the last level
        H, f = objective
        x, _f, flag, _info = daqp.solve(
            H, f, A[:end], bu[:end], bl[:end], sense[:end], breaks[:-1], **opts
        )
    else:
        x, _f, flag, _info = daqp.solve(None, None, A, bu, bl, sense, breaks, **opts)
    if flag not in (1, 2) or not all_finite(x):
        qdot, outcome = solve_cascade(levels, nv, "daqp", config)
        outcome.raw = {lv.index: f"{NATIVE} exit flag {flag}" for lv in levels}
        outcome.recoveries.insert(0, f"{NATIVE} failed (exit flag {flag}): the cascade on daqp")
        return qdot, outcome, f"{NATIVE}->daqp"
    bound = _damped_bound(rows, config)
    if float(np.linalg.norm(x)) > bound:  # DAQP does not damp: the damped cascade
        qdot, outcome = solve_cascade(levels, nv, "daqp", config)
        outcome.stacked = rows
        outcome.recoveries.insert(
            0,
            f"{NATIVE}: ‖q̇‖ = {np.linalg.norm(x):.3g} beyond the damped bound {bound:.3g} "
            "(a singular level): the cascade on daqp, damped",
        )
        return qdot, outcome, f"{NATIVE}->daqp"
    worst = worst_violations(
        A_all, lower, upper, x, np.array([lv.size for lv in nonempty], np.intp)
    ).tolist()
    unmet = [
        lv.index
        for lv, gap in zip(nonempty, worst, strict=True)
        if not gap <= config.feasibility_tol
    ]
    if not unmet:
        return x, Outcome(int(flag), stacked=rows), NATIVE
    first = unmet[0]
    unmet_at = [lv.index for lv in nonempty].index(first)
    # the objective weighs the last level's rows: only a soft level's weights are ignored
    soft = nonempty[:-1] if objective is not None else nonempty
    weighed = [lv.index for lv in soft if lv.index in unmet and _weighs_rows(lv)]
    if weighed:  # a compromise DAQP cannot weigh, at that level or below: the cascade
        return _cascade_from(
            levels, nonempty[:unmet_at], first, rows, nv, config, opts, weighed[0], int(flag)
        )
    if unmet_at == len(nonempty) - 1:  # the last level: none below it could break it
        return x, Outcome(int(flag), stacked=rows), NATIVE
    # DAQP again on the levels down to the unmet one alone: is it at its own optimum?
    prefix = nonempty[: unmet_at + 1]
    alone = _prefix_answer(prefix, rows, opts, config.feasibility_tol)
    end = sum(lv.size for lv in prefix)
    part = slice(end - prefix[-1].size, end)
    tol = config.feasibility_tol
    if alone is not None and _residual(rows, part, x) <= (
        _residual(rows, part, alone) * (1.0 + 1e-6) + tol
    ):
        return x, Outcome(int(flag), stacked=rows), NATIVE  # as good as it gets alone
    if alone is None:  # the cascade from the unmet level, from DAQP's q̇
        qdot, outcome = solve_cascade(levels, nv, "daqp", config, start=(first, x))
        note = "the cascade on daqp solved it and the levels below"
    else:  # the levels down to it as DAQP solves them alone, the cascade below
        after = nonempty[unmet_at + 1].index
        qdot, outcome = solve_cascade(levels, nv, "daqp", config, start=(after, alone))
        note = "DAQP solved it with the levels above alone; the cascade on daqp the levels below"
    outcome.stacked = rows
    outcome.recoveries.insert(
        0,
        f"level {first}: {NATIVE} left it off by {worst[unmet_at]:.3g} of a row's scale "
        f"in the whole stack; {note}",
    )
    if isinstance(outcome.raw, dict):
        outcome.raw.update({lv.index: int(flag) for lv in levels if lv.index <= first})
    return qdot, outcome, f"{NATIVE}+daqp"
