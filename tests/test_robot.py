"""The Robot API: state and validation, frames, Jacobians, distances to obstacles, self pairs."""

from __future__ import annotations

from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest
from _helpers import SEEDS, random_q

import taskqp as tq

FRAMES = {"lwr4": ("flange", "sensor"), "panda": ("panda_hand", "panda_hand_tcp")}
REFERENCES = {
    "local": pin.ReferenceFrame.LOCAL,
    "world": pin.ReferenceFrame.WORLD,
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}
Z0 = -0.2  # floor height [m], below the lwr4 base (0.3 also cuts through link 1)


def _shifted(robot: tq.Robot, q: np.ndarray, i: int, h: float) -> np.ndarray:
    dq = np.zeros(robot.nv)
    dq[i] = h
    return pin.integrate(robot.model, q, dq)


def _segment(placement: pin.SE3, capsule: coal.Capsule) -> tuple[np.ndarray, np.ndarray]:
    """End points of a capsule's segment in the world (coal capsules lie along local z)."""
    half = capsule.halfLength * placement.rotation[:, 2]
    return placement.translation - half, placement.translation + half


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def _point_box_distance(p_local: np.ndarray, half: np.ndarray) -> float:
    return float(np.linalg.norm(p_local - np.clip(p_local, -half, half)))


def _segment_box_distance(a: np.ndarray, b: np.ndarray, half: np.ndarray) -> float:
    """Distance from a segment to a box, both in the box frame (golden-section on a convex f)."""

    def f(t: float) -> float:
        return _point_box_distance(a + t * (b - a), half)

    lo, hi = 0.0, 1.0
    ratio = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(120):
        t1, t2 = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        if f(t1) <= f(t2):
            hi = t2
        else:
            lo = t1
    return min(f(0.0), f(1.0), f(0.5 * (lo + hi)))


# --------------------------------------------------------------------------------- state
def test_q_is_a_copy(lwr4: tq.Robot) -> None:
    """Mutating ``robot.q`` or the array given to ``update`` does not change the robot."""
    q = random_q(lwr4, 0)
    given = q.copy()
    lwr4.update(given)
    flange = lwr4.frame_placement("flange")
    lwr4.q[:] = 0.0
    got = lwr4.q
    got += 1.0
    given[:] = 0.0
    np.testing.assert_array_equal(lwr4.q, q)
    assert lwr4.q is not lwr4.q
    lwr4.update()  # recompute from the held q: still the same placement
    assert lwr4.frame_placement("flange").isApprox(flange, 1e-15)


def test_frame_placement_is_a_copy(lwr4: tq.Robot) -> None:
    """Mutating the SE3 returned by frame_placement leaves the robot's frames unchanged."""
    lwr4.update(random_q(lwr4, 1))
    before = lwr4.frame_placement("flange")
    placement = lwr4.frame_placement("flange")
    placement.translation = placement.translation + 1.0
    assert lwr4.frame_placement("flange").isApprox(before, 1e-15)


def test_shared_frame_state_follows_every_update(lwr4: tq.Robot) -> None:
    """The per-update frame cache the tasks share is fresh after each update, and read-only."""
    name = "tool" if "tool" in lwr4.frame_names else lwr4.frame_names[-1]
    fid = lwr4.frame_id(name)
    rng = np.random.default_rng(0)
    for _ in range(3):
        lwr4.update(random_q(lwr4, int(rng.integers(100))))
        T, J = lwr4.frame_state(name)
        assert lwr4.frame_state(name).transform is T  # computed once per update
        np.testing.assert_array_equal(T, lwr4.data.oMf[fid].homogeneous)
        local = pin.getFrameJacobian(lwr4.model, lwr4.data, fid, pin.ReferenceFrame.LOCAL)
        np.testing.assert_array_equal(J, local)
        assert not T.flags.writeable and not J.flags.writeable
    with pytest.raises(tq.InvalidFrame, match="no_such_frame"):
        lwr4.frame_state("no_such_frame")
    lwr4.update(lwr4.home)


