"""One QP ``min ½xᵀPx + qᵀx  s.t.  l ≤ Cx ≤ u`` on any installed back-end."""

from __future__ import annotations

import contextlib
import functools
import inspect
import os
import re
import sys
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np
import qpsolvers
from numpy.typing import NDArray

from .._compiled import UNBOUNDED
from .._validation import all_finite
from ..exceptions import InvalidSolverOption, UnknownSolver

try:  # a dependency, but the schemes run on any qpsolvers back-end without it
    import daqp
except ImportError:  # pragma: no cover - daqp ships with taskqp
    daqp = None

_INF = UNBOUNDED  # one value with the native path's compiled bounds

# Tight defaults: the cascade holds each level's optimum, so loose solves leak into priority.
DEFAULT_OPTIONS: dict[str, dict[str, object]] = {
    # measured on random mixed stacks: tighter settings make these back-ends fail more often
    "osqp": {
        "eps_abs": 1e-7,
        "eps_rel": 1e-7,
        "polishing": True,
        "max_iter": 100000,
        "verbose": False,
        "raise_error": False,
    },
    "proxqp": {  # without the duality-gap test it may stop far from the optimum, and say solved
        "eps_abs": 1e-9,
        "eps_rel": 0.0,
        "check_duality_gap": True,
        "eps_duality_gap_abs": 1e-9,
        "eps_duality_gap_rel": 0.0,
        "verbose": False,
    },
    "daqp": {"primal_tol": 1e-10},
}
_NO_OPTIONS: dict[str, object] = {}


@contextlib.contextmanager
def _quiet_stdout(active: bool) -> Iterator[None]:
    """Silence C-level writes to standard output (OSQP's polishing prints despite verbose=False)."""
    if not active:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def installed_solvers() -> list[str]:
    """QP back-ends usable by the cascade and the weighted scheme."""
    return list(qpsolvers.available_solvers)


def check_solver(name: str) -> str:
    """Return ``name`` if installed, else raise :class:`UnknownSolver` with the installed ones."""
    if name not in qpsolvers.available_solvers:
        raise UnknownSolver(name, installed_solvers())
    return name


# the arguments each back-end's function takes that are the problem, not an option
_PROBLEM_ARGUMENTS = {
    "daqp": {"H", "f", "A", "bupper", "blower", "sense", "break_points", "is_avi"},
    "proxqp": {"H", "g", "A", "b", "C", "l", "u", "l_box", "u_box", "x", "y", "z"},
}
_QPSOLVERS_ARGUMENTS = {"initvals", "verbose"}  # taken by every qpsolvers back-end


@functools.cache
def accepted_options(solver: str) -> frozenset[str] | None:
    """The option names a back-end accepts, read off the installed library (None: unknown).

    DAQP's from its ``solve`` signature (the native mode takes the same), ProxQP's from
    its dense ``solve`` signature, OSQP's from its settings structure (and qpsolvers'
    ``raise_error``), quadprog's ``factorized``; with qpsolvers' ``initvals`` and
    ``verbose`` for the cascade's back-ends other than DAQP.
    """
    if solver == "daqp":
        names = set(inspect.signature(daqp.solve).parameters)
        return frozenset(names - _PROBLEM_ARGUMENTS["daqp"] - {"primal_start", "dual_start"})
    if solver == "proxqp":
        from proxsuite import proxqp

        doc = proxqp.dense.solve.__doc__ or ""
        first = doc.splitlines()[0] if doc else ""
        names = set(re.findall(r"(\w+): ", first))
        return frozenset(names - _PROBLEM_ARGUMENTS["proxqp"])
    if solver == "osqp":
        from osqp.ext_builtin import OSQPSettings

        names = {n for n in dir(OSQPSettings()) if not n.startswith("_")}
        return frozenset(names | {"raise_error"} | _QPSOLVERS_ARGUMENTS)
    if solver == "quadprog":
        return frozenset({"factorized"} | _QPSOLVERS_ARGUMENTS)
    return None


