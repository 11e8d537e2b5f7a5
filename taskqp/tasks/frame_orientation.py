"""Orientation of a frame toward a target rotation (world)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import is_rotation
from ..exceptions import InvalidInput
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


def _as_rotation(value: ArrayLike) -> NDArray[np.float64]:
    R = np.array(value, dtype=float)
    if R.shape != (3, 3):
        raise InvalidInput(f"target: expected a 3×3 rotation matrix, got shape {R.shape}")
    if not np.all(np.isfinite(R)):
        raise InvalidInput("target: expected finite values, got NaN or inf")
    if not is_rotation(R):
        raise InvalidInput("target: expected a rotation matrix (orthonormal, det = +1)")
    return R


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
        self.frame = str(frame)
        self.target = _as_rotation(target)

    def set_target(self, target: ArrayLike) -> None:
        """Replace the target rotation (copied)."""
        self.target = _as_rotation(target)

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``log3(R*ᵀ R)`` [rad], shape ``(3,)``."""
        return np.array(pin.log3(self.target.T @ robot.frame_placement(self.frame).rotation))

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``Jlog3 · J_F^ang`` (LOCAL), shape ``(3, nv)``."""
        R = self.target.T @ robot.frame_placement(self.frame).rotation
        J = robot.frame_jacobian(self.frame, pin.ReferenceFrame.LOCAL)[3:]
        return pin.Jlog3(R) @ J
