"""Task base class: a task linearizes the robot state into rows ``A q̇ ∈ [lower, upper]``."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from ._validation import check_positive, check_type

if TYPE_CHECKING:
    from .robot import Robot


def out_of_bounds(
    value: NDArray[np.float64], lower: NDArray[np.float64], upper: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``value`` less its projection on ``[lower, upper]``: 0 within, the signed excess outside.

    A row's violation, wherever one is judged (a level's report, the cascade's held rows):
    positive above ``upper``, negative below ``lower``, NaN where a bound or the value is.
    """
    return value - np.minimum(np.maximum(value, lower), upper)


@dataclass(slots=True)
class Rows:
    """Linear rows on the joint velocity: ``lower ≤ A q̇ ≤ upper`` (equality where equal).

    Attributes:
        A: ``(m, nv)`` matrix.
        lower: ``(m,)`` lower bounds, ``-inf`` where unbounded.
        upper: ``(m,)`` upper bounds, ``+inf`` where unbounded.
        weight: ``(m,)`` non-negative weights of the rows within their level.
        columns: ``(m,)`` increasing velocity indices where row ``i`` of ``A`` is the unit
            row of ``q̇[columns[i]]`` (joint and velocity limits, a posture of Euclidean
            joints), or None for general rows: a scheme may pass such inequality rows to
            the back-end as variable bounds, and add such an equality task's cost on the
            diagonal.

    The arrays may be read-only and shared between steps (the limits' rows, the weights,
    the infinite side of the collision rows), and an equality's ``lower`` and ``upper`` may
    be one array: copy one before writing to it.
    """

    A: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    weight: NDArray[np.float64]
    columns: NDArray[np.intp] | None = None

    @property
    def size(self) -> int:
        """Number of rows."""
        return int(self.A.shape[0])

    @property
    def box(self) -> bool:
        """``A`` is the identity: the rows are one per velocity, in order."""
        return self.columns is not None and self.columns.size == self.A.shape[1]

    @property
    def is_equality(self) -> NDArray[np.bool_]:
        """Rows whose bounds coincide."""
        return np.asarray(self.lower == self.upper)

    def violation(self, qdot: NDArray[np.float64]) -> NDArray[np.float64]:
        """Signed distance of ``A q̇`` to the box ``[lower, upper]`` (0 where satisfied)."""
        return out_of_bounds(self.A @ qdot, self.lower, self.upper)


_ALL_COLUMNS: dict[int, NDArray[np.intp]] = {}


def all_columns(nv: int) -> NDArray[np.intp]:
    """``0, 1, …, nv − 1`` (read-only, made once per ``nv``): the columns of an identity ``A``."""
    columns = _ALL_COLUMNS.get(nv)
    if columns is None:
        columns = _ALL_COLUMNS[nv] = np.arange(nv)
        columns.setflags(write=False)
    return columns


def shared_full(cache: dict[int, NDArray[np.float64]], m: int, value: float) -> NDArray[np.float64]:
    """``(m,)`` copies of ``value``, read-only, made once per ``m`` and kept in ``cache``."""
    rows = cache.get(m)
    if rows is None:
        rows = cache[m] = np.full(m, value)
        rows.setflags(write=False)
    return rows


