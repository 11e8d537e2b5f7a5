"""Bad input to the robot and to robot loading: each refused with a named error and message.

Each case names the call, the exact error class and a fragment of its message; the good
neighbours beside them (a valid value next to a refused one) still work.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.robots import from_description, from_urdf
from taskqp.robots.build import example_robot_data_dir
from taskqp.robots.description import (
    ArmDescription,
    ArmJoint,
    Capsule,
    PartGeometry,
    to_mjcf_body,
    to_urdf,
    vertical_chain,
)

NAN = float("nan")
INF = float("inf")


@pytest.fixture(scope="module")
def robot() -> tq.Robot:
    """An LWR4+ of its own (obstacles are added to it), with one box obstacle."""
    r = tq.robots.load("lwr4")
    r.collision.add_box("box", [0.1, 0.1, 0.1], pin.SE3(np.eye(3), np.array([0.5, 0.0, 0.5])))
    return r


def _scaled_se3() -> pin.SE3:
    T = pin.SE3.Identity()
    T.rotation = 2.0 * np.eye(3)  # not a rotation: a phantom, doubled box
    return T


def _last_row() -> np.ndarray:
    M = np.eye(4)
    M[3, 0] = 0.5
    return M


def _sheared() -> np.ndarray:
    M = np.eye(4)
    M[0, 1] = 0.3
    return M


Case = tuple[Callable[[tq.Robot], object], type[Exception], str]

ROBOT_CASES: dict[str, Case] = {
    # point_jacobian: the joint index reached pinocchio unchecked (joint 8 crashed)
    "point_jacobian joint=8": (
        lambda r: r.point_jacobian(8, np.zeros(3)),
        tq.InvalidJoint,
        r"unknown joint 8; valid joints: 0 \(universe\), 1 \(A1\)",
    ),
    "point_jacobian joint=-1": (
        lambda r: r.point_jacobian(-1, np.zeros(3)),
        tq.InvalidJoint,
        "unknown joint -1",
    ),
    "point_jacobian joint=1.5": (
        lambda r: r.point_jacobian(1.5, np.zeros(3)),
        tq.InvalidJoint,
        "unknown joint 1.5",
    ),
    "point_jacobian joint=True": (
        lambda r: r.point_jacobian(True, np.zeros(3)),
        tq.InvalidJoint,
        "unknown joint True",
    ),
    "point_jacobian joint='A1'": (
        lambda r: r.point_jacobian("A1", np.zeros(3)),
        tq.InvalidJoint,
        "unknown joint 'A1'",
    ),
    "point_jacobian point (2,)": (
        lambda r: r.point_jacobian(1, [1.0, 2.0]),
        tq.InvalidShape,
        r"point: expected shape \(3,\), got \(2,\)",
    ),
    "point_jacobian point NaN": (
        lambda r: r.point_jacobian(1, [NAN, 0.0, 0.0]),
        tq.NonFiniteValue,
        "point: expected finite values",
    ),
    # q
    "update complex q": (
        lambda r: r.update(np.zeros(7) + 1j),
        tq.InvalidType,
        r"q: expected real numbers of shape \(7,\), got ndarray",
    ),
    "update text q": (lambda r: r.update("abc"), tq.InvalidType, "q: expected real numbers"),
    "update ragged q": (
        lambda r: r.update([[0.0], [0.0, 1.0]]),
        tq.InvalidType,
        "q: expected real numbers",
    ),
    "update q of objects": (
        lambda r: r.update([None] * 7),
        tq.InvalidType,
        "q: expected real numbers",
    ),
    # integrate
    "integrate dt<0": (
        lambda r: r.integrate(np.zeros(7), -0.001),
        tq.InvalidParameter,
        r"dt: expected a finite number > 0 \[s\], got -0.001",
    ),
    "integrate dt=0": (
        lambda r: r.integrate(np.zeros(7), 0.0),
        tq.InvalidParameter,
        r"dt: expected a finite number > 0 \[s\], got 0.0",
    ),
    "integrate dt=NaN": (
        lambda r: r.integrate(np.zeros(7), NAN),
        tq.InvalidParameter,
        "dt: expected a finite number > 0",
    ),
    "integrate dt=inf": (
        lambda r: r.integrate(np.zeros(7), INF),
        tq.InvalidParameter,
        "got inf",
    ),
    "integrate dt text": (
        lambda r: r.integrate(np.zeros(7), "0.01"),
        tq.InvalidParameter,
        "dt: expected a finite number > 0 \\[s\\], got '0.01'",
    ),
    "integrate dt array": (
        lambda r: r.integrate(np.zeros(7), np.array([0.01])),
        tq.InvalidParameter,
        "dt: expected a finite number",
    ),
    "integrate complex qdot": (
        lambda r: r.integrate(np.zeros(7, dtype=complex), 0.01),
        tq.InvalidType,
        "qdot: expected real numbers",
    ),
    # distances and pairs
    "distances max_distance=NaN": (
        lambda r: r.collision.distances(max_distance=NAN),
        tq.InvalidParameter,
        r"max_distance: expected a finite number \[m\], got nan",
    ),
    "distances max_distance=inf": (
        lambda r: r.collision.distances(max_distance=INF),
        tq.InvalidParameter,
        "max_distance: expected a finite number",
    ),
    "distances max_distance text": (
        lambda r: r.collision.distances(max_distance="0.1"),
        tq.InvalidParameter,
        "max_distance",
    ),
    "distances pairs=[999]": (
        lambda r: r.collision.distances(pairs=[999]),
        tq.InvalidParameter,
        r"pairs: expected collision pair indices, integers in \[0, \d+\], got 999",
    ),
    "distances pairs=[-1]": (
        lambda r: r.collision.distances(pairs=[-1]),
        tq.InvalidParameter,
        "got -1",
    ),
    "distances pairs=['a']": (
        lambda r: r.collision.distances(pairs=["a"]),
        tq.InvalidParameter,
        "got 'a'",
    ),
    "distances pairs=[1.0]": (
        lambda r: r.collision.distances(pairs=[1.0]),
        tq.InvalidParameter,
        "got 1.0",
    ),
    "distances pairs=5": (
        lambda r: r.collision.distances(pairs=5),
        tq.InvalidType,
        "pairs: expected an iterable of pair indices",
    ),
    "near_pairs [999]": (
        lambda r: r.collision.near_pairs([999], 0.1),
        tq.InvalidParameter,
        "pairs: expected collision pair indices",
    ),
    "near_pairs NaN distance": (
        lambda r: r.collision.near_pairs([0], NAN),
        tq.InvalidParameter,
        "max_distance: expected a finite number",
    ),
    "near_pairs None": (
        lambda r: r.collision.near_pairs(None, 0.1),
        tq.InvalidParameter,
        "pairs: expected collision pair indices",
    ),
    # configurations and references
    "random_configuration rng=0": (
        lambda r: r.random_configuration(0),
        tq.InvalidType,
        "rng: expected a numpy.random.Generator, got int 0",
    ),
    "random_configuration margin=NaN": (
        lambda r: r.random_configuration(np.random.default_rng(0), NAN),
        tq.InvalidParameter,
        r"margin: expected a finite number >= 0 \[rad\], got nan",
    ),
    "random_configuration margin<0": (
        lambda r: r.random_configuration(np.random.default_rng(0), -0.1),
        tq.InvalidParameter,
        "margin: expected a finite number >= 0",
    ),
    "random_configuration margin too large": (
        lambda r: r.random_configuration(np.random.default_rng(0), 10.0),
        tq.InvalidInput,
        "half the smallest joint range",
    ),
    "frame_jacobian reference": (
        lambda r: r.frame_jacobian("flange", "bogus"),
        tq.InvalidInput,
        "reference: expected one of local, world, local_world_aligned",
    ),
    "frame_placement unknown": (
        lambda r: r.frame_placement("nope"),
        tq.InvalidFrame,
        "unknown frame 'nope'; valid frames: universe",
    ),
    "joint_velocity_index 1.0": (
        lambda r: r.joint_velocity_index(1.0),
        tq.InvalidJoint,
        "unknown joint 1.0; valid joints: A1",
    ),
    "joint_velocity_index 7": (
        lambda r: r.joint_velocity_index(7),
        tq.InvalidJoint,
        "unknown joint 7",
    ),
    "exclude_pairs_in_contact margin=NaN": (
        lambda r: r.collision.exclude_pairs_in_contact(r.home, NAN),
        tq.InvalidParameter,
        r"margin: expected a finite number \[m\], got nan",
    ),
    "home set to NaN": (
        lambda r: setattr(r, "home", [NAN] * 7),
        tq.NonFiniteValue,
        "home: expected finite values",
    ),
    "home set to 6 entries": (
        lambda r: setattr(r, "home", [0.0] * 6),
        tq.InvalidShape,
        r"home: expected shape \(7,\), got \(6,\)",
    ),
    # obstacles
    "add_box non-rigid 4×4": (
        lambda r: r.collision.add_box("b", [0.1] * 3, 2.0 * np.eye(4)),
        tq.InvalidParameter,
        "placement: expected a rigid transform",
    ),
    "add_box 4×4 last row": (
        lambda r: r.collision.add_box("b", [0.1] * 3, _last_row()),
        tq.InvalidParameter,
        "last row 0 0 0 1",
    ),
    "add_box sheared 4×4": (
        lambda r: r.collision.add_box("b", [0.1] * 3, _sheared()),
        tq.InvalidParameter,
        "placement: expected a rigid transform",
    ),
    "add_box 3×3 placement": (
        lambda r: r.collision.add_box("b", [0.1] * 3, np.eye(3)),
        tq.InvalidShape,
        r"placement: expected a pin.SE3 or a 4×4 homogeneous matrix \(shape \(4, 4\)\)",
    ),
    "add_box text placement": (
        lambda r: r.collision.add_box("b", [0.1] * 3, "identity"),
        tq.InvalidType,
        "placement: expected a pin.SE3 or a 4×4 homogeneous matrix, got str",
    ),
    "add_box NaN placement": (
        lambda r: r.collision.add_box(
            "b", [0.1] * 3, pin.SE3(np.eye(3), np.array([NAN, 0.0, 0.0]))
        ),
        tq.NonFiniteValue,
        "placement: expected finite values",
    ),
    "add_box scaled SE3": (
        lambda r: r.collision.add_box("b", [0.1] * 3, _scaled_se3()),
        tq.InvalidParameter,
        "rotation: orthonormal, det = \\+1",
    ),
    "add_box NaN size": (
        lambda r: r.collision.add_box("b", [NAN, 0.1, 0.1]),
        tq.NonFiniteValue,
        "size: expected finite values",
    ),
    "add_box negative size": (
        lambda r: r.collision.add_box("b", [0.1, -0.1, 0.1]),
        tq.InvalidParameter,
        r"size: expected three side lengths > 0 \[m\], got \[0.1, -0.1, 0.1\]",
    ),
    "add_box name=5": (
        lambda r: r.collision.add_box(5, [0.1] * 3),
        tq.InvalidType,
        r"name: expected a non-empty name \(str\), got int 5",
    ),
    "add_box name=''": (
        lambda r: r.collision.add_box("", [0.1] * 3),
        tq.InvalidType,
        "name: expected a non-empty name",
    ),
    "add_box existing name": (
        lambda r: r.collision.add_box("box", [0.1] * 3),
        tq.InvalidInput,
        "obstacle 'box': a geometry of that name already exists",
    ),
    "add_plane coefficients": (
        lambda r: r.collision.add_plane("p", (0.0, 0.0, 1.0, 0.0)),
        tq.InvalidType,
        "plane: expected a taskqp.Plane, got tuple",
    ),
    "move_obstacle unknown": (
        lambda r: r.collision.move_obstacle("nope", pin.SE3.Identity()),
        tq.InvalidInput,
        r"obstacle 'nope': expected one of \['box'\]",
    ),
    "move_obstacle sheared 4×4": (
        lambda r: r.collision.move_obstacle("box", _sheared()),
        tq.InvalidParameter,
        "placement: expected a rigid transform",
    ),
}


@pytest.mark.parametrize("call, error, message", ROBOT_CASES.values(), ids=ROBOT_CASES.keys())
def test_robot_refuses(robot: tq.Robot, call, error: type[Exception], message: str) -> None:
    """Each bad input raises its named error, and the robot's state is left as it was."""
    q, home = robot.q, robot.home
    obstacles = robot.collision.obstacles
    pairs = len(robot.collision.pair_names)
    with pytest.raises(error, match=message):
        call(robot)
    np.testing.assert_array_equal(robot.q, q)
    np.testing.assert_array_equal(robot.home, home)
    assert robot.collision.obstacles == obstacles
    assert len(robot.collision.pair_names) == pairs


