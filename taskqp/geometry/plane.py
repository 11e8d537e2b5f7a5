"""Planes ``n·x + d = 0`` with a unit normal that points to the free side of the surface."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_points, as_se3
from ..exceptions import InvalidPlane, InvalidShape


def _one_point(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """One finite 3-vector (``(3,)`` or ``(1, 3)``).

    Raises:
        InvalidShape: Not one point.
        NonFiniteValue: It holds NaN or inf.
    """
    points = as_points(name, value)
    if points.shape[0] != 1:
        raise InvalidShape(name, (3,), points.shape)
    return points[0]


@dataclass(frozen=True, init=False)
class Plane:
    """A plane ``n·x + d = 0`` with ``|n| = 1``.

    The normal points to the free side of the surface (toward the sensor, away from the
    material), so the signed distance ``δ = n·x + d`` is positive in free space.

    Args:
        a: First normal coefficient (any scale).
        b: Second normal coefficient.
        c: Third normal coefficient.
        d: Offset, in the same scale as ``(a, b, c)`` [m × ‖(a, b, c)‖].

    Raises:
        InvalidPlane: The normal ``(a, b, c)`` is zero, a coefficient is not a finite real
            number, or the offset ``d / |(a, b, c)|`` is not finite (a plane at infinity).
    """

    normal: NDArray[np.float64]
    offset: float

    def __init__(self, a: float, b: float, c: float, d: float):
        coefficients = (a, b, c, d)
        try:
            if any(isinstance(x, (str, bytes, complex, np.complexfloating)) for x in coefficients):
                raise TypeError
            values = [float(x) for x in coefficients]
        except (TypeError, ValueError) as exc:
            raise InvalidPlane(coefficients) from exc
        if not all(math.isfinite(x) for x in values):
            raise InvalidPlane(values)
        # hypot: no overflow of the squares (1e200) nor underflow (1e-200) on the way
        norm = math.hypot(values[0], values[1], values[2])
        if norm < 1e-12:
            raise InvalidPlane(values)
        if not math.isfinite(norm):  # every coefficient finite, the norm beyond 1.8e308
            values = [x / 4.0 for x in values]
            norm = math.hypot(values[0], values[1], values[2])
        offset = values[3] / norm
        if not math.isfinite(offset):
            raise InvalidPlane(values)
        normal = np.array(values[:3]) / norm
        normal.setflags(write=False)
        object.__setattr__(self, "normal", normal)
        object.__setattr__(self, "offset", offset)

    @classmethod
    def from_unit(cls, normal: NDArray[np.float64], offset: float) -> Plane:
        """A plane from a unit normal and an offset known to be valid (the checks skipped).

        For the inner loops of plane fitting; use the constructor for outside values.
        """
        plane = object.__new__(cls)
        unit = np.array(normal, dtype=float)
        unit.setflags(write=False)
        object.__setattr__(plane, "normal", unit)
        object.__setattr__(plane, "offset", float(offset))
        return plane

    @classmethod
    def from_point_normal(cls, point: ArrayLike, normal: ArrayLike) -> Plane:
        """Plane through ``point`` [m] with normal ``normal`` (normalized here).

        Raises:
            InvalidShape: ``point`` or ``normal`` is not one 3-vector.
            NonFiniteValue: One holds NaN or inf.
            InvalidPlane: ``normal`` is zero.
        """
        p = _one_point("point", point)
        n = _one_point("normal", normal)
        norm = math.hypot(*n.tolist())
        if norm < 1e-12:
            raise InvalidPlane((*n.tolist(), 0.0))
        n = n / norm
        return cls(n[0], n[1], n[2], -float(n @ p))

    @property
    def coefficients(self) -> NDArray[np.float64]:
        """The normalized ``(a, b, c, d)``."""
        return np.array([*self.normal, self.offset])

    def signed_distance(self, points: ArrayLike) -> NDArray[np.float64]:
        """Signed distances ``n·x + d`` [m] of points ``(k, 3)`` or ``(3,)``; > 0 free side."""
        p = as_points("points", points)
        return p @ self.normal + self.offset

    def project(self, points: ArrayLike) -> NDArray[np.float64]:
        """Orthogonal projections ``A = M − δ n`` of points onto the plane, shape ``(k, 3)``."""
        p = as_points("points", points)
        return p - np.outer(p @ self.normal + self.offset, self.normal)

    def flipped(self) -> Plane:
        """The same plane with the opposite normal (free side and material side swapped)."""
        n = -self.normal
        return Plane(n[0], n[1], n[2], -self.offset)

    def transformed(self, transform: pin.SE3) -> Plane:
        """The plane expressed in another frame.

        Args:
            transform: ``T_ab``, mapping coordinates of this plane's frame ``b`` to frame
                ``a``: a ``pin.SE3`` or a 4×4 homogeneous matrix.

        Returns:
            The plane in frame ``a``, with ``n_a = R n_b`` and ``d_a = d_b − n_a·p``.

        Raises:
            InvalidInput: ``transform`` is not a finite rigid transform.
        """
        if not isinstance(transform, pin.SE3):
            transform = as_se3("transform", transform)
        n = transform.rotation @ self.normal
        return Plane(n[0], n[1], n[2], self.offset - float(n @ transform.translation))

    def oriented_toward(self, point: ArrayLike) -> Plane:
        """This plane, flipped if needed so that ``point`` lies on its positive (free) side.

        Raises:
            InvalidShape: ``point`` is not one 3-vector.
            NonFiniteValue: It holds NaN or inf.
        """
        return (
            self if self.signed_distance(_one_point("point", point))[0] >= 0.0 else self.flipped()
        )

    def __repr__(self) -> str:
        a, b, c = self.normal
        return f"Plane({a:.6g}, {b:.6g}, {c:.6g}, {self.offset:.6g})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Plane):
            return NotImplemented
        return bool(np.allclose(self.coefficients, other.coefficients, rtol=0.0, atol=1e-12))

    def __hash__(self) -> int:
        return hash(tuple(np.round(self.coefficients, 12)))
