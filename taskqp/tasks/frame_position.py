"""Position of a frame's origin toward a target point (world)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector, check_name
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


class FramePosition(Task):
    r"""Drive a frame's origin to a target position ``p*`` (world).

    .. math::

        e = p_{WF}(q) − p^*,\qquad J = {}^{W}\!J_F^{\,lin}(q)\ \text{(LOCAL\_WORLD\_ALIGNED)}

    Args:
        frame: Frame name.
        target: Target position [m], shape ``(3,)`` (copied).
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``frame`` is not a non-empty string, or ``target`` not real numbers.
        InvalidShape: ``target`` is not 3 coordinates.
        NonFiniteValue: ``target`` holds NaN or inf.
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
        """The target position ``p*`` [m], world frame.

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
        """``p − p*`` [m], shape ``(3,)``."""
        return np.array(robot.frame_placement(self.frame).translation) - self.target

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """Linear rows of the LOCAL_WORLD_ALIGNED Jacobian, shape ``(3, nv)``."""
        return robot.frame_jacobian(self.frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