def test_point_jacobian_accepts_every_joint_of_the_model(robot: tq.Robot) -> None:
    """The neighbours of the refused indices: 0 (the world) and the last joint work."""
    assert robot.model.njoints == 8
    np.testing.assert_array_equal(robot.point_jacobian(0, np.zeros(3)), np.zeros((3, 7)))
    J = robot.point_jacobian(np.int64(7), [0.1, 0.2, 0.3])
    assert J.shape == (3, 7) and np.all(np.isfinite(J))


def test_integrate_accepts_a_small_positive_step(robot: tq.Robot) -> None:
    """A step of 1e-9 s and an integer step work beside the refused 0 and negative steps."""
    qdot = np.ones(7)
    np.testing.assert_allclose(robot.integrate(qdot, 1e-9), robot.q + 1e-9)
    np.testing.assert_allclose(robot.integrate(qdot, 1), robot.q + 1.0)


def test_distances_accept_the_last_pair_and_a_zero_distance(robot: tq.Robot) -> None:
    """Pair indices 0 and n - 1 and max_distance = 0 are valid."""
    last = len(robot.collision.pair_names) - 1
    assert [d.pair for d in robot.collision.distances(pairs=[0, np.int64(last)])] == [0, last]
    touching = [d.pair for d in robot.collision.distances() if d.distance < 0.0]
    assert [d.pair for d in robot.collision.distances(max_distance=0.0)] == touching
    assert robot.collision.near_pairs([], 0.1) == []


