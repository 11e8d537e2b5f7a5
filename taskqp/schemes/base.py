"""Results and settings shared by the schemes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from .._compiled import plain, worst_violations
from .._validation import check_positive
from ..exceptions import InvalidInput
from ..stack import LevelRows, stack_rows
from ..task import Rows, out_of_bounds


class LevelStatus(str, Enum):
    """What a level obtained; each member equals its string (``LevelStatus.OPTIMAL == "optimal"``).

    Attributes:
        OPTIMAL: Every row within ``feasibility_tol`` of its scale.
        INFEASIBLE: Not every row met: solved in the least-squares sense.
        EMPTY: No enabled task.
        SOLVER_FAILED: No back-end found a solution.
        SKIPPED: Below a failed level.
    """

    OPTIMAL = "optimal"
    INFEASIBLE = "infeasible"
    EMPTY = "empty"
    SOLVER_FAILED = "solver_failed"
    SKIPPED = "skipped"

    def __str__(self) -> str:
        return self.value


NOT_MET = frozenset({LevelStatus.INFEASIBLE, LevelStatus.SOLVER_FAILED, LevelStatus.SKIPPED})
"""The statuses of a level whose rows the returned ``q̇`` does not meet."""


@dataclass
class LevelReport:
    """What one priority level obtained.

    Attributes:
        index: Priority level (0 = highest).
        tasks: Names of the level's enabled tasks.
        rows: Number of rows.
        residual: Norm of the rows' violation at the returned ``q̇`` [task units / s].
        violation: Per-row violation (``A q̇`` minus its projection on the bounds).
        status: A :class:`LevelStatus` (equal to its string): ``"optimal"``,
            ``"infeasible"``, ``"empty"``, ``"solver_failed"`` or ``"skipped"``.
        raw_status: The back-end's own status where relevant.
        worst: The largest signed gap of a row out of its bounds over its scale
            (:func:`relative_gaps`): positive out of them, negative inside (a margin), −inf
            where no row has a finite bound; ``≤ feasibility_tol`` exactly when the level
            is met (NaN if a row is NaN).
    """

    index: int
    tasks: list[str]
    rows: int
    residual: float
    violation: NDArray[np.float64]
    status: LevelStatus
    raw_status: object = None
    worst: float = 0.0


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
        recoveries: What the scheme did when a back-end failed or returned an answer it
            could not keep, one sentence each, in order.
    """

    __slots__ = ("raw", "recoveries", "stacked", "status")

    def __init__(
        self,
        raw: dict[int, object] | object = None,
        status: dict[int, LevelStatus] | None = None,
        stacked: Rows | None = None,
        recoveries: list[str] | None = None,
    ):
        self.raw = raw
        self.status = status if status is not None else {}
        self.stacked = stacked
        self.recoveries = recoveries if recoveries is not None else []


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

    __slots__ = (
        "_levels",
        "_outcome",
        "_rows",
        "_tol",
        "_violations",
        "qdot",
        "scheme",
        "solver",
        "timings",
    )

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
        self._violations: dict[int, float] | None = None

    @property
    def levels(self) -> list[LevelReport]:
        """One :class:`LevelReport` per level, highest priority first."""
        if self._levels is None:
            out = self._outcome
            reports = reports_at(self._rows, self.qdot, self._tol, stacked=out.stacked)
            for rep in reports:
                rep.raw_status = out.raw.get(rep.index) if isinstance(out.raw, dict) else out.raw
                forced = out.status.get(rep.index)
                if forced is not None and rep.status != LevelStatus.EMPTY:
                    rep.status = forced
            self._levels = reports
        return self._levels

    @property
    def violations(self) -> dict[int, float]:
        """Per non-empty level, its rows' largest relative violation at :attr:`qdot`.

        A row's violation is the larger of its two gaps out of its bounds over its scale
        (:func:`relative_gaps`): ``≤ 0`` when every row is met, NaN when a row is NaN. A
        level is met when this is at most the scheme's ``feasibility_tol`` and it is not
        one of :attr:`unsolved_levels` (:attr:`infeasible_levels`). Computed once, without
        building the reports; a copy.
        """
        return dict(self._worst())

    def _worst(self) -> dict[int, float]:
        """:attr:`violations` itself, made on first use (the properties here read it)."""
        if self._violations is None:
            sizes, indices = [], []
            for lv in self._rows:  # the non-empty levels
                if lv.size:
                    sizes.append(lv.size)
                    indices.append(lv.index)
            worst: list[float] = []
            if sizes:
                rows = self._outcome.stacked or stack_rows(self._rows)
                worst = worst_violations(
                    plain(rows.A),
                    plain(rows.lower),
                    plain(rows.upper),
                    plain(self.qdot),
                    np.array(sizes, np.intp),
                ).tolist()
            self._violations = dict(zip(indices, worst, strict=True))
        return self._violations

    @property
    def unsolved_levels(self) -> list[int]:
        """Indices of the non-empty levels no back-end solved: failed, or skipped below one.

        Such a level is not met whatever its rows give at :attr:`qdot` (its status
        ``"solver_failed"`` or ``"skipped"``); read without building the reports.
        """
        return [index for index in self._worst() if index in self._outcome.status]

    @property
    def infeasible_levels(self) -> list[int]:
        """Indices of levels not met (least-squares only, failed or skipped).

        Read at every step of a loop, so it judges each level's :attr:`violations`
        directly, without building the reports (the same statuses as :attr:`levels`).
        """
        if self._levels is not None:
            return [lv.index for lv in self._levels if lv.status in NOT_MET]
        unsolved, tol = self.unsolved_levels, self._tol
        return [
            index
            for index, gap in self._worst().items()
            if index in unsolved or not gap <= tol  # a NaN row is not met
        ]

    @property
    def recoveries(self) -> list[str]:
        """What the scheme did where a back-end failed, one sentence each (empty if none).

        For example a level whose QP the chosen back-end could not solve, handed to
        another back-end, or DAQP's hierarchical mode leaving a level unmet that the
        cascade then met.
        """
        return list(self._outcome.recoveries)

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
        feasibility_tol: The one tolerance that decides whether a row is met: its
            violation at most ``feasibility_tol`` times the row's scale
            (:func:`row_scales`). A level is ``"optimal"`` if every row is met and
            ``"infeasible"`` otherwise; the cascade holds the rows of a level it met to
            this tolerance, whatever the levels below ask.
        damping: Damping ``μ`` of the projector's pseudo-inverses (0 = none).
        singular_threshold: ``ε`` of the variable damping (:func:`variable_damping`):
            singular values below it are damped, the others inverted exactly
            [row units / (rad/s)], > 0.
        singular_damping: ``λ_max`` of the variable damping, its value at ``σ = 0``
            [row units / (rad/s)], ≥ 0 (0 = none).
        level_weights: Weights of the levels in the weighted scheme (default ``1e-3**k``).
        weighted_regularization: ``ε`` of ``½ε‖q̇‖²`` in the weighted scheme's single QP [—].
        solver_options: Keyword arguments passed to the QP back-end, checked against the
            options it accepts (:func:`taskqp.schemes.qp.check_options`) when solving.

    Raises:
        InvalidInput: A setting is negative, not finite, or of the wrong type.
    """

    regularization: float = 1e-9
    weighted_regularization: float = 1e-6
    rank_tol: float = 1e-9
    feasibility_tol: float = 1e-9
    damping: float = 0.0
    singular_threshold: float = 1e-3
    singular_damping: float = 1e-3
    level_weights: tuple[float, ...] | None = None
    solver_options: dict[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in (
            "regularization",
            "weighted_regularization",
            "rank_tol",
            "damping",
            "singular_damping",
        ):
            setattr(self, name, check_positive(name, getattr(self, name), allow_zero=True))
        self.feasibility_tol = check_positive("feasibility_tol", self.feasibility_tol)
        self.singular_threshold = check_positive("singular_threshold", self.singular_threshold)
        if self.level_weights is not None:
            weights = tuple(
                check_positive(f"level_weights[{k}]", w, allow_zero=True)
                for k, w in enumerate(self.level_weights)
            )
            self.level_weights = weights
        if not isinstance(self.solver_options, dict) or not all(
            isinstance(key, str) for key in self.solver_options
        ):
            raise InvalidInput(
                "solver_options: expected a dict of option names to values, got "
                f"{self.solver_options!r}"
            )


def least_squares_cost(
    A: NDArray[np.float64], b: NDArray[np.float64], w: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(AᵀWA, −AᵀWb)``: the quadratic form of ``½‖W^½(A q̇ − b)‖²``, less its constant.

    The weighted rows' cost, wherever a scheme makes one (the weighted scheme's levels, the
    native mode's last level as DAQP's objective); ``W = diag(w)``.
    """
    Aw = A.T * w
    return Aw @ A, -(Aw @ b)