@pytest.mark.parametrize("shape", [(6,), (8,), (7, 1), (1, 7), (), (0,)])
def test_update_wrong_shape_raises_invalid_shape(lwr4: tq.Robot, shape: tuple) -> None:
    """A q of the wrong shape raises InvalidShape naming (7,); q is left unchanged."""
    q = random_q(lwr4, 2)
    lwr4.update(q)
    with pytest.raises(tq.InvalidShape) as info:
        lwr4.update(np.zeros(shape))
    err = info.value
    assert isinstance(err, ValueError)
    assert isinstance(err, tq.TaskQPError)
    assert err.expected == (7,)
    assert err.actual == shape
    assert "(7,)" in str(err)
    np.testing.assert_array_equal(lwr4.q, q)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_update_non_finite_raises(lwr4: tq.Robot, bad: float) -> None:
    """A q holding NaN or inf raises NonFiniteValue (a ValueError, TaskQPError); q is kept."""
    q = random_q(lwr4, 3)
    lwr4.update(q)
    wrong = q.copy()
    wrong[4] = bad
    with pytest.raises(tq.NonFiniteValue) as info:
        lwr4.update(wrong)
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, tq.TaskQPError)
    np.testing.assert_array_equal(lwr4.q, q)


@pytest.mark.parametrize("name", ["nope", "", "Flange", 3])
def test_unknown_frame_raises_invalid_frame(lwr4: tq.Robot, name: object) -> None:
    """An unknown frame raises InvalidFrame carrying the name and every valid frame name."""
    for call in (lwr4.frame_placement, lwr4.frame_jacobian, lwr4.frame_id):
        with pytest.raises(tq.InvalidFrame) as info:
            call(name)  # type: ignore[arg-type]
        err = info.value
        assert isinstance(err, tq.TaskQPError)
        assert err.frame == str(name)
        assert err.valid == lwr4.frame_names
        message = str(err)
        assert repr(str(name)) in message
        for frame in lwr4.frame_names:
            assert frame in message


# ------------------------------------------------------------------------------ Jacobians
@pytest.mark.parametrize("seed", SEEDS)
def test_frame_jacobian_references_are_consistent(arm: tq.Robot, seed: int) -> None:
    """LOCAL_WORLD_ALIGNED = R·LOCAL (both rows), WORLD = Ad(T)·LOCAL; strings equal enums."""
    arm.update(random_q(arm, seed))
    for frame in FRAMES[arm.name]:
        T = arm.frame_placement(frame)
        R = T.rotation
        local = arm.frame_jacobian(frame, "local")
        aligned = arm.frame_jacobian(frame, "local_world_aligned")
        world = arm.frame_jacobian(frame, "world")
        np.testing.assert_allclose(aligned[:3], R @ local[:3], atol=1e-12)
        np.testing.assert_allclose(aligned[3:], R @ local[3:], atol=1e-12)
        np.testing.assert_allclose(world, T.toActionMatrix() @ local, atol=1e-12)
        np.testing.assert_array_equal(arm.frame_jacobian(frame), local)
        for text, enum in REFERENCES.items():
            np.testing.assert_array_equal(
                arm.frame_jacobian(frame, text), arm.frame_jacobian(frame, enum)
            )


@pytest.mark.parametrize("seed", SEEDS)
def test_local_frame_jacobian_matches_finite_differences(arm: tq.Robot, seed: int) -> None:
    """Column i of the LOCAL Jacobian is log6(T(q)⁻¹ T(q + h eᵢ)) / h (central differences)."""
    q = random_q(arm, seed)
    h = 1e-6
    for frame in FRAMES[arm.name]:
        arm.update(q)
        T = arm.frame_placement(frame)
        jac = arm.frame_jacobian(frame, "local")
        numeric = np.zeros_like(jac)
        for i in range(arm.nv):
            arm.update(_shifted(arm, q, i, h))
            plus = pin.log6(T.actInv(arm.frame_placement(frame))).vector
            arm.update(_shifted(arm, q, i, -h))
            minus = pin.log6(T.actInv(arm.frame_placement(frame))).vector
            numeric[:, i] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(jac, numeric, atol=1e-6)
    arm.update(q)


