"""Plane: normalization, validation, signed distance, flips and frame changes."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq


def test_coefficients_are_normalized() -> None:
    """(a, b, c, d) is scaled so that |n| = 1; the plane itself is unchanged."""
    plane = tq.Plane(0.0, 0.0, 2.0, -1.0)
    np.testing.assert_allclose(plane.normal, [0, 0, 1])
    assert plane.offset == pytest.approx(-0.5)
    assert plane.signed_distance([0.0, 0.0, 0.5])[0] == pytest.approx(0.0)


@pytest.mark.parametrize(
    "bad", [(0, 0, 0, 1), (0, 0, 1e-15, 0), (math.nan, 0, 1, 0), (0, 1, 0, math.inf)]
)
def test_zero_or_non_finite_normal_is_refused(bad: tuple) -> None:
    """A zero or non-finite normal raises InvalidPlane (a ValueError) naming the values."""
    with pytest.raises(tq.InvalidPlane) as info:
        tq.Plane(*bad)
    assert isinstance(info.value, ValueError)
    assert "non-zero normal" in str(info.value)


def test_signed_distance_positive_on_free_side() -> None:
    """δ = n·x + d is positive along the normal, negative behind."""
    plane = tq.Plane.from_point_normal([1.0, 2.0, 3.0], [0.0, 3.0, 4.0])
    points = np.array([[1.0, 2.0, 3.0], [1.0, 2.6, 3.8], [1.0, 1.4, 2.2]])
    np.testing.assert_allclose(plane.signed_distance(points), [0.0, 1.0, -1.0], atol=1e-12)


def test_flip_and_orientation() -> None:
    """flipped() negates δ; oriented_toward puts a point on the positive side."""
    plane = tq.Plane(1.0, 0.0, 0.0, -1.0)
    x = np.array([3.0, 0.0, 0.0])
    assert plane.flipped().signed_distance(x)[0] == pytest.approx(-plane.signed_distance(x)[0])
    for p in (plane, plane.flipped()):
        assert p.oriented_toward([0.0, 5.0, 0.0]).signed_distance([0.0, 5.0, 0.0])[0] > 0


def test_transformed_preserves_distances() -> None:
    """Expressing a plane in another frame keeps every point's signed distance."""
    rng = np.random.default_rng(0)
    plane = tq.Plane(*rng.normal(size=4))
    T_ab = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
    points_b = rng.normal(size=(5, 3))
    points_a = points_b @ T_ab.rotation.T + T_ab.translation
    np.testing.assert_allclose(
        plane.transformed(T_ab).signed_distance(points_a), plane.signed_distance(points_b)
    )


def test_projection_lies_on_plane() -> None:
    """project() gives A = M − δ n with δ(A) = 0 and M − A parallel to n."""
    plane = tq.Plane(0.2, -0.3, 0.9, 0.1)
    M = np.array([[0.5, 0.4, -0.2]])
    A = plane.project(M)
    assert plane.signed_distance(A)[0] == pytest.approx(0.0, abs=1e-14)
    np.testing.assert_allclose(np.cross(M[0] - A[0], plane.normal), 0.0, atol=1e-14)


def test_points_are_validated() -> None:
    """Points of the wrong shape or with NaN are refused."""
    plane = tq.Plane(0, 0, 1, 0)
    with pytest.raises(tq.InvalidShape):
        plane.signed_distance(np.zeros((2, 2)))
    with pytest.raises(tq.NonFiniteValue):
        plane.signed_distance([0.0, math.nan, 0.0])


def test_non_numeric_coefficients_are_named() -> None:
    """A coefficient that is not a number is refused with the values in the message."""
    with pytest.raises(tq.InvalidPlane, match="'x'"):
        tq.Plane("x", 0, 1, 0)  # type: ignore[arg-type]
