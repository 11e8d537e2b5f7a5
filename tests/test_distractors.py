"""Distractors in the sensor's view are never matched as the structure's planes.

The truths are the structure's faces read from the MuJoCo model
(:meth:`taskqp.sims.world.World.structure_faces`) or the synthetic scene's own geometry,
never the controller's planes.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.geometry import ExtractionConfig, PlaneTracker, extract_planes
from taskqp.sims import SensingConfig, run_sensing
from taskqp.sims.structure import ApproachInCollision
from taskqp.sims.world import Occluder, true_distances

GATES = {
    "max_turn": 4.0,
    "max_jump": 0.015,
    "min_extent": 0.05,
    "max_skew": 6.0,
    "max_gap": 0.05,
    "acquire_together": True,
}
UP = np.array([0.0, 0.0, 1.0])


def _patch(rng: np.random.Generator, origin, u, v, size: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Points on the square ``origin + a u + b v``, ``a, b ∈ [0, size]``, 1 mm noise."""
    a, b = np.meshgrid(np.arange(0.0, size, 0.01), np.arange(0.0, size, 0.01))
    points = np.asarray(origin) + np.outer(a.ravel(), u) + np.outer(b.ravel(), v)
    return points + rng.normal(scale=0.001, size=points.shape)


def _scene(box_height: float, tilt_deg: float) -> list:  # type: ignore[type-arg]
    """A corner at the origin (free side x, y < 0, z > 0) and a box top above the shelf.

    The box top is turned by ``tilt_deg`` about x. Returns the fits of the scene's cloud.
    """
    rng = np.random.default_rng(3)
    x, y, z = np.eye(3)
    shelf = _patch(rng, (-0.3, -0.3, 0.0), x, y, 0.3)
    wall1 = _patch(rng, (0.0, -0.3, 0.0), y, z, 0.3)
    wall2 = _patch(rng, (-0.3, 0.0, 0.0), x, z, 0.3)
    R = pin.exp3(np.radians(tilt_deg) * x)
    top = _patch(rng, (0.0, 0.0, 0.0), R @ x, R @ y, 0.14) + (-0.22, -0.22, box_height)
    cloud = np.vstack((shelf, wall1, wall2, top))
    return extract_planes(
        cloud, ExtractionConfig(max_planes=6, min_inliers=40), origin=(-0.4, -0.4, 0.4)
    )


def _expected(shelf_height: float, tilt_deg: float) -> dict[str, tq.Plane]:
    R = pin.exp3(np.radians(tilt_deg) * np.array([1.0, 0.0, 0.0]))
    return {
        "shelf": tq.Plane.from_point_normal((0.0, 0.0, shelf_height), R @ UP),
        "wall1": tq.Plane.from_point_normal((0.0, 0.0, 0.0), (-1.0, 0.0, 0.0)),
        "wall2": tq.Plane.from_point_normal((0.0, 0.0, 0.0), (0.0, -1.0, 0.0)),
    }


@pytest.mark.parametrize("gated", [True, False])
def test_a_box_top_in_the_window_is_not_taken_for_the_shelf(gated: bool) -> None:
    """A box top 10 cm above the shelf, closer in angle and offset to the believed shelf.

    Gated, the tracker takes the true shelf (the walls pass below the box top: no
    contact); without the gates it takes the box top: the test fails when they go.
    """
    fits = _scene(box_height=0.10, tilt_deg=3.0)
    tracker = PlaneTracker(
        _expected(0.09, 3.0),
        max_offset=0.15,
        reference=(-0.1, -0.1, 0.1),
        **(GATES if gated else {}),
    )
    shelf = tracker.update(fits)["shelf"]
    tilt = np.degrees(np.arccos(float(shelf.plane.normal @ UP)))
    at_origin = shelf.plane.offset  # the plane's distance to the corner point
    if gated:  # the true shelf: z = 0
        assert not shelf.lost and tilt < 1.0 and abs(at_origin) < 0.005
    else:  # the box top: turned by 3°, 10 cm up
        assert abs(tilt - 3.0) < 1.0 and at_origin < -0.09


@pytest.mark.parametrize("gated", [True, False])
def test_the_floor_within_the_window_is_not_taken_for_the_shelf(gated: bool) -> None:
    """The floor 25 cm below a shelf the sensor cannot see, the walls in view.

    The floor is parallel to the believed shelf and within its offset window; it does not
    meet the walls (they end 25 cm above it): gated, the shelf is lost, not the floor.
    """
    rng = np.random.default_rng(4)
    x, y, z = np.eye(3)
    wall1 = _patch(rng, (0.0, -0.3, 0.0), y, z, 0.3)
    wall2 = _patch(rng, (-0.3, 0.0, 0.0), x, z, 0.3)
    floor = _patch(rng, (-0.6, -0.6, -0.25), x, y, 0.5)
    cloud = np.vstack((wall1, wall2, floor))
    fits = extract_planes(
        cloud, ExtractionConfig(max_planes=6, min_inliers=40), origin=(-0.4, -0.4, 0.4)
    )
    tracker = PlaneTracker(
        _expected(-0.2, 0.0),
        max_offset=0.3,
        reference=(-0.1, -0.1, 0.0),
        **(GATES if gated else {}),
    )
    shelf = tracker.update(fits)["shelf"]
    assert shelf.lost is gated


@pytest.mark.parametrize(
    ("settings", "duration"),
    [
        ({"occluders": (Occluder((0.45, 0.10, 0.37), (0.14, 0.14, 0.14)),)}, 3.0),
    ],
    ids=["14 cm box"],
)
def test_a_matched_plane_is_the_true_one_with_a_distractor_in_view(
    settings: dict, duration: float
) -> None:
    """Whenever a sub-task's plane is matched, its distance is the true one within 2 cm.

    Without the gates these runs take the box or the floor for the structure (60–370 mm).
    """
    config = SensingConfig(seed=0, duration=duration, resolution=(80, 60), **settings)
    result = run_sensing(config)
    truth = true_distances(result.q, result.corner, config.occluders)
    for name, measured in result.measured.items():
        held = ~result.lost[name]
        assert np.all(np.abs(measured[held] - truth[name][held]) < 0.02), name


def test_the_floor_case_refuses_to_start() -> None:
    """At 30 cm / 30°, the floor in the shelf's window, the run refuses to start.

    Its approach folds the arm onto itself: the error names the pair, and nothing is driven
    toward any plane.

    The tracker's refusal of the floor itself is tested above, on a frame with the floor in
    the shelf's window and the shelf out of view.
    """
    with pytest.raises(ApproachInCollision, match="link5_capsule0 and gripper_box0"):
        run_sensing(SensingConfig(seed=0, duration=2.0, calib_trans=0.30, calib_rot=30.0))
