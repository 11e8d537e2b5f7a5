"""Signed distance from a point of the robot to a plane (paper eq. 1–6, orientation corrected)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .. import _compiled
from .._validation import as_points, check_name, check_number, check_type
from ..exceptions import InvalidInput
from ..geometry.plane import Plane
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


def point_plane_rows(
    plane: NDArray[np.float64],
    T: NDArray[np.float64],
    points: NDArray[np.float64],
    J: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(δ, ∂δ/∂q)`` of points fixed in a frame to a world plane: the task's formula.

    Args:
        plane: ``(n, d)`` of the plane ``n·x + d = 0``, shape ``(4,)``.
        T: ``T_wf`` of the frame, 4×4.
        points: ``(k, 3)`` points ``M`` in the frame.
        J: The frame's LOCAL Jacobian ``ᶠJ_F``, ``(6, nv)``.

    ``(n_F, δ₀) = (n, d)ᵀ T`` is the plane in the frame, so ``δ = M n_F + δ₀``, and
    ``(M × n_F)ᵀ = Mᵀ [n_F]×`` makes the rows ``n_Fᵀ J_v + M [n_F]× J_ω``.
    """
    n = plane[:3]
    n_f = n.dot(T[:3, :3])
    delta = points.dot(n_f) + (n.dot(T[:3, 3]) + plane[3])
    return delta, n_f.dot(J[:3]) + points.dot(pin.skew(n_f).dot(J[3:]))


ROWS: Callable[..., tuple[NDArray[np.float64], NDArray[np.float64]]] = _compiled.point_plane_rows
"""What the tasks compute their rows with: :func:`point_plane_rows` compiled, the same formula.

``benchmarks/task_rows.py`` times the two side by side; the tests compare them.
"""


