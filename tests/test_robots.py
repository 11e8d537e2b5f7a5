"""Model loading: names and URDF paths, Pinocchio/MuJoCo agreement, datasheet kinematics."""

from __future__ import annotations

from pathlib import Path

import coal
import mujoco
import numpy as np
import pinocchio as pin
import pytest
from _helpers import random_q

import taskqp as tq

DEG = np.pi / 180.0

# Datasheet values (degrees, degrees per second) and joint axes, independent of the package.
DATASHEET = {
    "lwr4": {
        "limits": (170, 120, 170, 120, 170, 120, 170),
        "velocity": (110, 110, 128, 128, 204, 184, 184),
        "axes": ("z", "-y", "z", "y", "z", "-y", "z"),
        "flange_z": 0.3105 + 0.40 + 0.39 + 0.078,
    },
    "iiwa14": {
        "limits": (170, 120, 170, 120, 170, 120, 175),
        "velocity": (85, 85, 100, 75, 130, 135, 135),
        "axes": ("z", "y", "z", "-y", "z", "y", "z"),
        "flange_z": 0.36 + 0.42 + 0.40 + 0.126,
    },
}
# Sites of the generated MJCF that must exist and match a Pinocchio frame.
EXPECTED_SITES = {"lwr4": {"flange", "sensor", "part", "gripper"}, "iiwa14": {"flange"}}


def _axis(label: str) -> np.ndarray:
    """Unit vector of a signed axis label such as ``"-y"``."""
    v = np.zeros(3)
    v["xyz".index(label[-1])] = -1.0 if label.startswith("-") else 1.0
    return v


def _mujoco(robot: tq.Robot) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = mujoco.MjModel.from_xml_string(robot.mjcf)
    return model, mujoco.MjData(model)


def _mj_kinematics(model: mujoco.MjModel, data: mujoco.MjData, q: np.ndarray) -> None:
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)


# ------------------------------------------------------------------ loading by name or path
def test_unknown_name_lists_known_robots() -> None:
    """An unknown name raises UnknownRobot (a TaskQPError) whose message lists every known name."""
    with pytest.raises(tq.UnknownRobot) as info:
        tq.robots.load("nope")
    err = info.value
    assert isinstance(err, tq.TaskQPError)
    assert err.name == "nope"
    assert list(err.known) == list(tq.robots.KNOWN)
    assert set(tq.robots.KNOWN) == {"lwr4", "iiwa14", "panda", "talos", "g1", "go2", "tiago"}
    message = str(err)
    assert "nope" in message
    for name in tq.robots.KNOWN:
        assert name in message


def test_missing_urdf_path_is_named_a_missing_file(tmp_path: Path) -> None:
    """A ``.urdf`` path with no file there is a file not found, not an unknown robot name."""
    with pytest.raises(tq.InvalidModelFile, match=r"missing\.urdf'.*got no such file"):
        tq.robots.load(tmp_path / "missing.urdf")
    with pytest.raises(tq.UnknownRobot):  # a name that is not a .urdf path
        tq.robots.load(tmp_path / "missing")


def test_load_from_urdf_path_matches_description(lwr4: tq.Robot, tmp_path: Path) -> None:
    """The lwr4 URDF written to disk loads with the same nq and flange placement at random q."""
    path = tmp_path / "lwr4.urdf"
    path.write_text(lwr4.urdf)
    for source in (path, str(path)):
        loaded = tq.robots.load(source)
        assert loaded.nq == lwr4.nq
        assert loaded.nv == lwr4.nv
        np.testing.assert_allclose(loaded.lower, lwr4.lower, rtol=0, atol=0)
        np.testing.assert_allclose(loaded.upper, lwr4.upper, rtol=0, atol=0)
    for seed in range(5):
        q = random_q(lwr4, seed)
        lwr4.update(q)
        loaded.update(q)
        expected = lwr4.frame_placement("flange")
        actual = loaded.frame_placement("flange")
        np.testing.assert_allclose(actual.translation, expected.translation, atol=1e-12)
        np.testing.assert_allclose(actual.rotation, expected.rotation, atol=1e-12)


def test_urdf_robot_self_collision_agrees_with_description(lwr4: tq.Robot, tmp_path: Path) -> None:
    """The lwr4 loaded from its URDF is self-collision free wherever the table-built lwr4 is."""
    path = tmp_path / "lwr4.urdf"
    path.write_text(lwr4.urdf)
    loaded = tq.robots.load(path)
    compared = 0
    for q in [lwr4.home] + [random_q(lwr4, seed) for seed in range(20)]:
        lwr4.update(q)
        loaded.update(q)
        if all(d.distance > 0 for d in lwr4.collision.distances()):
            compared += 1
            colliding = [
                (d.names, d.distance) for d in loaded.collision.distances() if d.distance <= 0
            ]
            assert not colliding, (q, colliding)
    assert compared >= 10


