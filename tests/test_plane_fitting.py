"""Plane extraction: known planes at given noise, orientation, matching, lost planes, bad clouds."""

from __future__ import annotations

import numpy as np
import pytest

import taskqp as tq
from taskqp.geometry import (
    DegenerateCloud,
    ExtractionConfig,
    PlaneTracker,
    extract_planes,
    fit_plane,
    ransac_plane,
)

# a room corner seen from a sensor at the origin: shelf below, two walls ahead
TRUTH = {
    "shelf": tq.Plane(0.0, 0.0, 1.0, 0.4),  # z = -0.4, normal up toward the sensor
    "wall1": tq.Plane(-1.0, 0.0, 0.0, 0.5),  # x = 0.5, normal toward -x
    "wall2": tq.Plane(0.0, -1.0, 0.0, 0.6),  # y = 0.6, normal toward -y
}


def corner_cloud(rng: np.random.Generator, sigma: float, n: int = 600) -> np.ndarray:
    """Points on the three visible faces of the corner, with Gaussian noise ``sigma`` [m]."""
    shelf = np.column_stack(
        [rng.uniform(-0.2, 0.5, n), rng.uniform(-0.2, 0.6, n), -0.4 * np.ones(n)]
    )
    wall1 = np.column_stack(
        [0.5 * np.ones(n), rng.uniform(-0.2, 0.6, n), rng.uniform(-0.4, 0.3, n)]
    )
    wall2 = np.column_stack(
        [rng.uniform(-0.2, 0.5, n), 0.6 * np.ones(n), rng.uniform(-0.4, 0.3, n)]
    )
    cloud = np.vstack([shelf, wall1, wall2])
    return cloud + rng.normal(scale=sigma, size=cloud.shape)


def _angle(a: tq.Plane, b: tq.Plane) -> float:
    return float(np.degrees(np.arccos(np.clip(a.normal @ b.normal, -1, 1))))


@pytest.mark.parametrize("sigma", [0.0, 0.001, 0.003])
def test_known_scene_gives_known_planes(sigma: float) -> None:
    """Three planes come out within 1° and 2 mm of the truth at up to 3 mm noise."""
    rng = np.random.default_rng(1)
    fits = extract_planes(
        corner_cloud(rng, sigma), ExtractionConfig(threshold=max(3 * sigma, 0.002)), rng=rng
    )
    assert len(fits) == 3
    tracker = PlaneTracker(TRUTH)
    tracked = tracker.update(fits)
    for name, truth in TRUTH.items():
        plane = tracked[name].plane
        assert not tracked[name].lost
        assert _angle(plane, truth) < 1.0
        assert abs(plane.offset - truth.offset) < 2e-3


def test_orientation_puts_the_sensor_on_the_free_side() -> None:
    """Whatever the order of the points, every normal points toward the origin."""
    rng = np.random.default_rng(2)
    cloud = corner_cloud(rng, 0.001)
    for seed in range(5):
        shuffled = cloud[np.random.default_rng(seed).permutation(cloud.shape[0])]
        for fit in extract_planes(
            shuffled, ExtractionConfig(threshold=0.003), rng=np.random.default_rng(seed)
        ):
            assert fit.plane.signed_distance([0.0, 0.0, 0.0])[0] > 0


def test_matching_follows_normals_not_order() -> None:
    """Reordering the fits of a frame changes no assignment."""
    rng = np.random.default_rng(3)
    fits = extract_planes(corner_cloud(rng, 0.001), ExtractionConfig(threshold=0.003), rng=rng)
    reference = {n: t.plane for n, t in PlaneTracker(TRUTH).update(fits).items()}
    for order in ([2, 0, 1], [1, 2, 0], [0, 2, 1]):
        tracked = PlaneTracker(TRUTH).update([fits[i] for i in order])
        for name, plane in reference.items():
            assert tracked[name].plane == plane


def test_lost_plane_is_reported_and_kept() -> None:
    """A plane missing from a frame is lost, keeps its last estimate, and is found again."""
    rng = np.random.default_rng(4)
    cloud = corner_cloud(rng, 0.001)
    tracker = PlaneTracker(TRUTH)
    tracker.update(extract_planes(cloud, ExtractionConfig(threshold=0.003), rng=rng))
    before = tracker.planes["wall2"].plane
    without = cloud[np.abs(cloud[:, 1] - 0.6) > 0.01]  # wall 2 occluded
    tracked = tracker.update(extract_planes(without, ExtractionConfig(threshold=0.003), rng=rng))
    assert tracked["wall2"].lost and tracked["wall2"].lost_frames == 1
    assert tracked["wall2"].plane == before
    assert not tracked["shelf"].lost and not tracked["wall1"].lost
    tracked = tracker.update(extract_planes(cloud, ExtractionConfig(threshold=0.003), rng=rng))
    assert not tracked["wall2"].lost and tracked["wall2"].lost_frames == 0