def test_a_rigid_4x4_placement_is_the_same_as_its_se3() -> None:
    """add_box and move_obstacle take a 4×4 homogeneous matrix that is a rigid transform."""
    r = tq.robots.load("lwr4")
    T = pin.SE3(pin.rpy.rpyToMatrix(0.1, 0.2, 0.3), np.array([0.5, 0.1, 0.4]))
    r.collision.add_box("as_matrix", [0.1, 0.2, 0.3], T.homogeneous)
    r.collision.add_box("as_se3", [0.1, 0.2, 0.3], T)
    placements = {
        name: r.collision.model.geometryObjects[r.collision.model.getGeometryId(name)].placement
        for name in ("as_matrix", "as_se3")
    }
    assert placements["as_matrix"].isApprox(placements["as_se3"], 1e-15)
    T2 = pin.SE3(np.eye(3), np.array([0.6, 0.0, 0.4]))
    r.collision.move_obstacle("as_matrix", T2.homogeneous)
    moved = r.collision.model.geometryObjects[r.collision.model.getGeometryId("as_matrix")]
    assert moved.placement.isApprox(T2, 1e-15)


def test_robot_constructor_refuses_wrong_types() -> None:
    """Robot() names a model, a collision model, a home or a name of the wrong kind."""
    model = tq.robots.load("lwr4").model
    with pytest.raises(tq.InvalidType, match=r"model: expected a pinocchio\.Model, got NoneType"):
        tq.Robot(None)  # type: ignore[arg-type]
    with pytest.raises(tq.InvalidType, match=r"collision_model: expected a pin\.GeometryModel"):
        tq.Robot(model, "capsules")  # type: ignore[arg-type]
    with pytest.raises(tq.InvalidShape, match=r"home: expected shape \(7,\), got \(2,\)"):
        tq.Robot(model, home=[1.0, 2.0])
    with pytest.raises(tq.InvalidType, match="name: expected a non-empty name"):
        tq.Robot(model, name=5)  # type: ignore[arg-type]
    assert tq.Robot(model, home=np.zeros(7), name="bare").nv == 7  # the good neighbour