@pytest.mark.parametrize("reference", ["global", "", "LOCAL ", 3, None])
def test_invalid_reference_raises(lwr4: tq.Robot, reference: object) -> None:
    """A reference that is not local, world or local_world_aligned raises InvalidInput."""
    with pytest.raises(tq.InvalidInput) as info:
        lwr4.frame_jacobian("flange", reference)  # type: ignore[arg-type]
    for name in REFERENCES:
        assert name in str(info.value)


@pytest.mark.parametrize("seed", SEEDS[:5])
def test_point_jacobian_matches_finite_differences(arm: tq.Robot, seed: int) -> None:
    """point_jacobian(j, p) is the derivative of the world position of p carried by joint j."""
    rng = np.random.default_rng(100 + seed)
    q = random_q(arm, seed)
    h = 1e-6
    for joint in range(1, arm.model.njoints):
        arm.update(q)
        point = arm.data.oMi[joint].translation + rng.uniform(-0.3, 0.3, size=3)
        attached = arm.data.oMi[joint].actInv(point)
        jac = arm.point_jacobian(joint, point)
        assert jac.shape == (3, arm.nv)
        numeric = np.zeros((3, arm.nv))
        for i in range(arm.nv):
            arm.update(_shifted(arm, q, i, h))
            plus = arm.data.oMi[joint].act(attached)
            arm.update(_shifted(arm, q, i, -h))
            minus = arm.data.oMi[joint].act(attached)
            numeric[:, i] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(jac, numeric, atol=1e-7)
        # Joints after ``joint`` do not move the point.
        np.testing.assert_array_equal(jac[:, arm.model.idx_vs[joint] + 1 :], 0.0)
    arm.update(q)
    np.testing.assert_array_equal(arm.point_jacobian(0, np.ones(3)), np.zeros((3, arm.nv)))


# ------------------------------------------------------------------------------ distances
@pytest.mark.parametrize("z0", [Z0, 0.3])
def test_floor_distances_match_geometry(z0: float) -> None:
    """Signed distance to a floor z = z0 is the body's lowest z minus z0; witnesses agree."""
    robot = tq.robots.load("lwr4")
    n_pairs = len(robot.collision.model.collisionPairs)
    gid = robot.collision.add_plane("floor", tq.Plane(0, 0, 1, -z0))
    assert robot.collision.obstacles == ["floor"]
    model = robot.collision.model
    moving = [
        g
        for g in robot.collision.geometry_names
        if model.geometryObjects[model.getGeometryId(g)].parentJoint
    ]
    assert len(moving) == len(robot.collision.geometry_names) - 1  # all but the base capsule
    assert len(model.collisionPairs) == n_pairs + len(moving)
    separated = penetrating = 0
    for seed in SEEDS:
        robot.update(random_q(robot, seed))
        floor = [d for d in robot.collision.distances() if d.names[1] == "floor"]
        assert sorted(d.names[0] for d in floor) == sorted(moving)
        for d in floor:
            k = model.getGeometryId(d.names[0])
            assert d.joints == (model.geometryObjects[k].parentJoint, 0)
            assert model.collisionPairs[d.pair].second == gid
            M = robot.collision.data.oMg[k]
            shape = model.geometryObjects[k].geometry
            if isinstance(shape, coal.Capsule):
                lowest = M.translation[2] - shape.halfLength * abs(M.rotation[2, 2]) - shape.radius
                a, b = _segment(M, shape)
                on_body = _point_segment_distance(d.point1, a, b) - shape.radius
            else:
                assert isinstance(shape, coal.Box)
                lowest = M.translation[2] - np.abs(M.rotation[2]) @ shape.halfSide
                local = M.actInv(d.point1)
                on_body = np.max(np.abs(local) / shape.halfSide) - 1.0
            assert d.distance == pytest.approx(lowest - z0, abs=1e-9)
            penetrating += d.distance < 0
            if d.distance > 0:
                separated += 1
                assert on_body == pytest.approx(0.0, abs=1e-9)
                assert d.point1[2] == pytest.approx(lowest, abs=1e-9)
                assert d.point2[2] == pytest.approx(z0, abs=1e-12)
                np.testing.assert_allclose(d.point2[:2], d.point1[:2], atol=1e-9)
                gap = d.point2 - d.point1
                np.testing.assert_allclose(d.normal, gap / np.linalg.norm(gap), atol=1e-9)
                np.testing.assert_allclose(d.normal, [0.0, 0.0, -1.0], atol=1e-9)
    assert separated >= 40
    assert penetrating >= (1 if z0 > 0 else 0)


