"""The example-robot-data robots by name, and floating bases: free flyers and a planar base.

The models come from the ``example-robot-data`` files installed with the package (offline).
Frame Jacobians on a free flyer are checked against finite differences taken on the
manifold (``pin.integrate`` and ``pin.log6``), which share no code with the Jacobian.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest
from _helpers import HQP_SOLVERS

import taskqp as tq
from taskqp.robots.build import example_robot_data_dir

# name: (nq, nv, the root joint's pinocchio type, the SRDF postures)
EXPECTED = {
    "talos": (39, 38, "JointModelFreeFlyer", {"half_sitting"}),
    "g1": (36, 35, "JointModelFreeFlyer", set()),
    "go2": (19, 18, "JointModelFreeFlyer", {"standing"}),
    "tiago": (54, 51, "JointModelPlanar", set()),
}


def _random_q(robot: tq.Robot, rng: np.random.Generator) -> np.ndarray:
    """A configuration within the joint limits, the free flyer within 1 m and normalized."""
    lower = np.maximum(robot.lower, -1.0)
    upper = np.minimum(robot.upper, 1.0)
    return pin.randomConfiguration(robot.model, lower, upper)


@pytest.mark.parametrize("name", EXPECTED)
def test_a_named_robot_loads_offline_with_its_base(name: str) -> None:
    """Its sizes, its root joint, its SRDF postures; home is the posture the catalogue names."""
    nq, nv, root, postures = EXPECTED[name]
    robot = tq.robots.load(name)
    assert (robot.nq, robot.nv) == (nq, nv)
    assert robot.model.joints[1].shortname() == root
    assert set(robot.references) == postures
    entry = tq.robots.CATALOGUE[name]
    if entry.reference is not None:
        np.testing.assert_array_equal(robot.home, robot.references[entry.reference])
    assert len(robot.collision.model.collisionPairs) > 0
    assert pin.isNormalized(robot.model, robot.home, 1e-12)


def _vertices(robot: tq.Robot, geometry: int) -> np.ndarray | None:
    """A convex geometry's vertices in the world ``(n, 3)``, None for a primitive shape."""
    shape = robot.collision.model.geometryObjects[geometry].geometry
    if not isinstance(shape, coal.ConvexBase):
        return None
    placement = robot.collision.data.oMg[geometry]
    return np.array(shape.points()) @ placement.rotation.T + placement.translation


@pytest.mark.parametrize("name", [*EXPECTED, "panda"])
def test_every_mesh_distance_is_the_exact_distance_between_the_hulls(name: str) -> None:
    """At random configurations, each pair's distance has its certificate, whatever came before.

    The plane through the witness points, normal to the pair's normal, separates the two
    convex geometries: no vertex of the first lies beyond it, none of the second before
    it. A distance longer than the true one fails this (the two sets then reach past the
    plane). The pairs are computed in one order, then in the reverse order: the same
    distances, to 1 µm (coal's support search on a hull starts from the vertex its last
    call on that pair ended at; on G1's hulls of up to 2000 vertices the answer moves by
    up to 0.5 µm with that start).
    """
    robot = tq.robots.load(name)
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(3):
        robot.update(robot.random_configuration(rng, margin=0.05))
        pairs = list(range(len(robot.collision.pairs)))
        distances = robot.collision.distances(pairs)
        again = robot.collision.distances(pairs[::-1])[::-1]
        np.testing.assert_allclose(
            [d.distance for d in again], [d.distance for d in distances], rtol=0, atol=1e-6
        )
        for d in distances:
            if d.distance < 1e-4:  # in contact: no separating plane to check
                continue
            pair = robot.collision.model.collisionPairs[d.pair]
            n = d.normal
            assert abs(n @ (d.point2 - d.point1) - d.distance) < 1e-8, d.names
            first, second = _vertices(robot, pair.first), _vertices(robot, pair.second)
            if first is not None:
                assert (first @ n).max() <= n @ d.point1 + 1e-7, d.names
                checked += 1
            if second is not None:
                assert (second @ n).min() >= n @ d.point2 - 1e-7, d.names
                checked += 1
    assert checked > 100


