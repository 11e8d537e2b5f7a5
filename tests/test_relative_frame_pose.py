"""RelativeFramePose: one frame placed in another, its Jacobian, carried by the base, held."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq

HANDS = ("arm_right_7_link", "arm_left_7_link")  # B placed in A
IDENTITY = pin.SE3.Identity()


def test_error_is_the_pose_of_b_in_a(talos: tq.Robot) -> None:
    """At T_AB* = T_AB the error is zero; a target 5 cm off along A's x reads 5 cm."""
    talos.update(talos.home)
    Ta, Tb = (talos.frame_placement(f) for f in reversed(HANDS))
    T_ab = Ta.inverse() * Tb
    task = tq.tasks.RelativeFramePose(*HANDS, T_ab)
    assert np.abs(task.error(talos)).max() < 1e-12
    shifted = pin.SE3(np.eye(3), np.array([0.05, 0.0, 0.0])) * T_ab  # B 5 cm further in A
    task.set_target(shifted)
    assert np.linalg.norm(task.error(talos)[:3]) == pytest.approx(0.05, rel=1e-9)


@pytest.mark.parametrize("frames", [HANDS, ("left_sole_link", "arm_left_7_link")])
def test_jacobian_matches_finite_differences(talos: tq.Robot, frames: tuple[str, str]) -> None:
    """J v ≈ (e(q ⊕ εv) − e(q)) / ε at random states, the step taken on the manifold."""
    rng = np.random.default_rng(0)
    eps = 1e-6
    task = tq.tasks.RelativeFramePose(
        *frames, pin.SE3(pin.exp3(np.array([0.1, 0.2, 0.3])), np.ones(3))
    )
    for _ in range(5):
        q = talos.random_configuration(rng)
        v = rng.normal(size=talos.nv)
        talos.update(q)
        J, e0 = task.jacobian(talos), task.error(talos)
        talos.update(pin.integrate(talos.model, q, eps * v))
        np.testing.assert_allclose(J @ v, (task.error(talos) - e0) / eps, atol=1e-4)


def test_the_free_flyer_carries_both_frames_alike(talos: tq.Robot) -> None:
    """The base's six columns are zero: moving the whole robot does not move B in A."""
    talos.update(talos.random_configuration(np.random.default_rng(1)))
    J = tq.tasks.RelativeFramePose(*HANDS, pin.SE3.Identity()).jacobian(talos)
    np.testing.assert_allclose(J[:, :6], 0.0, atol=1e-12)
    assert np.abs(J[:, 6:]).max() > 0.1


@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_two_hands_keep_their_grip_while_one_reaches(talos: tq.Robot, scheme: str) -> None:
    """The hands' relative pose held (level 0) while the left hand goes 10 cm up (level 1)."""
    talos.update(talos.home)
    Ta, Tb = (talos.frame_placement(f) for f in reversed(HANDS))
    grip = tq.tasks.RelativeFramePose(*HANDS, Ta.inverse() * Tb, gain=5.0)
    goal = pin.SE3(Ta.rotation, Ta.translation + np.array([0.0, 0.0, 0.1]))
    reach = tq.tasks.FramePose(HANDS[1], goal, gain=2.0)
    stack = tq.Stack([[grip], [reach], [tq.tasks.Posture(talos, talos.home)]])
    for _ in range(500):  # 5 s at λ = 2 /s: e^-10 of the 10 cm left
        talos.update(talos.integrate(tq.solve(talos, stack, scheme=scheme).qdot, 0.01))
    assert np.abs(grip.error(talos)).max() < 1e-5
    moved = talos.frame_placement(HANDS[1]).translation - Ta.translation
    np.testing.assert_allclose(moved, [0.0, 0.0, 0.1], atol=1e-4)


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda: tq.tasks.RelativeFramePose("", "a", pin.SE3.Identity()), tq.InvalidType, "frame"),
        (
            lambda: tq.tasks.RelativeFramePose("a", 3, pin.SE3.Identity()),
            tq.InvalidType,
            "reference",
        ),
        (lambda: tq.tasks.RelativeFramePose("a", "b", np.eye(3)), tq.InvalidShape, "target"),
        (
            lambda: tq.tasks.RelativeFramePose("a", "a", pin.SE3.Identity()),
            tq.InvalidInput,
            "reference: expected a frame other than the one placed, got 'a' twice",
        ),
    ],
)
def test_bad_input_is_named(call, error: type[Exception], message: str) -> None:
    with pytest.raises(error, match=message):
        call()