def test_box_distances_match_geometry() -> None:
    """Distances from link capsules to a rotated box equal the segment–box distance − radius."""
    robot = tq.robots.load("lwr4")
    half = np.array([0.15, 0.2, 0.05])
    rotation = pin.utils.rpyToMatrix(0.3, -0.2, 0.6)
    placement = pin.SE3(rotation, np.array([0.35, 0.1, 0.45]))
    gid = robot.collision.add_box("table", 2 * half, placement)
    assert robot.collision.obstacles == ["table"]
    model = robot.collision.model
    np.testing.assert_allclose(model.geometryObjects[gid].geometry.halfSide, half)
    separated = penetrating = 0
    for seed in SEEDS:
        robot.update(random_q(robot, seed, margin=0.3))
        for d in robot.collision.distances():
            k = model.getGeometryId(d.names[0])
            shape = model.geometryObjects[k].geometry
            if d.names[1] != "table" or not isinstance(shape, coal.Capsule):
                continue
            a, b = _segment(robot.collision.data.oMg[k], shape)
            gap = _segment_box_distance(placement.actInv(a), placement.actInv(b), half)
            if gap <= 1e-3:  # the segment itself meets the box: no closed form here
                continue
            # Signed: a capsule whose segment stays outside the box penetrates by radius − gap.
            assert d.distance == pytest.approx(gap - shape.radius, abs=1e-8)
            if d.distance <= 0:
                penetrating += 1
                continue
            separated += 1
            assert _point_segment_distance(d.point1, a, b) == pytest.approx(shape.radius, abs=1e-8)
            assert np.max(np.abs(placement.actInv(d.point2)) / half) == pytest.approx(1.0, abs=1e-8)
            vec = d.point2 - d.point1
            assert np.linalg.norm(vec) == pytest.approx(d.distance, abs=1e-8)
            np.testing.assert_allclose(d.normal, vec / np.linalg.norm(vec), atol=1e-6)
    assert separated >= 40
    assert penetrating >= 1


def test_obstacle_names_and_sizes_are_validated() -> None:
    """Duplicate names and non-positive or malformed box sizes raise InvalidInput, add nothing."""
    robot = tq.robots.load("lwr4")
    robot.collision.add_plane("floor", tq.Plane(0, 0, 1, -Z0))

    def counts() -> tuple[int, int, list[str]]:
        model = robot.collision.model
        return len(model.geometryObjects), len(model.collisionPairs), robot.collision.obstacles

    before = counts()
    attempts = [
        lambda: robot.collision.add_plane("floor", tq.Plane(0, 0, 1, 0.0)),
        lambda: robot.collision.add_box("floor", [0.1, 0.1, 0.1]),
        lambda: robot.collision.add_box("link7_capsule0", [0.1, 0.1, 0.1]),
        lambda: robot.collision.add_box("b", [0.1, 0.0, 0.1]),
        lambda: robot.collision.add_box("b", [0.1, 0.1, -0.1]),
        lambda: robot.collision.add_box("b", [0.1, 0.1]),
        lambda: robot.collision.add_box("b", [0.1, np.nan, 0.1]),
    ]
    for attempt in attempts:
        with pytest.raises(tq.InvalidInput):
            attempt()
        assert counts() == before
    robot.collision.add_box("b", [0.1, 0.1, 0.1])
    assert robot.collision.obstacles == ["floor", "b"]


def _check_self_pairs(robot: tq.Robot, complete: bool) -> None:
    """No pair on one joint or on parent/child joints; if complete, every other pair is there."""
    geoms = list(robot.collision.model.geometryObjects)
    parents = robot.model.parents

    def adjacent(ja: int, jb: int) -> bool:
        return ja == jb or parents[ja] == jb or parents[jb] == ja

    pairs = set()
    for cp in robot.collision.model.collisionPairs:
        a, b = geoms[cp.first], geoms[cp.second]
        assert not adjacent(a.parentJoint, b.parentJoint), (a.name, b.name)
        pairs.add((a.name, b.name))
    assert pairs
    if complete:
        expected = {
            (a.name, b.name)
            for i, a in enumerate(geoms)
            for b in geoms[i + 1 :]
            if not adjacent(a.parentJoint, b.parentJoint)
        }
        assert pairs == expected - set(robot.collision.excluded_pairs)


