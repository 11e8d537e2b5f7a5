"""CollisionAvoidance: distance Jacobians, damper rows, no contact in closed loop, pair choice."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import HQP_SOLVERS, SEEDS, random_q

import taskqp as tq
from taskqp.tasks.damper import damper_bound


@pytest.fixture
def walled() -> tq.Robot:
    """A fresh LWR4+ with a box obstacle in front of it and a floor plane."""
    robot = tq.robots.load("lwr4")
    robot.collision.add_box(
        "wall", [0.05, 1.0, 1.0], pin.SE3(np.eye(3), np.array([0.75, 0.0, 0.6]))
    )
    robot.collision.add_plane("floor", tq.Plane(0, 0, 1, 0.05))
    return robot


@pytest.fixture(scope="module")
def walled_panda() -> tq.Robot:
    """A fresh Panda (convex-hull link meshes) with a box obstacle and a floor."""
    robot = tq.robots.load("panda")
    robot.collision.add_box("wall", [0.05, 1.0, 1.0], pin.SE3(np.eye(3), np.array([0.7, 0.0, 0.5])))
    robot.collision.add_plane("floor", tq.Plane(0, 0, 1, 0.05))
    return robot


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("which", ["lwr4", "panda"])
def test_distance_jacobian_matches_finite_differences(
    walled: tq.Robot, walled_panda: tq.Robot, which: str, seed: int
) -> None:
    """nᵀ(J_p2 − J_p1) equals finite differences of every pair's coal distance."""
    walled = walled if which == "lwr4" else walled_panda
    task = tq.tasks.CollisionAvoidance(walled, influence=10.0)
    q = random_q(walled, seed, margin=0.3)
    walled.update(q)
    dists = task.distances(walled)
    h = 1e-6
    checked = 0
    for d in dists:
        if d.distance < 1e-3:
            continue  # touching: the distance is not differentiable there
        row = task.distance_jacobian(walled, d)
        fd = np.zeros(walled.nv)
        for i in range(walled.nv):
            dq = np.zeros(walled.nv)
            dq[i] = h
            walled.update(pin.integrate(walled.model, q, dq))
            plus = walled.collision.distances([d.pair])[0].distance
            walled.update(pin.integrate(walled.model, q, -dq))
            minus = walled.collision.distances([d.pair])[0].distance
            fd[i] = (plus - minus) / (2 * h)
        walled.update(q)
        np.testing.assert_allclose(row, fd, atol=2e-5, err_msg=str(d.names))
        checked += 1
    assert checked > 10


def test_rows_only_for_near_pairs(walled: tq.Robot) -> None:
    """Pairs beyond d_i give no row; the bound of a near pair is the damper's."""
    walled.update(walled.home)
    task = tq.tasks.CollisionAvoidance(
        walled, pairs="environment", influence=0.5, safety_distance=0.01
    )
    near = [d for d in task.distances(walled) if d.distance < 0.5]
    rows = task.linearize(walled)
    assert rows.size == len(near) > 0
    expected = -0.3 * (np.array([d.distance for d in near]) - 0.01) / (0.5 - 0.01)
    np.testing.assert_allclose(rows.lower, np.minimum(expected, 0.3))
    # the same bound as the shared damper's (which the joint limits are pinned to as well)
    distances = np.array([d.distance for d in near])
    np.testing.assert_allclose(rows.lower, damper_bound(distances, 0.3, 0.5, 0.01))
    assert np.all(np.isposinf(rows.upper))


def test_arm_stops_before_the_wall(walled: tq.Robot) -> None:
    """A position target behind the wall: collision avoidance on top keeps d ≥ d_s."""
    walled.update(walled.home)
    avoid = tq.tasks.CollisionAvoidance(
        walled, pairs="environment", influence=0.08, safety_distance=0.01, gain=0.3
    )
    reach = tq.tasks.FramePosition("flange", [1.0, 0.0, 0.6], gain=3.0)
    limits = [tq.tasks.JointLimits(walled), tq.tasks.VelocityLimits(walled), avoid]
    stack = tq.Stack([limits, [reach]])
    closest = np.inf
    for _ in range(300):
        res = tq.solve(walled, stack)
        walled.update(walled.integrate(res.qdot, 0.01))
        closest = min(closest, min(d.distance for d in avoid.distances(walled)))
    assert closest >= 0.01 - 2e-3
    assert closest < 0.03  # the arm did press toward the wall
    # without the task the same motion goes through the wall
    walled.update(walled.home)
    free = tq.Stack([limits[:2], [reach]])
    for _ in range(300):
        walled.update(walled.integrate(tq.solve(walled, free).qdot, 0.01))
    assert min(d.distance for d in avoid.distances(walled)) < 0.0


