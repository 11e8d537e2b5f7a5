"""Bad input to planes, plane extraction and the plane tracker: named errors with messages.

Each case names the call, the exact error class and a fragment of its message; the good
neighbours beside them (a plane of huge coefficients, a cloud far from the origin) still work.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.geometry import (
    ExtractionConfig,
    PlaneFit,
    PlaneTracker,
    extract_planes,
    fit_plane,
    ransac_plane,
)
from taskqp.geometry.least_squares import MAX_COORDINATE

NAN = float("nan")
SHELF = tq.Plane(0.0, 0.0, 1.0, -0.1)


def _cloud(scale: float = 1.0) -> np.ndarray:
    """Two walls of 200 points each, in front of the origin, times ``scale``."""
    rng = np.random.default_rng(0)
    a = np.column_stack([rng.uniform(-0.5, 0.5, 200), rng.uniform(-0.5, 0.5, 200), np.ones(200)])
    b = np.column_stack([np.full(200, 0.6), rng.uniform(-0.5, 0.5, 200), rng.uniform(0.5, 1, 200)])
    return np.vstack([a, b]) * scale


def _tracker() -> PlaneTracker:
    return PlaneTracker({"shelf": SHELF})


CASES: dict[str, tuple[Callable[[], object], type[Exception], str]] = {
    # Plane
    "Plane zero normal": (lambda: tq.Plane(0, 0, 0, 1), tq.InvalidPlane, "non-zero normal"),
    "Plane text": (lambda: tq.Plane("x", 0, 1, 0), tq.InvalidPlane, r"\('x', 0, 1, 0\)"),
    "Plane complex": (lambda: tq.Plane(1j, 0, 1, 0), tq.InvalidPlane, "finite, non-zero"),
    "Plane NaN": (lambda: tq.Plane(NAN, 0, 1, 0), tq.InvalidPlane, r"\(nan, 0.0, 1.0, 0.0\)"),
    "Plane at infinity": (
        lambda: tq.Plane(1e-11, 0.0, 0.0, 1e300),
        tq.InvalidPlane,
        r"plane \(a, b, c, d\) = \(1e-11, 0.0, 0.0, 1e\+300\)",
    ),
    "from_point_normal two normals": (
        lambda: tq.Plane.from_point_normal([0, 0, 0], [[1, 0, 0], [0, 1, 0]]),
        tq.InvalidShape,
        r"normal: expected shape \(3,\), got \(2, 3\)",
    ),
    "from_point_normal zero normal": (
        lambda: tq.Plane.from_point_normal([0, 0, 0], [0, 0, 0]),
        tq.InvalidPlane,
        "non-zero normal",
    ),
    "from_point_normal NaN point": (
        lambda: tq.Plane.from_point_normal([NAN, 0, 0], [0, 0, 1]),
        tq.NonFiniteValue,
        "point: expected finite values",
    ),
    "transformed by a 3×3": (
        lambda: SHELF.transformed(np.eye(3)),
        tq.InvalidShape,
        "transform: expected a pin.SE3 or a 4×4 homogeneous matrix",
    ),
    "transformed by text": (
        lambda: SHELF.transformed("identity"),
        tq.InvalidType,
        "transform: expected a pin.SE3 or a 4×4 homogeneous matrix, got str",
    ),
    "transformed by a scaled 4×4": (
        lambda: SHELF.transformed(2.0 * np.eye(4)),
        tq.InvalidParameter,
        "transform: expected a rigid transform",
    ),
    "signed_distance of text": (
        lambda: SHELF.signed_distance("abc"),
        tq.InvalidType,
        r"points: expected real numbers of shape \('k', 3\), got str 'abc'",
    ),
    "signed_distance complex": (
        lambda: SHELF.signed_distance([1j, 0, 0]),
        tq.InvalidType,
        "points: expected real numbers",
    ),
    "project (k, 2)": (
        lambda: SHELF.project(np.zeros((4, 2))),
        tq.InvalidShape,
        r"points: expected shape \('k', 3\), got \(4, 2\)",
    ),
    "oriented_toward two points": (
        lambda: SHELF.oriented_toward(np.zeros((2, 3))),
        tq.InvalidShape,
        r"point: expected shape \(3,\), got \(2, 3\)",
    ),
    # extraction
    "extract max_planes=-1": (
        lambda: extract_planes(_cloud(), ExtractionConfig(max_planes=-1)),
        tq.InvalidParameter,
        "max_planes: expected an integer >= 1, got -1",
    ),
    "extract max_planes=1.5": (
        lambda: extract_planes(_cloud(), ExtractionConfig(max_planes=1.5)),
        tq.InvalidParameter,
        "max_planes: expected an integer >= 1, got 1.5",
    ),
    "extract min_inliers=-1": (
        lambda: extract_planes(_cloud(), ExtractionConfig(min_inliers=-1)),
        tq.InvalidParameter,
        "min_inliers: expected an integer >= 3, got -1",
    ),
    "extract iterations=0": (
        lambda: extract_planes(_cloud(), ExtractionConfig(iterations=0)),
        tq.InvalidParameter,
        "iterations: expected an integer >= 1, got 0",
    ),
    "extract iterations=1.5": (
        lambda: extract_planes(_cloud(), ExtractionConfig(iterations=1.5)),
        tq.InvalidParameter,
        "iterations: expected an integer >= 1, got 1.5",
    ),
    "extract threshold=NaN": (
        lambda: extract_planes(_cloud(), ExtractionConfig(threshold=NAN)),
        tq.InvalidParameter,
        r"threshold: expected a finite number > 0 \[m\], got nan",
    ),
    "extract rng=3": (
        lambda: extract_planes(_cloud(), rng=3),
        tq.InvalidType,
        "rng: expected a numpy.random.Generator or None, got int 3",
    ),
    "extract a cloud scaled by 1e200": (
        lambda: extract_planes(_cloud(1e200)),
        tq.InvalidParameter,
        r"points: expected coordinates within ±1e\+12 \[m\], got 1(\.\d+)?e\+200",
    ),
    "extract text": (
        lambda: extract_planes("abc"),
        tq.InvalidType,
        "points: expected real numbers",
    ),
    "extract complex cloud": (
        lambda: extract_planes(np.ones((10, 3)) * 1j),
        tq.InvalidType,
        "points: expected real numbers",
    ),
    "extract NaN cloud": (
        lambda: extract_planes(np.vstack([_cloud(), [NAN, 0, 0]])),
        tq.NonFiniteValue,
        "points: expected finite values",
    ),
    "extract (k, 2) cloud": (
        lambda: extract_planes(np.zeros((10, 2))),
        tq.InvalidShape,
        r"points: expected shape \('k', 3\), got \(10, 2\)",
    ),
    "extract one hint, not a list": (
        lambda: extract_planes(_cloud(), hints=SHELF),
        tq.InvalidType,
        "hints: expected a sequence of taskqp.Plane, got Plane",
    ),
    "extract origin of two points": (
        lambda: extract_planes(_cloud(), origin=[1.0, 2.0]),
        tq.InvalidShape,
        r"origin: expected shape \('k', 3\), got \(1, 2\)",
    ),
    "fit_plane of a cloud scaled by 1e200": (
        lambda: fit_plane(_cloud(1e200)),
        tq.InvalidParameter,
        "points: expected coordinates within",
    ),
    "ransac_plane of a cloud scaled by 1e200": (
        lambda: ransac_plane(_cloud(1e200)),
        tq.InvalidParameter,
        "points: expected coordinates within",
    ),
    # tracker
    "tracker update with text": (
        lambda: _tracker().update("garbage"),
        tq.InvalidType,
        r"fits: expected a sequence of PlaneFit \(as extract_planes returns\), got str",
    ),
    "tracker update with numbers": (
        lambda: _tracker().update([1, 2]),
        tq.InvalidType,
        r"fits\[0\]: expected a PlaneFit \(as extract_planes returns\), got int 1",
    ),
    "tracker update with None": (
        lambda: _tracker().update(None),
        tq.InvalidType,
        "fits: expected a sequence of PlaneFit",
    ),
    "tracker update with planes": (
        lambda: _tracker().update([SHELF]),
        tq.InvalidType,
        r"fits\[0\]: expected a PlaneFit",
    ),
    "tracker update with one fit": (
        lambda: _tracker().update(fit_plane(_cloud()[:200])),
        tq.InvalidType,
        "fits: expected a sequence of PlaneFit.*got PlaneFit",
    ),
    "tracker of numbers": (
        lambda: PlaneTracker({"shelf": 1}),
        tq.InvalidType,
        r"expected\['shelf'\]: expected a taskqp.Plane, got int 1",
    ),
    "tracker of a list": (
        lambda: PlaneTracker([SHELF]),
        tq.InvalidType,
        "expected: expected a mapping of names to taskqp.Plane, got list",
    ),
    "tracker min_inliers=-1": (
        lambda: PlaneTracker({"shelf": SHELF}, min_inliers=-1),
        tq.InvalidParameter,
        "min_inliers: expected an integer >= 3, got -1",
    ),
    "tracker reference NaN": (
        lambda: PlaneTracker({"shelf": SHELF}, reference=(NAN, 0.0, 0.0)),
        tq.NonFiniteValue,
        "reference: expected finite values",
    ),
    "tracker max_angle=NaN": (
        lambda: PlaneTracker({"shelf": SHELF}, max_angle=NAN),
        tq.InvalidParameter,
        r"max_angle: expected a finite number > 0 \[deg\], got nan",
    ),
}


@pytest.mark.parametrize("call, error, message", CASES.values(), ids=CASES.keys())
def test_geometry_refuses(call, error: type[Exception], message: str) -> None:
    """Each bad input raises its named error."""
    with pytest.raises(error, match=message):
        call()


def test_planes_of_huge_and_tiny_coefficients_are_normalized() -> None:
    """Plane(1e200, 1e200, 0, 0) overflowed in its norm; it is the plane x + y = 0."""
    s = 1.0 / np.sqrt(2.0)
    np.testing.assert_allclose(tq.Plane(1e200, 1e200, 0, 0).coefficients, [s, s, 0, 0])
    np.testing.assert_allclose(tq.Plane(1e-11, 0, 0, 2e-11).coefficients, [1, 0, 0, 2])
    big = tq.Plane(1.5e308, -1.5e308, 0.0, 1.5e308)  # the norm itself beyond the floats
    np.testing.assert_allclose(big.coefficients, [s, -s, 0, s])


def test_transformed_takes_a_rigid_matrix_as_its_se3() -> None:
    """The neighbour of the refused transforms: a rigid 4×4 gives the SE3's plane."""
    T = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 0.1), np.array([0.1, 0.2, 0.3]))
    assert SHELF.transformed(T.homogeneous) == SHELF.transformed(T)


