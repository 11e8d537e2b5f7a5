"""Orientation of a frame toward a target rotation (world)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_rotation, check_name
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


class FrameOrientation(Task):
    r"""Drive a frame's orientation to a target rotation ``R*`` (world).

    .. math::

        e = \log_3(R^{*T} R_{WF}(q)),\qquad J = J_{\log_3}(R^{*T}R_{WF})\,{}^F\!J_F^{\,ang}(q)

    Args:
        frame: Frame name.
        target: Target rotation matrix ``(3, 3)`` (copied).
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``frame`` is not a non-empty string, or ``target`` not real numbers.
        InvalidShape: ``target`` is not 3×3.
        NonFiniteValue: ``target`` holds NaN or inf.
        InvalidParameter: ``target`` is not a rotation.
        InvalidFrame: (when evaluated) the robot has no such frame.
    """

    def __init__(
        self,
        frame: str,
        target: ArrayLike,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(gain, weight, name)
        self.frame = check_name("frame", frame)
        self.target = target

    @property
    def target(self) -> NDArray[np.float64]:
        """The target rotation ``R*`` ``(3, 3)``, world frame.

        Set: checked and copied.
        """
        return self._target

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = as_rotation("target", value)

    def set_target(self, target: ArrayLike) -> None:
        """Replace the target rotation (copied)."""
        self.target = target

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``log3(R*ᵀ R)`` [rad], shape ``(3,)``."""
        return np.array(pin.log3(self.target.T @ robot.frame_placement(self.frame).rotation))

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``Jlog3 · J_F^ang`` (LOCAL), shape ``(3, nv)``."""
        R = self.target.T @ robot.frame_placement(self.frame).rotation
        J = robot.frame_jacobian(self.frame, pin.ReferenceFrame.LOCAL)[3:]
        return pin.Jlog3(R) @ J