def test_a_plane_far_from_the_expected_one_is_not_taken() -> None:
    """A fit 40° off every expected normal matches nothing (no chasing a wrong plane)."""
    rng = np.random.default_rng(5)
    n = 500
    tilted = tq.Plane(np.sin(np.radians(40)), 0.0, np.cos(np.radians(40)), 0.4)
    pts = rng.uniform(-0.3, 0.3, (n, 3))
    pts -= np.outer(tilted.signed_distance(pts), tilted.normal)
    tracked = PlaneTracker(TRUTH).update(
        extract_planes(pts, ExtractionConfig(max_planes=1, threshold=0.002))
    )
    assert all(t.lost for t in tracked.values())


def test_bad_clouds_give_named_errors() -> None:
    """Empty, NaN, collinear or wrongly shaped clouds raise the named errors."""
    with pytest.raises(DegenerateCloud, match="at least"):
        extract_planes(np.zeros((0, 3)))
    with pytest.raises(tq.NonFiniteValue):
        extract_planes(np.array([[0.0, 0.0, np.nan]] * 10))
    line = np.outer(np.linspace(0, 1, 50), [1.0, 2.0, 3.0])
    with pytest.raises(DegenerateCloud, match="collinear"):
        fit_plane(line)
    with pytest.raises(tq.InvalidShape):
        fit_plane(np.zeros((10, 2)))
    assert extract_planes(line, ExtractionConfig(min_inliers=10)) == []  # collinear: none
    assert issubclass(DegenerateCloud, tq.TaskQPError)


def test_smoothing_averages_frames_and_takes_the_first_match_whole() -> None:
    """With α < 1 the estimate of a static plane scatters less than the raw fits."""
    rng = np.random.default_rng(6)
    expected = {"shelf": tq.Plane(0.0, 0.0, 1.0, 0.5)}  # believed 10 cm off the truth
    raw = PlaneTracker(expected)
    smooth = PlaneTracker(expected, smoothing=0.2)
    offsets_raw, offsets_smooth = [], []
    for k in range(40):
        pts = np.column_stack([rng.uniform(-0.3, 0.3, (300, 2)), -0.4 + rng.normal(0, 0.003, 300)])
        fits = extract_planes(pts, ExtractionConfig(max_planes=1, threshold=0.01), rng=rng)
        r = raw.update(fits)["shelf"].plane
        s = smooth.update(fits)["shelf"].plane
        if k == 0:
            assert s == r  # the first match replaces the believed plane whole
        else:
            offsets_raw.append(r.offset)
            offsets_smooth.append(s.offset)
    assert np.std(offsets_smooth) < 0.6 * np.std(offsets_raw)
    assert np.mean(offsets_smooth) == pytest.approx(0.4, abs=1e-3)
    with pytest.raises(tq.InvalidInput, match="smoothing"):
        PlaneTracker(expected, smoothing=0.0)


@pytest.mark.parametrize("distance", [0.0, 10.0, 100.0])
def test_collinear_clouds_far_away_are_still_collinear(distance: float) -> None:
    """The scatter is taken about a point of the cloud: no cancellation far from the origin."""
    line = distance + np.outer(np.linspace(0.0, 1.0, 5000), [1.0, 2.0, 3.0])
    with pytest.raises(DegenerateCloud, match="collinear"):
        fit_plane(line)


def test_largest_plane_first_in_an_ordered_cloud() -> None:
    """Points in image order (a small plane's pixels first): RANSAC still finds the larger."""
    rng = np.random.default_rng(1)
    small = np.column_stack([rng.uniform(0, 0.3, (180, 2)), np.full(180, 0.5)])  # z = 0.5
    large = np.column_stack([np.full(420, 0.4), rng.uniform(0, 0.3, (420, 2))])  # x = 0.4
    cloud = np.vstack([small, large])
    for seed in range(20):
        fit = ransac_plane(cloud, threshold=0.005, rng=np.random.default_rng(seed))
        assert fit.count >= 420 and abs(fit.plane.normal[0]) > 0.99