def test_pair_selection(walled: tq.Robot) -> None:
    """'self' and 'environment' split the pairs; excluded names and unknown pairs are handled."""
    every = tq.tasks.CollisionAvoidance(walled).pairs
    env = tq.tasks.CollisionAvoidance(walled, pairs="environment").pairs
    own = tq.tasks.CollisionAvoidance(walled, pairs="self").pairs
    assert sorted(env + own) == sorted(every) and env and own
    no_part = tq.tasks.CollisionAvoidance(walled, exclude=["part_box0"]).pairs
    names = walled.collision.model.geometryObjects
    for k in no_part:
        cp = walled.collision.model.collisionPairs[k]
        assert "part_box0" not in (names[cp.first].name, names[cp.second].name)
    with pytest.raises(tq.InvalidInput, match="unknown geometries"):
        tq.tasks.CollisionAvoidance(walled, exclude=["nope"])
    with pytest.raises(tq.InvalidInput, match="not collision pairs"):
        tq.tasks.CollisionAvoidance(walled, pairs=[("link1_capsule0", "link2_capsule0")])
    with pytest.raises(tq.InvalidInput, match="safety_distance"):
        tq.tasks.CollisionAvoidance(walled, influence=0.01, safety_distance=0.05)


@pytest.mark.parametrize("seed", SEEDS)
def test_broad_phase_keeps_every_close_pair(walled: tq.Robot, seed: int) -> None:
    """With max_distance, every pair closer than it is still returned, with the same distance."""
    walled.update(random_q(walled, seed, margin=0.3))
    every = {d.pair: d.distance for d in walled.collision.distances()}
    culled = {d.pair: d.distance for d in walled.collision.distances(max_distance=0.1)}
    close = {k for k, v in every.items() if v < 0.1}
    assert close <= set(culled)
    for k in culled:
        assert culled[k] == pytest.approx(every[k], abs=1e-12)
    assert len(culled) < len(every)  # the broad phase did skip far pairs


