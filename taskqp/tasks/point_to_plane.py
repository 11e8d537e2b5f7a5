"""Signed distance from a point of the robot to a plane (paper eq. 1–6, orientation corrected)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._kernels import point_plane_rows
from .._validation import as_points, check_name, check_number, check_type
from ..exceptions import InvalidInput
from ..geometry.plane import Plane
from ..task import Rows, Task

if TYPE_CHECKING:
    from ..robot import Robot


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
        self._coefficients: tuple[Plane, NDArray[np.float64]] | None = None  # (plane, (n, d))
        self._plane_frame = check_name("plane_frame", plane_frame)
        self._world_plane: Plane | None = None
        self.set_plane(plane)

    @property
    def target(self) -> float:
        """Desired signed distance ``d*`` [m]; set: checked."""
        return self._target

    @target.setter
    def target(self, value: float) -> None:
        self._target = check_number("target", value, unit="m")

    @property
    def plane(self) -> Plane:
        """The plane in ``plane_frame`` coordinates; set: as :meth:`set_plane` without a robot."""
        return self._plane

    @plane.setter
    def plane(self, value: Plane) -> None:
        self.set_plane(value)

    @property
    def plane_frame(self) -> str:
        """``"world"`` or the robot frame the plane is measured in; set: re-anchored."""
        return self._plane_frame

    @plane_frame.setter
    def plane_frame(self, value: str) -> None:
        self._plane_frame = check_name("plane_frame", value)
        self.set_plane(self._plane)

    @property
    def points(self) -> NDArray[np.float64]:
        """``(k, 3)`` points [m] in ``frame`` coordinates; set: checked and copied."""
        return self._points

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
        """``(δ, ∂δ/∂q)``: the distances and their Jacobian, from one frame look-up.

        ``(n, d)ᵀ T = (Rᵀn, n·p + d)`` is the plane in the frame, so
        ``δ = (Rᵀn)·M + n·p + d``; the rows are one compiled call
        (:func:`taskqp._kernels.point_plane_rows`) on the frame's pose and LOCAL Jacobian,
        which the tasks on the frame share.
        """
        plane = self._world_plane or self.world_plane(robot)
        if self._coefficients is None or self._coefficients[0] is not plane:
            self._coefficients = (plane, np.append(plane.normal, plane.offset))
        T, J = robot._frame_local(robot.frame_id(self.frame))
        return point_plane_rows(self._coefficients[1], T, self.points, J)

    def distance(self, robot: Robot) -> NDArray[np.float64]:
        """Signed distances ``δ`` [m] of the points to the plane, shape ``(k,)``."""
        return self._rows(robot)[0]

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``δ − d*`` [m], shape ``(k,)``."""
        return self.distance(robot) - self.target

    def interaction_matrix(self, robot: Robot) -> NDArray[np.float64]:
        """Rows ``[n_Fᵀ, (M × n_F)ᵀ]`` mapping the frame's LOCAL twist to ``δ̇``, ``(k, 6)``."""
        T = robot.frame_placement(self.frame).homogeneous
        plane = self.world_plane(robot)
        n_f = T[:3, :3].T @ plane.normal  # the normal in the frame
        return np.hstack([np.tile(n_f, (self.points.shape[0], 1)), np.cross(self.points, n_f)])

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``∂δ/∂q = L · J_F`` (LOCAL frame Jacobian), shape ``(k, nv)``."""
        return self._rows(robot)[1]

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``J q̇ = −λ (δ − d*)``, error and Jacobian from one frame look-up."""
        delta, A = self._rows(robot)
        goal = self._target
        target = self.desired_rates([d - goal for d in delta.tolist()])
        return Rows(A, target, target, self.row_weights(target.size))
