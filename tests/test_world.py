"""The MuJoCo corner world: generated from the robot table, the true planes, an invisible robot."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from _helpers import random_q

import taskqp as tq
from taskqp.sensors import DepthSensor
from taskqp.sims.corner import make_corner
from taskqp.sims.scenario import approach
from taskqp.sims.world import World


@pytest.fixture(scope="module")
def world() -> tuple[tq.Robot, World]:
    robot = tq.robots.load("lwr4")
    corner = make_corner(0.1, 10.0, 0)
    return robot, World(robot.description, corner)


def test_sites_match_pinocchio_frames(world) -> None:
    """The world's robot has the Pinocchio frames at random configurations (one table)."""
    robot, w = world
    for seed in range(5):
        q = random_q(robot, seed)
        robot.update(q)
        w.set_q(q)
        for name in ("flange", "sensor", "part"):
            np.testing.assert_allclose(
                w.site_pose(name), robot.frame_placement(name).homogeneous, atol=1e-9
            )


def test_sensor_sees_the_true_planes_and_not_the_robot(world) -> None:
    """At the approach pose every returned point lies on a true plane or the floor."""
    robot, w = world
    robot.update(robot.home)
    approach(robot, w.corner, standoff=0.13)
    w.set_q(robot.q)
    sensor = DepthSensor(w.model, w.data)
    frame = sensor.capture()
    T = robot.frame_placement("sensor")
    world_points = frame.points @ T.rotation.T + T.translation
    hit = sensor._geomid[np.isfinite(frame.depth.ravel())]
    names = {w.model.geom(g).name for g in np.unique(hit)}
    assert {"shelf", "wall1", "wall2"} <= names
    assert names <= {"shelf", "wall1", "wall2", "floor"}  # no robot geom is ever seen
    planes = w.corner.planes("true")
    for name in ("shelf", "wall1", "wall2"):
        on = world_points[hit == w.model.geom(name).id]
        np.testing.assert_allclose(planes[name].signed_distance(on), 0.0, atol=1e-9)


def test_occluders_are_seen_by_the_sensor_only() -> None:
    """An occluder in front of the sensor takes the rays it covers; the robot stays unseen."""
    from taskqp.sims.world import Occluder

    robot = tq.robots.load("lwr4")
    corner = make_corner(0.1, 10.0, 0)
    approach(robot, corner, standoff=0.13)
    T = robot.frame_placement("sensor")
    ahead = T.act(np.array([0.0, 0.0, 0.12]))  # 12 cm along the optical axis
    box = [Occluder(tuple(ahead), (0.04, 0.04, 0.04))]
    w = World(robot.description, corner, occluders=box)
    w.set_q(robot.q)
    sensor = DepthSensor(w.model, w.data)
    frame = sensor.capture()
    hit = sensor._geomid[np.isfinite(frame.depth.ravel())]
    names = {w.model.geom(g).name for g in np.unique(hit)}
    assert "occluder0" in names
    assert names <= {"shelf", "wall1", "wall2", "floor", "occluder0"}
    assert w.model.geom("occluder0").contype == 0  # nothing collides with it


def _occluded_world(ahead: tuple[float, float, float]) -> World:
    """The world at the approach pose, a 4 cm occluder at ``ahead`` in the sensor frame."""
    from taskqp.sims.world import Occluder

    robot = tq.robots.load("lwr4")
    corner = make_corner(0.1, 10.0, 0)
    approach(robot, corner, standoff=0.13)
    centre = robot.frame_placement("sensor").act(np.array(ahead))
    box = Occluder(tuple(centre), (0.04, 0.04, 0.04))
    w = World(robot.description, corner, occluders=[box])
    w.set_q(robot.q)
    return w


@pytest.mark.parametrize("noise", ["none", "kinect"])
def test_rays_cast_in_the_static_copy_give_the_same_image(noise: str) -> None:
    """The copy of the visible static geoms gives the full model's depths, hits and points."""
    from taskqp.sensors import Noise

    w = _occluded_world((0.02, 0.0, 0.12))
    fast = DepthSensor(w.model, w.data, noise=Noise(noise), seed=4)
    full = DepthSensor(w.model, w.data, noise=Noise(noise), seed=4, static_scene=False)
    assert fast.scene is not None and full.scene is None
    scene, _data = fast.scene
    assert scene.nbody == 1 and scene.ngeom == 5  # floor, shelf, two walls, the occluder
    for _ in range(2):
        a, b = fast.capture(), full.capture()
        np.testing.assert_array_equal(a.depth, b.depth)
        np.testing.assert_array_equal(a.points, b.points)
        np.testing.assert_array_equal(fast._geomid, full._geomid)  # the model's geom ids


def test_rays_that_can_see_the_robot_are_cast_in_the_full_model(world) -> None:
    """With the robot's group visible, its moving geoms rule out a static copy."""
    robot, w = world
    robot.update(robot.home)
    w.set_q(robot.q)
    sensor = DepthSensor(w.model, w.data, geomgroup=(1, 1, 1, 0, 0, 0))
    assert sensor.scene is None
    assert sensor.capture().depth.shape == (60, 80)


def test_the_static_copy_follows_edits_of_the_model() -> None:
    """Geoms hidden or moved, or the groups changed, after the sensor was made.

    The copy is made again (or dropped), and the image stays the full model's.
    """
    w = _occluded_world((0.0, 0.0, 0.12))
    fast = DepthSensor(w.model, w.data)
    full = DepthSensor(w.model, w.data, static_scene=False)
    occluder = w.model.geom("occluder0").id

    def same() -> None:
        np.testing.assert_array_equal(fast.capture().depth, full.capture().depth)

    same()
    w.model.geom_rgba[occluder, 3] = 0.0  # hidden
    same()
    w.model.geom_rgba[occluder, 3] = 0.6
    w.model.geom_pos[occluder] += [0.0, 0.03, 0.0]  # moved
    mujoco.mj_kinematics(w.model, w.data)
    same()
    fast.geomgroup[1] = full.geomgroup[1] = 1  # the robot made visible: no static copy
    same()
    assert fast.scene is None