@pytest.mark.parametrize("name", ["lwr4", "iiwa14", "panda"])
def test_self_pairs_exclude_adjacent_links(name: str, request: pytest.FixtureRequest) -> None:
    """No self pair joins geometries on the same joint or on a parent/child pair of joints."""
    robot: tq.Robot = request.getfixturevalue(name)
    # Robots from a table keep every other pair unless excluded; Panda's SRDF removes more.
    _check_self_pairs(robot, complete=name != "panda")


def test_urdf_self_pairs_exclude_adjacent_links(lwr4: tq.Robot, tmp_path: Path) -> None:
    """A robot loaded from a URDF path (no SRDF) pairs exactly its non-adjacent geometries."""
    path = tmp_path / "lwr4.urdf"
    path.write_text(lwr4.urdf)  # type: ignore[attr-defined]
    robot = tq.robots.load(path)
    assert len(robot.collision.geometry_names) > len(
        lwr4.collision.geometry_names
    )  # cylinders and spheres
    _check_self_pairs(robot, complete=True)


# ---------------------------------------------------------------- sampling, integration
@pytest.mark.parametrize("name", ["lwr4", "iiwa14", "panda"])
@pytest.mark.parametrize("margin", [0.0, 0.2])
def test_random_configuration_within_limits(
    name: str, margin: float, request: pytest.FixtureRequest
) -> None:
    """random_configuration draws q of shape (nq,) within the limits shrunk by margin."""
    robot: tq.Robot = request.getfixturevalue(name)
    rng = np.random.default_rng(7)
    samples = np.array([robot.random_configuration(rng, margin=margin) for _ in range(500)])
    assert samples.shape == (500, robot.nq)
    assert np.all(samples >= robot.lower + margin)
    assert np.all(samples <= robot.upper - margin)
    assert np.all(samples.std(axis=0) > 0.1)  # it does sample, not return a fixed point
    again = robot.random_configuration(np.random.default_rng(7), margin=margin)
    np.testing.assert_array_equal(again, samples[0])


def test_integrate_validates_and_does_not_move(lwr4: tq.Robot) -> None:
    """Integrate returns q + q̇·dt without changing q and rejects bad q̇ shapes or values."""
    q = random_q(lwr4, 8)
    lwr4.update(q)
    qdot = np.random.default_rng(8).normal(size=lwr4.nv)
    np.testing.assert_allclose(lwr4.integrate(qdot, 0.01), q + 0.01 * qdot, atol=1e-15)
    np.testing.assert_array_equal(lwr4.q, q)
    for wrong in (np.zeros(6), np.zeros(8), np.zeros((7, 1)), 0.0):
        with pytest.raises(tq.InvalidShape):
            lwr4.integrate(wrong, 0.01)
    with pytest.raises(tq.NonFiniteValue):
        lwr4.integrate(np.full(7, np.nan), 0.01)
    np.testing.assert_array_equal(lwr4.q, q)


_CONTINUOUS = """<robot name="wheel">
  <link name="base"/><link name="l1"/><link name="l2"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.3" effort="1" velocity="1"/></joint>
</robot>
"""


def _load_urdf(tmp_path, name: str, text: str) -> tq.Robot:
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return tq.robots.load(path)


def _assert_integrates_as_pinocchio(robot: tq.Robot, seed: int, dt: float) -> None:
    """At 5 random states, integrate gives pin.integrate's configuration to the bit."""
    assert robot._vector_space
    rng = np.random.default_rng(seed)
    for _ in range(5):
        robot.update(robot.random_configuration(rng))
        qdot = rng.normal(size=robot.nv)
        np.testing.assert_array_equal(
            robot.integrate(qdot, dt), pin.integrate(robot.model, robot.q, qdot * dt)
        )


@pytest.mark.parametrize("name", ["lwr4", "panda", "iiwa14"])
def test_integrate_equals_pinocchio_on_arms(name: str) -> None:
    """On arms of one-angle revolute joints, q + q̇ dt is pin.integrate's result, exactly."""
    _assert_integrates_as_pinocchio(tq.robots.load(name), seed=3, dt=0.003)