# -------------------------------------------------------------------- Pinocchio vs MuJoCo
@pytest.mark.parametrize("name", ["lwr4", "iiwa14"])
def test_mujoco_sites_match_pinocchio_frames(name: str, request: pytest.FixtureRequest) -> None:
    """MuJoCo site poses equal Pinocchio frame placements at 20 random q (to 1e-9)."""
    robot: tq.Robot = request.getfixturevalue(name)
    model, data = _mujoco(robot)
    assert model.nq == robot.nq
    sites = [model.site(i).name for i in range(model.nsite)]
    shared = [s for s in sites if s in robot.frame_names]
    assert EXPECTED_SITES[name] <= set(shared)
    for seed in range(20):
        q = random_q(robot, seed)
        robot.update(q)
        _mj_kinematics(model, data, q)
        for site in shared:
            placement = robot.frame_placement(site)
            np.testing.assert_allclose(data.site(site).xpos, placement.translation, atol=1e-9)
            np.testing.assert_allclose(
                data.site(site).xmat.reshape(3, 3), placement.rotation, atol=1e-9
            )


@pytest.mark.parametrize("name", ["lwr4", "iiwa14"])
def test_mujoco_joints_match_pinocchio(name: str, request: pytest.FixtureRequest) -> None:
    """MuJoCo hinge names, ranges, world axes and anchors equal Pinocchio's joints."""
    robot: tq.Robot = request.getfixturevalue(name)
    model, data = _mujoco(robot)
    assert [model.joint(i).name for i in range(model.njnt)] == robot.joint_names
    np.testing.assert_allclose(model.jnt_range[:, 0], robot.lower, atol=1e-9)
    np.testing.assert_allclose(model.jnt_range[:, 1], robot.upper, atol=1e-9)
    for seed in (0, 1):
        q = random_q(robot, seed)
        robot.update(q)
        _mj_kinematics(model, data, q)
        world = robot.frame_jacobian("flange", "world")  # angular columns: world axes
        np.testing.assert_allclose(data.xaxis, world[3:].T, atol=1e-12)
        np.testing.assert_allclose(
            data.xanchor,
            [robot.data.oMi[j].translation for j in range(1, robot.model.njoints)],
            atol=1e-12,
        )


def _pin_geoms(robot: tq.Robot, kind: type) -> list[int]:
    return [
        k
        for k in range(len(robot.collision.geometry_names))
        if isinstance(robot.collision.model.geometryObjects[k].geometry, kind)
    ]


def _mj_geoms(model: mujoco.MjModel, kind: int) -> list[int]:
    return [i for i in range(model.ngeom) if model.geom_type[i] == kind]


@pytest.mark.parametrize("name", ["lwr4", "iiwa14"])
def test_capsules_match_between_coal_and_mujoco(name: str, request: pytest.FixtureRequest) -> None:
    """Coal and MuJoCo capsules (matched by order) have equal radius, half length and segment."""
    robot: tq.Robot = request.getfixturevalue(name)
    model, data = _mujoco(robot)
    pin_caps = _pin_geoms(robot, coal.Capsule)
    mj_caps = _mj_geoms(model, mujoco.mjtGeom.mjGEOM_CAPSULE)
    assert len(pin_caps) == len(mj_caps) == robot.nq + 1  # base and one per link
    for k, i in zip(pin_caps, mj_caps, strict=True):
        shape = robot.collision.model.geometryObjects[k].geometry
        assert shape.radius == pytest.approx(model.geom_size[i][0], abs=1e-12)
        assert shape.halfLength == pytest.approx(model.geom_size[i][1], abs=1e-12)
    for seed in (1, 2, 3):
        q = random_q(robot, seed)
        robot.update(q)
        pin.updateGeometryPlacements(
            robot.model, robot.data, robot.collision.model, robot.collision.data
        )
        _mj_kinematics(model, data, q)
        for k, i in zip(pin_caps, mj_caps, strict=True):
            placement = robot.collision.data.oMg[k]
            np.testing.assert_allclose(placement.translation, data.geom_xpos[i], atol=1e-9)
            # A capsule is symmetric: its axis matters up to sign (MuJoCo's fromto points -z).
            axis_mj = data.geom_xmat[i].reshape(3, 3)[:, 2]
            assert abs(placement.rotation[:, 2] @ axis_mj) == pytest.approx(1.0, abs=1e-9)


