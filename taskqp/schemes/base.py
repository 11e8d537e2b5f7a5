"""Results and settings shared by the schemes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .._kernels import plain, worst_violations
from ..stack import LevelRows, stack_rows
from ..task import Rows


@dataclass
class LevelReport:
    """What one priority level obtained.

    Attributes:
        index: Priority level (0 = highest).
        tasks: Names of the level's enabled tasks.
        rows: Number of rows.
        residual: Norm of the rows' violation at the returned ``q̇`` [task units / s].
        violation: Per-row violation (``A q̇`` minus its projection on the bounds).
        status: ``"optimal"`` (residual within tolerance), ``"infeasible"`` (solved in the
            least-squares sense), ``"empty"`` (no enabled task), ``"solver_failed"`` (the
            back-end found no solution) or ``"skipped"`` (below a failed level).
        raw_status: The back-end's own status where relevant.
    """

    index: int
    tasks: list[str]
    rows: int
    residual: float
    violation: NDArray[np.float64]
    status: str
    raw_status: object = None


@dataclass(slots=True)
class Timings:
    """Wall-clock times of one call to :func:`taskqp.solve` [s]."""

    build: float = 0.0
    solve: float = 0.0

    @property
    def total(self) -> float:
        """Build plus solve [s]."""
        return self.build + self.solve


class Outcome:
    """What a scheme returns besides ``q̇``: back-end statuses and statuses it imposes.

    Attributes:
        raw: The back-end's raw status, per level index (or one for every level).
        status: Statuses that override the one judged from the residual
            (``"solver_failed"``, ``"skipped"``), per level index.
        stacked: The stacked rows of every level, if the scheme built them.
    """

    __slots__ = ("raw", "stacked", "status")

    def __init__(
        self,
        raw: dict[int, object] | object = None,
        status: dict[int, str] | None = None,
        stacked: Rows | None = None,
    ):
        self.raw = raw
        self.status = status if status is not None else {}
        self.stacked = stacked


class SolveResult:
    """The joint velocity a scheme computed, with a report per level.

    Attributes:
        qdot: Joint velocity ``(nv,)`` [rad/s]; always finite.
        scheme: The scheme name.
        solver: The back-end used (``"numpy"`` for the projector).
        timings: Build and solve times.

    The per-level reports (:attr:`levels`) are computed when first asked for, at ``qdot``:
    a control loop that only reads ``qdot`` does not pay for them.
    """

    __slots__ = ("_levels", "_outcome", "_rows", "_tol", "qdot", "scheme", "solver", "timings")

    def __init__(
        self,
        qdot: NDArray[np.float64],
        scheme: str,
        solver: str,
        timings: Timings,
        rows: Sequence[LevelRows],
        outcome: Outcome,
        tol: float,
    ):
        self.qdot = qdot
        self.scheme = scheme
        self.solver = solver
        self.timings = timings
        self._rows = rows
        self._outcome = outcome
        self._tol = tol
        self._levels: list[LevelReport] | None = None

    @property
    def levels(self) -> list[LevelReport]:
        """One :class:`LevelReport` per level, highest priority first."""
        if self._levels is None:
            out = self._outcome
            reports = reports_at(self._rows, self.qdot, self._tol, stacked=out.stacked)
            for rep in reports:
                rep.raw_status = out.raw.get(rep.index) if isinstance(out.raw, dict) else out.raw
                forced = out.status.get(rep.index)
                if forced is not None and rep.status != "empty":
                    rep.status = forced
            self._levels = reports
        return self._levels

    @property
    def infeasible_levels(self) -> list[int]:
        """Indices of levels not met: least-squares only, failed or skipped.

        Read at every step of a loop, so it judges the worst violation of each level
        directly, without building the reports (the same statuses as :attr:`levels`).
        """
        bad = ("infeasible", "solver_failed", "skipped")
        if self._levels is not None:
            return [lv.index for lv in self._levels if lv.status in bad]
        forced = self._outcome.status
        sizes, indices = [], []
        for lv in self._rows:  # the non-empty levels
            if lv.size:
                sizes.append(lv.size)
                indices.append(lv.index)
        if not sizes:
            return []
        rows = self._outcome.stacked or stack_rows(self._rows)
        # a row's violation is the larger of its two gaps (negative inside the bounds)
        worst = worst_violations(
            plain(rows.A),
            plain(rows.lower),
            plain(rows.upper),
            plain(self.qdot),
            np.array(sizes, np.intp),
        ).tolist()
        tol = self._tol
        return [
            index
            for index, gap in zip(indices, worst, strict=True)
            if index in forced or not gap <= tol  # a NaN row is not met
        ]

    @property
    def residuals(self) -> NDArray[np.float64]:
        """Residual norm per level."""
        return np.array([lv.residual for lv in self.levels])

    def __repr__(self) -> str:
        return (
            f"SolveResult(scheme={self.scheme!r}, solver={self.solver!r}, "
            f"qdot={np.array2string(self.qdot, precision=4)})"
        )


@dataclass
class SchemeConfig:
    """Numerical settings of the schemes.

    Attributes:
        regularization: ``ε`` of ``½ε‖q̇‖²`` added to each level's QP [—].
        rank_tol: Singular values below ``rank_tol · max(1, σ_max)`` count as zero.
        feasibility_tol: A row violated by more than this counts as not met.
        damping: Damping ``μ`` of the projector's pseudo-inverses (0 = none).
        singular_threshold: ``ε`` of the projector's variable damping: singular values
            below it are damped, the others inverted exactly [row units / (rad/s)], > 0.
        singular_damping: ``λ_max`` of the projector's variable damping, its value at
            ``σ = 0`` [row units / (rad/s)], ≥ 0 (0 = none).
        level_weights: Weights of the levels in the weighted scheme (default ``1e-3**k``).
        weighted_regularization: ``ε`` of ``½ε‖q̇‖²`` in the weighted scheme's single QP [—].
        solver_options: Keyword arguments passed to the QP back-end.
    """

    regularization: float = 1e-9
    weighted_regularization: float = 1e-6
    rank_tol: float = 1e-9
    feasibility_tol: float = 1e-7
    damping: float = 0.0
    singular_threshold: float = 1e-3
    singular_damping: float = 1e-3
    level_weights: tuple[float, ...] | None = None
    solver_options: dict[str, object] = field(default_factory=dict)


def reports_at(
    levels: Sequence[LevelRows],
    qdot: NDArray[np.float64],
    tol: float,
    raw_status: object = None,
    stacked: Rows | None = None,
) -> list[LevelReport]:
    """The reports of every level at ``q̇``, computed in one pass over the stacked rows.

    Args:
        levels: The levels.
        qdot: The joint velocity to judge.
        tol: Feasibility tolerance.
        raw_status: The back-end status to record.
        stacked: ``stack_rows(levels)`` if the caller has it already.
    """
    sizes = [lv.rows.size for lv in levels]
    if sum(sizes) == 0:
        return [report(lv, qdot, tol, raw_status) for lv in levels]
    rows = stacked if stacked is not None else stack_rows(levels)
    value = rows.A @ qdot
    violation = value - np.minimum(np.maximum(value, rows.lower), rows.upper)
    counts = [m for m in sizes if m]
    starts = np.cumsum([0, *counts[:-1]])
    worst = np.maximum.reduceat(np.abs(violation), starts).tolist()
    norms = np.sqrt(np.add.reduceat(violation * violation, starts)).tolist()
    out = []
    start = 0
    j = 0
    for lv, m in zip(levels, sizes, strict=True):
        names = [t.name for t in lv.tasks]
        if m == 0:
            out.append(LevelReport(lv.index, names, 0, 0.0, np.zeros(0), "empty", raw_status))
            continue
        status = "optimal" if worst[j] <= tol else "infeasible"
        out.append(
            LevelReport(
                lv.index, names, m, norms[j], violation[start : start + m], status, raw_status
            )
        )
        start += m
        j += 1
    return out


def report(
    level: LevelRows, qdot: NDArray[np.float64], tol: float, raw_status: object = None
) -> LevelReport:
    """The report of a level at ``q̇``."""
    names = [t.name for t in level.tasks]
    if level.rows.size == 0:
        return LevelReport(level.index, names, 0, 0.0, np.zeros(0), "empty", raw_status)
    violation = level.rows.violation(qdot)
    residual = float(np.sqrt(violation @ violation))
    status = "optimal" if float(np.max(np.abs(violation))) <= tol else "infeasible"
    return LevelReport(level.index, names, level.rows.size, residual, violation, status, raw_status)
