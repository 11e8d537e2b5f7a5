"""The centroidal angular momentum toward a target rate (zero by default): a velocity task."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


class AngularMomentum(Task):
    r"""Ask for the angular momentum ``L`` about the centre of mass: the rows ``A_L q̇ = L*``.

    ``A_L`` is the angular part of the centroidal momentum map ``A_g`` (Orin & Goswami 2008;
    :meth:`~taskqp.Robot.centroidal_map`), ``h = (p, L) = A_g q̇``, world axes, ``L`` about
    the centre of mass [kg m²/s]:

    .. math::

        e = 0,\qquad J = A_g(q)_{[3:6]},\qquad J\,\dot q = L^*\ \text{(the feedforward)}

    A velocity task, like :class:`JointVelocity`: ``L`` is no function of ``q``, so the
    error is zero and the rows ask for ``L*`` directly (no gain). Below the tasks that
    move the robot (a hand reaching, the centre of mass), ``L* = 0`` spends the redundancy
    they leave on keeping the whole body's spin about its centre of mass small. It works on
    any robot, a fixed-base arm too.

    Args:
        target: Target angular momentum ``L*`` [kg m²/s], shape ``(3,)``, world axes
            (copied); zero by default.
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``target`` is not real numbers.
        InvalidShape: ``target`` is not 3 coordinates.
        NonFiniteValue: ``target`` holds NaN or inf.
    """

    def __init__(
        self,
        target: ArrayLike = (0.0, 0.0, 0.0),
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(1.0, weight, name)
        self.target = target

    @property
    def target(self) -> NDArray[np.float64]:
        """The target angular momentum ``L*`` [kg m²/s], world axes.

        Set: checked and copied.
        """
        return self._target

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = as_vector("target", value, 3)

    def set_target(self, target: ArrayLike) -> None:
        """Replace the target angular momentum [kg m²/s] (copied)."""
        self.target = target

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """Zero: a velocity task has no position error, shape ``(3,)``."""
        return np.zeros(3)

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``A_g[3:]``, shape ``(3, nv)``, read-only (shared until the next update)."""
        return robot.centroidal_map()[3:]

    def feedforward(self, robot: Robot) -> NDArray[np.float64]:
        """``L*`` [kg m²/s], shape ``(3,)``: the rows ask for this momentum."""
        return self._target.copy()
