"""A MuJoCo world posed from Pinocchio: Talos's geometries where Pinocchio puts them, its camera."""

from __future__ import annotations

import collections

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.geometry import ExtractionConfig, extract_planes
from taskqp.sensors import DepthSensor, Intrinsics
from taskqp.sims import humanoid
from taskqp.sims.assembly import PART, AssemblyConfig
from taskqp.sims.posed_world import ROBOT_GROUP, SENSOR_GEOMGROUP, PosedWorld
from taskqp.sims.scenario import approach


@pytest.fixture(scope="module")
def looking() -> tuple[tq.Robot, tq.sims.Corner, PosedWorld]:
    """Talos after the approach, its head's camera on the corner (10 cm / 10°, seed 0)."""
    robot = humanoid.TALOS.load()
    corner = humanoid.TALOS.make_corner(0.10, 10.0, 0)
    gaze = tq.tasks.Gaze(humanoid.TALOS.camera, corner.believed.translation, gain=1.0)
    config = AssemblyConfig()
    below = [[gaze], [tq.tasks.Posture(robot, robot.home)]]
    steps = round(config.approach_time / config.dt)
    first = humanoid.TALOS.level_zero(robot)
    ended = approach(
        robot, corner, config.approach_standoff, first, below, dt=config.dt, steps=steps, tol=1e-4
    )
    assert ended is not None
    return robot, corner, PosedWorld(robot, corner, humanoid.TALOS.camera, PART)


def _sensor(world: PosedWorld, filtered: bool) -> DepthSensor:
    return DepthSensor(
        world.model,
        world.data,
        intrinsics=Intrinsics.from_fov(160, 120, 58.0),
        geomgroup=SENSOR_GEOMGROUP,
        filtered_groups=(ROBOT_GROUP,) if filtered else (),
    )


def test_each_geometry_and_the_camera_are_where_pinocchio_puts_them(
    looking: tuple[tq.Robot, tq.sims.Corner, PosedWorld],
) -> None:
    """At a random configuration (floating base too), each mocap body is its geometry's oMg.

    The sensor site is the camera frame; the part's box is at the part's frame.
    """
    robot, corner, _ = looking
    world = PosedWorld(robot, corner, humanoid.TALOS.camera, PART)
    q = robot.random_configuration(np.random.default_rng(3), margin=0.05)
    looked = robot.q
    world.set_q(q)
    robot.update(q)
    geometry = robot.collision.model
    data = pin.GeometryData(geometry)
    pin.updateGeometryPlacements(robot.model, robot.data, geometry, data)
    posed = 0
    for k, obj in enumerate(geometry.geometryObjects):
        body = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, obj.name)
        if body < 0:  # the camera's own link, and the part's box (drawn as the part's body)
            head = robot.model.frames[robot.frame_id(humanoid.TALOS.camera)].parentJoint
            assert obj.parentJoint == head or obj.name == f"{PART.frame}_box0"
            continue
        np.testing.assert_allclose(world.data.xpos[body], data.oMg[k].translation, atol=1e-12)
        R = world.data.xmat[body].reshape(3, 3)
        np.testing.assert_allclose(R, data.oMg[k].rotation, atol=1e-9)
        posed += 1
    assert posed >= 45
    site = world.model.site("sensor").id
    camera = robot.frame_placement(humanoid.TALOS.camera)
    np.testing.assert_allclose(world.data.site_xpos[site], camera.translation, atol=1e-12)
    np.testing.assert_allclose(world.data.site_xmat[site].reshape(3, 3), camera.rotation, atol=1e-9)
    part = world.model.body(PART.frame).id
    np.testing.assert_allclose(
        world.data.xpos[part], robot.frame_placement(PART.frame).translation, atol=1e-12
    )
    robot.update(looked)  # the fixture's robot, back where it looks at the corner


