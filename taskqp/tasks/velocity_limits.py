"""Joint velocity limits as an inequality task."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._validation import RobotBinding, as_vector, check_number
from ..exceptions import InvalidParameter
from ..task import InequalityTask, Rows

if TYPE_CHECKING:
    from ..robot import Robot


class VelocityLimits(InequalityTask):
    r"""Bound every joint speed: ``−s v_max ≤ q̇ ≤ s v_max``.

    Args:
        robot: The robot.
        limits: Velocity limits ``(nv,)`` [rad/s] (the model's by default).
        scale: Fraction ``s ∈ (0, 1]`` of the limits to use.
        weight: Weight of the slack within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
        InvalidShape: ``limits`` does not have ``nv`` entries.
        NonFiniteValue: ``limits`` holds NaN or inf.
        InvalidParameter: A limit is not > 0, or ``scale`` not in ``(0, 1]``.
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
        self._A = np.eye(robot.nv)
        self._A.setflags(write=False)
        v = robot.velocity_limits if limits is None else limits
        s = check_number("scale", scale, 0.0, 1.0, low_open=True)
        self.limits = s * as_vector("limits", v, robot.nv)

    @property
    def limits(self) -> np.ndarray:
        """The bounds ``s v_max`` [rad/s] applied (read-only); set: checked, rows rebuilt.

        Raises:
            InvalidShape: Set to something other than ``nv`` entries.
            NonFiniteValue: Set to values holding NaN or inf.
            InvalidParameter: Set to a limit that is not > 0.
        """
        return self._upper

    @limits.setter
    def limits(self, value: ArrayLike) -> None:
        v = as_vector("limits", value, self._A.shape[0])
        if not np.all(v > 0):
            raise InvalidParameter("limits", v.tolist(), "velocity limits > 0 [rad/s]")
        # the rows never change until set again: built once, read-only
        self._lower = -v
        self._upper = v
        for array in (self._lower, self._upper):
            array.setflags(write=False)

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``I q̇ ∈ [−v, v]`` (read-only arrays, shared between steps).

        Raises:
            WrongRobot: ``robot`` is another model than the task was built for.
        """
        self._binding.check(robot, self)
        return Rows(self._A, self._lower, self._upper, self.row_weights(self._A.shape[0]), box=True)
