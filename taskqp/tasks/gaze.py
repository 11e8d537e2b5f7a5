"""Gaze: point an axis of a frame (a sensor's optical axis) at a point of the world."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._kernels import gaze_rows
from .._validation import as_vector, check_name
from ..exceptions import InvalidInput
from ..task import Rows, Task

if TYPE_CHECKING:
    from ..robot import Robot


class Gaze(Task):
    r"""Turn an axis ``a`` of a frame toward a target point ``p`` (keeps a scene in view).

    With ``w = R^T (p − o)`` the target in the frame and ``d = w / |w|``:

    .. math::

        e = a × d,\qquad
        \dot e = [a]_× \frac{I − d d^T}{|w|}\,[\,−I,\ [w]_×\,]\,(v, ω),\qquad
        J = [a]_× \frac{I − d d^T}{|w|}\,[\,−I,\ [w]_×\,]\,{}^F\!J_F(q)

    (``ẇ = w × ω − v`` for the frame's LOCAL twist). The error is zero when the axis points
    at the target; its three rows have rank 2 (a rotation about ``d`` changes nothing).

    Args:
        frame: The frame (e.g. ``"sensor"``).
        target: The point to look at [m], world frame.
        axis: The axis in the frame (the optical axis ``z`` by default).
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``frame`` is not a non-empty string, or ``target`` or ``axis`` not
            real numbers.
        InvalidShape: ``target`` or ``axis`` is not 3 coordinates.
        NonFiniteValue: ``target`` or ``axis`` holds NaN or inf.
        InvalidInput: ``axis`` is zero; (when evaluated) the frame is at the target.
        InvalidFrame: (when evaluated) the robot has no such frame.
    """

    def __init__(
        self,
        frame: str,
        target: ArrayLike,
        axis: ArrayLike = (0.0, 0.0, 1.0),
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(gain, weight, name)
        self.frame = check_name("frame", frame)
        self.target = target
        self.axis = axis

    @property
    def target(self) -> NDArray[np.float64]:
        """The point to look at [m], world frame; set: checked and copied."""
        return self._target

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = as_vector("target", value, 3)

    @property
    def axis(self) -> NDArray[np.float64]:
        """The unit axis in the frame; set: checked, copied and normalized."""
        return self._axis

    @axis.setter
    def axis(self, value: ArrayLike) -> None:
        a = as_vector("axis", value, 3)
        norm = float(np.linalg.norm(a))
        if norm < 1e-9:
            raise InvalidInput(f"axis: expected a non-zero vector, got {a.tolist()}")
        self._axis = a / norm

    def set_target(self, target: ArrayLike) -> None:
        """Replace the point to look at [m] (copied)."""
        self.target = target

    def _linearized(self, robot: Robot) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(e, J)`` from one frame look-up, in one compiled call.

        With ``w = Rᵀ (target − p)`` (the target in the frame), ``r = |w|``, ``d = w / r``
        and ``S = [a]×``: ``ẇ = −v + [w]× ω``, ``ḋ = (I − d dᵀ) ẇ / r`` and ``ė = S ḋ``, so
        ``J = M [−I, [w]×] J_F`` with ``M = S (I − d dᵀ) / r``
        (:func:`taskqp._kernels.gaze_rows`).
        """
        T, J6 = robot._frame_local(robot.frame_id(self.frame))
        e, J, r = gaze_rows(self.target, T, self.axis, J6)
        if not r >= 1e-9:
            raise InvalidInput(f"target: the frame {self.frame!r} is at the target point")
        return e, J

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``a × d``, shape ``(3,)`` (the sine of the angle between them, as a vector)."""
        return self._linearized(robot)[0]

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``∂(a × d)/∂q``, shape ``(3, nv)``."""
        return self._linearized(robot)[1]

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``J q̇ = −λ e``."""
        e, J = self._linearized(robot)
        target = self.desired_rates(e.tolist())
        return Rows(J, target, target, self.row_weights(3))
