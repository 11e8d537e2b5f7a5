"""One QP ``min ½xᵀPx + qᵀx  s.t.  l ≤ Cx ≤ u`` on any installed back-end."""

from __future__ import annotations

import contextlib
import functools
import inspect
import os
import re
import sys
import warnings
from collections.abc import Iterator, Mapping

import numpy as np
import qpsolvers
from numpy.typing import NDArray

from .._kernels import UNBOUNDED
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


def daqp_bounds(
    lower: NDArray[np.float64], upper: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intc]]:
    """DAQP's ``(bupper, blower, sense)`` of two-sided bounds.

    ±inf become ±1e30, DAQP's "unbounded"; equal bounds are equalities (sense 5): the rule
    :func:`taskqp._kernels.daqp_rows` applies to the native mode's rows. The
    arrays are new ones (DAQP takes writable arrays only, and the callers' serve reports).
    """
    bu = np.minimum(upper, _INF)  # new arrays, with ±inf clamped
    bl = np.maximum(lower, -_INF)
    sense = np.zeros(bu.size, dtype=np.intc)
    sense[bl == bu] = 5
    return bu, bl, sense


def solve_qp(
    P: NDArray[np.float64],
    q: NDArray[np.float64],
    C: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    solver: str,
    options: dict[str, object] | None = None,
    lb: NDArray[np.float64] | None = None,
    ub: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64] | None, object]:
    """Solve a dense QP with two-sided linear constraints and optional variable bounds.

    ``lb ≤ x ≤ ub`` (both or neither) are passed to the back-end as bounds, not as rows.

    Returns:
        ``(x, status)``: ``x`` is None when the back-end found no solution; ``status`` is
        the back-end's raw status (an exit flag or a string).
    """
    defaults = DEFAULT_OPTIONS.get(solver, _NO_OPTIONS)
    opts = {**defaults, **options} if options else defaults
    if solver == "daqp":  # the fast path: two-sided bounds natively, no conversion
        if lb is not None and ub is not None:  # DAQP: the first n bounds apply to x itself
            if C.shape[0]:
                upper = np.concatenate([ub, upper])
                lower = np.concatenate([lb, lower])
            else:
                upper, lower = ub, lb
        bu, bl, sense = daqp_bounds(lower, upper)
        x, _f, flag, _info = daqp.solve(
            np.ascontiguousarray(P),
            np.ascontiguousarray(q),
            np.ascontiguousarray(C),
            bu,
            bl,
            sense,
            **opts,
        )
        ok = flag in (1, 2) and all_finite(x)
        return (x if ok else None), int(flag)
    if (
        solver == "proxqp"
    ):  # two-sided rows natively (one-sided pairs confuse its infeasibility test)
        from proxsuite import proxqp

        eq = (lower == upper) & np.isfinite(lower)
        C_in, l_in, u_in = C[~eq], lower[~eq], upper[~eq]
        result = proxqp.dense.solve(
            P,
            q,
            C[eq] if np.any(eq) else None,
            lower[eq] if np.any(eq) else None,
            C_in if C_in.shape[0] else None,
            np.where(np.isfinite(l_in), l_in, -_INF) if C_in.shape[0] else None,
            np.where(np.isfinite(u_in), u_in, _INF) if C_in.shape[0] else None,
            l_box=np.maximum(lb, -_INF) if lb is not None else None,
            u_box=np.minimum(ub, _INF) if ub is not None else None,
            **opts,
        )
        ok = result.info.status == proxqp.QPSolverOutput.PROXQP_SOLVED
        x = np.asarray(result.x)
        return (x if ok and np.all(np.isfinite(x)) else None), str(result.info.status)
    finite_l = np.isfinite(lower)
    finite_u = np.isfinite(upper)
    eq = (lower == upper) & finite_l
    G = np.vstack([C[~eq & finite_u], -C[~eq & finite_l]])
    h = np.concatenate([upper[~eq & finite_u], -lower[~eq & finite_l]])
    A = C[eq] if np.any(eq) else None
    b = lower[eq] if np.any(eq) else None
    problem = qpsolvers.Problem(
        P,
        q,
        G if G.shape[0] else None,
        h if h.shape[0] else None,
        A,
        b,
        np.maximum(lb, -_INF) if lb is not None else None,
        np.minimum(ub, _INF) if ub is not None else None,
    )
    try:
        with warnings.catch_warnings(), _quiet_stdout(solver == "osqp"):
            # qpsolvers converts dense matrices for OSQP and says so
            warnings.simplefilter("ignore", qpsolvers.warnings.SparseConversionWarning)
            warnings.simplefilter("ignore", UserWarning)  # "OSQP exited with status ..."
            solution = qpsolvers.solve_problem(problem, solver=solver, **opts)  # type: ignore[arg-type]
    except (qpsolvers.QPError, ValueError) as exc:  # e.g. quadprog: "P is not positive definite"
        return None, f"{type(exc).__name__}: {exc}"
    x = solution.x
    if not solution.found or x is None or not np.all(np.isfinite(x)):
        return None, solution.extras.get("status", "not found") if solution.extras else "not found"
    return np.asarray(x), "found"
