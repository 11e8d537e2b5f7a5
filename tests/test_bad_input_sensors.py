"""Bad input to the depth sensor, its intrinsics and its noise model: named errors.

Each case names the call, the exact error class and a fragment of its message; the good
neighbours beside them still work, and a setting changed later is checked as when made.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
import pytest

import taskqp as tq
from taskqp.sensors import DepthSensor, Intrinsics, Noise

NAN = float("nan")

WALL = """
<mujoco>
  <worldbody>
    <site name="cam"/>
    <geom type="box" pos="0 0 1.05" size="3 3 0.05"/>
  </worldbody>
</mujoco>
"""

Scene = tuple[mujoco.MjModel, mujoco.MjData]


@pytest.fixture(scope="module")
def scene() -> Scene:
    """A sensor site at the origin looking along +z at a wall 1 m away."""
    model = mujoco.MjModel.from_xml_string(WALL)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return model, data


def _sensor(scene: Scene, **settings: object) -> DepthSensor:
    model, data = scene
    return DepthSensor(model, data, site="cam", **settings)  # type: ignore[arg-type]


CASES: dict[str, tuple[Callable[[Scene], object], type[Exception], str]] = {
    # noise model
    "dropout NaN": (
        lambda s: Noise(dropout=NAN),
        tq.InvalidParameter,
        r"dropout: expected a finite number in \[0, 1\), got nan",
    ),
    "dropout 1": (lambda s: Noise(dropout=1.0), tq.InvalidParameter, r"dropout: .*\[0, 1\)"),
    "dropout text": (lambda s: Noise(dropout="x"), tq.InvalidParameter, "dropout: .*got 'x'"),
    "outliers < 0": (lambda s: Noise(outliers=-0.1), tq.InvalidParameter, "outliers: expected"),
    "lateral_px NaN": (
        lambda s: Noise("kinect", lateral_px=NAN),
        tq.InvalidParameter,
        r"lateral_px: expected a finite number >= 0 \[px\], got nan",
    ),
    "lateral_px < 0": (
        lambda s: Noise("kinect", lateral_px=-1.0),
        tq.InvalidParameter,
        "lateral_px: expected a finite number >= 0",
    ),
    "noise kind 5": (lambda s: Noise(5), tq.InvalidInput, "noise: expected one of none, kinect"),
    # intrinsics
    "width 80.5": (
        lambda s: Intrinsics.from_fov(80.5, 60),
        tq.InvalidParameter,
        r"resolution: expected \(width, height\), two integers from 1×1 up to 320×240, "
        r"got \(80.5, 60\)",
    ),
    "width 0": (lambda s: Intrinsics.from_fov(0, 60), tq.InvalidParameter, "got \\(0, 60\\)"),
    "640×480": (lambda s: Intrinsics.from_fov(640, 480), tq.InvalidParameter, "320×240"),
    "fov NaN": (
        lambda s: Intrinsics.from_fov(80, 60, NAN),
        tq.InvalidParameter,
        r"fov_deg: expected a finite number in \(0, 180\) \[deg\], got nan",
    ),
    "fov 180": (lambda s: Intrinsics.from_fov(80, 60, 180.0), tq.InvalidParameter, "fov_deg"),
    "fx NaN": (
        lambda s: Intrinsics(80, 60, NAN, 1.0, 1.0, 1.0),
        tq.InvalidParameter,
        r"fx: expected a finite number > 0 \[px\], got nan",
    ),
    "fy < 0": (lambda s: Intrinsics(80, 60, 1.0, -1.0, 1.0, 1.0), tq.InvalidParameter, "fy"),
    "cx inf": (
        lambda s: Intrinsics(80, 60, 1.0, 1.0, float("inf"), 1.0),
        tq.InvalidParameter,
        r"cx: expected a finite number \[px\], got inf",
    ),
    "height 0 (direct)": (
        lambda s: Intrinsics(80, 0, 1.0, 1.0, 1.0, 1.0),
        tq.InvalidParameter,
        "resolution: .*got \\(80, 0\\)",
    ),
    # sensor
    "model None": (
        lambda s: DepthSensor(None, s[1]),
        tq.InvalidType,
        "model: expected a mujoco.MjModel, got NoneType",
    ),
    "data None": (
        lambda s: DepthSensor(s[0], None),
        tq.InvalidType,
        "data: expected a mujoco.MjData, got NoneType",
    ),
    "site 5": (
        lambda s: DepthSensor(s[0], s[1], site=5),
        tq.InvalidType,
        "site: expected a non-empty name",
    ),
    "unknown site": (
        lambda s: DepthSensor(s[0], s[1], site="nope"),
        tq.InvalidInput,
        "site 'nope' not in the model; sites: cam",
    ),
    "near NaN": (
        lambda s: _sensor(s, near=NAN),
        tq.InvalidParameter,
        r"near: expected a finite number > 0 \[m\], got nan",
    ),
    "far < 0": (lambda s: _sensor(s, far=-1.0), tq.InvalidParameter, "far: expected a finite"),
    "far <= near": (
        lambda s: _sensor(s, near=1.0, far=0.5),
        tq.InvalidParameter,
        r"far: expected a range > near \(1.0 m\), got 0.5",
    ),
    "seed -1": (
        lambda s: _sensor(s, seed=-1),
        tq.InvalidParameter,
        "seed: expected an integer >= 0, got -1",
    ),
    "seed 1.5": (lambda s: _sensor(s, seed=1.5), tq.InvalidParameter, "seed: .*got 1.5"),
    "geomgroup of 3": (
        lambda s: _sensor(s, geomgroup=(1, 0, 1)),
        tq.InvalidInput,
        r"geomgroup: expected 6 flags 0 or 1 \(MuJoCo's geom groups\), got \(1, 0, 1\)",
    ),
    "geomgroup of a 2": (
        lambda s: _sensor(s, geomgroup=(2, 0, 0, 0, 0, 0)),
        tq.InvalidInput,
        "geomgroup: expected 6 flags 0 or 1",
    ),
    "intrinsics text": (
        lambda s: _sensor(s, intrinsics="kinect"),
        tq.InvalidType,
        "intrinsics: expected a taskqp.sensors.Intrinsics, got str",
    ),
    "render_depth camera 5": (
        lambda s: _sensor(s).render_depth(camera=5),
        tq.InvalidType,
        "camera: expected a non-empty name",
    ),
    "noise text": (
        lambda s: _sensor(s, noise="kinect"),
        tq.InvalidType,
        "noise: expected a taskqp.sensors.Noise, got str 'kinect'",
    ),
}


@pytest.mark.parametrize("call, error, message", CASES.values(), ids=CASES.keys())
def test_sensor_refuses(scene: Scene, call, error: type[Exception], message: str) -> None:
    """Each bad input raises its named error."""
    with pytest.raises(error, match=message):
        call(scene)


LATER: dict[str, tuple[str, object, type[Exception], str]] = {
    "near = -1": ("near", -1.0, tq.InvalidParameter, "near: expected a finite number > 0"),
    "near beyond far": ("near", 5.0, tq.InvalidParameter, r"near: expected a depth < far \(3.0"),
    "far below near": ("far", 0.01, tq.InvalidParameter, r"far: expected a range > near"),
    "noise None": ("noise", None, tq.InvalidType, "noise: expected a taskqp.sensors.Noise"),
    "intrinsics a tuple": ("intrinsics", (80, 60), tq.InvalidType, "intrinsics: expected"),
    "geomgroup all 2": ("geomgroup", (2,) * 6, tq.InvalidInput, "geomgroup: expected 6 flags"),
}


@pytest.mark.parametrize("attribute, value, error, message", LATER.values(), ids=LATER.keys())
def test_settings_set_later_are_checked(
    scene: Scene, attribute: str, value: object, error: type[Exception], message: str
) -> None:
    """A setting changed after construction is checked; the sensor keeps capturing as before."""
    sensor = _sensor(scene, intrinsics=Intrinsics.from_fov(8, 6))
    before = sensor.capture().depth
    with pytest.raises(error, match=message):
        setattr(sensor, attribute, value)
    np.testing.assert_array_equal(sensor.capture().depth, before)


def test_a_group_edited_in_place_is_checked_at_the_next_capture(scene: Scene) -> None:
    """A geom group edited in place (as the world tests do) takes effect; a bad flag is refused."""
    sensor = _sensor(scene, intrinsics=Intrinsics.from_fov(8, 6))
    sensor.geomgroup[0] = 0  # the wall's group hidden: no return at all
    assert np.isnan(sensor.capture().depth).all()
    sensor.geomgroup[0] = 7
    with pytest.raises(tq.InvalidInput, match="geomgroup: expected 6 flags 0 or 1"):
        sensor.capture()


def test_valid_neighbours_work(scene: Scene) -> None:
    """Largest image, rates just below 1, zero jitter, and new intrinsics set later."""
    assert Intrinsics.from_fov(320, 240).width == 320
    assert Intrinsics.from_fov(np.int64(8), 6, 179.0).height == 6
    Noise("kinect", dropout=0.999, outliers=0.0, lateral_px=0.0)
    sensor = _sensor(scene, intrinsics=Intrinsics.from_fov(8, 6), seed=np.int64(3))
    sensor.intrinsics = Intrinsics.from_fov(4, 3)
    frame = sensor.capture()
    assert frame.depth.shape == (3, 4)
    np.testing.assert_allclose(frame.depth, 1.0, atol=1e-9)
    sensor.near, sensor.far = 0.5, 2.0
    assert (sensor.near, sensor.far) == (0.5, 2.0)
