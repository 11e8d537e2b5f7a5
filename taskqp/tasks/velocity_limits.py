"""Joint velocity limits as an inequality task."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_vector, check_positive
from ..exceptions import InvalidInput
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
    """

    def __init__(
        self,
        robot: Robot,
        limits: ArrayLike | None = None,
        scale: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(1.0, weight, name)
        v = as_vector("limits", robot.velocity_limits if limits is None else limits, robot.nv)
        if np.any(v <= 0):
            raise InvalidInput(f"limits: expected velocity limits > 0 [rad/s], got {v.tolist()}")
        s = check_positive("scale", scale)
        if s > 1.0:
            raise InvalidInput(f"scale: expected a value in (0, 1], got {s}")
        self.limits = s * v
        # the rows never change: built once, read-only
        self._A = np.eye(v.size)
        self._lower = -self.limits
        self._upper = self.limits.copy()
        for array in (self._A, self._lower, self._upper):
            array.setflags(write=False)

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``I q̇ ∈ [−v, v]`` (read-only arrays, shared between steps)."""
        return Rows(self._A, self._lower, self._upper, self.row_weights(self._A.shape[0]), box=True)
