"""BaseOrientation: the base's frame, the tilt's math, its Jacobian, priority under contacts."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import numeric_jacobian

import taskqp as tq

E_Z = np.array([0.0, 0.0, 1.0])


def _with_base(robot: tq.Robot, R: np.ndarray) -> np.ndarray:
    """The home configuration with the free flyer turned to ``R`` (world)."""
    q = robot.home
    q[3:7] = pin.Quaternion(R).coeffs()
    return q


def _feet(robot: tq.Robot) -> list[tq.tasks.Contact]:
    return [tq.tasks.Contact.here(robot, f"{side}_sole_link") for side in ("left", "right")]


def test_the_base_is_the_body_of_the_root_joint(talos: tq.Robot, go2: tq.Robot) -> None:
    """The root joint's first BODY frame; the home orientation is the default target."""
    assert tq.tasks.BaseOrientation(talos).frame == "base_link"
    assert tq.tasks.BaseOrientation(go2).frame == "base"
    for robot in (talos, go2):
        robot.update(robot.random_configuration(np.random.default_rng(0)))
        for upright in (False, True):
            task = tq.tasks.BaseOrientation(robot, upright=upright)  # the target from home
            robot.update(robot.home)
            assert task.error(robot).shape == ((2,) if upright else (3,))
            np.testing.assert_allclose(task.error(robot), 0.0, atol=1e-12)
    chest = tq.tasks.BaseOrientation(talos, frame="torso_2_link")
    assert chest.frame == "torso_2_link"
    np.testing.assert_allclose(chest.target, talos.frame_placement("torso_2_link").rotation)


def test_the_full_form_is_frame_orientation_on_the_base(talos: tq.Robot) -> None:
    """The 3-D rows are FrameOrientation's on the base frame (one formula, one place)."""
    talos.update(talos.random_configuration(np.random.default_rng(1)))
    target = pin.exp3(np.array([0.2, -0.4, 0.3]))
    ours = tq.tasks.BaseOrientation(talos, target, gain=3.0).linearize(talos)
    theirs = tq.tasks.FrameOrientation("base_link", target, gain=3.0).linearize(talos)
    np.testing.assert_array_equal(ours.A, theirs.A)
    np.testing.assert_array_equal(ours.lower, theirs.lower)
    talos.update(talos.home)


def test_the_tilt_is_the_smallest_rotation_from_the_vertical(talos: tq.Robot) -> None:
    """``e`` is the x, y of ``log3`` of the shortest rotation taking ``e_z`` to ``R R*ᵀ e_z``.

    The reference is Pinocchio's ``Quaternion.FromTwoVectors``: that rotation vector is
    horizontal, its norm the tilt angle. A roll ``α`` gives ``(α, 0)``, a pitch ``β``
    ``(0, β)``, and a yaw of the target changes nothing.
    """
    rng = np.random.default_rng(2)
    target = pin.exp3(np.array([0.1, 0.2, -0.7]))
    task = tq.tasks.BaseOrientation(talos, target, upright=True)
    for _ in range(20):
        R = pin.exp3(rng.normal(size=3))
        talos.update(_with_base(talos, R))
        w = R @ target.T @ E_Z
        swing = pin.log3(pin.Quaternion.FromTwoVectors(E_Z, w).matrix())
        assert abs(swing[2]) < 1e-12
        np.testing.assert_allclose(task.error(talos), swing[:2], atol=1e-9)
    level = tq.tasks.BaseOrientation(talos, np.eye(3), upright=True)
    for angle in (1e-4, 0.3, 1.2, 3.0):
        talos.update(_with_base(talos, pin.exp3(np.array([angle, 0.0, 0.0]))))
        np.testing.assert_allclose(level.error(talos), [angle, 0.0], atol=1e-12)
        talos.update(_with_base(talos, pin.exp3(np.array([0.0, angle, 0.0]))))
        np.testing.assert_allclose(level.error(talos), [0.0, angle], atol=1e-12)
    for yaw in (-2.0, 0.5, 3.1):
        talos.update(_with_base(talos, pin.exp3(np.array([0.0, 0.0, yaw])) @ target))
        np.testing.assert_allclose(task.error(talos), 0.0, atol=1e-12)
    talos.update(talos.home)