_SLIDES = """<robot name="slides">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <joint name="j1" type="prismatic"><parent link="base"/><child link="l1"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <axis xyz="0.6 0.8 0"/><limit lower="0" upper="0.3" effort="1" velocity="1"/></joint>
</robot>
"""


def test_integrate_on_prismatic_and_x_joints_equals_pinocchio(tmp_path) -> None:
    """Prismatic joints (on an axis and unaligned) and a revolute about x: pin.integrate's q."""
    robot = _load_urdf(tmp_path, "slides", _SLIDES)
    kinds = {j.shortname() for j in robot.model.joints[1:]}
    assert {"JointModelPX", "JointModelRX", "JointModelPrismaticUnaligned"} <= kinds
    _assert_integrates_as_pinocchio(robot, seed=4, dt=0.01)


def test_integrate_on_a_continuous_joint_stays_on_the_circle(tmp_path) -> None:
    """A continuous joint (cos, sin in q) is integrated by Pinocchio: q stays unit-norm."""
    robot = _load_urdf(tmp_path, "wheel", _CONTINUOUS)
    assert not robot._vector_space and robot.nq == 3 and robot.nv == 2
    q = robot.integrate([np.pi / 2, 0.1], 1.0)  # a quarter turn, 10 cm
    np.testing.assert_allclose(q, [0.0, 1.0, 0.1], atol=1e-12)


@pytest.mark.parametrize("name", ["lwr4", "panda"])
def test_joint_velocity_index(name: str, request: pytest.FixtureRequest) -> None:
    """Joint names map to their q̇ index, valid indices to themselves; others raise InvalidJoint."""
    robot: tq.Robot = request.getfixturevalue(name)
    assert len(robot.joint_names) == robot.nv
    for i, joint in enumerate(robot.joint_names):
        assert robot.joint_velocity_index(joint) == i
        assert robot.joint_velocity_index(i) == i
        assert robot.joint_velocity_index(np.int64(i)) == i
    for wrong in (-1, robot.nv, "nope", True, 1.0):
        with pytest.raises(tq.InvalidJoint) as info:
            robot.joint_velocity_index(wrong)  # type: ignore[arg-type]
        assert isinstance(info.value, tq.TaskQPError)
        assert info.value.valid == robot.joint_names


def test_limited_joints_are_the_one_coordinate_joints_with_finite_limits() -> None:
    """On TIAGo the torso's prismatic joint and the revolute ones, not the planar base.

    Each at its own index in q and in q̇; on an arm every joint, at equal indices.
    """
    tiago = tq.robots.load("tiago")
    joints = tiago.limited_joints
    names = [joint.name for joint in joints]
    assert "root_joint" not in names and names[0] == "torso_lift_joint"
    model = tiago.model
    for joint in joints:
        j = model.getJointId(joint.name)
        assert (joint.index_q, joint.index_v) == (model.idx_qs[j], model.idx_vs[j])
        assert np.isfinite(tiago.lower[joint.index_q]) and np.isfinite(tiago.upper[joint.index_q])
    unlimited = {model.names[j] for j in range(1, model.njoints)} - set(names)
    for name in unlimited:  # every joint left out has several coordinates or no limits
        j = model.getJointId(name)
        lo = tiago.lower[model.idx_qs[j] : model.idx_qs[j] + model.nqs[j]]
        assert model.nqs[j] != 1 or model.nvs[j] != 1 or not np.isfinite(lo).all()
    lwr4 = tq.robots.load("lwr4")
    assert [(j.index_q, j.index_v) for j in lwr4.limited_joints] == [(i, i) for i in range(7)]


def test_velocity_names_name_each_coordinate_of_qdot() -> None:
    """A free flyer's six coordinates as root_joint[i], then one name per joint."""
    talos = tq.robots.load("talos")
    names = talos.velocity_names
    assert len(names) == talos.nv
    assert names[:7] == [*(f"root_joint[{i}]" for i in range(6)), talos.joint_names[1]]
    assert tq.robots.load("lwr4").velocity_names == tq.robots.load("lwr4").joint_names