@pytest.mark.parametrize("which", ["lwr4", "panda"])
def test_cached_broad_phase_matches_a_fresh_one_along_a_motion(
    walled: tq.Robot, walled_panda: tq.Robot, which: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The cached candidates give exactly the pairs a brute-force pass finds close.

    Along a random walk, with an obstacle nudged every few steps and moved far once.
    """
    robot = walled if which == "lwr4" else walled_panda
    calls = []
    fresh = robot.collision._broad_phase
    monkeypatch.setattr(robot.collision, "_broad_phase", lambda *a: calls.append(1) or fresh(*a))
    wall_id = robot.collision.model.getGeometryId("wall")
    home = pin.SE3(robot.collision.model.geometryObjects[wall_id].placement)
    rng = np.random.default_rng(3)
    q = random_q(robot, 5, margin=0.3)
    seen = 0
    try:
        for step in range(300):
            q = np.clip(q + rng.normal(scale=0.003, size=robot.nv), robot.lower, robot.upper)
            robot.update(q)
            if step == 150:
                robot.collision.move_obstacle("wall", pin.SE3(np.eye(3), np.array([0.5, 0.1, 0.5])))
            elif step % 7 == 0:  # small moves (a sensor's updates): bounded, not a rebuild
                placement = robot.collision.model.geometryObjects[wall_id].placement
                nudge = pin.exp6(pin.Motion(rng.normal(scale=2e-3, size=6)))
                robot.collision.move_obstacle("wall", placement * nudge)
            culled = {d.pair: d.distance for d in robot.collision.distances(max_distance=0.15)}
            brute = {d.pair: d.distance for d in robot.collision.distances() if d.distance < 0.15}
            assert culled.keys() == brute.keys()
            seen += len(brute)
            for k, value in culled.items():
                assert value == pytest.approx(brute[k], abs=1e-12)
    finally:
        robot.collision.move_obstacle("wall", home)
    assert seen > 100  # close pairs were there to find (self pairs, the wall, the floor)
    assert 2 <= len(calls) < 100  # rebuilt when the motion or the obstacle asked, not each step


@pytest.mark.parametrize("turn", [0.0, 2e-3])
def test_an_obstacle_moved_in_small_steps_is_seen_coming(walled: tq.Robot, turn: float) -> None:
    """A wall brought toward a still robot 1 mm at a time (and turned a little each time).

    Each step is far below the broad phase's skin, so nothing is rebuilt: the pairs' bounds
    must shrink by how far the wall's points moved, or a pair would be skipped as it comes
    within reach. The culled distances equal a brute-force pass at every step.
    """
    wall_id = walled.collision.model.getGeometryId("wall")
    home = pin.SE3(walled.collision.model.geometryObjects[wall_id].placement)
    walled.update(random_q(walled, 11, margin=0.3))
    near = 0.05
    start = min(d.distance for d in walled.collision.distances() if "wall" in d.names)
    step = pin.SE3(pin.exp3(np.array([0.0, 0.0, turn])), np.array([-1e-3, 0.0, 0.0]))
    placement = pin.SE3(np.eye(3), home.translation + np.array([near + 0.02 - start, 0, 0]))
    found = 0
    try:
        walled.collision.move_obstacle("wall", placement)
        for _ in range(60):
            placement = placement * step
            walled.collision.move_obstacle("wall", placement)
            culled = {d.pair: d.distance for d in walled.collision.distances(max_distance=near)}
            brute = {d.pair: d.distance for d in walled.collision.distances() if d.distance < near}
            assert culled.keys() == brute.keys()
            found += len(brute)
    finally:
        walled.collision.move_obstacle("wall", home)
    assert found > 0  # the wall did come within reach


_ODD_JOINTS = """<robot name="odd">
  <link name="base"/>
  <link name="l1"><collision><origin xyz="0 0 0.2"/><geometry><box size="0.05 0.05 0.4"/>
    </geometry></collision></link>
  <link name="l2"><collision><origin xyz="0.2 0 0"/><geometry><cylinder radius="0.03"
    length="0.4"/></geometry></collision></link>
  <link name="l3"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>
    <axis xyz="0.6 0.8 0"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1"
    velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.3" effort="1"
    velocity="1"/></joint>
</robot>
"""


_FLOATING_LINK = """<robot name="loose">
  <link name="base"/>
  <link name="l1"><collision><geometry><box size="0.05 0.05 0.4"/></geometry></collision></link>
  <link name="l2"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="floating"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.4"/></joint>
</robot>
"""


def _walk_near_a_wall(
    robot: tq.Robot, hand: str, seed: int, monkeypatch: pytest.MonkeyPatch, steps: int = 40
) -> tuple[int, int]:
    """Small random steps with a wall 4 cm from ``hand``: the culled distances, brute force.

    Returns the pairs found within reach over the walk and the broad phases it ran.
    """
    rng = np.random.default_rng(seed)
    robot.update(robot.home)
    at = robot.frame_placement(hand).translation + np.array([0.04, 0.0, 0.0])
    robot.collision.add_box("wall", [0.02, 0.6, 0.6], pin.SE3(np.eye(3), at))
    scene = robot.collision
    phases = []
    broad = scene._broad_phase
    monkeypatch.setattr(scene, "_broad_phase", lambda *args: phases.append(1) or broad(*args))
    found = 0
    for _ in range(steps):
        step = 5e-4 * rng.normal(size=robot.nv)  # a control step's motion per joint
        q = robot.integrate(step, 1.0)
        robot.update(np.clip(q, robot.model.lowerPositionLimit, robot.model.upperPositionLimit))
        culled = {d.pair: d.distance for d in scene.distances(max_distance=0.05)}
        brute = {d.pair: d.distance for d in scene.distances() if d.distance < 0.05}
        assert culled.keys() == brute.keys()
        for k, value in brute.items():
            assert culled[k] == pytest.approx(value, abs=1e-6)
        found += len(brute)
    return found, len(phases)


def _load(name: str, tmp_path) -> tq.Robot:
    """A shipped robot, or the odd one (continuous, revolute, prismatic joints)."""
    if name != "odd":
        return tq.robots.load(name)
    path = tmp_path / "odd.urdf"
    path.write_text(_ODD_JOINTS)
    return tq.robots.load(path)


def _sphere_points(robot: tq.Robot, q: np.ndarray) -> np.ndarray:
    """Each robot geometry's bounding-sphere centre and six points of the sphere, at ``q``.

    ``(geometries, 7, 3)`` in the world: the six along the geometry frame's axes.
    """
    scene = robot.collision
    model = robot.model
    data = model.createData()
    geometry_data = pin.GeometryData(scene.model)
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, scene.model, geometry_data)
    offsets = np.vstack([np.zeros(3), np.eye(3), -np.eye(3)])
    out = []
    for g, obj in enumerate(scene.model.geometryObjects):
        if obj.parentJoint == 0:
            continue
        obj.geometry.computeLocalAABB()
        centre, radius = np.array(obj.geometry.aabb_center), float(obj.geometry.aabb_radius)
        local = centre + radius * offsets
        placement = geometry_data.oMg[g]
        out.append(local @ placement.rotation.T + placement.translation)
    return np.array(out)


@pytest.mark.parametrize("name", ["odd", "talos", "tiago"])
def test_the_motion_bound_holds_between_any_two_configurations(name: str, tmp_path) -> None:
    """No point of a geometry's bounding sphere moves further than ``Σ ρ_i |Δ_i|``.

    ``Δ = difference(q₀, q₁)`` between configurations drawn far apart within the limits
    (a base anywhere within 1 m and turned anyhow, every prismatic joint over its stroke):
    the bound on which the cached broad phase's skin stands
    (:meth:`~taskqp.collision.scene.CollisionScene._joint_reach`).
    """
    robot = _load(name, tmp_path)
    reach = robot.collision._reach
    assert reach is not None
    rng = np.random.default_rng(9)
    tightest = 0.0
    for _ in range(50):
        q0, q1 = robot.random_configuration(rng), robot.random_configuration(rng)
        bound = float(np.abs(pin.difference(robot.model, q0, q1)) @ reach)
        moved = np.linalg.norm(_sphere_points(robot, q1) - _sphere_points(robot, q0), axis=2)
        assert moved.max() <= bound
        tightest = max(tightest, float(moved.max()) / bound)
    assert tightest > 0.1  # a bound that is not vacuous


@pytest.mark.parametrize(
    ("name", "hand"),
    [("odd", "l3"), ("talos", "gripper_right_base_link"), ("tiago", "arm_tool_link")],
)
def test_on_every_joint_kind_the_cached_broad_phase_keeps_the_exact_distances(
    name: str, hand: str, tmp_path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Continuous and prismatic joints, a free flyer, a planar base: the cache stands.

    Over a control step's motion the broad phase is rebuilt at fewer than half of 40
    steps, and the culled distances equal brute force at every step.
    """
    robot = _load(name, tmp_path)
    found, phases = _walk_near_a_wall(robot, hand, 4, monkeypatch)
    assert found > 0 and phases < 20


def test_past_a_prismatic_limit_the_distances_are_computed_afresh(
    tmp_path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A prismatic joint beyond its stroke lengthens the levers above it past their bound.

    The odd robot's slide at 3 m (its limit is 0.3 m), the joint above it turning: a
    wall 3 cm ahead of the sphere's path is found at every step, as brute force finds it.
    """
    robot = _load("odd", tmp_path)
    q0 = np.array([1.0, 0.0, 0.0, 3.0])  # (cos, sin) of j1, j2, the slide j3
    robot.update(q0)
    start = robot.frame_placement("l3").translation
    end_q = q0.copy()
    end_q[2] = 0.06
    robot.update(end_q)
    end = robot.frame_placement("l3").translation
    ahead = (end - start) / np.linalg.norm(end - start)
    facing = pin.Quaternion.FromTwoVectors(np.array([1.0, 0.0, 0.0]), ahead).matrix()
    wall = pin.SE3(facing, end + ahead * (0.05 + 0.01 + 0.03))
    robot.collision.add_box("wall", [0.02, 0.6, 0.6], wall)
    for t in np.linspace(0.0, 1.0, 7):
        q = q0.copy()
        q[2] = 0.06 * t
        robot.update(q)
        culled = {d.pair for d in robot.collision.distances(max_distance=0.05)}
        brute = {d.pair for d in robot.collision.distances() if d.distance < 0.05}
        assert culled == brute
    assert brute  # the wall came within reach


def test_a_joint_without_a_motion_bound_falls_back_to_a_fresh_broad_phase(
    tmp_path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A free joint below the root (its translation unbounded): a broad phase at every call.

    The distances with max_distance still equal brute force.
    """
    path = tmp_path / "loose.urdf"
    path.write_text(_FLOATING_LINK)
    robot = tq.robots.load(path)
    assert robot.collision._reach is None
    found, phases = _walk_near_a_wall(robot, "l2", 5, monkeypatch, steps=10)
    assert found > 0 and phases == 10


def test_move_obstacle_refuses_a_bad_placement(walled: tq.Robot) -> None:
    """A NaN placement or a matrix that is not a rotation raises, and changes nothing."""
    before = {d.pair: d.distance for d in walled.collision.distances(max_distance=0.3)}
    bad = pin.SE3(np.eye(3), np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(tq.NonFiniteValue):
        walled.collision.move_obstacle("wall", bad)
    sheared = pin.SE3.Identity()
    sheared.rotation = np.diag([1.0, 2.0, 0.5])
    with pytest.raises(tq.InvalidInput, match="rotation"):
        walled.collision.move_obstacle("wall", sheared)
    after = {d.pair: d.distance for d in walled.collision.distances(max_distance=0.3)}
    assert after.keys() == before.keys()
    for k, value in after.items():
        assert value == pytest.approx(before[k], abs=1e-12)


def _cornered() -> tq.Robot:
    """A fresh LWR4+ holding its part, with the scenario's shelf and two walls near the tool."""
    from taskqp.sims.corner import Structure, make_corner

    robot = tq.robots.load("lwr4")
    corner = make_corner(0.1, 10.0, 1).believed
    for name, (centre, half) in Structure().boxes().items():
        robot.collision.add_box(name, 2 * half, pin.SE3(corner.rotation, corner.act(centre)))
    return robot


def test_collision_rows_are_a_function_of_the_state_alone() -> None:
    """Two linearizations at one state give the same rows, whatever came before.

    Along a random walk near the structure (capsules and boxes meet face to face, where
    witness points are not unique), with the structure nudged and moved: each state's rows,
    taken twice, equal those of a second robot that reaches the same state from another
    configuration and computes every pair without a broad phase.
    """
    walker, other = _cornered(), _cornered()
    influence = 0.05
    task = tq.tasks.CollisionAvoidance(walker, influence=influence)
    check = tq.tasks.CollisionAvoidance(other, influence=influence)
    rng = np.random.default_rng(7)
    q = walker.home
    rows = 0
    for step in range(400):
        q = np.clip(q + rng.normal(scale=0.02, size=walker.nv), walker.lower, walker.upper)
        walker.update(q)
        if step % 9 == 0:  # the structure seen elsewhere: small moves and, once, a far one
            for name in walker.collision.obstacles:
                gid = walker.collision.model.getGeometryId(name)
                placement = walker.collision.model.geometryObjects[gid].placement
                scale = 0.2 if step == 198 else 2e-3
                placement = pin.exp6(pin.Motion(rng.normal(scale=scale, size=6))) * placement
                walker.collision.move_obstacle(name, placement)
                other.collision.move_obstacle(name, placement)
        first, second = task.linearize(walker), task.linearize(walker)
        other.update(walker.random_configuration(rng))  # another history
        other.collision.distances()
        other.update(q)
        near = [d for d in other.collision.distances(check.pairs) if d.distance < influence]
        A = np.array([check.distance_jacobian(other, d) for d in near]).reshape(-1, other.nv)
        lower = damper_bound(np.array([d.distance for d in near]), 0.3, influence, 0.005)
        for rows_ in (first, second):
            assert rows_.A.shape == A.shape
            np.testing.assert_allclose(rows_.A, A, rtol=0, atol=1e-12)
            np.testing.assert_allclose(rows_.lower, lower, rtol=0, atol=1e-12)
        rows += len(near)
    assert rows > 200  # pairs within reach were there to linearize


@pytest.fixture(scope="module")
def tiago() -> tq.Robot:
    return tq.robots.load("tiago")


@pytest.mark.parametrize(
    ("scheme", "solver"),
    [("hqp", s) for s in HQP_SOLVERS] + [("projector", None), ("weighted", "daqp")],
)
def test_on_a_mobile_base_the_self_pairs_hold_while_the_hand_reaches(
    tiago: tq.Robot, scheme: str, solver: str | None
) -> None:
    """TIAGo, planar base: self-collision at level 0 from home, met at every step.

    Its hand's finger phalanges and its shoulder rest within the 5 mm safety distance of
    each other at home; the loader leaves those pairs out, so level 0 is feasible from the
    first step. The hand then reaches 40 cm away, no pair closer than 5 mm.
    """
    tiago.update(tiago.home)
    hand = "arm_tool_link"
    start = tiago.frame_placement(hand)
    goal = pin.SE3(start.rotation, start.translation + np.array([0.3, 0.2, 0.1]))
    pose = tq.tasks.FramePose(hand, goal, gain=4.0)
    collision = tq.tasks.CollisionAvoidance(tiago, pairs="self")
    stack = tq.Stack(
        [
            [tq.tasks.JointLimits(tiago), tq.tasks.VelocityLimits(tiago), collision],
            [pose],
            [tq.tasks.Posture(tiago, weight=1e-3)],
        ]
    )
    closest = np.inf
    for _ in range(400):
        result = tq.solve(tiago, stack, scheme=scheme, solver=solver)
        assert 0 not in result.infeasible_levels
        tiago.update(tiago.integrate(result.qdot, 0.01))
        closest = min(closest, min(d.distance for d in collision.distances(tiago)))
    assert closest > tq.collision.SAFETY_DISTANCE - 1e-6
    assert np.linalg.norm(pose.error(tiago)) < 1e-3
