"""Contact: a frame held where it touches, 6-D or a point, under the levels below it."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import HQP_SOLVERS

import taskqp as tq


def test_rows_are_those_of_the_pose_or_the_position(talos: tq.Robot) -> None:
    """A 6-D contact is FramePose to its placement, a point contact FramePosition."""
    talos.update(talos.home)
    frame = "left_sole_link"
    T = talos.frame_placement(frame)
    T = pin.SE3(T.rotation, T.translation + np.array([0.01, 0.0, 0.0]))
    full = tq.tasks.Contact(frame, T).linearize(talos)
    pose = tq.tasks.FramePose(frame, T).linearize(talos)
    np.testing.assert_array_equal(full.A, pose.A)
    np.testing.assert_array_equal(full.lower, pose.lower)
    point = tq.tasks.Contact(frame, T, point=True).linearize(talos)
    position = tq.tasks.FramePosition(frame, T.translation).linearize(talos)
    assert point.A.shape == (3, talos.nv)
    np.testing.assert_array_equal(point.A, position.A)
    np.testing.assert_array_equal(point.lower, position.lower)


def test_here_holds_the_current_placement(talos: tq.Robot) -> None:
    talos.update(talos.home)
    contact = tq.tasks.Contact.here(talos, "right_sole_link")
    assert np.abs(contact.error(talos)).max() < 1e-12
    rows = contact.linearize(talos)
    np.testing.assert_allclose(rows.lower, 0.0, atol=1e-12)


@pytest.mark.parametrize(
    ("scheme", "solver"), [("hqp", s) for s in HQP_SOLVERS] + [("projector", None)]
)
def test_the_feet_stay_while_a_hand_reaches(
    talos: tq.Robot, scheme: str, solver: str | None
) -> None:
    """Both soles held at the top; a hand asked 30 cm away below: the soles do not move.

    The top level is met at every step (its rows are exact to first order); what the soles
    move, 2e-5 at most here, is the second-order drift of a 10 ms Euler step on the
    manifold, which the contacts' gain (1 /s) takes back.
    """
    talos.update(talos.home)
    feet = [tq.tasks.Contact.here(talos, f"{side}_sole_link") for side in ("left", "right")]
    start = [talos.frame_placement(f.frame) for f in feet]
    hand = talos.frame_placement("arm_left_7_link")
    target = pin.SE3(hand.rotation, hand.translation + np.array([0.3, 0.0, 0.0]))
    stack = tq.Stack([feet, [tq.tasks.FramePose("arm_left_7_link", target, gain=2.0)]])
    for _ in range(100):
        result = tq.solve(talos, stack, scheme=scheme, solver=solver)
        assert result.levels[0].status == "optimal"
        talos.update(talos.integrate(result.qdot, 0.01))
    for foot, sole in zip(feet, start, strict=True):
        moved = pin.log6(sole.actInv(talos.frame_placement(foot.frame))).vector
        assert np.abs(moved).max() < 1e-4, foot.frame
    reached = talos.frame_placement("arm_left_7_link").translation - hand.translation
    assert reached[0] > 0.05  # the hand did move, with what the feet leave


def test_a_point_contact_lets_the_frame_turn(talos: tq.Robot) -> None:
    """A hand held at a point, its orientation asked to turn 0.3 rad: it turns, stays put."""
    talos.update(talos.home)
    frame = "arm_left_7_link"
    contact = tq.tasks.Contact.here(talos, frame, point=True)
    start = talos.frame_placement(frame)
    turned = start.rotation @ pin.exp3(np.array([0.0, 0.0, 0.3]))
    stack = tq.Stack([[contact], [tq.tasks.FrameOrientation(frame, turned, gain=5.0)]])
    for _ in range(200):
        talos.update(talos.integrate(tq.solve(talos, stack).qdot, 0.01))
    now = talos.frame_placement(frame)
    np.testing.assert_allclose(now.translation, start.translation, atol=1e-5)  # Euler drift
    assert np.linalg.norm(pin.log3(start.rotation.T @ now.rotation)) > 0.29


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda: tq.tasks.Contact("", pin.SE3.Identity()), tq.InvalidType, "frame"),
        (lambda: tq.tasks.Contact("f", np.eye(3)), tq.InvalidShape, "placement"),
        (lambda: tq.tasks.Contact("f", np.full((4, 4), np.nan)), tq.NonFiniteValue, "placement"),
    ],
)
def test_bad_input_is_named(call, error: type[Exception], message: str) -> None:
    with pytest.raises(error, match=message):
        call()


def test_an_unknown_frame_is_named_when_evaluated(talos: tq.Robot) -> None:
    with pytest.raises(tq.InvalidFrame, match="nope"):
        tq.tasks.Contact("nope", pin.SE3.Identity()).linearize(talos)
