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


@dataclass(slots=True)
class Rows:
    """Linear rows on the joint velocity: ``lower ≤ A q̇ ≤ upper`` (equality where equal).

    Attributes:
        A: ``(m, nv)`` matrix.
        lower: ``(m,)`` lower bounds, ``-inf`` where unbounded.
        upper: ``(m,)`` upper bounds, ``+inf`` where unbounded.
        weight: ``(m,)`` non-negative weights of the rows within their level.
        box: ``A`` is the identity (joint and velocity limits, a posture of Euclidean
            joints): a scheme may pass inequality rows to the back-end as variable bounds,
            and add an equality task's cost on the diagonal.

    The arrays may be read-only and shared between steps (the limits' rows, the weights,
    the infinite side of the collision rows), and an equality's ``lower`` and ``upper`` may
    be one array: copy one before writing to it.
    """

    A: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    weight: NDArray[np.float64]
    box: bool = False

    @property
    def size(self) -> int:
        """Number of rows."""
        return int(self.A.shape[0])

    @property
    def is_equality(self) -> NDArray[np.bool_]:
        """Rows whose bounds coincide."""
        return np.asarray(self.lower == self.upper)

    def violation(self, qdot: NDArray[np.float64]) -> NDArray[np.float64]:
        """Signed distance of ``A q̇`` to the box ``[lower, upper]`` (0 where satisfied)."""
        value = self.A @ qdot
        return value - np.minimum(np.maximum(value, self.lower), self.upper)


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
    the rows ``J q̇ = −λ e``. Inequality tasks override :meth:`linearize`.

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
        """Name shown in reports; set to None: the class name."""
        return self._name

    @name.setter
    def name(self, value: str | None) -> None:
        if value is not None:
            check_type("name", value, str, "a string or None")
        self._name = value or type(self).__name__

    def desired_rates(self, errors: list[float]) -> NDArray[np.float64]:
        """:meth:`desired_rate` of a few errors given as floats, in scalars.

        The tasks' fast path for their few rows (numpy's calls cost more than the
        arithmetic on three numbers); a :meth:`desired_rate` overridden in a subclass, or
        replaced on the instance, is applied as it is.
        """
        if getattr(self.desired_rate, "__func__", None) is not Task.desired_rate:
            return self.desired_rate(np.array(errors))
        gain = -self._gain  # a float, checked when set
        if self._max_rate is None:
            return np.array([gain * e for e in errors])
        cap = self._max_rate
        low = -cap
        return np.array([min(max(gain * e, low), cap) for e in errors])

    def desired_rate(self, e: NDArray[np.float64]) -> NDArray[np.float64]:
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

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``J q̇ = −λ e`` at the robot's current state."""
        e = self.error(robot)
        target = self.desired_rate(e)
        return Rows(self.jacobian(robot), target, target, self.row_weights(e.size))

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
