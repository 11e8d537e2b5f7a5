"""A constant speed on one joint: the paper's auxiliary motion (§4, second experiment)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..exceptions import InvalidInput
from ..task import Rows, Task

if TYPE_CHECKING:
    from ..robot import Robot


class JointVelocity(Task):
    r"""Ask one joint to move at a given speed: the row ``q̇_j = ω``.

    A velocity task has no position error: :meth:`error` is zero and the row asks for
    ``ω`` directly. Placed below the positioning tasks, the joint moves until that motion
    becomes incompatible with them (paper Fig. 5).

    Args:
        robot: The robot.
        joint: Joint name or velocity index.
        velocity: Desired joint speed ``ω`` [rad/s].
        weight: Weight within the level.
        name: Name in reports.
    """

    def __init__(
        self,
        robot: Robot,
        joint: str | int,
        velocity: float,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(1.0, weight, name)
        self.index = robot.joint_velocity_index(joint)
        self._nv = robot.nv
        speed = float(velocity)
        if not np.isfinite(speed):
            raise InvalidInput(f"velocity: expected a finite speed [rad/s], got {velocity!r}")
        self.velocity = speed

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """Zero: a velocity task has no position error, shape ``(1,)``."""
        return np.zeros(1)

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """The selection row ``e_jᵀ``, shape ``(1, nv)``."""
        J = np.zeros((1, robot.nv))
        J[0, self.index] = 1.0
        return J

    def linearize(self, robot: Robot) -> Rows:
        """The row ``q̇_j = ω``."""
        target = np.array([self.velocity])
        return Rows(self.jacobian(robot), target, target, self.row_weights(1))
