"""Planes ``n·x + d = 0`` with a unit normal that points to the free side of the surface."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_points
from ..exceptions import InvalidPlane


@dataclass(frozen=True, init=False)
class Plane:
    """A plane ``n·x + d = 0`` with ``|n| = 1``.

    The normal points to the free side of the surface (toward the sensor, away from the
    material), so the signed distance ``δ = n·x + d`` is positive in free space.

    Args:
        a: First normal coefficient (any scale).
        b: Second normal coefficient.
        c: Third normal coefficient.
        d: Offset, in the same scale as ``(a, b, c)`` [m × |(a, b, c)|].

    Raises:
        InvalidPlane: The normal ``(a, b, c)`` is zero or a coefficient is not finite.
    """

    normal: NDArray[np.float64]
    offset: float

    def __init__(self, a: float, b: float, c: float, d: float):
        coefficients = (a, b, c, d)
        try:
            values = [float(x) for x in coefficients]
        except (TypeError, ValueError) as exc:
            raise InvalidPlane(coefficients) from exc
        if not all(math.isfinite(x) for x in values):
            raise InvalidPlane(values)
        norm = math.sqrt(values[0] ** 2 + values[1] ** 2 + values[2] ** 2)
        if norm < 1e-12:
            raise InvalidPlane(values)
        normal = np.array(values[:3]) / norm
        normal.setflags(write=False)
        object.__setattr__(self, "normal", normal)
        object.__setattr__(self, "offset", values[3] / norm)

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
        """Plane through ``point`` [m] with normal ``normal`` (normalized here)."""
        p = as_points("point", point)[0]
        n = as_points("normal", normal)[0]
        norm = float(np.linalg.norm(n))
        if norm < 1e-12:
            raise InvalidPlane((*n, 0.0))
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
            transform: ``T_ab``, mapping coordinates of this plane's frame ``b`` to frame ``a``.

        Returns:
            The plane in frame ``a``: ``n_a = R n_b``, ``d_a = d_b − n_a·p``.
        """
        n = transform.rotation @ self.normal
        return Plane(n[0], n[1], n[2], self.offset - float(n @ transform.translation))

    def oriented_toward(self, point: ArrayLike) -> Plane:
        """This plane, flipped if needed so that ``point`` lies on its positive (free) side."""
        return self if self.signed_distance(point)[0] >= 0.0 else self.flipped()

    def __repr__(self) -> str:
        a, b, c = self.normal
        return f"Plane({a:.6g}, {b:.6g}, {c:.6g}, {self.offset:.6g})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Plane):
            return NotImplemented
        return bool(np.allclose(self.coefficients, other.coefficients, rtol=0.0, atol=1e-12))

    def __hash__(self) -> int:
        return hash(tuple(np.round(self.coefficients, 12)))
