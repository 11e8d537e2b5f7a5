"""Bad input to the tasks, at construction and set afterwards, and a task on another robot.

Each case names the call, the exact error class and a fragment of its message; a refused
setting leaves the task as it was, and the good neighbours beside them still work.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.tasks import (
    CollisionAvoidance,
    FrameOrientation,
    FramePose,
    FramePosition,
    Gaze,
    JointLimits,
    JointVelocity,
    PlaneToPlane,
    PointToPlane,
    Posture,
    VelocityLimits,
)

NAN = float("nan")
INF = float("inf")
SHELF = tq.Plane(0.0, 0.0, 1.0, -0.1)


def _scaled() -> pin.SE3:
    T = pin.SE3.Identity()
    T.rotation = np.diag([1.0, 2.0, 0.5])
    return T


def _last_row() -> np.ndarray:
    M = np.eye(4)
    M[3, 2] = 1.0
    return M


Build = Callable[[tq.Robot], object]

CONSTRUCTION: dict[str, tuple[Build, type[Exception], str]] = {
    "gain < 0": (
        lambda r: FramePosition("flange", [0.0, 0.0, 0.0], gain=-1.0),
        tq.InvalidParameter,
        r"gain: expected a finite number >= 0 \[1/s\], got -1.0",
    ),
    "gain text": (
        lambda r: FramePosition("flange", [0.0, 0.0, 0.0], gain="2"),
        tq.InvalidParameter,
        "gain: expected a finite number >= 0 \\[1/s\\], got '2'",
    ),
    "gain True": (
        lambda r: FramePosition("flange", [0.0, 0.0, 0.0], gain=True),
        tq.InvalidParameter,
        "gain: expected a finite number >= 0 \\[1/s\\], got True",
    ),
    "weight NaN": (
        lambda r: FramePosition("flange", [0.0, 0.0, 0.0], weight=NAN),
        tq.InvalidParameter,
        "weight: expected a finite number >= 0, got nan",
    ),
    "name 5": (
        lambda r: FramePosition("flange", [0.0, 0.0, 0.0], name=5),
        tq.InvalidType,
        "name: expected a string or None, got int 5",
    ),
    "frame 5": (
        lambda r: FramePosition(5, [0.0, 0.0, 0.0]),
        tq.InvalidType,
        r"frame: expected a non-empty name \(str\), got int 5",
    ),
    "FramePosition target (2,)": (
        lambda r: FramePosition("flange", [0.0, 0.0]),
        tq.InvalidShape,
        r"target: expected shape \(3,\), got \(2,\)",
    ),
    "FramePose target text": (
        lambda r: FramePose("flange", "abc"),
        tq.InvalidType,
        "target: expected a pin.SE3 or a 4×4 homogeneous matrix, got str 'abc'",
    ),
    "FramePose target 3×3": (
        lambda r: FramePose("flange", np.eye(3)),
        tq.InvalidShape,
        r"target: expected a pin.SE3 or a 4×4 homogeneous matrix \(shape \(4, 4\)\), got shape",
    ),
    "FramePose target last row": (
        lambda r: FramePose("flange", _last_row()),
        tq.InvalidParameter,
        "target: expected a rigid transform",
    ),
    "FramePose target NaN": (
        lambda r: FramePose("flange", np.full((4, 4), NAN)),
        tq.NonFiniteValue,
        "target: expected finite values",
    ),
    "FrameOrientation reflection": (
        lambda r: FrameOrientation("flange", np.diag([1.0, 1.0, -1.0])),
        tq.InvalidParameter,
        r"target: expected a rotation matrix \(orthonormal, det = \+1\)",
    ),
    "FrameOrientation target 4×4": (
        lambda r: FrameOrientation("flange", np.eye(4)),
        tq.InvalidShape,
        "target: expected a 3×3 rotation matrix",
    ),
    "PointToPlane target text": (
        lambda r: PointToPlane("flange", [0.0, 0.0, 0.0], SHELF, target="x"),
        tq.InvalidParameter,
        r"target: expected a finite number \[m\], got 'x'",
    ),
    "PointToPlane plane as a tuple": (
        lambda r: PointToPlane("flange", [0.0, 0.0, 0.0], (0.0, 0.0, 1.0, 0.0)),
        tq.InvalidType,
        "plane: expected a taskqp.Plane, got tuple",
    ),
    "PointToPlane plane_frame 5": (
        lambda r: PointToPlane("flange", [0.0, 0.0, 0.0], SHELF, plane_frame=5),
        tq.InvalidType,
        "plane_frame: expected a non-empty name",
    ),
    "PointToPlane complex point": (
        lambda r: PointToPlane("flange", [1j, 0.0, 0.0], SHELF),
        tq.InvalidType,
        "point: expected real numbers",
    ),
    "PointToPlane max_rate 0": (
        lambda r: PointToPlane("flange", [0.0, 0.0, 0.0], SHELF, max_rate=0.0),
        tq.InvalidParameter,
        "max_rate: expected a finite number > 0, got 0.0",
    ),
    "PlaneToPlane 4 points": (
        lambda r: PlaneToPlane("part", np.eye(4)[:, :3], SHELF),
        tq.InvalidInput,
        "points: expected 1, 2 or 3 points",
    ),
    "Gaze zero axis": (
        lambda r: Gaze("sensor", [1.0, 0.0, 0.0], axis=[0.0, 0.0, 0.0]),
        tq.InvalidInput,
        "axis: expected a non-zero vector",
    ),
    "JointVelocity velocity text": (
        lambda r: JointVelocity(r, "A1", "fast"),
        tq.InvalidParameter,
        r"velocity: expected a finite number \[rad/s\], got 'fast'",
    ),
    "JointVelocity joint 7": (
        lambda r: JointVelocity(r, 7, 0.1),
        tq.InvalidJoint,
        "unknown joint 7; valid joints: A1, A2",
    ),
    "JointVelocity unknown joint": (
        lambda r: JointVelocity(r, "A9", 0.1),
        tq.InvalidJoint,
        "unknown joint 'A9'",
    ),
    "JointVelocity robot None": (
        lambda r: JointVelocity(None, "A1", 0.1),
        tq.InvalidType,
        "robot: expected a taskqp.Robot, got NoneType",
    ),
    "JointLimits robot None": (
        lambda r: JointLimits(None),
        tq.InvalidType,
        "robot: expected a taskqp.Robot, got NoneType",
    ),
    "JointLimits gain 0": (
        lambda r: JointLimits(r, gain=0.0),
        tq.InvalidParameter,
        "gain: expected a finite number > 0, got 0.0",
    ),
    "JointLimits influence <= safety_distance": (
        lambda r: JointLimits(r, influence=0.01, safety_distance=0.02),
        tq.InvalidParameter,
        r"influence: expected a distance > safety_distance \(0.02\), got 0.01",
    ),
    "VelocityLimits scale 1.5": (
        lambda r: VelocityLimits(r, scale=1.5),
        tq.InvalidParameter,
        r"scale: expected a finite number in \(0, 1\], got 1.5",
    ),
    "VelocityLimits zero limit": (
        lambda r: VelocityLimits(r, limits=[1.0] * 6 + [0.0]),
        tq.InvalidParameter,
        r"limits: expected velocity limits > 0 \[rad/s\]",
    ),
    "VelocityLimits limits NaN": (
        lambda r: VelocityLimits(r, limits=[NAN] * 7),
        tq.InvalidParameter,
        r"limits: expected velocity limits > 0 \[rad/s\] \(inf: unbounded\)",
    ),
    "VelocityLimits limit -inf": (
        lambda r: VelocityLimits(r, limits=[1.0] * 6 + [-INF]),
        tq.InvalidParameter,
        r"limits: expected velocity limits > 0",
    ),
    "Posture target (3,)": (
        lambda r: Posture(r, [0.0] * 3),
        tq.InvalidShape,
        r"target: expected shape \(7,\), got \(3,\)",
    ),
    "CollisionAvoidance pairs of ints": (
        lambda r: CollisionAvoidance(r, pairs=[1, 2]),
        tq.InvalidType,
        "pairs: expected a collection",
    ),
    "CollisionAvoidance a pair of one": (
        lambda r: CollisionAvoidance(r, pairs=[("link1_capsule0",)]),
        tq.InvalidType,
        "pairs: expected 2 geometry names",
    ),
    "CollisionAvoidance exclude as one string": (
        lambda r: CollisionAvoidance(r, exclude="link1_capsule0"),
        tq.InvalidType,
        r"exclude: expected a collection \(list, tuple, set\), got str",
    ),
    "CollisionAvoidance unknown selection": (
        lambda r: CollisionAvoidance(r, pairs="nearby"),
        tq.InvalidInput,
        "pairs: expected 'all', 'environment', 'self' or name pairs, got 'nearby'",
    ),
    "CollisionAvoidance influence NaN": (
        lambda r: CollisionAvoidance(r, influence=NAN),
        tq.InvalidParameter,
        "influence: expected a finite number > 0, got nan",
    ),
}


@pytest.mark.parametrize("build, error, message", CONSTRUCTION.values(), ids=CONSTRUCTION.keys())
def test_construction_refuses(lwr4: tq.Robot, build: Build, error: type[Exception], message: str):
    """A task given a bad argument raises its named error."""
    with pytest.raises(error, match=message):
        build(lwr4)


def _tasks(robot: tq.Robot) -> dict[str, tq.tasks.Task]:
    return {
        "position": FramePosition("flange", [0.3, 0.2, 0.5]),
        "pose": FramePose("flange", pin.SE3.Identity()),
        "orientation": FrameOrientation("flange", np.eye(3)),
        "plane": PointToPlane("part", [0.0, 0.0, 0.02], SHELF, target=0.01),
        "gaze": Gaze("sensor", [0.6, 0.3, 0.3]),
        "speed": JointVelocity(robot, "A3", 0.2),
        "limits": JointLimits(robot),
        "velocities": VelocityLimits(robot),
        "posture": Posture(robot),
        "collision": CollisionAvoidance(robot),
    }


SETTINGS: dict[str, tuple[str, str, object, type[Exception], str]] = {
    "gain = -1": ("position", "gain", -1.0, tq.InvalidParameter, "gain: expected a finite"),
    "gain = NaN": ("plane", "gain", NAN, tq.InvalidParameter, "gain: expected .* got nan"),
    "gain = inf": ("gaze", "gain", INF, tq.InvalidParameter, "got inf"),
    "damper gain = 0": ("limits", "gain", 0.0, tq.InvalidParameter, "gain: .*> 0, got 0.0"),
    "weight = -1": ("pose", "weight", -1.0, tq.InvalidParameter, "weight: expected"),
    "max_rate = -0.1": ("plane", "max_rate", -0.1, tq.InvalidParameter, "max_rate: expected"),
    "name = 3": ("orientation", "name", 3, tq.InvalidType, "name: expected a string or None"),
    "influence = NaN": ("limits", "influence", NAN, tq.InvalidParameter, "influence"),
    "influence below safety_distance": (
        "collision",
        "influence",
        0.001,
        tq.InvalidParameter,
        r"influence: expected a distance > safety_distance \(0.005\), got 0.001",
    ),
    "safety_distance = -0.01": (
        "limits",
        "safety_distance",
        -0.01,
        tq.InvalidParameter,
        "safety_distance: .*>= 0",
    ),
    "safety_distance above influence": (
        "collision",
        "safety_distance",
        1.0,
        tq.InvalidParameter,
        r"safety_distance: expected a distance >= 0 and < influence \(0.05\), got 1.0",
    ),
    "position target NaN": (
        "position",
        "target",
        [NAN, 0.0, 0.0],
        tq.NonFiniteValue,
        "target: expected finite values",
    ),
    "pose target scaled": (
        "pose",
        "target",
        _scaled(),
        tq.InvalidParameter,
        "target: expected a rigid transform",
    ),
    "orientation target scaled": (
        "orientation",
        "target",
        2.0 * np.eye(3),
        tq.InvalidParameter,
        "target: expected a rotation matrix",
    ),
    "plane target inf": ("plane", "target", INF, tq.InvalidParameter, r"target: .*\[m\]"),
    "plane = text": ("plane", "plane", "shelf", tq.InvalidType, "plane: expected a taskqp.Plane"),
    "plane_frame = None": ("plane", "plane_frame", None, tq.InvalidType, "plane_frame"),
    "points = two": ("plane", "points", np.zeros((2, 3)), tq.InvalidInput, "one point"),
    "gaze target text": ("gaze", "target", "corner", tq.InvalidType, "target: expected real"),
    "gaze axis zero": ("gaze", "axis", [0.0, 0.0, 0.0], tq.InvalidInput, "non-zero vector"),
    "speed velocity NaN": ("speed", "velocity", NAN, tq.InvalidParameter, "velocity"),
    "velocity limits negative": (
        "velocities",
        "limits",
        [-1.0] * 7,
        tq.InvalidParameter,
        "limits: expected velocity limits > 0",
    ),
    "velocity limits of 3": ("velocities", "limits", [1.0] * 3, tq.InvalidShape, r"\(7,\)"),
    "posture target NaN": ("posture", "target", [NAN] * 7, tq.NonFiniteValue, "target"),
}


@pytest.mark.parametrize("task, attribute, value, error, message", SETTINGS.values(), ids=SETTINGS)
def test_settings_set_later_are_checked(
    lwr4: tq.Robot, task: str, attribute: str, value: object, error: type[Exception], message: str
) -> None:
    """A setting changed after construction is checked as at construction; it stays as was."""
    lwr4.update(lwr4.home)
    t = _tasks(lwr4)[task]
    before = t.linearize(lwr4)
    with pytest.raises(error, match=message):
        setattr(t, attribute, value)
    after = t.linearize(lwr4)  # (coal's distances repeat to ~1e-16, not to the bit)
    np.testing.assert_allclose(after.A, before.A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(after.lower, before.lower, rtol=0, atol=1e-12)
    np.testing.assert_allclose(after.upper, before.upper, rtol=0, atol=1e-12)


def test_valid_settings_set_later_take_effect(lwr4: tq.Robot) -> None:
    """The neighbours of the refused values: gain 0 (hold), a new gain, weight, target."""
    lwr4.update(lwr4.home)
    tasks = _tasks(lwr4)
    plane = tasks["plane"]
    rate = plane.linearize(lwr4).lower[0]
    plane.gain = 2.0
    assert plane.linearize(lwr4).lower[0] == pytest.approx(2.0 * rate)
    plane.gain = 0
    assert plane.linearize(lwr4).lower[0] == 0.0
    plane.target = 0.02  # an int or float distance is fine
    plane.max_rate = None
    position = tasks["position"]
    e = position.error(lwr4)
    position.target = (0.3, 0.2, 0.6)  # a tuple, copied
    np.testing.assert_allclose(e - position.error(lwr4), [0.0, 0.0, 0.1], atol=1e-15)
    pose = tasks["pose"]
    pose.target = pin.SE3(np.eye(3), np.array([0.1, 0.2, 0.3])).homogeneous
    np.testing.assert_allclose(pose.target.translation, [0.1, 0.2, 0.3])
    limits = tasks["limits"]
    limits.safety_distance = 0.0
    limits.influence = 0.3
    assert (limits.safety_distance, limits.influence) == (0.0, 0.3)
    tasks["velocities"].limits = np.full(7, 0.5)
    np.testing.assert_array_equal(tasks["velocities"].linearize(lwr4).upper, 0.5)
    speed = tasks["speed"]
    speed.velocity = -0.4
    assert speed.linearize(lwr4).lower.tolist() == [-0.4]
    plane.name = None
    assert plane.name == "PointToPlane"


ROBOT_BOUND = ("speed", "limits", "velocities", "posture", "collision")


@pytest.mark.parametrize("task", ROBOT_BOUND)
@pytest.mark.parametrize("other", ["panda", "iiwa14"])
def test_a_task_on_another_robot_is_refused(request, lwr4: tq.Robot, task: str, other: str):
    """A task built for the LWR4+ evaluated on the Panda or the iiwa (7 joints too) raises."""
    robot: tq.Robot = request.getfixturevalue(other)
    robot.update(robot.home)
    t = _tasks(lwr4)[task]
    message = rf"task '{t.name}': built for robot 'lwr4', got robot '{other}' \(they differ in name"
    with pytest.raises(tq.WrongRobot, match=message):
        t.linearize(robot)
    if task in ("speed", "posture"):  # the tasks whose error and Jacobian read the robot
        with pytest.raises(tq.WrongRobot, match="built for robot 'lwr4'"):
            t.jacobian(robot)
    with pytest.raises(tq.InvalidType, match=r"robot: expected a taskqp\.Robot, got str"):
        t.linearize("lwr4")  # type: ignore[arg-type]


def test_a_second_load_of_the_same_model_is_accepted(lwr4: tq.Robot) -> None:
    """The neighbour of another robot: a second LWR4+ (same joints and limits) is the same."""
    twin = tq.robots.load("lwr4")
    twin.update(lwr4.home)
    lwr4.update(lwr4.home)
    for name in ROBOT_BOUND:
        t = _tasks(lwr4)[name]
        a, b = t.linearize(lwr4), t.linearize(twin)
        np.testing.assert_allclose(a.A, b.A, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.lower, b.lower, rtol=0, atol=1e-12)


def test_collision_task_refuses_a_robot_with_other_pairs(lwr4: tq.Robot) -> None:
    """Same joints, another obstacle list: the task's pair indices would mean other pairs."""
    walled = tq.robots.load("lwr4")
    task = CollisionAvoidance(walled, pairs="self")
    bare = tq.robots.load("lwr4")
    bare.collision.exclude_pairs_in_contact(
        bare.home, margin=0.05
    )  # fewer self pairs, shifted indices
    with pytest.raises(tq.WrongRobot, match=r"\(they differ in collision pairs\)"):
        task.linearize(bare)