def test_talos_stands_at_half_sitting(talos: tq.Robot) -> None:
    """Home is the SRDF's half sitting: the pelvis about 1 m up, both soles on the ground."""
    talos.update(talos.home)
    assert talos.home[2] == pytest.approx(1.019, abs=1e-3)
    for sole in ("left_sole_link", "right_sole_link"):
        assert abs(talos.frame_placement(sole).translation[2]) < 2e-3, sole


def test_a_urdf_path_with_the_options_is_the_named_robot(talos: tq.Robot) -> None:
    """load(path, floating_base=True, package_dirs, srdf, reference) is load("talos").

    Without the SRDF its disabled pairs stay: more collision pairs, and no postures. Without
    package_dirs, its package:// meshes resolve from the folders above the URDF.
    """
    share = example_robot_data_dir()
    folder = share / "example-robot-data/robots/talos_data"
    urdf, srdf = folder / "robots/talos_reduced.urdf", folder / "srdf/talos.srdf"
    same = tq.robots.load(
        urdf, floating_base=True, package_dirs=[share], srdf=srdf, reference="half_sitting"
    )
    assert (same.nq, same.nv) == (talos.nq, talos.nv)
    np.testing.assert_array_equal(same.home, talos.home)
    pairs = len(talos.collision.model.collisionPairs)
    assert len(same.collision.model.collisionPairs) == pairs
    unfiltered = tq.robots.load(urdf, floating_base=True)  # the issue's own first try
    geometries = [obj.name for obj in talos.collision.model.geometryObjects]
    assert [obj.name for obj in unfiltered.collision.model.geometryObjects] == geometries
    assert len(unfiltered.collision.model.collisionPairs) > pairs
    assert unfiltered.references == {}


def test_the_base_can_be_fixed() -> None:
    """floating_base=False fixes Talos's pelvis to the world: nq = nv = 32."""
    robot = tq.robots.load("talos", floating_base=False)
    assert (robot.nq, robot.nv) == (32, 32)
    assert robot.model.joints[1].shortname() == "JointModelRZ"


def test_integration_stays_on_the_manifold(talos: tq.Robot) -> None:
    """Robot.integrate is pin.integrate: the free flyer's quaternion stays of unit norm."""
    rng = np.random.default_rng(0)
    talos.update(_random_q(talos, rng))
    qdot = rng.normal(size=talos.nv)
    q = talos.integrate(qdot, 0.1)
    np.testing.assert_allclose(q, pin.integrate(talos.model, talos.q, 0.1 * qdot), atol=1e-15)
    assert np.linalg.norm(q[3:7]) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("frame", ["arm_left_7_link", "left_sole_link", "rgbd_link"])
def test_frame_jacobians_on_a_free_flyer_match_finite_differences(
    talos: tq.Robot, frame: str
) -> None:
    """J v ≈ log6(T(q)⁻¹ T(q ⊕ εv)) / ε in the frame, at random states and directions."""
    rng = np.random.default_rng(1)
    eps = 1e-6
    for _ in range(5):
        q = _random_q(talos, rng)
        v = rng.normal(size=talos.nv)
        talos.update(q)
        J = talos.frame_jacobian(frame)
        T0 = talos.frame_placement(frame)
        talos.update(pin.integrate(talos.model, q, eps * v))
        twist = pin.log6(T0.inverse() * talos.frame_placement(frame)).vector / eps
        np.testing.assert_allclose(J @ v, twist, atol=1e-4 * max(1.0, np.abs(twist).max()))


def test_a_hand_reaches_its_target_with_the_base_free(talos: tq.Robot) -> None:
    """FramePose then Posture on the 38-DoF model: the hand within 1 µm of a 15 cm offset."""
    talos.update(talos.home)
    hand = "arm_left_7_link"
    start = talos.frame_placement(hand)
    target = pin.SE3(start.rotation, start.translation + np.array([0.1, 0.05, 0.1]))
    stack = tq.Stack(
        [[tq.tasks.FramePose(hand, target, gain=5.0)], [tq.tasks.Posture(talos, talos.home)]]
    )
    for _ in range(300):
        talos.update(talos.integrate(tq.solve(talos, stack).qdot, 0.01))
    assert np.linalg.norm(talos.frame_placement(hand).translation - target.translation) < 1e-6
    assert pin.isNormalized(talos.model, talos.q, 1e-9)


