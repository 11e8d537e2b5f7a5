"""Joint posture: all joints toward a reference configuration."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import RobotBinding
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


class Posture(Task):
    r"""Drive the configuration to a reference ``q*``.

    .. math::

        e = q \ominus q^* \ (\text{pin.difference}(q^*, q)),\qquad
        J = \partial (q \ominus q^*) / \partial q \ (= I \text{ for revolute joints})

    Args:
        robot: The robot (sets the dimension).
        target: Reference configuration ``(nq,)`` [rad] (the robot's home if None).
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
        InvalidShape: ``target`` does not have ``nq`` entries.
        NonFiniteValue: ``target`` holds NaN or inf.
        InvalidInput: ``target`` holds a quaternion or a (cos, sin) pair not of unit norm.
        WrongRobot: (from :meth:`~taskqp.Task.linearize`, :meth:`error`, :meth:`jacobian`)
            evaluated on another robot than its own.
    """

    def __init__(
        self,
        robot: Robot,
        target: ArrayLike | None = None,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        self._binding = RobotBinding(robot)  # checks that it is a Robot
        super().__init__(gain, weight, name)
        self._robot = robot  # checks each target as one of its configurations
        # nq == nv: every joint is Euclidean (revolute, prismatic), q ⊖ q* = q − q* and J = I
        self._identity: NDArray[np.float64] | None = None
        if robot.nq == robot.nv:
            self._identity = np.eye(robot.nv)
            self._identity.setflags(write=False)
        self.target = robot.home if target is None else target

    @property
    def target(self) -> NDArray[np.float64]:
        """The reference configuration ``q*`` ``(nq,)`` [rad].

        Set: checked as a configuration of the robot (unit quaternions included) and
        copied.
        """
        return self._target

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = self._robot.check_configuration(value, "target")

    def set_target(self, target: ArrayLike) -> None:
        """Replace the reference configuration (copied)."""
        self.target = target

    @property
    def identity_jacobian(self) -> bool:
        """Every joint is Euclidean (``nq = nv``), so ``J = I`` and the rows may be bounds."""
        return self._identity is not None

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``q ⊖ q*`` [rad], shape ``(nv,)``."""
        self._binding.check(robot, self)
        return np.array(pin.difference(robot.model, self._target, robot.q))

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``∂(q ⊖ q*)/∂q``, shape ``(nv, nv)`` (the identity, read-only, if ``nq = nv``)."""
        self._binding.check(robot, self)
        if self._identity is not None:
            return self._identity
        return np.array(
            pin.dDifference(robot.model, self._target, robot.q, pin.ArgumentPosition.ARG1)
        )