def variable_damping(s: NDArray[np.float64], config: SchemeConfig) -> NDArray[np.float64]:
    r"""``λ²(σ)`` of singular values ``s``: the variable damping of Chiaverini (1997).

    .. math::

        λ^2(σ) = λ_{max}^2 \max\left(0,\; 1 − (σ/ε)^2\right)

    with ``ε = singular_threshold`` and ``λ_max = singular_damping``: zero for ``σ ≥ ε``, so a
    level whose singular values are all above ``ε`` is solved exactly; below, the damped
    inverse ``σ / (σ² + λ²)`` stays under ``1/ε`` (with the defaults ``λ_max = ε``), so a
    level adds at most its target over ``ε`` to ``‖q̇‖``, at any configuration.
    """
    ratio = s / config.singular_threshold
    return config.singular_damping**2 * np.maximum(0.0, 1.0 - ratio * ratio)


def row_scales(
    A: NDArray[np.float64], lower: NDArray[np.float64], upper: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The scale of each row ``lᵢ ≤ aᵢ·q̇ ≤ uᵢ``: ``max(‖aᵢ‖, |lᵢ|, |uᵢ|)``, finite bounds only.

    A row's violation is judged relative to it, so that a tolerance means the same for a
    joint speed [rad/s], a distance rate [m/s] and a row scaled by a weight.
    """
    norms = np.sqrt(np.einsum("ij,ij->i", A, A))
    lo = np.where(np.isfinite(lower), np.abs(lower), 0.0)
    up = np.where(np.isfinite(upper), np.abs(upper), 0.0)
    return np.maximum(norms, np.maximum(lo, up))


def relative_gaps(
    A: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    qdot: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Each row's ``max(lᵢ − aᵢ·q̇, aᵢ·q̇ − uᵢ)`` over its :func:`row_scales` (≤ 0: met).

    A row of scale 0 (``aᵢ = 0`` and bounds 0) is met; a NaN row gives NaN (never met).
    """
    value = A @ qdot
    gap = np.maximum(lower - value, value - upper)
    scale = row_scales(A, lower, upper)
    return np.divide(gap, scale, out=np.minimum(gap, 0.0), where=scale > 0.0)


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
        tol: Feasibility tolerance, relative to each row's scale (:func:`row_scales`).
        raw_status: The back-end status to record.
        stacked: ``stack_rows(levels)`` if the caller has it already.
    """
    sizes = [lv.rows.size for lv in levels]
    if sum(sizes) == 0:
        return [
            LevelReport(
                lv.index,
                [t.name for t in lv.tasks],
                0,
                0.0,
                np.zeros(0),
                LevelStatus.EMPTY,
                raw_status,
            )
            for lv in levels
        ]
    rows = stacked if stacked is not None else stack_rows(levels)
    violation = out_of_bounds(rows.A @ qdot, rows.lower, rows.upper)
    gaps = relative_gaps(rows.A, rows.lower, rows.upper, qdot)
    out = []
    start = 0
    for lv, m in zip(levels, sizes, strict=True):
        names = [t.name for t in lv.tasks]
        if m == 0:
            out.append(
                LevelReport(lv.index, names, 0, 0.0, np.zeros(0), LevelStatus.EMPTY, raw_status)
            )
            continue
        part = violation[start : start + m]
        worst = float(np.max(gaps[start : start + m]))
        # a NaN row is not met
        status = LevelStatus.OPTIMAL if worst <= tol else LevelStatus.INFEASIBLE
        residual = float(np.sqrt(part @ part))
        out.append(LevelReport(lv.index, names, m, residual, part, status, raw_status, worst))
        start += m
    return out


def report(
    level: LevelRows, qdot: NDArray[np.float64], tol: float, raw_status: object = None
) -> LevelReport:
    """The report of a level at ``q̇``."""
    return reports_at([level], qdot, tol, raw_status)[0]
