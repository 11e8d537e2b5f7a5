"""A plane fitted to points, and its footprint: the patch of the plane its points cover.

A plane's inliers are the points near the whole infinite plane, which holds stray points of
other surfaces where they cross it; its footprint is the largest connected patch of them, on
a grid in the plane, bounded by its outer points along a few in-plane directions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .plane import Plane

OUTLINE_DIRECTIONS = 8
"""In-plane directions of a fit's footprint (its outer inliers both ways along each, evenly
spread over 180°): the smallest width they give is within ``1 − cos(90°/8)`` (2 %) of the
footprint's smallest width."""

PATCH_CELL = 0.03
"""Cell of the grid on which a fit's footprint is its largest connected patch [m]: wider
than the gaps between a depth image's neighbouring points on a surface seen at a slant.
A plane's inliers are the points near the whole infinite plane, which holds stray points of
other surfaces where they cross it (the floor beside a wall's foot), apart from its patch."""


@dataclass(frozen=True)
class PlaneFit:
    """A plane fitted to points.

    Attributes:
        plane: The plane (normal toward the sensor origin when extracted).
        inliers: Indices of the points within the threshold, into the cloud given.
        rms: Root-mean-square distance of the inliers to the plane [m].
        outline: ``(2m, 3)`` inliers that bound the footprint, in the plane's frame (see
            :func:`footprint`); None when not known. An affine function of the points (a
            signed distance to another plane) is smallest and largest over the footprint's
            convex hull at its vertices, which the outline samples.
        extent: The footprint's smallest width [m] (see :func:`footprint`; 0 when not
            known).
    """

    plane: Plane
    inliers: NDArray[np.intp]
    rms: float
    outline: NDArray[np.float64] | None = None
    extent: float = 0.0

    @property
    def count(self) -> int:
        """Number of inliers."""
        return int(self.inliers.size)

    def transformed(self, transform: pin.SE3) -> PlaneFit:
        """The fit in another frame (``T_ab`` maps this fit's frame ``b`` to ``a``)."""
        outline = None
        if self.outline is not None:  # p_a = R p_b + t
            outline = self.outline @ transform.rotation.T + transform.translation
        plane = self.plane.transformed(transform)
        return PlaneFit(plane, self.inliers, self.rms, outline, self.extent)


def footprint(
    points: NDArray[np.float64], normal: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """``(outline, extent)`` of a planar cloud: its patch's outer points, its smallest width.

    The patch is the largest 8-connected set of occupied cells of a grid of
    :data:`PATCH_CELL` in the plane (:func:`_largest_patch`). With ``(u, v)`` an
    orthonormal basis of the plane and ``e_k = cos θ_k u + sin θ_k v``, ``θ_k = kπ/m``
    (``m`` = :data:`OUTLINE_DIRECTIONS`), row ``k`` of the outline is the patch's point of
    largest ``e_k·p`` and row ``m + k`` its point of smallest; the extent is
    ``min_k (max e_k·p − min e_k·p)`` over the patch [m].

    Args:
        points: ``(k, 3)`` points of the plane, ``k ≥ 1``.
        normal: The plane's unit normal.
    """
    u = np.cross(normal, (1.0, 0.0, 0.0) if abs(normal[0]) < 0.9 else (0.0, 1.0, 0.0))
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    patch = points[_largest_patch(points @ np.array((u, v)).T, PATCH_CELL)]
    theta = np.pi * np.arange(OUTLINE_DIRECTIONS) / OUTLINE_DIRECTIONS
    directions = np.outer(np.cos(theta), u) + np.outer(np.sin(theta), v)  # (m, 3)
    along = patch @ directions.T  # (k, m)
    widths = along.max(axis=0) - along.min(axis=0)
    outer = np.concatenate((along.argmax(axis=0), along.argmin(axis=0)))
    return patch[outer], float(widths.min())


def _largest_patch(coords: NDArray[np.float64], cell: float) -> NDArray[np.bool_]:
    """Which 2-D points lie in the largest 8-connected patch of occupied ``cell`` cells.

    Each occupied cell starts with its own label and takes the largest label among its
    occupied neighbours until none changes: the labels are then the connected patches'.
    A cloud wider than 256 cells takes cells of its width over 256 (a bounded grid).
    """
    low = coords.min(axis=0)
    cell = max(cell, float(np.max(coords.max(axis=0) - low)) / 256)
    ij = ((coords - low) // cell).astype(np.intp)
    shape = tuple(ij.max(axis=0) + 1)
    occupied = np.zeros(shape, dtype=bool)
    occupied[ij[:, 0], ij[:, 1]] = True
    labels = np.where(occupied, np.arange(occupied.size).reshape(shape), -1)
    while True:
        padded = np.pad(labels, 1, constant_values=-1)
        spread = labels.copy()
        for di in (0, 1, 2):
            for dj in (0, 1, 2):
                np.maximum(spread, padded[di : di + shape[0], dj : dj + shape[1]], out=spread)
        spread[~occupied] = -1
        if np.array_equal(spread, labels):
            break
        labels = spread
    counts = np.bincount(labels[ij[:, 0], ij[:, 1]])
    return labels[ij[:, 0], ij[:, 1]] == counts.argmax()