def check_options(solver: str, options: Mapping[str, object]) -> None:
    """Raise :class:`InvalidSolverOption` if ``options`` holds a name ``solver`` does not take.

    Back-ends whose options taskqp cannot list are passed their options unchecked.
    """
    if not options:
        return
    accepted = accepted_options(solver)
    if accepted is None:
        return
    unknown = sorted(set(options) - accepted)
    if unknown:
        raise InvalidSolverOption(solver, unknown, sorted(accepted))


def clamped(
    lower: NDArray[np.float64], upper: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``lower`` and ``upper`` with ±inf as ±1e30, the back-ends' "unbounded" (new arrays).

    Every back-end's bounds and variable bounds go through here (qpsolvers' back-ends are
    given the finite sides only). A NaN stays NaN: DAQP and ProxQP leave a row of NaN bounds
    out, and the scheme's report says it is not met.
    """
    return np.maximum(lower, -_INF), np.minimum(upper, _INF)


def daqp_bounds(
    lower: NDArray[np.float64], upper: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intc]]:
    """DAQP's ``(bupper, blower, sense)`` of two-sided bounds.

    ±inf become ±1e30, DAQP's "unbounded"; equal bounds are equalities (sense 5): the rule
    :func:`taskqp._kernels.daqp_rows` applies to the native mode's rows. The
    arrays are new ones (DAQP takes writable arrays only, and the callers' serve reports).
    """
    bl, bu = clamped(lower, upper)
    sense = np.zeros(bu.size, dtype=np.intc)
    sense[bl == bu] = 5
    return bu, bl, sense


@dataclass(frozen=True, slots=True)
class QPSolution:
    """A back-end's answer to one QP.

    Attributes:
        x: The solution, finite; None when the back-end found none.
        status: The back-end's raw status (DAQP's exit flag, ProxQP's status, qpsolvers'
            ``"found"`` or its error), for the reports.
    """

    x: NDArray[np.float64] | None
    status: object

    @property
    def found(self) -> bool:
        """Whether the back-end gave a solution."""
        return self.x is not None


@dataclass(frozen=True, slots=True)
class QP:
    """``min ½xᵀPx + qᵀx  s.t.  lower ≤ Cx ≤ upper`` and, if given, ``lb ≤ x ≤ ub``.

    Equal bounds are equalities, infinite ones absent; ``lb`` and ``ub`` are both given or
    neither, and go to the back-end as variable bounds, not rows.
    """

    P: NDArray[np.float64]
    q: NDArray[np.float64]
    C: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    lb: NDArray[np.float64] | None = None
    ub: NDArray[np.float64] | None = None


def _finite(x: NDArray[np.float64] | None, ok: bool, status: object) -> QPSolution:
    """The solution if the back-end says so and it is finite; none otherwise."""
    return QPSolution(x if ok and x is not None and all_finite(x) else None, status)


def _solve_daqp(qp: QP, options: Mapping[str, object]) -> QPSolution:
    """DAQP: two-sided rows natively, the variable bounds as its first ``n`` rows."""
    upper, lower = qp.upper, qp.lower
    if qp.lb is not None and qp.ub is not None:
        upper = np.concatenate([qp.ub, upper]) if qp.C.shape[0] else qp.ub
        lower = np.concatenate([qp.lb, lower]) if qp.C.shape[0] else qp.lb
    bu, bl, sense = daqp_bounds(lower, upper)
    x, _f, flag, _info = daqp.solve(
        np.ascontiguousarray(qp.P),
        np.ascontiguousarray(qp.q),
        np.ascontiguousarray(qp.C),
        bu,
        bl,
        sense,
        **options,
    )
    return _finite(x, flag in (1, 2), int(flag))


def _solve_proxqp(qp: QP, options: Mapping[str, object]) -> QPSolution:
    """ProxQP's dense solver: equality rows apart, two-sided inequality rows natively.

    One-sided pairs would confuse its infeasibility test, so the rows stay two-sided.
    """
    from proxsuite import proxqp

    C, lower, upper = qp.C, qp.lower, qp.upper
    eq = (lower == upper) & np.isfinite(lower)
    C_in, (l_in, u_in) = C[~eq], clamped(lower[~eq], upper[~eq])
    rows = C_in.shape[0] > 0
    l_box, u_box = (None, None) if qp.lb is None or qp.ub is None else clamped(qp.lb, qp.ub)
    result = proxqp.dense.solve(
        qp.P,
        qp.q,
        C[eq] if np.any(eq) else None,
        lower[eq] if np.any(eq) else None,
        C_in if rows else None,
        l_in if rows else None,
        u_in if rows else None,
        l_box=l_box,
        u_box=u_box,
        **options,
    )
    solved = result.info.status == proxqp.QPSolverOutput.PROXQP_SOLVED
    return _finite(np.asarray(result.x), solved, str(result.info.status))


def _solve_qpsolvers(solver: str, qp: QP, options: Mapping[str, object]) -> QPSolution:
    """Any other back-end through qpsolvers: one-sided rows ``Gx ≤ h`` and ``Ax = b``."""
    C, lower, upper = qp.C, qp.lower, qp.upper
    finite_l, finite_u = np.isfinite(lower), np.isfinite(upper)
    eq = (lower == upper) & finite_l
    G = np.vstack([C[~eq & finite_u], -C[~eq & finite_l]])
    h = np.concatenate([upper[~eq & finite_u], -lower[~eq & finite_l]])
    lb, ub = (None, None) if qp.lb is None or qp.ub is None else clamped(qp.lb, qp.ub)
    problem = qpsolvers.Problem(
        qp.P,
        qp.q,
        G if G.shape[0] else None,
        h if h.shape[0] else None,
        C[eq] if np.any(eq) else None,
        lower[eq] if np.any(eq) else None,
        lb,
        ub,
    )
    try:
        with warnings.catch_warnings(), _quiet_stdout(solver == "osqp"):
            # qpsolvers converts dense matrices for OSQP and says so
            warnings.simplefilter("ignore", qpsolvers.warnings.SparseConversionWarning)
            warnings.simplefilter("ignore", UserWarning)  # "OSQP exited with status ..."
            solution = qpsolvers.solve_problem(problem, solver=solver, **options)  # type: ignore[arg-type]
    except (qpsolvers.QPError, ValueError) as exc:  # e.g. quadprog: "P is not positive definite"
        return QPSolution(None, f"{type(exc).__name__}: {exc}")
    if not solution.found or solution.x is None:
        status = solution.extras.get("status", "not found") if solution.extras else "not found"
        return QPSolution(None, status)
    return _finite(np.asarray(solution.x), True, "found")


# the back-ends with an adapter of their own; every other one goes through qpsolvers
_ADAPTERS: dict[str, Callable[[QP, Mapping[str, object]], QPSolution]] = {
    "daqp": _solve_daqp,
    "proxqp": _solve_proxqp,
}


def solve_qp(qp: QP, solver: str, options: Mapping[str, object] | None = None) -> QPSolution:
    """Solve a dense QP on ``solver``, with its :data:`DEFAULT_OPTIONS` under ``options``.

    Each back-end has one adapter (DAQP's and ProxQP's own calls, which take two-sided
    rows; qpsolvers for the others) and every adapter returns a :class:`QPSolution`.
    """
    defaults = DEFAULT_OPTIONS.get(solver, _NO_OPTIONS)
    opts = {**defaults, **options} if options else defaults
    adapter = _ADAPTERS.get(solver)
    if adapter is not None:
        return adapter(qp, opts)
    return _solve_qpsolvers(solver, qp, opts)