class PointToPlane(Task):
    r"""Distance from a point fixed in a frame to a plane, driven to a target distance.

    With the point ``M`` in the task frame ``F``, the plane ``n·x + d = 0`` (normal to the
    free side) and the twist ``(v, ω)`` of ``F`` in ``F``:

    .. math::

        e = δ − d^*,\quad δ = n·M + d,\qquad
        \dot δ = [\,n_F^T,\ (M × n_F)^T\,]\,(v, ω),\qquad
        J = [\,n_F^T,\ (M × n_F)^T\,]\,{}^F\!J_F(q)

    (DESIGN §1; the paper's eq. 6 is the same row with the normal flipped).

    Args:
        frame: Frame the point is attached to (e.g. ``"sensor"`` or ``"part"``).
        point: The point ``M`` [m] in ``frame`` coordinates, shape ``(3,)``.
        plane: The plane, in the world unless ``plane_frame`` names a robot frame.
        target: Desired signed distance ``d*`` [m].
        gain: ``λ`` [1/s] of ``ė* = −λ e`` (paper eq. 9).
        weight: Weight within the level.
        plane_frame: ``"world"`` or the robot frame the plane is measured in. A measured
            plane is taken as fixed in the world at the pose the frame has the first time
            the task is evaluated after :meth:`set_plane` (or after construction).
        name: Name in reports.
        max_rate: Cap on ``|δ̇*|`` [m/s] (None: no cap).

    ``point`` (``points``), ``plane``, ``plane_frame``, ``target``, ``gain``, ``weight`` and
    ``max_rate`` may be set again between steps, each checked when set.

    Raises:
        InvalidType: ``frame`` or ``plane_frame`` is not a non-empty string, ``point`` not
            real numbers, or ``plane`` not a :class:`~taskqp.Plane`.
        InvalidShape: ``point`` is not one point ``(3,)``.
        NonFiniteValue: ``point`` holds NaN or inf.
        InvalidParameter: ``target`` is not a finite number, or a gain, weight or rate is
            out of its range.
        InvalidFrame: (when evaluated) the robot has no such frame.
    """

    def __init__(
        self,
        frame: str,
        point: ArrayLike,
        plane: Plane,
        target: float = 0.0,
        gain: float = 1.0,
        weight: float = 1.0,
        plane_frame: str = "world",
        name: str | None = None,
        max_rate: float | None = None,
    ):
        super().__init__(gain, weight, name, max_rate)
        self.frame = check_name("frame", frame)
        self.points = point
        self.target = target
        self._plane_frame = check_name("plane_frame", plane_frame)
        self._coefficients: tuple[Plane, NDArray[np.float64]] | None = None  # (plane, (n, d))
        self._memo: (
            tuple[
                object, Plane, NDArray[np.float64], tuple[NDArray[np.float64], NDArray[np.float64]]
            ]
            | None
        ) = None
        self._world_plane: Plane | None = None
        self.set_plane(plane)
        _compiled.ready(ROWS)  # compiled (or loaded) now: no control step compiles it

    @property
    def target(self) -> float:
        """Desired signed distance ``d*`` [m].

        Set: checked.
        """
        return self._target

    @target.setter
    def target(self, value: float) -> None:
        self._target = check_number("target", value, unit="m")

    @property
    def plane(self) -> Plane:
        """The plane in ``plane_frame`` coordinates.

        Set: as :meth:`set_plane` without a robot.
        """
        return self._plane

    @plane.setter
    def plane(self, value: Plane) -> None:
        self.set_plane(value)

    @property
    def plane_frame(self) -> str:
        """``"world"`` or the robot frame the plane is measured in.

        Set: re-anchored.
        """
        return self._plane_frame

    @plane_frame.setter
    def plane_frame(self, value: str) -> None:
        self._plane_frame = check_name("plane_frame", value)
        self.set_plane(self._plane)

    @property
    def points(self) -> NDArray[np.float64]:
        """``(k, 3)`` points [m] in ``frame`` coordinates, read-only.

        Set: checked and copied.
        """
        view = self._points.view()
        view.setflags(write=False)  # set the attribute to change them: the rows follow
        return view

    @points.setter
    def points(self, value: ArrayLike) -> None:
        self._points = self._checked_points(value)

    def _checked_points(self, value: ArrayLike) -> NDArray[np.float64]:
        """The points as a finite, C-ordered ``(k, 3)`` copy; here exactly one."""
        points = as_points("point", value)
        if points.shape[0] != 1:
            raise InvalidInput(f"point: expected one point (3,), got {points.shape}")
        return points

    @property
    def point(self) -> NDArray[np.float64]:
        """The (first) point, frame coordinates [m]."""
        return self.points[0].copy()

    def set_plane(self, plane: Plane, robot: Robot | None = None) -> None:
        """Replace the plane (a new measurement).

        Args:
            plane: The plane in ``plane_frame`` coordinates.
            robot: If given and the plane is measured in a robot frame, anchor it in the
                world at the robot's current pose now; otherwise at the next evaluation.

        Raises:
            InvalidType: ``plane`` is not a :class:`~taskqp.Plane`.
        """
        check_type("plane", plane, Plane, "a taskqp.Plane")
        self._plane = plane
        self._world_plane = plane if self._plane_frame == "world" else None
        if robot is not None:
            self.world_plane(robot)

    def world_plane(self, robot: Robot) -> Plane:
        """The plane in world coordinates (anchoring a measured plane if not done yet)."""
        if self._world_plane is None:
            self._world_plane = self.plane.transformed(robot.frame_placement(self.plane_frame))
        return self._world_plane

    def _rows(self, robot: Robot) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(δ, ∂δ/∂q)`` on the frame's shared pose and LOCAL Jacobian, through :data:`ROWS`.

        Computed once per robot update (the robot's :class:`~taskqp.robot.FrameState` is a
        new object after each) and plane and points, for :meth:`error` and :meth:`jacobian`
        alike.
        """
        plane = self.world_plane(robot)
        if self._coefficients is None or self._coefficients[0] is not plane:
            self._coefficients = (plane, np.append(plane.normal, plane.offset))
        state = robot.frame_state(self.frame)
        memo = self._memo
        if (
            memo is None
            or memo[0] is not state
            or memo[1] is not plane
            or memo[2] is not self._points
        ):
            rows = ROWS(self._coefficients[1], state.transform, self._points, state.jacobian)
            for array in rows:  # shared until the next update
                array.setflags(write=False)
            memo = self._memo = (state, plane, self._points, rows)
        return memo[3]

    def distance(self, robot: Robot) -> NDArray[np.float64]:
        """Signed distances ``δ = n_F·M + δ₀`` [m] of the points to the plane, read-only."""
        return self._rows(robot)[0]

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``δ − d*`` [m], shape ``(k,)``."""
        return self._rows(robot)[0] - self._target

    def interaction_matrix(self, robot: Robot) -> NDArray[np.float64]:
        """Rows ``[n_Fᵀ, (M × n_F)ᵀ]`` mapping the frame's LOCAL twist to ``δ̇``, ``(k, 6)``."""
        n_f = self.world_plane(robot).normal.dot(robot.frame_state(self.frame).transform[:3, :3])
        return np.hstack([np.tile(n_f, (self.points.shape[0], 1)), self.points @ pin.skew(n_f)])

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``∂δ/∂q = [n_Fᵀ, (M × n_F)ᵀ] ᶠJ_F`` (LOCAL frame Jacobian), ``(k, nv)``; read-only."""
        return self._rows(robot)[1]