def test_a_quaternion_not_of_unit_norm_is_refused(talos: tq.Robot) -> None:
    """Robot.update checks the free flyer's quaternion; the robot keeps its last q."""
    q = talos.home
    talos.update(q)
    bad = q.copy()
    bad[3:7] = [0.0, 0.0, 0.0, 2.0]
    with pytest.raises(tq.InvalidInput, match=r"q: expected unit quaternions .*q\[3:7\]"):
        talos.update(bad)
    np.testing.assert_array_equal(talos.q, q)
    with pytest.raises(tq.InvalidInput, match="home: expected unit quaternions"):
        talos.home = bad


@pytest.mark.parametrize("quaternion", [[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 2.0]])
def test_every_configuration_a_robot_or_task_takes_is_checked(
    talos: tq.Robot, quaternion: list[float]
) -> None:
    """A posture's target, a reference and a posed world's q are refused as q is.

    A zero quaternion made the posture's error NaN before; a non-unit one was taken as a
    rotation it is not.
    """
    bad = talos.home
    bad[3:7] = quaternion
    with pytest.raises(tq.InvalidInput, match=r"target: expected unit quaternions .*q\[3:7\]"):
        tq.tasks.Posture(talos, bad)
    posture = tq.tasks.Posture(talos)
    with pytest.raises(tq.InvalidInput, match="target: expected unit quaternions"):
        posture.target = bad
    np.testing.assert_array_equal(posture.target, talos.home)  # the last target kept
    assert np.isfinite(posture.error(talos)).all()
    with pytest.raises(tq.InvalidInput, match=r"references\['crouch'\]: expected unit"):
        tq.Robot(talos.model, references={"crouch": bad})
    np.testing.assert_array_equal(talos.check_configuration(talos.home), talos.home)


@pytest.mark.parametrize(
    ("scheme", "solver"),
    [("hqp", s) for s in HQP_SOLVERS] + [("projector", None), ("weighted", "daqp")],
)
def test_limits_then_a_hand_then_the_posture_on_every_scheme(
    talos: tq.Robot, scheme: str, solver: str | None
) -> None:
    """Joint and velocity limits at the top: the hand reaches, no joint leaves its limits."""
    talos.update(talos.home)
    hand = "arm_left_7_link"
    start = talos.frame_placement(hand)
    target = pin.SE3(start.rotation, start.translation + np.array([0.1, 0.05, 0.1]))
    limits = [tq.tasks.JointLimits(talos), tq.tasks.VelocityLimits(talos)]
    pose = tq.tasks.FramePose(hand, target, gain=5.0)
    stack = tq.Stack([limits, [pose], [tq.tasks.Posture(talos, talos.home)]])
    bound = talos.velocity_limits[6:] * (1 + 1e-6)
    for _ in range(300):
        qdot = tq.solve(talos, stack, scheme=scheme, solver=solver).qdot
        assert np.all(np.abs(qdot[6:]) <= bound)
        talos.update(talos.integrate(qdot, 0.01))
        assert np.all(talos.q[7:] >= talos.lower[7:]) and np.all(talos.q[7:] <= talos.upper[7:])
    error = np.linalg.norm(talos.frame_placement(hand).translation - target.translation)
    assert error < (1e-3 if scheme == "weighted" else 1e-6)


@pytest.mark.parametrize("name", ["talos", "tiago"])
def test_random_configurations_on_a_floating_base(name: str) -> None:
    """Unit quaternions and (cos, sin) pairs, angles within the limits, the same per seed."""
    robot = tq.robots.load(name)
    draws = [robot.random_configuration(np.random.default_rng(3), margin=0.1) for _ in range(2)]
    np.testing.assert_array_equal(draws[0], draws[1])
    rng = np.random.default_rng(4)
    one_angle = [
        j.idx_q for j in robot.model.joints[1:] if j.nq == 1 and np.isfinite(robot.lower[j.idx_q])
    ]
    for _ in range(50):
        q = robot.random_configuration(rng, margin=0.1)
        assert pin.isNormalized(robot.model, q, 1e-12)
        assert np.all(q[one_angle] >= robot.lower[one_angle] + 0.1 - 1e-12)
        assert np.all(q[one_angle] <= robot.upper[one_angle] - 0.1 + 1e-12)
        robot.update(q)  # accepted as it is