def test_obstacles_of_the_robot_are_not_posed_as_the_robot() -> None:
    """The collision scene's obstacles are no robot geoms, and one added later changes nothing.

    The believed structure added to Talos's collision scene (as the scenarios' collision
    level does) would otherwise stand, as the robot, where the planes are believed, and hide
    the true ones behind returns the self filter drops.
    """
    from taskqp.sims.structure import add_structure

    robot = humanoid.TALOS.load()
    corner = humanoid.TALOS.make_corner(0.10, 10.0, 0)
    add_structure(robot, corner.believed, corner.structure)
    assert robot.collision.obstacles  # the believed shelf and walls
    world = PosedWorld(robot, corner, humanoid.TALOS.camera, PART)
    bodies = {world.model.body(b).name for b in range(world.model.nbody)}
    assert not bodies & set(robot.collision.obstacles)
    robot.collision.add_box("late", [0.1, 0.1, 0.1], pin.SE3.Identity())
    q = robot.random_configuration(np.random.default_rng(4), margin=0.05)
    world.set_q(q)  # the geometries posed are the robot's own, as at construction
    robot.update(q)
    geometry = robot.collision.model
    posed = 0
    for name in robot.collision.geometry_names:
        body = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if body < 0:  # the camera's own link
            continue
        obj = geometry.geometryObjects[geometry.getGeometryId(name)]
        expected = robot.data.oMi[obj.parentJoint] * obj.placement
        np.testing.assert_allclose(world.data.xpos[body], expected.translation, atol=1e-12)
        posed += 1
    assert posed >= 45


def test_the_head_sees_the_true_planes_and_its_arm_hides_some(
    looking: tuple[tq.Robot, tq.sims.Corner, PosedWorld],
) -> None:
    """Without noise, a frame from the head holds the three true planes to 1e-9.

    The arm and the part are in view: unfiltered, rays return on them; filtered, those
    rays give no point, and no other ray changes.
    """
    robot, corner, world = looking
    world.set_q(robot.q)
    plain, filtered = _sensor(world, False), _sensor(world, True)
    frame, kept = plain.capture(), filtered.capture()
    hits = collections.Counter(
        int(world.model.geom_group[g]) for g in frame.geoms.ravel() if g >= 0
    )
    assert hits[ROBOT_GROUP] > 100 and hits[0] > 1000
    assert kept.points.shape[0] == frame.points.shape[0] - hits[ROBOT_GROUP]
    same = np.isfinite(kept.depth)
    np.testing.assert_array_equal(kept.depth[same], frame.depth[same])
    T_ws = pin.SE3(kept.pose)
    fits = extract_planes(
        kept.points,
        ExtractionConfig(max_planes=8, threshold=0.002, min_inliers=40),
        rng=np.random.default_rng(0),
    )
    planes = [fit.transformed(T_ws).plane for fit in fits]
    for name, truth in corner.planes("true").items():
        best = min(
            np.linalg.norm(p.normal - truth.normal) + abs(p.offset - truth.offset) for p in planes
        )
        assert best < 1e-9, name


def test_a_robot_without_that_frame_is_refused(
    looking: tuple[tq.Robot, tq.sims.Corner, PosedWorld],
) -> None:
    """An unknown camera frame raises InvalidFrame, which lists the robot's frames."""
    robot, corner, _ = looking
    with pytest.raises(tq.InvalidFrame, match="rgbd_optical_frame"):
        PosedWorld(robot, corner, "no_such_camera")


def test_a_configuration_not_of_the_robot_is_refused(
    looking: tuple[tq.Robot, tq.sims.Corner, PosedWorld],
) -> None:
    """set_q checks q as the robot does: a quaternion not of unit norm poses nothing."""
    robot, _, world = looking
    before = world.data.mocap_pos.copy()
    bad = robot.q
    bad[3:7] = [0.0, 0.0, 0.0, 2.0]
    with pytest.raises(tq.InvalidInput, match="q: expected unit quaternions"):
        world.set_q(bad)
    np.testing.assert_array_equal(world.data.mocap_pos, before)
    with pytest.raises(tq.InvalidShape):
        world.set_q(robot.q[:-1])
