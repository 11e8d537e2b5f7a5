"""A point cloud as plane fitting takes it, and its least-squares plane.

A cloud is ``(k, 3)`` real, finite coordinates [m], in the sensor's frame, within
:data:`MAX_COORDINATE`. Its least-squares plane (total least squares) has the direction of
least scatter as its normal: the eigenvector of the smallest eigenvalue of the 3×3 scatter
matrix of the points. The helpers here work on raw ``(normal, offset)`` pairs for the inner
loops of RANSAC, of the extraction and of the reassignment (:mod:`.ransac`,
:mod:`.extraction`, :mod:`.reassignment`), which import them.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import real_array
from ..exceptions import InvalidInput, InvalidParameter, InvalidShape, NonFiniteValue
from .plane import Plane
from .plane_fit import PlaneFit, footprint

MAX_COORDINATE = 1e12
"""Largest coordinate [m] of a cloud's point: far beyond any sensor's range, and small
enough that the fits' sums of squares and cross products of cross products stay finite."""


class DegenerateCloud(InvalidInput):
    """A point cloud that defines no plane: empty, too few points, or collinear.

    Attributes:
        reason: What is wrong with it.
        count: Number of points received.
    """

    def __init__(self, reason: str, count: int):
        self.reason = reason
        self.count = count
        super().__init__(f"point cloud of {count} points: {reason}")


def _cloud(points: ArrayLike, minimum: int = 3) -> NDArray[np.float64]:
    """The cloud as a ``(k, 3)`` float array: real, finite, within ``MAX_COORDINATE``.

    Raises:
        InvalidType: Not real numbers (text, complex).
        InvalidShape: Not ``(k, 3)``.
        NonFiniteValue: A coordinate is NaN or infinite.
        InvalidParameter: A coordinate is beyond ``MAX_COORDINATE``.
        DegenerateCloud: Fewer than ``minimum`` points.
    """
    if type(points) is np.ndarray and points.dtype == np.float64:
        P = points  # a sensor's cloud: no copy
    else:
        P = real_array("points", points, ("k", 3))
    if P.ndim != 2 or P.shape[1] != 3:
        raise InvalidShape("points", ("k", 3), P.shape)
    largest = float(np.abs(P).max()) if P.size else 0.0
    if not largest <= MAX_COORDINATE:  # NaN compares False
        if not np.isfinite(P).all():
            raise NonFiniteValue("points")
        raise InvalidParameter("points", largest, f"coordinates within ±{MAX_COORDINATE:g} [m]")
    if P.shape[0] < minimum:
        raise DegenerateCloud(f"expected at least {minimum} points", P.shape[0])
    return P


def fit_plane(points: ArrayLike, collinear_tol: float = 1e-6) -> PlaneFit:
    """Least-squares plane through points: the normal is the direction of least scatter.

    Total least squares, from the eigenvectors of the 3×3 scatter matrix; the points count as
    collinear when the middle singular value is below ``collinear_tol`` times the largest.

    Raises:
        DegenerateCloud: Fewer than 3 points, or all on one line.
        NonFiniteValue: A coordinate is NaN or infinite.
    """
    P = _cloud(points)
    normal, offset, rms = _fit(P, collinear_tol)
    return PlaneFit(
        Plane.from_unit(normal, offset), np.arange(P.shape[0]), rms, *footprint(P, normal)
    )


def _fit(
    P: NDArray[np.float64], collinear_tol: float = 1e-6
) -> tuple[NDArray[np.float64], float, float]:
    """``(normal, offset, rms)`` of the least-squares plane of a checked cloud.

    The scatter matrix comes from the moments about the first point ``p₀``:
    ``QᵀQ − k c cᵀ`` with ``Q = P − p₀`` and ``c`` the mean of ``Q`` (the cancellation is
    at the scale of the cloud's spread, not of its distance). Its six entries are dot
    products of ``Q``'s three columns, each contiguous: for a few thousand points, several
    times faster than one matrix product of a ``(k, 3)`` array.

    Raises:
        DegenerateCloud: The points are collinear.
    """
    k = P.shape[0]
    # moments about one of the points, not the origin: no cancellation however far the
    # cloud lies (a collinear cloud 100 m away is still found collinear)
    origin = P[0]
    x, y, z = np.subtract(P.T, origin[:, None], order="C")  # Q's columns
    mx, my, mz = float(x.sum()) / k, float(y.sum()) / k, float(z.sum()) / k
    scatter = np.array(
        (
            (x.dot(x) - k * mx * mx, x.dot(y) - k * mx * my, x.dot(z) - k * mx * mz),
            (0.0, y.dot(y) - k * my * my, y.dot(z) - k * my * mz),
            (0.0, 0.0, z.dot(z) - k * mz * mz),
        )
    )
    eigenvalues, vectors = np.linalg.eigh(scatter, UPLO="U")
    s = np.sqrt(np.maximum(eigenvalues, 0.0)).tolist()  # singular values, ascending
    if s[1] <= collinear_tol * max(1.0, s[2]):
        raise DegenerateCloud("the points are collinear", k)
    normal = vectors[:, 0]  # unit length, from eigh
    nx, ny, nz = normal.tolist()
    offset = -float(normal @ origin) - (nx * mx + ny * my + nz * mz)
    return normal, offset, s[0] / math.sqrt(k)


def _oriented(
    normal: NDArray[np.float64], offset: float, point: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """The plane flipped if needed so that ``point`` is on its positive side."""
    return (normal, offset) if float(normal @ point) + offset >= 0.0 else (-normal, -offset)
