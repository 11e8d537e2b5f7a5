"""Plane-to-plane constraint: k point-to-plane distances at points of one face of the part."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import as_points
from ..exceptions import InvalidInput
from ..geometry.plane import Plane
from .point_to_plane import PointToPlane


class PlaneToPlane(PointToPlane):
    r"""A face of the part kept parallel to a plane at a target distance (paper §2, Fig. 3).

    ``k`` ∈ {1, 2, 3} point-to-plane distances at non-collinear points ``M_i`` of the face,
    all driven to the same target ``d*``:

    .. math::

        e_i = n·M_i + d − d^*,\qquad J_i = [\,n_F^T,\ (M_i × n_F)^T\,]\,{}^F\!J_F(q)

    Three points fix one translation and two rotations; two points (a face resting on a
    line) fix two DoF; one point fixes one. Three plane-to-plane constraints with 3 + 2 + 1
    points constrain the six DoF of the part (paper Fig. 3b); 3 + 3 + 3 is redundant
    (Fig. 3c) and is handled by the rank tolerance of the schemes.

    Args:
        frame: Frame the points are attached to (e.g. ``"part"``).
        points: ``(k, 3)`` points of the face [m] in ``frame`` coordinates.
        plane: The plane (normal to the free side).
        target: Desired distance ``d*`` [m] of every point.
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        plane_frame: ``"world"`` or the robot frame the plane is measured in.
        name: Name in reports.
        max_rate: Cap on each distance's ``|δ̇*|`` [m/s] (None: no cap).
    """

    def __init__(
        self,
        frame: str,
        points: ArrayLike,
        plane: Plane,
        target: float = 0.0,
        gain: float = 1.0,
        weight: float = 1.0,
        plane_frame: str = "world",
        name: str | None = None,
        max_rate: float | None = None,
    ):
        super().__init__(frame, points, plane, target, gain, weight, plane_frame, name, max_rate)

    def _checked_points(self, value: ArrayLike) -> NDArray[np.float64]:
        """The points as a finite, C-ordered ``(k, 3)`` copy: 1–3 distinct, non-collinear."""
        pts = as_points("points", value)
        k = pts.shape[0]
        if k not in (1, 2, 3):
            raise InvalidInput(f"points: expected 1, 2 or 3 points (k, 3), got {pts.shape}")
        if k >= 2 and np.min(np.linalg.norm(pts[1:] - pts[0], axis=1)) < 1e-9:
            raise InvalidInput("points: expected distinct points, got repeated ones")
        if k == 3 and np.linalg.norm(np.cross(pts[1] - pts[0], pts[2] - pts[0])) < 1e-12:
            raise InvalidInput("points: expected 3 non-collinear points, got collinear ones")
        return pts