@pytest.mark.parametrize("upright", [False, True])
@pytest.mark.parametrize("robot_name", ["talos", "go2"])
def test_jacobian_matches_finite_differences(
    robot_name: str, upright: bool, request: pytest.FixtureRequest
) -> None:
    """``J`` equals central differences of ``e`` on the manifold, at random configurations."""
    robot: tq.Robot = request.getfixturevalue(robot_name)
    rng = np.random.default_rng(3)
    for _ in range(3):
        target = pin.exp3(rng.normal(size=3))
        task = tq.tasks.BaseOrientation(robot, target, upright=upright)
        q = robot.random_configuration(rng, margin=0.05)
        robot.update(q)
        J = task.jacobian(robot)
        assert J.shape == ((2 if upright else 3), robot.nv)
        np.testing.assert_allclose(J, numeric_jacobian(task, robot, q), atol=1e-6)
    robot.update(robot.home)


@pytest.mark.parametrize("tilt", [0.0, 1e-7, 0.999e-3, 1.001e-3, 0.5, 2.5])
def test_the_tilt_jacobian_holds_near_upright(talos: tq.Robot, tilt: float) -> None:
    """The series of ``θ/sin θ`` below 1e-3 rad and the closed form above agree with FD.

    At ``e = 0`` the rows are the world x, y rates of the base's rotation.
    """
    task = tq.tasks.BaseOrientation(talos, np.eye(3), upright=True)
    q = _with_base(talos, pin.exp3(tilt * np.array([0.6, -0.8, 0.0])))
    talos.update(q)
    J = task.jacobian(talos)
    np.testing.assert_allclose(J, numeric_jacobian(task, talos, q, h=1e-8), atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(task.error(talos)), tilt, rtol=1e-12, atol=1e-15)
    if tilt == 0.0:
        world = talos.frame_jacobian("base_link", "local_world_aligned")[3:5]
        np.testing.assert_allclose(J, world, atol=1e-15)
    talos.update(talos.home)


def test_upside_down_the_tilt_takes_world_x(talos: tq.Robot) -> None:
    """At a half-turn of tilt the axis is undefined: ``e = (π, 0)``, the rows finite."""
    task = tq.tasks.BaseOrientation(talos, np.eye(3), upright=True)
    talos.update(_with_base(talos, pin.exp3(np.array([0.0, np.pi, 0.0]))))
    np.testing.assert_allclose(task.error(talos), [np.pi, 0.0], atol=1e-7)
    assert np.isfinite(task.jacobian(talos)).all()
    talos.update(talos.home)


@pytest.mark.parametrize("upright", [False, True])
@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_a_tilted_base_is_reached_with_the_feet_held(
    talos: tq.Robot, scheme: str, upright: bool
) -> None:
    """Soles held (top level), the base asked 0.2 rad off: reached, the soles still.

    What the soles move, 2e-5 at most here, is the second-order drift of a 10 ms Euler
    step, which the contacts' gain (1 /s) takes back.
    """
    talos.update(talos.home)
    feet = _feet(talos)
    soles = [talos.frame_placement(f.frame) for f in feet]
    target = pin.exp3(np.array([0.05, 0.1, 0.2])) @ talos.frame_placement("base_link").rotation
    base = tq.tasks.BaseOrientation(talos, target, upright=upright, gain=5.0)
    assert np.linalg.norm(base.error(talos)) > 0.1
    stack = tq.Stack([feet, [base], [tq.tasks.Posture(talos)]])
    for _ in range(300):  # 3 s at λ = 5 /s: e^-15 of the error
        result = tq.solve(talos, stack, scheme=scheme)
        assert [level.status for level in result.levels[:2]] == ["optimal", "optimal"]
        talos.update(talos.integrate(result.qdot, 0.01))
    assert np.abs(base.error(talos)).max() < 1e-6
    for foot, sole in zip(feet, soles, strict=True):
        moved = pin.log6(sole.actInv(talos.frame_placement(foot.frame))).vector
        assert np.abs(moved).max() < 1e-4, foot.frame


