"""The centre of mass kept over a support polygon, in velocity-damper form."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_name, real_array
from ..exceptions import InvalidInput, InvalidShape, InvalidType, NonFiniteValue
from ..task import Rows
from .damper import DamperTask, damper_bound

if TYPE_CHECKING:
    from ..robot import Robot


class SupportPolygon(DamperTask):
    r"""Keep the centre of mass's ground projection inside a convex polygon (world x, y).

    For each edge ``k`` of the polygon, with outward unit normal ``n_k`` and the edge's line
    ``n_k · p = b_k``, the projection ``c_xy`` of the centre of mass is ``d_k = b_k − n_k ·
    c_xy`` inside it. The velocity damper (:func:`~taskqp.tasks.damper.damper_bound`) bounds
    its rate:

    .. math::

        \dot d_k = −n_k^T J_{c,xy}\,\dot q \;≥\; −ξ\,\frac{d_k − d_s}{d_i − d_s}
        \quad\Longleftrightarrow\quad n_k^T J_{c,xy}\,\dot q \;≤\; ξ\,\frac{d_k − d_s}{d_i − d_s}

    on the edges within ``d_i``; the others are free (``+inf``). :meth:`of_contacts` builds
    the polygon from the footprints of contact frames (the convex hull of their corners).

    Args:
        vertices: The polygon's corners ``(k, 2)`` [m], world x and y, counter-clockwise,
            convex, ``k ≥ 3`` (copied).
        gain: ``ξ`` [m/s].
        influence: ``d_i`` [m].
        safety_distance: ``d_s`` [m], the margin kept inside every edge.
        weight: Weight of the slack within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``vertices`` is not real numbers.
        InvalidShape: ``vertices`` is not ``(k, 2)`` with ``k ≥ 3``.
        NonFiniteValue: ``vertices`` holds NaN or inf.
        InvalidInput: The polygon is not convex and counter-clockwise (an edge of zero
            length, a turn clockwise or a straight one).
        InvalidParameter: A damper setting is not a finite number in its range.
    """

    def __init__(
        self,
        vertices: ArrayLike,
        gain: float = 0.1,
        influence: float = 0.03,
        safety_distance: float = 0.01,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(gain, influence, safety_distance, weight, name)
        self.vertices = vertices

    @property
    def vertices(self) -> NDArray[np.float64]:
        """The polygon's corners ``(k, 2)`` [m].

        Set: checked, the edges computed again.
        """
        return self._vertices

    @vertices.setter
    def vertices(self, value: ArrayLike) -> None:
        v = real_array("vertices", value, ("k", 2))
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
            raise InvalidShape("vertices", ("k ≥ 3", 2), v.shape)
        if not np.all(np.isfinite(v)):
            raise NonFiniteValue("vertices")
        edges = np.roll(v, -1, axis=0) - v
        following = np.roll(edges, -1, axis=0)
        lengths = np.linalg.norm(edges, axis=1)
        turns = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]  # z of e × e+1
        if np.any(lengths <= 1e-9) or np.any(turns <= 0.0):
            raise InvalidInput(
                "vertices: expected the corners of a convex polygon, counter-clockwise, got "
                f"{np.array2string(v, precision=4)}"
            )
        self._vertices = v
        self._vertices.setflags(write=False)
        # outward normals (an edge turned clockwise) and the lines' offsets n·p = b
        self._normals = np.column_stack([edges[:, 1], -edges[:, 0]]) / lengths[:, None]
        self._offsets = np.einsum("ij,ij->i", self._normals, v)

    @classmethod
    def of_contacts(
        cls,
        robot: Robot,
        frames: Sequence[str],
        footprint: ArrayLike,
        gain: float = 0.1,
        influence: float = 0.03,
        safety_distance: float = 0.01,
        weight: float = 1.0,
        name: str | None = None,
    ) -> SupportPolygon:
        """The polygon of contact frames at the robot's current state.

        Args:
            robot: The robot, updated.
            frames: The contact frames (the soles, say).
            footprint: The corners of each frame's contact surface ``(m, 3)`` [m], in that
                frame (a sole's rectangle, say).
            gain: ``ξ`` [m/s].
            influence: ``d_i`` [m].
            safety_distance: ``d_s`` [m].
            weight: Weight of the slack within the level.
            name: Name in reports.

        Raises:
            InvalidType: ``frames`` is one name rather than a sequence of them.
            InvalidFrame: A frame is not the robot's.
            InvalidShape: ``footprint`` is not ``(m, 3)``.
        """
        if isinstance(frames, str):  # its letters would be taken for frames
            raise InvalidType("frames", "a sequence of frame names ([name] for one)", frames)
        corners = real_array("footprint", footprint, ("m", 3))
        if corners.ndim != 2 or corners.shape[1] != 3 or corners.shape[0] < 1:
            raise InvalidShape("footprint", ("m", 3), corners.shape)
        points = [
            robot.frame_placement(check_name("frames", frame)).act(corner)[:2]
            for frame in frames
            for corner in corners
        ]
        return cls(convex_hull(np.array(points)), gain, influence, safety_distance, weight, name)

    def distances(self, robot: Robot) -> NDArray[np.float64]:
        """``d_k`` [m] of the centre of mass's projection inside each edge (< 0: outside)."""
        return self._offsets - self._normals @ robot.center_of_mass()[:2]

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``n_kᵀ J_c,xy q̇ ≤ −damper_bound(d_k)``, one per edge (``+inf``: free)."""
        J = self._normals @ robot.center_of_mass_jacobian()[:2]
        d = self.distances(robot)
        upper = -damper_bound(d, self._gain, self._influence, self._safety_distance)
        k = d.size
        return Rows(J, np.full(k, -np.inf), upper, self.row_weights(k))


def convex_hull(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """The corners of the convex hull of ``(n, 2)`` points, counter-clockwise.

    Andrew's monotone chain: the points sorted by x then y, the lower and the upper chains
    each kept turning counter-clockwise (collinear points dropped).

    Raises:
        InvalidInput: The points span no area (fewer than 3 corners).
    """

    def cross(o: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    ordered = points[np.lexsort((points[:, 1], points[:, 0]))]
    chains = []
    for sweep in (ordered, ordered[::-1]):
        chain: list[NDArray[np.float64]] = []
        for p in sweep:
            while len(chain) >= 2 and cross(chain[-2], chain[-1], p) <= 0.0:
                chain.pop()
            chain.append(p)
        chains.append(chain[:-1])  # its last point is the other chain's first
    hull = np.array(chains[0] + chains[1])
    if hull.shape[0] < 3:
        raise InvalidInput(f"footprint: expected corners that span an area, got {points.tolist()}")
    return hull
