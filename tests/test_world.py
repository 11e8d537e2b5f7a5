"""The MuJoCo corner world: generated from the robot table, the true planes, an invisible robot."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import random_q

import taskqp as tq
from taskqp.sensors import DepthSensor
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import approach
from taskqp.sims.world import World


@pytest.fixture(scope="module")
def world() -> tuple[tq.Robot, World]:
    robot = tq.robots.load("lwr4")
    corner = make_corner(0.1, 10.0, 0)
    return robot, World(robot.description, corner)  # type: ignore[attr-defined]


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
    w = World(robot.description, corner, occluders=box)  # type: ignore[attr-defined]
    w.set_q(robot.q)
    sensor = DepthSensor(w.model, w.data)
    frame = sensor.capture()
    hit = sensor._geomid[np.isfinite(frame.depth.ravel())]
    names = {w.model.geom(g).name for g in np.unique(hit)}
    assert "occluder0" in names
    assert names <= {"shelf", "wall1", "wall2", "floor", "occluder0"}
    assert w.model.geom("occluder0").contype == 0  # nothing collides with it