# ----------------------------------------------------------------------- loading models
MESH_URDF = """<robot name="m">
<link name="base"><collision><geometry><mesh filename="package://nope/missing.stl"/>
</geometry></collision></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" velocity="1" effort="1"/></joint><link name="l1"/></robot>
"""
GOOD_URDF = MESH_URDF.replace(
    '<collision><geometry><mesh filename="package://nope/missing.stl"/>\n</geometry></collision>',
    "",
)


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("urdf")
    texts = {
        "malformed": "<robot name='x'><link name='a'",
        "empty": "",
        "mesh": MESH_URDF,
        "nojoint": "<robot name='x'><link name='a'/></robot>",
        "good": GOOD_URDF,
    }
    out = {}
    for name, text in texts.items():
        out[name] = folder / f"{name}.urdf"
        out[name].write_text(text)
    out["srdf"] = folder / "bad.srdf"
    out["srdf"].write_text("<robot name='s'>")
    return out


def _panda_urdf() -> tuple[Path, Path]:
    share = example_robot_data_dir()
    return share / "example-robot-data/robots/panda_description/urdf/panda.urdf", share


LOAD_CASES: dict[str, tuple[Callable[[dict[str, Path]], object], type[Exception], str]] = {
    "malformed URDF": (
        lambda f: from_urdf(f["malformed"]),
        tq.InvalidModelFile,
        "malformed.urdf': expected a readable robot description, got: .*valid URDF model",
    ),
    "empty URDF": (
        lambda f: from_urdf(f["empty"]),
        tq.InvalidModelFile,
        "empty.urdf'.*valid URDF model",
    ),
    "missing mesh": (
        lambda f: from_urdf(f["mesh"]),
        tq.InvalidModelFile,
        "Mesh package://nope/missing.stl could not be found",
    ),
    "no joints": (
        lambda f: from_urdf(f["nojoint"]),
        tq.InvalidModelFile,
        "got a model without joints",
    ),
    "no such file": (
        lambda f: from_urdf(f["good"].with_name("absent.urdf")),
        tq.InvalidModelFile,
        "absent.urdf': expected a readable robot description, got no such file",
    ),
    "load() of a malformed URDF path": (
        lambda f: tq.robots.load(f["malformed"]),
        tq.InvalidModelFile,
        "valid URDF model",
    ),
    "load() of a missing URDF path": (
        lambda f: tq.robots.load(f["good"].with_name("absent.urdf")),
        tq.InvalidModelFile,
        "absent.urdf': expected a readable robot description, got no such file",
    ),
    "load() with locked joints as a list": (
        lambda f: tq.robots.load("talos", locked_joints=["arm_left_7_joint"]),  # type: ignore[arg-type]
        tq.InvalidType,
        "locked_joints: expected a dict of joint name to value, got list",
    ),
    "load(None)": (
        lambda f: tq.robots.load(None),  # type: ignore[arg-type]
        tq.InvalidType,
        "name_or_path: expected a robot name or a URDF path, got NoneType",
    ),
    "load unknown name": (
        lambda f: tq.robots.load("kuka"),
        tq.UnknownRobot,
        "unknown robot 'kuka': expected one of lwr4, iiwa14, panda, talos, g1, go2, tiago",
    ),
    "from_urdf path=3": (
        lambda f: from_urdf(3),  # type: ignore[arg-type]
        tq.InvalidType,
        "path: expected a URDF file path",
    ),
    "from_urdf package_dirs as one string": (
        lambda f: from_urdf(f["good"], package_dirs="/tmp"),  # type: ignore[arg-type]
        tq.InvalidType,
        "package_dirs: expected a list of folders",
    ),
    "from_urdf locked unknown joint": (
        lambda f: from_urdf(f["good"], locked_joints={"nope": 0.0}),
        tq.InvalidJoint,
        "unknown joint 'nope'; valid joints: j1",
    ),
    "from_urdf locked NaN": (
        lambda f: from_urdf(f["good"], locked_joints={"j1": NAN}),
        tq.InvalidParameter,
        r"locked_joints\['j1'\]: expected a finite number, got nan",
    ),
    "from_urdf home of 3": (
        lambda f: from_urdf(f["good"], home=[0.0, 0.0, 0.0]),
        tq.InvalidShape,
        r"home: expected shape \(1,\), got \(3,\)",
    ),
    "malformed SRDF": (
        lambda f: from_urdf(_panda_urdf()[0], package_dirs=[_panda_urdf()[1]], srdf=f["srdf"]),
        tq.InvalidModelFile,
        "bad.srdf': expected a readable robot description",
    ),
    "missing SRDF": (
        lambda f: from_urdf(f["good"], srdf=f["good"].with_name("absent.srdf")),
        tq.InvalidModelFile,
        "absent.srdf'.*got no such file",
    ),
    "from_urdf floating_base='wheeled'": (
        lambda f: from_urdf(f["good"], floating_base="wheeled"),
        tq.InvalidInput,
        "floating_base: expected False, True or 'free' .*'planar', got 'wheeled'",
    ),
    "from_urdf reference without an SRDF": (
        lambda f: from_urdf(f["good"], reference="home"),
        tq.InvalidInput,
        "reference: expected an SRDF posture name with srdf given and no home",
    ),
    "load('talos') unknown reference": (
        lambda f: tq.robots.load("talos", reference="standing"),
        tq.InvalidInput,
        r"reference: expected a posture of talos.srdf \(half_sitting\), got 'standing'",
    ),
    "load('talos') package_dirs": (
        lambda f: tq.robots.load("talos", package_dirs=["/tmp"]),
        tq.InvalidInput,
        "package_dirs: expected none for 'talos'",
    ),
    "load('lwr4') floating_base": (
        lambda f: tq.robots.load("lwr4", floating_base=True),
        tq.InvalidInput,
        "floating_base: expected none for 'lwr4' .*its model is built in",
    ),
    "load(path) floating_base=2": (
        lambda f: tq.robots.load(f["good"], floating_base=2),  # type: ignore[arg-type]
        tq.InvalidInput,
        "floating_base: expected False, True or 'free'",
    ),
    "from_description of a name": (
        lambda f: from_description("lwr4"),  # type: ignore[arg-type]
        tq.InvalidType,
        "desc: expected a taskqp.robots.ArmDescription, got str",
    ),
}


