"""A constant speed on one joint: the paper's auxiliary motion (§4, second experiment)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._validation import RobotBinding, check_number
from ..task import Task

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

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
        InvalidJoint: ``joint`` is not a joint of the robot (the error lists them).
        InvalidParameter: ``velocity`` is not a finite number.
        WrongRobot: (from :meth:`linearize`) evaluated on another robot than its own.
    """

    def __init__(
        self,
        robot: Robot,
        joint: str | int,
        velocity: float,
        weight: float = 1.0,
        name: str | None = None,
    ):
        self._binding = RobotBinding(robot)  # checks that it is a Robot
        super().__init__(1.0, weight, name)
        self._index = robot.joint_velocity_index(joint)
        self._row = np.zeros((1, robot.nv))
        self._row[0, self._index] = 1.0
        self._row.setflags(write=False)
        self.velocity = velocity

    @property
    def index(self) -> int:
        """Index of the joint in ``q̇`` (fixed at construction)."""
        return self._index

    @property
    def velocity(self) -> float:
        """The joint speed ``ω`` asked for [rad/s].

        Set: checked.
        """
        return self._velocity

    @velocity.setter
    def velocity(self, value: float) -> None:
        self._velocity = check_number("velocity", value, unit="rad/s")

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """Zero: a velocity task has no position error, shape ``(1,)``."""
        return np.zeros(1)

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """The selection row ``e_jᵀ``, shape ``(1, nv)``, read-only.

        Raises:
            WrongRobot: ``robot`` is another model than the task was built for.
        """
        self._binding.check(robot, self)
        return self._row

    def feedforward(self, robot: Robot) -> NDArray[np.float64]:
        """``ω`` [rad/s], shape ``(1,)``: the row asks for this speed."""
        return np.array([self._velocity])
