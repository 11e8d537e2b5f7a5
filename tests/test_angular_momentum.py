"""AngularMomentum: its rows are the centroidal momentum's, and below a reaching hand."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq


def _angular_momentum(robot: tq.Robot, qdot: np.ndarray) -> np.ndarray:
    """``L`` about the centre of mass at ``(q, q̇)``, from Pinocchio's own computation."""
    data = robot.model.createData()
    return np.array(pin.computeCentroidalMomentum(robot.model, data, robot.q, qdot).angular)


def _feet(robot: tq.Robot) -> list[tq.tasks.Contact]:
    return [tq.tasks.Contact.here(robot, f"{side}_sole_link") for side in ("left", "right")]


@pytest.mark.parametrize("robot_name", ["talos", "go2", "lwr4"])
def test_the_rows_are_the_centroidal_angular_momentum(
    robot_name: str, request: pytest.FixtureRequest
) -> None:
    """``J q̇`` is ``pin.computeCentroidalMomentum(q, q̇).angular`` at random ``q``, ``q̇``."""
    robot: tq.Robot = request.getfixturevalue(robot_name)
    task = tq.tasks.AngularMomentum()
    rng = np.random.default_rng(0)
    for _ in range(5):
        robot.update(robot.random_configuration(rng))
        qdot = rng.normal(size=robot.nv)
        J = task.jacobian(robot)
        assert J.shape == (3, robot.nv)
        L = _angular_momentum(robot, qdot)
        np.testing.assert_allclose(J @ qdot, L, rtol=1e-10, atol=1e-10 * np.abs(L).max())
    robot.update(robot.home)


def test_the_rows_ask_for_the_target(talos: tq.Robot) -> None:
    """Zero error, the rows ``A_g[3:] q̇ = L*`` whatever the gain; the target is copied."""
    talos.update(talos.random_configuration(np.random.default_rng(1)))
    given = np.array([0.5, -0.3, 1.0])
    task = tq.tasks.AngularMomentum(given, weight=2.0)
    given[0] = 9.0
    rows = task.linearize(talos)
    np.testing.assert_array_equal(task.error(talos), np.zeros(3))
    np.testing.assert_array_equal(rows.A, talos.centroidal_map()[3:])
    assert rows.lower.tolist() == [0.5, -0.3, 1.0] and rows.upper.tolist() == [0.5, -0.3, 1.0]
    assert rows.weight.tolist() == [2.0, 2.0, 2.0] and not rows.box
    task.gain = 7.0
    np.testing.assert_array_equal(task.linearize(talos).lower, rows.lower)
    talos.update(talos.home)


@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_the_momentum_asked_is_the_momentum_made(talos: tq.Robot, scheme: str) -> None:
    """Soles held above it, ``L* = (0.5, −0.3, 1)`` kg m²/s: ``q̇`` carries exactly that."""
    talos.update(talos.home)
    feet = _feet(talos)
    target = np.array([0.5, -0.3, 1.0])
    stack = tq.Stack([feet, [tq.tasks.AngularMomentum(target)]])
    result = tq.solve(talos, stack, scheme=scheme)
    assert [level.status for level in result.levels] == ["optimal", "optimal"]
    np.testing.assert_allclose(_angular_momentum(talos, result.qdot), target, atol=1e-8)
    for foot in feet:
        np.testing.assert_allclose(foot.jacobian(talos) @ result.qdot, 0.0, atol=1e-9)


@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_below_a_reaching_hand_it_keeps_the_spin_small(talos: tq.Robot, scheme: str) -> None:
    """A hand asked 30 cm forward over the soles, 1 s, with and without ``L* = 0`` below it.

    Without it, the minimum-norm motion spins the body (|L| up to about 5 kg m²/s here);
    with it, |L| stays a thousand times smaller, and the hand's rows are met at every step
    as before (a lower level cannot change a higher one's): it closes the same share of
    its error.
    """
    runs = {}
    for with_momentum in (False, True):
        talos.update(talos.home)
        hand = talos.frame_placement("arm_left_7_link")
        target = pin.SE3(hand.rotation, hand.translation + np.array([0.3, 0.0, 0.0]))
        reach = tq.tasks.FramePose("arm_left_7_link", target, gain=2.0)
        levels: list[list[tq.tasks.Task]] = [list(_feet(talos)), [reach]]
        if with_momentum:
            levels.append([tq.tasks.AngularMomentum()])
        stack = tq.Stack(levels)
        spin = 0.0
        for _ in range(100):
            rows = reach.linearize(talos)
            result = tq.solve(talos, stack, scheme=scheme)
            assert np.abs(rows.violation(result.qdot)).max() < 1e-8  # the hand's rows met
            spin = max(spin, float(np.linalg.norm(_angular_momentum(talos, result.qdot))))
            talos.update(talos.integrate(result.qdot, 0.01))
        runs[with_momentum] = (spin, float(np.linalg.norm(reach.error(talos))))
    (free, free_error), (held, held_error) = runs[False], runs[True]
    assert free > 1.0, free  # the comparison measures something
    assert held < 1e-3 * free, (held, free)
    assert held_error == pytest.approx(free_error, rel=1e-2)  # e^-2 of the 30 cm, both
    talos.update(talos.home)


@pytest.mark.parametrize(
    ("target", "error", "message"),
    [
        ([0.0, 0.0], tq.InvalidShape, r"target: expected shape \(3,\), got \(2,\)"),
        ([0.0, np.nan, 0.0], tq.NonFiniteValue, "target: expected finite values"),
        ("abc", tq.InvalidType, "target: expected real numbers"),
    ],
)
def test_bad_targets_are_named(target: object, error: type[Exception], message: str) -> None:
    with pytest.raises(error, match=message):
        tq.tasks.AngularMomentum(target)  # type: ignore[arg-type]
    task = tq.tasks.AngularMomentum()
    with pytest.raises(error, match=message):
        task.set_target(target)  # type: ignore[arg-type]
    assert task.target.tolist() == [0.0, 0.0, 0.0]