def test_search_on_a_share_of_the_points_keeps_the_whole_clouds_accuracy() -> None:
    """Searching on every s-th point, then refitting on all, gives the full search's planes.

    The inliers index the whole cloud, each lies within the threshold of its plane (of the
    plane before the last refit: up to 0.1 mm more after it), and the planes agree with the
    full search's within 0.05° and 0.05 mm.
    """
    rng = np.random.default_rng(7)
    cloud = corner_cloud(rng, 0.001, n=4000)
    full = extract_planes(cloud, ExtractionConfig(threshold=0.003), rng=np.random.default_rng(1))
    shared = extract_planes(
        cloud, ExtractionConfig(threshold=0.003, search_points=1000), rng=np.random.default_rng(1)
    )
    assert len(shared) == len(full) == 3
    by_name = PlaneTracker(TRUTH).update(full)
    reference = {n: t.plane for n, t in by_name.items()}
    tracked = PlaneTracker(TRUTH).update(shared)
    for name, plane in reference.items():
        assert _angle(tracked[name].plane, plane) < 0.05
        assert abs(tracked[name].plane.offset - plane.offset) < 5e-5
    for fit in shared:
        assert fit.inliers.max() < cloud.shape[0]
        assert fit.count > 3500  # the whole cloud's points, not the searched quarter's
        assert np.all(np.abs(fit.plane.signed_distance(cloud[fit.inliers])) < 0.0031)
    assert len({int(i) for f in shared for i in f.inliers}) == sum(f.count for f in shared)


def test_search_points_below_three_are_refused() -> None:
    with pytest.raises(tq.InvalidInput, match="search_points: expected None or an integer ≥ 3"):
        extract_planes(
            corner_cloud(np.random.default_rng(0), 0.0), ExtractionConfig(search_points=2)
        )


def test_repeated_points_give_no_degenerate_hypothesis() -> None:
    """Four points repeated 50 times: the plane through them is found.

    Triplets of repeats give zero normals, which vote for nothing.
    """
    base = np.array([[0.0, 0.0, 0.5], [0.1, 0.0, 0.5], [0.0, 0.1, 0.5], [0.1, 0.1, 0.5]])
    cloud = np.repeat(base, 50, axis=0)
    fit = ransac_plane(cloud, threshold=0.001, rng=np.random.default_rng(0))
    assert fit.count == cloud.shape[0]
    assert abs(abs(fit.plane.normal[2]) - 1.0) < 1e-9


def test_search_points_must_be_an_integer_and_origin_one_finite_point() -> None:
    cloud = corner_cloud(np.random.default_rng(0), 0.0)
    with pytest.raises(tq.InvalidInput, match="search_points: expected None or an integer"):
        extract_planes(cloud, ExtractionConfig(search_points=1000.0))  # type: ignore[arg-type]
    with pytest.raises(tq.NonFiniteValue):
        extract_planes(cloud, origin=(np.nan, 0.0, 0.0))
    with pytest.raises(tq.InvalidShape):
        extract_planes(cloud, origin=np.zeros((2, 3)))
    assert len(extract_planes(cloud, origin=[[0.0, 0.0, 0.0]])) == 3  # one point, as (1, 3)


def test_a_planes_noise_tail_is_not_reported_as_a_second_plane() -> None:
    """One plane with noise at half the threshold: its tails beyond it are no plane.

    About 5 % of the points (here ~250, above ``min_inliers``) lie beyond the threshold;
    RANSAC on what the plane leaves finds a parallel plane through one tail, most of whose
    points within the threshold belong to the first plane: it is not reported, and the
    plane keeps all its points.
    """
    rng = np.random.default_rng(3)
    n = 5000
    cloud = np.column_stack([rng.uniform(-0.3, 0.3, (n, 2)), np.full(n, 0.5)])
    cloud[:, 2] += rng.normal(scale=0.0025, size=n)
    for seed in range(5):
        fits = extract_planes(
            cloud,
            ExtractionConfig(max_planes=3, threshold=0.005, min_inliers=30),
            rng=np.random.default_rng(seed),
        )
        assert len(fits) == 1, [(f.plane, f.count) for f in fits]
        assert fits[0].count > 0.95 * n
        assert abs(fits[0].plane.offset - 0.5) < 2e-4  # normal toward the origin: -z


def test_hints_give_the_planes_of_a_full_search() -> None:
    """The previous frame's planes as hints: the same planes as a search from scratch.

    Hinted planes slightly off (0.5°, 1 mm) are refitted on this cloud: the results agree
    with the full search's within 0.05° and 0.05 mm, and RANSAC draws nothing.
    """
    rng = np.random.default_rng(4)
    cloud = corner_cloud(rng, 0.001, n=2000)
    full = extract_planes(cloud, ExtractionConfig(threshold=0.003), rng=np.random.default_rng(1))
    tilt = tq.Plane(0.0, np.sin(np.radians(0.5)), np.cos(np.radians(0.5)), 0.401)
    hints = [tilt, TRUTH["wall1"], TRUTH["wall2"]]
    draws = np.random.default_rng(1)
    hinted = extract_planes(cloud, ExtractionConfig(threshold=0.003), rng=draws, hints=hints)
    assert len(hinted) == len(full) == 3
    reference = {n: t.plane for n, t in PlaneTracker(TRUTH).update(full).items()}
    tracked = PlaneTracker(TRUTH).update(hinted)
    for name, plane in reference.items():
        assert _angle(tracked[name].plane, plane) < 0.05
        assert abs(tracked[name].plane.offset - plane.offset) < 5e-5
    assert draws.integers(1 << 30) == np.random.default_rng(1).integers(1 << 30)