@pytest.mark.parametrize("call, error, message", LOAD_CASES.values(), ids=LOAD_CASES.keys())
def test_loading_refuses(files: dict[str, Path], call, error: type[Exception], message: str):
    """Unreadable files and wrong arguments raise named errors, not pinocchio's ValueError."""
    with pytest.raises(error, match=message):
        call(files)


def test_a_valid_urdf_beside_the_broken_ones_loads(files: dict[str, Path]) -> None:
    """The same URDF without the missing mesh loads, locked joints and home included."""
    robot = from_urdf(files["good"], home=[0.5])
    assert robot.joint_names == ["j1"] and robot.home.tolist() == [0.5]


def _joint(**change: object) -> ArmJoint:
    values: dict[str, object] = dict(
        name="A1",
        link="link1",
        origin=(0.0, 0.0, 0.1),
        axis=(0.0, 0.0, 1.0),
        lower=-1.0,
        upper=1.0,
        velocity=1.0,
        effort=10.0,
        mass=1.0,
    )
    values.update(change)
    return ArmJoint(**values)  # type: ignore[arg-type]


DESCRIPTION_CASES: dict[str, tuple[Callable[[], object], type[Exception], str]] = {
    "axis not a coordinate axis": (
        lambda: _joint(axis=(1.0, 1.0, 0.0)),
        tq.InvalidParameter,
        r"axis: expected a signed coordinate axis, e.g. \(0, -1, 0\), got \(1.0, 1.0, 0.0\)",
    ),
    "upper below lower": (
        lambda: _joint(lower=1.0, upper=-1.0),
        tq.InvalidParameter,
        r"upper: expected a finite number > 1 \[rad\], got -1.0",
    ),
    "velocity NaN": (
        lambda: _joint(velocity=NAN),
        tq.InvalidParameter,
        r"velocity: expected a finite number > 0 \[rad/s\]",
    ),
    "joint name empty": (lambda: _joint(name=""), tq.InvalidType, "name: expected a non-empty"),
    "capsule radius < 0": (
        lambda: Capsule((0.0, 0.0, 0.0), (0.0, 0.0, 0.1), -0.05),
        tq.InvalidParameter,
        r"radius: expected a finite number > 0 \[m\], got -0.05",
    ),
    "capsule end NaN": (
        lambda: Capsule((0.0, 0.0, NAN), (0.0, 0.0, 0.1), 0.05),
        tq.NonFiniteValue,
        "a: expected finite values",
    ),
    "no joints": (
        lambda: ArmDescription("arm", "base", ()),
        tq.InvalidInput,
        "joints: expected at least one ArmJoint",
    ),
    "a link named twice": (
        lambda: ArmDescription("arm", "link1", (_joint(),)),
        tq.InvalidInput,
        r"links: expected unique link and frame names, got \['link1'\] twice",
    ),
    "home of the wrong size": (
        lambda: ArmDescription("arm", "base", (_joint(),), home=(0.0, 0.0)),
        tq.InvalidShape,
        r"home: expected shape \(1,\), got \(2,\)",
    ),
    "joints not ArmJoint": (
        lambda: ArmDescription("arm", "base", ("A1",)),  # type: ignore[arg-type]
        tq.InvalidType,
        r"joints\[0\]: expected ArmJoint, got str",
    ),
    "part half extent 0": (
        lambda: PartGeometry("part", (0.1, 0.0, 0.1)),
        tq.InvalidParameter,
        "half: expected three half extents > 0",
    ),
    "face_points k=4": (
        lambda: PartGeometry("part", (0.1, 0.1, 0.1)).face_points("+z", 4),
        tq.InvalidParameter,
        r"k \(points per face\): expected an integer in \[1, 3\], got 4",
    ),
    "face_points unknown face": (
        lambda: PartGeometry("part", (0.1, 0.1, 0.1)).face_points("+w"),
        tq.InvalidInput,
        r"face: expected one of \+x, -x, \+y, -y, \+z, -z, got '\+w'",
    ),
    "vertical_chain tables of other lengths": (
        lambda: vertical_chain(
            (0.1, 0.2),
            0.05,
            ((0, 0, 1),) * 2,
            (90.0,),
            (60.0,) * 2,
            (1.0,) * 2,
            (1.0,) * 2,
            (0.05,) * 2,
        ),
        tq.InvalidInput,
        r"expected 2 entries \(one per origin\) in every table, got \{'limits_deg': 1\}",
    ),
    "to_urdf of a name": (
        lambda: to_urdf("lwr4"),  # type: ignore[arg-type]
        tq.InvalidType,
        "desc: expected a taskqp.robots.ArmDescription, got str",
    ),
    "to_mjcf_body prefix 5": (
        lambda: to_mjcf_body(ArmDescription("arm", "base", (_joint(),)), prefix=5),
        tq.InvalidType,
        "prefix: expected a string, got int 5",
    ),
    "face_points inset 2": (
        lambda: PartGeometry("part", (0.1, 0.1, 0.1)).face_points("+z", 3, inset=2.0),
        tq.InvalidParameter,
        r"inset: expected a finite number in \(0, 1\]",
    ),
}


@pytest.mark.parametrize(
    "call, error, message", DESCRIPTION_CASES.values(), ids=DESCRIPTION_CASES.keys()
)
def test_descriptions_refuse(call, error: type[Exception], message: str) -> None:
    """An arm table that would make a broken URDF is refused where it is written."""
    with pytest.raises(error, match=message):
        call()


def test_a_valid_description_builds_a_robot() -> None:
    """The neighbour of the refused tables: one joint about −y, a base and a flange."""
    desc = ArmDescription("arm", "base", (_joint(axis=(0.0, -1.0, 0.0)),))
    robot = from_description(desc)
    assert robot.joint_names == ["A1"] and robot.nv == 1
    points = PartGeometry("part", (0.1, 0.2, 0.3)).face_points("+z", 3, inset=1.0)
    assert points.shape == (3, 3)