def test_upright_leaves_the_yaw_free_and_the_full_form_holds_it(talos: tq.Robot) -> None:
    """Below an upright base, a 0.5 rad yaw of the base is reached and the tilt stays 0.

    Below the 3-D form the same yaw is refused (its level infeasible), the base held.
    """
    talos.update(talos.home)
    start = talos.frame_placement("base_link").rotation
    yawed = pin.exp3(np.array([0.0, 0.0, 0.5])) @ start
    for upright in (True, False):
        talos.update(talos.home)
        base = tq.tasks.BaseOrientation(talos, upright=upright, gain=5.0)
        turn = tq.tasks.FrameOrientation("base_link", yawed, gain=5.0)
        stack = tq.Stack([[base], [turn]])
        worst = 0.0
        for _ in range(400):  # 4 s at λ = 5 /s: e^-20 of the 0.5 rad
            result = tq.solve(talos, stack)
            talos.update(talos.integrate(result.qdot, 0.01))
            worst = max(worst, float(np.abs(base.error(talos)).max()))
        assert worst < 1e-5, upright  # the Euler steps' second-order drift
        if upright:
            np.testing.assert_allclose(turn.error(talos), 0.0, atol=1e-6)
        else:
            assert result.levels[1].status == "infeasible"
            np.testing.assert_allclose(turn.error(talos), [0.0, 0.0, -0.5], atol=1e-5)
    talos.update(talos.home)


def test_a_fixed_base_arm_is_refused(lwr4: tq.Robot) -> None:
    """The error says what was expected: a free-flyer or planar root joint."""
    with pytest.raises(tq.InvalidInput, match=r"robot 'lwr4': expected a floating base") as info:
        tq.tasks.BaseOrientation(lwr4)
    assert "its first joint 'A1' is a JointModelRZ" in str(info.value)
    with pytest.raises(tq.InvalidInput, match="expected a floating base"):
        tq.tasks.BaseOrientation(lwr4, upright=True, frame="flange")


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"target": np.eye(4)}, tq.InvalidShape, r"target: expected a 3×3 rotation matrix"),
        ({"target": np.full((3, 3), np.nan)}, tq.NonFiniteValue, "target: expected finite"),
        ({"target": 2.0 * np.eye(3)}, tq.InvalidParameter, "target: expected a rotation"),
        ({"target": "abc"}, tq.InvalidType, "target: expected a 3×3 rotation matrix"),
        ({"frame": "nope"}, tq.InvalidFrame, "unknown frame 'nope'"),
        ({"frame": ""}, tq.InvalidType, "frame: expected a non-empty name"),
        ({"upright": "yes"}, tq.InvalidType, "upright: expected True or False"),
    ],
)
def test_bad_input_is_named(
    talos: tq.Robot, kwargs: dict[str, object], error: type[Exception], message: str
) -> None:
    with pytest.raises(error, match=message):
        tq.tasks.BaseOrientation(talos, **kwargs)  # type: ignore[arg-type]


def test_a_refused_target_leaves_the_task_as_it_was(talos: tq.Robot) -> None:
    task = tq.tasks.BaseOrientation(talos, upright=True)
    before = task.target.copy()
    with pytest.raises(tq.NonFiniteValue, match="target"):
        task.set_target(np.full((3, 3), np.inf))
    np.testing.assert_array_equal(task.target, before)


def test_another_robot_is_named(talos: tq.Robot, go2: tq.Robot) -> None:
    task = tq.tasks.BaseOrientation(go2)
    with pytest.raises(tq.WrongRobot, match="built for robot"):
        task.error(talos)
    with pytest.raises(tq.InvalidType, match=r"robot: expected a taskqp\.Robot"):
        tq.tasks.BaseOrientation("talos")  # type: ignore[arg-type]