class Task(ABC):
    """A task: an error ``e(q)`` with Jacobian ``J = ∂e/∂q``, or an inequality on ``q̇``.

    An equality task asks for the reference behaviour ``ė* = −λ e`` (paper eq. 9), that is
    the rows ``J q̇ = −λ e``: it gives :meth:`error` and :meth:`jacobian`, and the base
    class alone turns them into rows (:meth:`linearize`). An inequality task
    (:class:`InequalityTask`) gives its rows.

    ``gain``, ``weight``, ``name`` and ``max_rate`` may be set again between steps; each is
    checked when set, as in the constructor.

    Args:
        gain: ``λ ≥ 0`` [1/s].
        weight: Weight ``≥ 0`` of the task's rows within their priority level.
        name: Name shown in reports (the class name by default).
        max_rate: If set, each row's ``|ė*|`` is capped at this rate [error units/s], so a
            large error is closed at a bounded speed (and exponentially at the end).

    Raises:
        InvalidParameter: ``gain`` or ``weight`` negative or not finite, ``max_rate`` not
            None nor a finite number > 0.
        InvalidType: ``name`` neither None nor a string.
    """

    inequality: ClassVar[bool] = False

    def __init__(
        self,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
        max_rate: float | None = None,
    ):
        self.gain = gain
        self.weight = weight
        self.name = name  # None: the class name
        self.max_rate = max_rate

    @property
    def gain(self) -> float:
        """``λ ≥ 0`` [1/s] of ``ė* = −λ e``."""
        return self._gain

    @gain.setter
    def gain(self, value: float) -> None:
        self._gain = check_positive("gain", value, allow_zero=True, unit="1/s")

    @property
    def max_rate(self) -> float | None:
        """Cap on each row's ``|ė*|`` [error units/s], or None for no cap."""
        return self._max_rate

    @max_rate.setter
    def max_rate(self, value: float | None) -> None:
        self._max_rate = None if value is None else check_positive("max_rate", value)

    @property
    def name(self) -> str:
        """Name shown in reports.

        Set to None: the class name.
        """
        return self._name

    @name.setter
    def name(self, value: str | None) -> None:
        if value is not None:
            check_type("name", value, str, "a string or None")
        self._name = value or type(self).__name__

    def reference_rate(self, e: NDArray[np.float64]) -> NDArray[np.float64]:
        """``ė* = −λ e``, capped at ``max_rate`` if set."""
        rate = -self._gain * e
        cap = self._max_rate
        if cap is not None:  # two in-place ufuncs: cheaper than np.clip on small arrays
            np.minimum(rate, cap, out=rate)
            np.maximum(rate, -cap, out=rate)
        return rate

    @property
    def weight(self) -> float:
        """Weight ``≥ 0`` of the task's rows within their level."""
        return self._weight

    @weight.setter
    def weight(self, value: float) -> None:
        self._weight = check_positive("weight", value, allow_zero=True)
        self._weight_rows: dict[int, NDArray[np.float64]] = {}

    def row_weights(self, m: int) -> NDArray[np.float64]:
        """``(m,)`` copies of the weight, read-only and reused between steps."""
        return shared_full(self._weight_rows, m, self._weight)

    @abstractmethod
    def error(self, robot: Robot) -> NDArray[np.float64]:
        """Task error ``e(q)``, shape ``(m,)``."""

    @abstractmethod
    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """Task Jacobian ``∂e/∂q``, shape ``(m, nv)``."""

    def feedforward(self, robot: Robot) -> NDArray[np.float64] | None:
        """A rate ``ė_d`` [error units/s] added to ``−λ e``, or None for none (the default).

        A velocity task (a joint speed, say) has no position error: its error is zero and
        its rows ask for this rate.
        """
        return None

    @property
    def identity_jacobian(self) -> bool:
        """The Jacobian is the identity ``(nv, nv)`` (a posture of Euclidean joints, say).

        The rows then name their ``columns`` (all of them): a scheme may add their cost on
        the diagonal.
        """
        return False

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``J q̇ = ė* = ė_d − λ e`` at the robot's current state.

        The one place an equality task becomes rows: a task gives :meth:`error` and
        :meth:`jacobian` (and :meth:`feedforward` if it asks for a rate).
        """
        J = self.jacobian(robot)
        target = self.reference_rate(self.error(robot))
        rate = self.feedforward(robot)
        if rate is not None:
            target = target + rate
        columns = all_columns(J.shape[1]) if self.identity_jacobian else None
        return Rows(J, target, target, self.row_weights(target.size), columns)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, gain={self.gain}, weight={self.weight})"


class InequalityTask(Task):
    """A task whose rows bound ``q̇`` from one or both sides rather than fixing it."""

    inequality: ClassVar[bool] = True

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """Violation of the constraint at the current state (0 where it holds)."""
        rows = self.linearize(robot)
        return rows.violation(np.zeros(robot.nv))

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """The constrained rows ``A``."""
        return self.linearize(robot).A

    @abstractmethod
    def linearize(self, robot: Robot) -> Rows:
        """Rows ``lower ≤ A q̇ ≤ upper``."""
