"""The robot's centre of mass toward a target point (world)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


class CenterOfMass(Task):
    r"""Drive the centre of mass ``c`` to a target point ``c*`` (world).

    .. math::

        e = c(q) − c^*,\qquad J = \frac{\partial c}{\partial q}(q)

    ``c`` is the mass-weighted mean of the links' centres of mass (Pinocchio's
    ``jacobianCenterOfMass``, once per robot update).

    Args:
        target: Target position ``c*`` [m], shape ``(3,)`` (copied).
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``target`` is not real numbers.
        InvalidShape: ``target`` is not 3 coordinates.
        NonFiniteValue: ``target`` holds NaN or inf.
    """

    def __init__(
        self,
        target: ArrayLike,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(gain, weight, name)
        self.target = target

    @property
    def target(self) -> NDArray[np.float64]:
        """The target position ``c*`` [m], world frame.

        Set: checked and copied.
        """
        return self._target

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = as_vector("target", value, 3)

    def set_target(self, target: ArrayLike) -> None:
        """Replace the target position [m] (copied)."""
        self.target = target

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``c − c*`` [m], shape ``(3,)``."""
        return robot.center_of_mass() - self.target

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``∂c/∂q``, shape ``(3, nv)``."""
        return robot.center_of_mass_jacobian()
