"""Gaze: point an axis of a frame (a sensor's optical axis) at a point of the world."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .. import _compiled
from .._validation import as_vector, check_name
from ..exceptions import InvalidInput
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


def gaze_rows(
    target: NDArray[np.float64],
    T: NDArray[np.float64],
    axis: NDArray[np.float64],
    J: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """``(e, ∂e/∂q, |w|)`` of the gaze error ``e = a × d``: the task's formula.

    Args:
        target: The point looked at ``p`` [m], world frame, shape ``(3,)``.
        T: ``T_wf`` of the frame, 4×4.
        axis: The unit axis ``a`` in the frame, shape ``(3,)``.
        J: The frame's LOCAL Jacobian ``ᶠJ_F``, ``(6, nv)``.

    With ``w = Rᵀ (p − o)``, ``r = |w|`` and ``d = w / r``: ``e = [a]× d`` and
    ``∂e/∂q = [a]× (I − d dᵀ) / r · (−J_v + [w]× J_ω)``. If ``r < 1e-9`` (the frame at the
    target) there is no direction: ``e`` and the rows are zeros, and the caller raises.
    """
    w = (target - T[:3, 3]).dot(T[:3, :3])
    r = float(np.sqrt(w.dot(w)))
    if not r >= 1e-9:  # NaN too
        return np.zeros(3), np.zeros((3, J.shape[1])), r
    d = w / r
    S = pin.skew(axis)
    M = S.dot(np.eye(3) - np.outer(d, d)) / r
    return S.dot(d), M.dot(pin.skew(w).dot(J[3:]) - J[:3]), r


ROWS: Callable[..., tuple[NDArray[np.float64], NDArray[np.float64], float]] = _compiled.gaze_rows
"""What the tasks compute their rows with: :func:`gaze_rows` compiled, the same formula.

``benchmarks/task_rows.py`` times the two side by side; the tests compare them.
"""


class Gaze(Task):
    r"""Turn an axis ``a`` of a frame toward a target point ``p`` (keeps a scene in view).

    With ``w = R^T (p − o)`` the target in the frame and ``d = w / |w|``:

    .. math::

        e = a × d,\qquad
        \dot e = [a]_× \frac{I − d d^T}{|w|}\,[\,−I,\ [w]_×\,]\,(v, ω),\qquad
        J = [a]_× \frac{I − d d^T}{|w|}\,[\,−I,\ [w]_×\,]\,{}^F\!J_F(q)

    (``ẇ = w × ω − v`` for the frame's LOCAL twist). The error is zero when the axis points
    at the target; its three rows have rank 2 (a rotation about ``d`` changes nothing).

    It is zero facing away too: ``|e| = sin θ`` (``θ`` from ``a`` to ``d``) falls past 90°,
    so from further than 90° off the task turns the axis away from the target and settles
    facing away, its level met. Start it with the target within 90° of the axis.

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
        self._memo: (
            tuple[
                object,
                NDArray[np.float64],
                NDArray[np.float64],
                tuple[NDArray[np.float64], NDArray[np.float64]],
            ]
            | None
        ) = None
        self.frame = check_name("frame", frame)
        self.target = target
        self.axis = axis
        _compiled.ready(ROWS)  # compiled (or loaded) now: no control step compiles it

    @property
    def target(self) -> NDArray[np.float64]:
        """The point to look at [m], world frame (a read-only view).

        Set: checked and copied.
        """
        view = self._target.view()
        view.setflags(write=False)  # set the attribute to change it: the rows follow
        return view

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = as_vector("target", value, 3)

    @property
    def axis(self) -> NDArray[np.float64]:
        """The unit axis in the frame (a read-only view).

        Set: checked, copied and normalized.
        """
        view = self._axis.view()
        view.setflags(write=False)
        return view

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

    def _rows(self, robot: Robot) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(e, ∂e/∂q)`` on the frame's shared pose and LOCAL Jacobian, through :data:`ROWS`.

        Computed once per robot update (the robot's :class:`~taskqp.robot.FrameState` is a
        new object after each), target and axis, for :meth:`error` and :meth:`jacobian`.

        Raises:
            InvalidInput: The frame is at the target (``|w| < 1e-9``): no direction.
        """
        state = robot.frame_state(self.frame)
        memo = self._memo
        if (
            memo is None
            or memo[0] is not state
            or memo[1] is not self._target
            or memo[2] is not self._axis
        ):
            e, A, r = ROWS(self._target, state.transform, self._axis, state.jacobian)
            if not r >= 1e-9:
                raise InvalidInput(f"target: the frame {self.frame!r} is at the target point")
            e.setflags(write=False)  # shared until the next update
            A.setflags(write=False)
            memo = self._memo = (state, self._target, self._axis, (e, A))
        return memo[3]

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``a × d`` (the sine of the angle between them, as a vector), ``(3,)``; read-only."""
        return self._rows(robot)[0]

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``∂(a × d)/∂q``, shape ``(3, nv)``; read-only (shared until the next update)."""
        return self._rows(robot)[1]
