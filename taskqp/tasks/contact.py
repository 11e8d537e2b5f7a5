"""A contact: a frame held where it touches (a foot on the ground, a hand on a handle)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pinocchio as pin
from numpy.typing import NDArray

from .._validation import as_se3
from ..task import Task
from .frame_pose import FramePose
from .frame_position import FramePosition

if TYPE_CHECKING:
    from ..robot import Robot


class Contact(Task):
    r"""Hold a frame at its contact placement ``T_c``: the frame does not move.

    A 6-D contact (a flat foot) holds the frame's pose, as :class:`FramePose` to ``T_c``; a
    point contact holds its origin only, as :class:`FramePosition` to ``T_c``'s
    translation, and leaves it free to turn:

    .. math::

        e = \log_6(T_c^{-1} T_{WF}(q)) \ \text{(6-D)},\qquad e = p_{WF}(q) − p_c \
        \text{(point)}

    The gain ``λ`` corrects a drift of the integration; at the contact placement the rows
    ask ``J q̇ = 0``.

    Args:
        frame: Frame name.
        placement: The contact placement ``T_c`` (world; copied).
        point: A point contact (3 rows) instead of a 6-D one (6 rows).
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``frame`` is not a non-empty string, or ``placement`` neither a
            ``pin.SE3`` nor a matrix.
        InvalidShape: ``placement`` is a matrix that is not 4×4.
        NonFiniteValue: ``placement`` holds NaN or inf.
        InvalidParameter: ``placement`` is not a rigid transform.
        InvalidFrame: (when evaluated) the robot has no such frame.
    """

    def __init__(
        self,
        frame: str,
        placement: pin.SE3,
        point: bool = False,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(gain, weight, name)
        placement = as_se3("placement", placement)
        self._held: FramePose | FramePosition = (
            FramePosition(frame, placement.translation) if point else FramePose(frame, placement)
        )

    @property
    def frame(self) -> str:
        """The frame held."""
        return self._held.frame

    @property
    def point(self) -> bool:
        """Whether it is a point contact (its position held only)."""
        return isinstance(self._held, FramePosition)

    @classmethod
    def here(
        cls,
        robot: Robot,
        frame: str,
        point: bool = False,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ) -> Contact:
        """A contact at the frame's current placement on ``robot``.

        Raises:
            InvalidFrame: The robot has no such frame.
        """
        return cls(frame, robot.frame_placement(frame), point, gain, weight, name)

    def error(self, robot: Robot) -> NDArray:
        """The held task's error: ``(6,)`` [m, rad] or ``(3,)`` [m]."""
        return self._held.error(robot)

    def jacobian(self, robot: Robot) -> NDArray:
        """The held task's Jacobian: ``(6, nv)`` or ``(3, nv)``."""
        return self._held.jacobian(robot)
