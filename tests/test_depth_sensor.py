"""Depth sensor: exact depths, the Kinect noise model, dropout, outliers, range, validation."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import taskqp as tq
from taskqp.sensors import DepthSensor, Intrinsics, Noise

WALL = """
<mujoco>
  <worldbody>
    <site name="cam"/>
    <geom type="box" pos="0 0 1.05" size="3 3 0.05"/>
  </worldbody>
</mujoco>
"""


@pytest.fixture
def scene() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A sensor at the origin looking along +z at a wall 1 m away."""
    model = mujoco.MjModel.from_xml_string(WALL)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return model, data


def test_rays_are_unit_and_span_the_field_of_view() -> None:
    """Rays have unit norm; the corner columns are ±fov/2 from the axis horizontally."""
    K = Intrinsics.from_fov(80, 60, 58.0)
    rays = K.rays()
    np.testing.assert_allclose(np.linalg.norm(rays, axis=1), 1.0)
    row = rays.reshape(60, 80, 3)[30]
    half = np.degrees(np.arctan2(np.abs(row[:, 0]), row[:, 2])).max()
    # the outermost pixel centre is 39.5 px from the axis, with f = 40 px / tan(29°)
    assert half == pytest.approx(np.degrees(np.arctan(39.5 / 40 * np.tan(np.radians(29)))))


def test_exact_depths_without_noise(scene) -> None:
    """Every pixel sees the wall at depth 1 m; the points lie on the plane z = 1."""
    model, data = scene
    frame = DepthSensor(model, data, site="cam").capture()
    assert frame.points.shape == (4800, 3)
    np.testing.assert_allclose(frame.depth, 1.0, atol=1e-9)
    np.testing.assert_allclose(frame.points[:, 2], 1.0, atol=1e-9)


def test_kinect_axial_noise_has_the_published_sigma(scene) -> None:
    """The depth spread at 1 m is σ(1) = 1.2 + 1.9·0.6² mm (Nguyen et al. 2012) within 10 %."""
    model, data = scene
    noise = Noise("kinect", lateral_px=0.0)
    frame = DepthSensor(model, data, site="cam", noise=noise, seed=3).capture()
    expected = 0.0012 + 0.0019 * 0.6**2
    residual = frame.depth.ravel() - 1.0
    assert abs(np.mean(residual)) < 3 * expected / np.sqrt(residual.size)
    assert np.std(residual) == pytest.approx(expected, rel=0.1)


def test_dropout_and_outlier_rates(scene) -> None:
    """About the asked fraction of pixels is missing, and about the asked fraction is wild."""
    model, data = scene
    sensor = DepthSensor(model, data, site="cam", noise=Noise("none", dropout=0.2, outliers=0.1))
    frame = sensor.capture()
    missing = np.mean(np.isnan(frame.depth))
    assert missing == pytest.approx(0.2, abs=0.03)
    returned = frame.depth[np.isfinite(frame.depth)]
    wild = np.mean(np.abs(returned - 1.0) > 1e-6)
    assert wild == pytest.approx(0.1, abs=0.03)


def test_range_is_clipped(scene) -> None:
    """A wall beyond ``far`` gives no point at all."""
    model, data = scene
    frame = DepthSensor(model, data, site="cam", far=0.9).capture()
    assert frame.points.shape == (0, 3) and np.all(np.isnan(frame.depth))


SCREEN = """
<mujoco>
  <worldbody>
    <site name="cam"/>
    <geom type="box" pos="0 0 1.05" size="3 3 0.05" group="0"/>
    <geom type="box" pos="0.25 0 0.5" size="0.25 3 0.01" group="3"/>
  </worldbody>
</mujoco>
"""


def test_a_filtered_group_hides_what_lies_behind_it_and_gives_no_point() -> None:
    """A screen in group 3 over the image's right half (x > 0): filtered, it is no point.

    Its pixels see neither it nor the wall behind it (the rays stop there, as on a robot's
    own arm): the left half alone gives the wall's points, at 1 m.
    """
    model = mujoco.MjModel.from_xml_string(SCREEN)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    seen = (1, 0, 0, 1, 0, 0)
    plain = DepthSensor(model, data, site="cam", geomgroup=seen).capture()
    filtered = DepthSensor(model, data, site="cam", geomgroup=seen, filtered_groups=(3,))
    frame = filtered.capture()
    right = plain.points[:, 0] > 0
    np.testing.assert_allclose(plain.points[right, 2], 0.49, atol=1e-9)  # the screen's face
    assert frame.points.shape[0] == int((~right).sum()) > 1000
    np.testing.assert_allclose(frame.points[:, 2], 1.0, atol=1e-9)
    assert np.all(frame.points[:, 0] < 0)
    assert np.all(np.isnan(frame.depth[:, 40:]))  # the right half: no return kept


def test_a_filtered_group_must_be_seen(scene) -> None:
    """A group the rays do not see, or not a tuple of groups, names the groups they see."""
    model, data = scene
    with pytest.raises(tq.InvalidInput, match=r"the geom groups the rays see \(0, 2\)"):
        DepthSensor(model, data, site="cam", filtered_groups=(1,))
    with pytest.raises(tq.InvalidInput, match="filtered_groups"):
        DepthSensor(model, data, site="cam", filtered_groups=3)  # type: ignore[arg-type]


def test_bad_parameters_are_named(scene) -> None:
    """Unknown sites or noise models, a too large image, far ≤ near: named errors."""
    model, data = scene
    with pytest.raises(tq.InvalidInput, match="sites: cam"):
        DepthSensor(model, data, site="nope")
    with pytest.raises(tq.InvalidInput, match="none, kinect"):
        Noise("gaussian")
    with pytest.raises(tq.InvalidInput, match="320×240"):
        Intrinsics.from_fov(640, 480)
    with pytest.raises(tq.InvalidInput, match="near"):
        DepthSensor(model, data, site="cam", near=1.0, far=0.5)
    with pytest.raises(tq.InvalidInput, match="dropout"):
        Noise("none", dropout=1.5)


def test_rendered_depth_matches_ray_casting() -> None:
    """MuJoCo's offscreen depth (optional, needs OpenGL) equals the ray-cast depth."""
    from taskqp.sims.corner import make_corner
    from taskqp.sims.scenario import approach
    from taskqp.sims.world import World

    robot = tq.robots.load("lwr4")
    corner = make_corner(0.1, 10.0, 0)
    approach(robot, corner, standoff=0.13)
    world = World(robot.description, corner)
    world.set_q(robot.q)
    sensor = DepthSensor(world.model, world.data, intrinsics=Intrinsics.from_fov(80, 60, 87))
    try:
        rendered = sensor.render_depth()
    except tq.InvalidInput as exc:
        if "OpenGL" not in str(exc):
            raise
        pytest.skip(f"no OpenGL here: {exc}")
    cast = sensor.capture().depth
    both = np.isfinite(cast) & np.isfinite(rendered)
    assert both.mean() > 0.99
    gap = np.abs(cast - rendered)[both]
    assert np.percentile(gap, 95) < 1e-5  # the rest sit on edges between two surfaces