def test_a_hint_out_of_view_or_repeated_adds_no_plane() -> None:
    """A hint where no point lies is dropped, and so is a second copy of a hinted plane.

    The planes reported are the cloud's three, each within 0.2° and 0.3 mm of the truth.
    """
    rng = np.random.default_rng(5)
    cloud = corner_cloud(rng, 0.001, n=2000)
    away = tq.Plane(0.0, 0.0, 1.0, -0.3)  # z = 0.3: no point there
    copy = tq.Plane(0.0, 0.0, 1.0, 0.402)
    hints = [TRUTH["shelf"], copy, away, TRUTH["wall1"]]
    fits = extract_planes(
        cloud, ExtractionConfig(threshold=0.003), rng=np.random.default_rng(2), hints=hints
    )
    assert len(fits) == 3
    tracked = PlaneTracker(TRUTH).update(fits)
    for name, truth in TRUTH.items():
        assert not tracked[name].lost
        assert _angle(tracked[name].plane, truth) < 0.2
        assert abs(tracked[name].plane.offset - truth.offset) < 3e-4


@pytest.mark.parametrize(
    ("tilt", "shift", "stride"),
    [(2.0, 0.0, None), (3.0, 0.0, None), (10.0, 0.0, None), (0.0, 0.006, None), (3.0, 0.0, 1250)],
)
def test_a_hint_off_a_surface_becomes_that_surface(
    tilt: float, shift: float, stride: int | None
) -> None:
    """A hint tilted across a plane, or shifted off it past the threshold: one plane.

    The hint's points within the threshold are a strip (or a noise tail) of the surface;
    refitted on them it is the surface's plane, which takes all its points, and RANSAC
    finds nothing more. Without the refit it would be reported beside the surface.
    """
    rng = np.random.default_rng(6)
    n = 5000
    cloud = np.column_stack([rng.uniform(-0.3, 0.3, (n, 2)), np.full(n, 0.5)])
    cloud[:, 2] += rng.normal(scale=0.001, size=n)
    a = np.radians(tilt)
    hint = tq.Plane(0.0, np.sin(a), -np.cos(a), 0.5 + shift)  # through (0, 0, 0.5 + shift)
    fits = extract_planes(
        cloud,
        ExtractionConfig(threshold=0.005, search_points=stride),
        rng=np.random.default_rng(0),
        hints=[hint],
    )
    assert [f.count for f in fits] == [n]
    assert abs(fits[0].plane.normal[2]) > np.cos(np.radians(0.1))


def test_a_narrow_face_beside_a_wide_plane_is_kept() -> None:
    """A face 8 mm tall on a floor (threshold 5 mm): both are reported.

    Most of the face's points lie within the threshold of the floor too, but it is at 90°
    to the floor: no second estimate of it.
    """
    rng = np.random.default_rng(0)
    floor = np.column_stack([rng.uniform(-0.3, 0.3, (4000, 2)), np.zeros(4000)])
    face = np.column_stack(
        [np.full(800, 0.3), rng.uniform(-0.3, 0.3, 800), rng.uniform(0.0, 0.008, 800)]
    )
    cloud = np.vstack([floor, face]) + [0.0, 0.0, -0.8]
    cloud += rng.normal(scale=3e-4, size=cloud.shape)
    fits = extract_planes(
        cloud,
        ExtractionConfig(max_planes=3, threshold=0.005, min_inliers=30),
        rng=np.random.default_rng(0),
    )
    assert len(fits) == 2
    assert abs(fits[0].plane.normal[2]) > 0.999 and abs(fits[1].plane.normal[0]) > 0.999
    assert fits[1].count > 700


def test_a_hint_must_be_a_plane() -> None:
    cloud = corner_cloud(np.random.default_rng(0), 0.0)
    with pytest.raises(tq.InvalidInput, match=r"hints\[1\]: expected a taskqp.Plane, got tuple"):
        extract_planes(cloud, hints=[TRUTH["shelf"], (0.0, 0.0, 1.0, 0.4)])  # type: ignore[list-item]
