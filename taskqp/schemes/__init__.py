"""Schemes that turn a :class:`~taskqp.Stack` into joint velocities.

- ``"hqp"``: hierarchical QP, strict priority, equalities and inequalities at any level;
- ``"projector"``: the null-space projector recursion, damped, with inequality rows
  saturated in the null space (SNS);
- ``"weighted"``: one QP with weights per level.
"""

from __future__ import annotations

import time

import numpy as np

from .. import _compiled
from .._validation import all_finite
from ..exceptions import InvalidInput, SolverFailed, TaskQPError, UnknownScheme, UnknownSolver
from ..robot import Robot
from ..stack import Stack, faulty_rows
from .base import LevelReport, LevelStatus, SchemeConfig, SolveResult, Timings
from .hqp import NATIVE, solve_cascade, solve_native
from .projector import solve_projector
from .qp import check_options, check_solver, installed_solvers
from .weighted import solve_weighted

SCHEMES = ("hqp", "projector", "weighted")
_DEFAULT_CONFIG = SchemeConfig()
_CHECKED: set[str] = set()  # back-ends found installed (the list does not change)
_DEFAULTS: dict[str, str] = {}  # the default back-end of each scheme, found once


def available_solvers(scheme: str = "hqp") -> list[str]:
    """Back-ends a scheme can use here (``"daqp_native"`` included for ``"hqp"``)."""
    if scheme not in SCHEMES:
        raise UnknownScheme(scheme, SCHEMES)
    if scheme == "projector":
        return ["numpy"]
    solvers = installed_solvers()
    return ([NATIVE] if scheme == "hqp" and "daqp" in solvers else []) + solvers


def _default_solver(scheme: str) -> str:
    solvers = available_solvers(scheme)
    if scheme == "hqp" and NATIVE in solvers:
        return NATIVE
    for preferred in ("daqp", "proxqp", "quadprog", "osqp"):
        if preferred in solvers:
            return preferred
    if not solvers:
        raise UnknownSolver("any", [])
    return solvers[0]


def prepare(scheme: str = "hqp") -> None:
    """Compile (or load from numba's cache) what a step of ``scheme`` calls, before the loop.

    A :class:`~taskqp.Stack` readies the kernels of every scheme's step when it is
    constructed (DAQP's rows, the feasibility check); the projector's own kernel is readied
    by its first solve, inside that control step, unless this is called first. The
    scenarios call it before their loops; a controller of a real robot should too.

    Raises:
        UnknownScheme: ``scheme`` is not one of ``SCHEMES``.
    """
    if scheme not in SCHEMES:
        raise UnknownScheme(scheme, SCHEMES)
    _compiled.ready(*_compiled.STEP_KERNELS)
    if scheme == "projector":
        _compiled.ready(_compiled.projector_solve)


def solve(
    robot: Robot,
    stack: Stack,
    scheme: str = "hqp",
    solver: str | None = None,
    config: SchemeConfig | None = None,
) -> SolveResult:
    """Joint velocities for a stack at the robot's current state.

    Args:
        robot: The robot, already updated at the current ``q``.
        stack: The prioritized tasks.
        scheme: ``"hqp"`` (default), ``"projector"`` or ``"weighted"``.
        solver: QP back-end: ``"daqp_native"`` (hqp default), or any installed
            ``qpsolvers`` back-end (``"daqp"``, ``"proxqp"``, ``"osqp"``, ``"quadprog"``…).
            Ignored by the projector.
        config: Numerical settings.

    Returns:
        A :class:`SolveResult`; ``qdot`` is always finite. A level that cannot be met is
        solved in the least-squares sense and reported as ``"infeasible"``.

    Raises:
        UnknownScheme: ``scheme`` is not one of ``SCHEMES``.
        UnknownSolver: ``solver`` is not installed.
        InvalidSolverOption: ``config.solver_options`` names an option the back-end does
            not accept (the message lists those it does).
        InvalidInput: ``robot``, ``stack`` or ``config`` is not of its type; or a scheme
            failed on a task's rows that no scheme can solve (a wrong shape, NaN or inf in
            ``A`` or in an equality's target, a lower bound above the upper): the error
            names the level and the task (:func:`taskqp.stack.faulty_rows`).
        SolverFailed: A back-end returned a non-finite vector (never expected: a level
            that no back-end solves is reported as ``"solver_failed"`` and the weighted
            scheme returns ``q̇ = 0``; if DAQP's native mode fails, the cascade takes over).
    """
    if scheme not in SCHEMES:
        raise UnknownScheme(scheme, SCHEMES)
    if not isinstance(robot, Robot):
        raise InvalidInput(f"robot: expected a taskqp.Robot, got {type(robot).__name__}")
    if not isinstance(stack, Stack):
        raise InvalidInput(
            f"stack: expected a taskqp.Stack (tq.Stack([[task, ...], ...])), got "
            f"{type(stack).__name__}"
        )
    cfg = _DEFAULT_CONFIG if config is None else config
    if not isinstance(cfg, SchemeConfig):
        raise InvalidInput(f"config: expected a SchemeConfig, got {type(cfg).__name__}")
    if scheme == "projector":
        used = "numpy"
    else:
        used = (
            solver or _DEFAULTS.get(scheme) or _DEFAULTS.setdefault(scheme, _default_solver(scheme))
        )
        if used == NATIVE:
            if scheme != "hqp":
                raise UnknownSolver(used, available_solvers(scheme))
            if "daqp" not in _CHECKED:
                _CHECKED.add(check_solver("daqp"))
        elif used not in _CHECKED:
            _CHECKED.add(check_solver(used))
        check_options("daqp" if used == NATIVE else used, cfg.solver_options)
    t0 = time.perf_counter()
    levels = stack.build(robot)
    t1 = time.perf_counter()
    nv = robot.nv
    try:
        if scheme == "projector":
            qdot, outcome = solve_projector(levels, nv, cfg)
        elif scheme == "weighted":
            qdot, outcome = solve_weighted(levels, nv, used, cfg)
        elif used == NATIVE:
            qdot, outcome, used = solve_native(levels, nv, cfg)
        else:
            qdot, outcome = solve_cascade(levels, nv, used, cfg)
    except TaskQPError:  # taskqp's own: it names what it found (the cascade's check, say)
        raise
    except (ValueError, IndexError, np.linalg.LinAlgError) as exc:  # numpy's, on the rows
        fault = faulty_rows(levels, nv)  # a task's rows the cause: named
        if fault is None:
            raise
        raise fault from exc
    t2 = time.perf_counter()
    finite = all_finite(qdot)
    if outcome.status or not finite:  # a level not solved: its tasks' rows the cause?
        failed = [lv for lv in levels if outcome.status.get(lv.index) == LevelStatus.SOLVER_FAILED]
        fault = faulty_rows(failed if finite else levels, nv)
        if fault is not None:
            raise fault
    if not finite:  # defensive: no back-end may leak a NaN
        raise SolverFailed(used, None, "non-finite solution")
    timings = Timings(t1 - t0, t2 - t1)
    return SolveResult(qdot, scheme, used, timings, levels, outcome, cfg.feasibility_tol)


__all__ = [
    "NATIVE",
    "SCHEMES",
    "LevelReport",
    "LevelStatus",
    "SchemeConfig",
    "SolveResult",
    "Timings",
    "available_solvers",
    "prepare",
    "solve",
]