def test_boxes_match_between_coal_and_mujoco(lwr4: tq.Robot) -> None:
    """The lwr4 tool boxes (gripper, part, sensor) have equal half sides and poses in both."""
    model, data = _mujoco(lwr4)
    pin_boxes = _pin_geoms(lwr4, coal.Box)
    mj_boxes = _mj_geoms(model, mujoco.mjtGeom.mjGEOM_BOX)
    assert len(pin_boxes) == len(mj_boxes) == 5
    q = random_q(lwr4, 4)
    lwr4.update(q)
    pin.updateGeometryPlacements(lwr4.model, lwr4.data, lwr4.collision.model, lwr4.collision.data)
    _mj_kinematics(model, data, q)
    for k, i in zip(pin_boxes, mj_boxes, strict=True):
        shape = lwr4.collision.model.geometryObjects[k].geometry
        np.testing.assert_allclose(shape.halfSide, model.geom_size[i], atol=1e-12)
        placement = lwr4.collision.data.oMg[k]
        np.testing.assert_allclose(placement.translation, data.geom_xpos[i], atol=1e-9)
        np.testing.assert_allclose(placement.rotation, data.geom_xmat[i].reshape(3, 3), atol=1e-9)


# ----------------------------------------------------------------- published kinematics
@pytest.mark.parametrize("name", ["lwr4", "iiwa14"])
def test_flange_at_zero_is_published_height(name: str, request: pytest.FixtureRequest) -> None:
    """At q = 0 the flange sits on the base z axis at the sum of the published offsets."""
    robot: tq.Robot = request.getfixturevalue(name)
    robot.update(np.zeros(robot.nq))
    flange = robot.frame_placement("flange")
    expected = np.array([0.0, 0.0, DATASHEET[name]["flange_z"]])
    np.testing.assert_allclose(flange.translation, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(flange.rotation, np.eye(3), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["lwr4", "iiwa14"])
def test_limits_equal_datasheet(name: str, request: pytest.FixtureRequest) -> None:
    """Position limits are ± the datasheet degrees and velocity limits the datasheet °/s."""
    robot: tq.Robot = request.getfixturevalue(name)
    sheet = DATASHEET[name]
    np.testing.assert_allclose(robot.upper / DEG, sheet["limits"], rtol=0, atol=1e-8)
    np.testing.assert_allclose(robot.lower / DEG, -np.array(sheet["limits"]), rtol=0, atol=1e-8)
    np.testing.assert_allclose(robot.velocity_limits / DEG, sheet["velocity"], rtol=0, atol=1e-8)


@pytest.mark.parametrize("name", ["lwr4", "iiwa14"])
def test_joint_axes_equal_published_axes(name: str, request: pytest.FixtureRequest) -> None:
    """Each joint turns about the published signed axis (LOCAL Jacobian column at q = 0)."""
    robot: tq.Robot = request.getfixturevalue(name)
    robot.update(np.zeros(robot.nq))
    for i, (joint, label) in enumerate(
        zip(robot.joint_names, DATASHEET[name]["axes"], strict=True)
    ):
        # All joint frames are parallel to the base at q = 0, so LOCAL equals world here.
        np.testing.assert_allclose(robot.frame_placement(joint).rotation, np.eye(3), atol=1e-12)
        local = robot.frame_jacobian(joint, "local")
        np.testing.assert_allclose(local[3:, i], _axis(label), rtol=0, atol=1e-12)
        np.testing.assert_allclose(local[:3, i], np.zeros(3), rtol=0, atol=1e-12)
        np.testing.assert_allclose(local[:, i + 1 :], 0.0, rtol=0, atol=0)


# ---------------------------------------------------------------------------- the part
def test_lwr4_has_tool_frames(lwr4: tq.Robot) -> None:
    """The lwr4 model has the flange, sensor and part frames and a part description."""
    assert {"flange", "sensor", "part"} <= set(lwr4.frame_names)
    assert lwr4.part.frame == "part"


@pytest.mark.parametrize("face", tq.robots.PartGeometry.FACES)
def test_part_face_points_lie_on_face(lwr4: tq.Robot, face: str) -> None:
    """face_points(face, k) lie on that face of the part box; three are non-collinear."""
    part = lwr4.part
    half = np.array(part.half)
    normal = part.face_normal(face)
    axis = int(np.argmax(np.abs(normal)))
    assert np.linalg.norm(normal) == pytest.approx(1.0)
    for k in (1, 2, 3):
        points = part.face_points(face, k)
        assert points.shape == (k, 3)
        np.testing.assert_allclose(points @ normal, half[axis], rtol=0, atol=1e-15)
        assert np.all(np.abs(points) <= half + 1e-15)
        assert len({tuple(p) for p in points}) == k
    p = part.face_points(face, 3)
    cross = np.cross(p[1] - p[0], p[2] - p[0])
    assert np.linalg.norm(cross) > 1e-6
    np.testing.assert_allclose(np.abs(cross / np.linalg.norm(cross)), np.abs(normal), atol=1e-12)


def test_part_face_points_lie_on_part_collision_box(lwr4: tq.Robot) -> None:
    """Face points mapped by the part frame lie on the surface of the part's collision box."""
    part = lwr4.part
    gid = lwr4.collision.model.getGeometryId("part_box0")
    box = lwr4.collision.model.geometryObjects[gid].geometry
    np.testing.assert_allclose(box.halfSide, part.half, atol=1e-15)
    lwr4.update(random_q(lwr4, 6))
    pin.updateGeometryPlacements(lwr4.model, lwr4.data, lwr4.collision.model, lwr4.collision.data)
    box_pose = lwr4.collision.data.oMg[gid]
    part_pose = lwr4.frame_placement("part")
    for face in part.FACES:
        world = part.face_points(face, 3) @ part_pose.rotation.T + part_pose.translation
        local = (world - box_pose.translation) @ box_pose.rotation
        ratio = np.max(np.abs(local) / box.halfSide, axis=1)
        np.testing.assert_allclose(ratio, 1.0, atol=1e-9)


@pytest.mark.parametrize(("face", "k"), [("x", 3), ("+w", 1), ("", 2), ("+x", 0), ("+x", 4)])
def test_part_face_points_reject_bad_input(lwr4: tq.Robot, face: str, k: int) -> None:
    """An unknown face name or a point count outside {1, 2, 3} raises ValueError."""
    with pytest.raises(ValueError):
        lwr4.part.face_points(face, k)


# ------------------------------------------------------------------------------- Panda
def test_panda_loads_offline_with_locked_fingers(panda: tq.Robot) -> None:
    """Panda from local example-robot-data: 7 DoF (fingers locked), hand frame, geometry."""
    assert panda.nq == panda.nv == 7
    assert "panda_hand" in panda.frame_names
    assert not any("finger" in j for j in panda.joint_names)
    assert Path(panda.source).is_file()
    assert "example-robot-data" in panda.source
    assert len(panda.collision.geometry_names) > 0
    assert len(panda.collision.model.collisionPairs) > 0


def test_panda_table_is_the_urdf_arm(panda: tq.Robot) -> None:
    """The Panda from Franka's published table is example-robot-data's arm.

    Its flange (the tool's mount) is the URDF's ``panda_link8`` to 1e-6 at 50 random
    configurations, position [m] and rotation; its position and velocity limits are the
    URDF's, and its joint axes at q = 0 the table's (z, y, z, −y, z, −y, −z in the base).
    """
    table = tq.robots.load("panda", tool=True)
    assert table.joint_names == panda.joint_names
    np.testing.assert_array_equal(table.lower, panda.lower)
    np.testing.assert_array_equal(table.upper, panda.upper)
    np.testing.assert_array_equal(table.velocity_limits, panda.velocity_limits)
    rng = np.random.default_rng(0)
    for _ in range(50):
        q = rng.uniform(panda.lower, panda.upper)
        table.update(q)
        panda.update(q)
        flange = table.frame_placement("flange")
        link8 = panda.frame_placement("panda_link8")
        np.testing.assert_allclose(flange.translation, link8.translation, rtol=0, atol=1e-6)
        np.testing.assert_allclose(flange.rotation, link8.rotation, rtol=0, atol=1e-6)
    table.update(np.zeros(table.nq))
    world = table.frame_jacobian("flange", "world")[3:]
    for i, label in enumerate(("z", "y", "z", "-y", "z", "-y", "-z")):
        np.testing.assert_allclose(world[:, i], _axis(label), rtol=0, atol=1e-12)


def test_panda_home_is_collision_free(panda: tq.Robot) -> None:
    """At home every self pair of the Panda is separated (distance > 0), none auto-excluded."""
    panda.update(panda.home)
    assert panda.collision.excluded_pairs == []  # the SRDF already disables the pairs in contact
    distances = panda.collision.distances()
    assert len(distances) == len(panda.collision.model.collisionPairs)
    assert all(d.distance > 0.0 for d in distances), [
        (d.names, d.distance) for d in distances if d.distance <= 0
    ]