def test_a_cloud_far_from_the_origin_is_still_extracted() -> None:
    """A cloud scaled by 1e6 (within the coordinate limit) gives the same two planes."""
    assert 1e6 * 2 < MAX_COORDINATE
    near = extract_planes(_cloud(), ExtractionConfig(max_planes=2, min_inliers=3))
    far = extract_planes(_cloud(1e6), ExtractionConfig(max_planes=2, threshold=5e3, min_inliers=3))
    assert [f.count for f in near] == [f.count for f in far] == [200, 200]
    for a, b in zip(near, far, strict=True):
        np.testing.assert_allclose(a.plane.normal, b.plane.normal, atol=1e-9)
    assert len(extract_planes(_cloud(), ExtractionConfig(max_planes=1))) == 1


def test_tracker_takes_any_sequence_of_fits_and_checks_settings_set_later() -> None:
    """A tuple of fits or an empty list is fine; a setting made NaN later is refused."""
    tracker = _tracker()
    fit = PlaneFit(tq.Plane(0.0, 0.0, 1.0, -0.1), np.arange(50), 0.001)
    assert not tracker.update((fit,))["shelf"].lost
    assert tracker.update([])["shelf"].lost
    tracker.max_offset = NAN
    with pytest.raises(tq.InvalidParameter, match="max_offset: expected a finite number > 0"):
        tracker.update([fit])
    assert tracker.planes["shelf"].lost_frames == 1  # left as the last good update made it


def test_extraction_settings_are_keyword_only_frozen_and_typed() -> None:
    """``ExtractionConfig`` takes names only, cannot change once checked, and is required."""
    from dataclasses import FrozenInstanceError

    config = ExtractionConfig(threshold=0.003)
    assert config.threshold == 0.003 and config.max_planes == 3
    with pytest.raises(TypeError):
        ExtractionConfig(3)  # type: ignore[misc]
    with pytest.raises(FrozenInstanceError):
        config.threshold = 0.01  # type: ignore[misc]
    cloud = np.random.default_rng(0).uniform(-1.0, 1.0, (100, 3))
    with pytest.raises(tq.InvalidType, match=r"config: expected a taskqp\.geometry\.Extraction"):
        extract_planes(cloud, {"threshold": 0.003})  # type: ignore[arg-type]
