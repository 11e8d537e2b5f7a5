"""Joint velocity limits as an inequality task."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._validation import RobotBinding, check_number, real_array
from ..exceptions import InvalidParameter, InvalidShape
from ..task import InequalityTask, Rows

if TYPE_CHECKING:
    from ..robot import Robot


class VelocityLimits(InequalityTask):
    r"""Bound every joint speed: ``−s v_max ≤ q̇ ≤ s v_max``.

    A limit of ``inf`` leaves its velocity unbounded (a free flyer's, whose model gives
    none): one row per bounded velocity, all of them on a fixed-base arm.

    Args:
        robot: The robot.
        limits: Velocity limits ``(nv,)`` [rad/s] (the model's by default).
        scale: Fraction ``s ∈ (0, 1]`` of the limits to use.
        weight: Weight of the slack within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
        InvalidShape: ``limits`` does not have ``nv`` entries.
        InvalidParameter: A limit is not > 0 (NaN included), or ``scale`` not in ``(0, 1]``.
        WrongRobot: (from :meth:`linearize`) evaluated on another robot than its own.
    """

    def __init__(
        self,
        robot: Robot,
        limits: ArrayLike | None = None,
        scale: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        self._binding = RobotBinding(robot)  # checks that it is a Robot
        super().__init__(1.0, weight, name)
        self._nv = robot.nv
        v = robot.velocity_limits if limits is None else limits
        s = check_number("scale", scale, 0.0, 1.0, low_open=True)
        self.limits = s * self._checked(v)

    def _checked(self, value: ArrayLike) -> np.ndarray:
        """``value`` as ``nv`` limits, each > 0 (``inf``: unbounded)."""
        v = real_array("limits", value, (self._nv,))
        if v.shape != (self._nv,):
            raise InvalidShape("limits", (self._nv,), v.shape)
        if not np.all(v > 0):  # NaN too
            raise InvalidParameter(
                "limits", v.tolist(), "velocity limits > 0 [rad/s] (inf: unbounded)"
            )
        return v

    @property
    def limits(self) -> np.ndarray:
        """The bounds ``s v_max`` [rad/s] applied (read-only).

        Set: checked, rows rebuilt.

        Raises:
            InvalidShape: Set to something other than ``nv`` entries.
            InvalidParameter: Set to a limit that is not > 0 (NaN included).
        """
        return self._limits

    @limits.setter
    def limits(self, value: ArrayLike) -> None:
        v = self._checked(value)
        # the rows never change until set again: built once, read-only
        self._limits = v
        index = np.flatnonzero(np.isfinite(v))  # the bounded velocities
        self._A = np.eye(self._nv)[index]
        self._lower = -v[index]
        self._upper = v[index]
        self._columns = index  # row i is the unit row of q̇[index[i]]
        for array in (self._limits, self._A, self._lower, self._upper, self._columns):
            array.setflags(write=False)

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``q̇ᵢ ∈ [−vᵢ, vᵢ]`` of the bounded velocities (read-only, shared between steps).

        Raises:
            WrongRobot: ``robot`` is another model than the task was built for.
        """
        self._binding.check(robot, self)
        m = self._A.shape[0]
        return Rows(self._A, self._lower, self._upper, self.row_weights(m), self._columns)
