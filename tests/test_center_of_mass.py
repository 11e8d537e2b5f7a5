"""CenterOfMass: the value, its Jacobian on fixed and floating bases, priority under contacts."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq


def _mean_of_link_masses(robot: tq.Robot, q: np.ndarray) -> np.ndarray:
    """Σ mᵢ cᵢ / Σ mᵢ from each body's inertia placed by forward kinematics."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    total, moment = 0.0, np.zeros(3)
    for i in range(1, robot.model.njoints):
        inertia = robot.model.inertias[i]
        total += inertia.mass
        moment += inertia.mass * data.oMi[i].act(inertia.lever)
    return moment / total


@pytest.mark.parametrize("name", ["lwr4", "talos"])
def test_the_centre_of_mass_is_the_mean_of_the_link_masses(name: str) -> None:
    robot = tq.robots.load(name)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = robot.random_configuration(rng)
        robot.update(q)
        np.testing.assert_allclose(
            robot.center_of_mass(), _mean_of_link_masses(robot, q), atol=1e-12
        )


@pytest.mark.parametrize("name", ["lwr4", "talos"])
def test_jacobian_matches_finite_differences(name: str) -> None:
    """J v ≈ (c(q ⊕ εv) − c(q)) / ε, the step taken on the manifold."""
    robot = tq.robots.load(name)
    task = tq.tasks.CenterOfMass(np.zeros(3))
    rng = np.random.default_rng(1)
    eps = 1e-7
    for _ in range(5):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        robot.update(q)
        J, c0 = task.jacobian(robot), task.error(robot)
        robot.update(pin.integrate(robot.model, q, eps * v))
        np.testing.assert_allclose(J @ v, (task.error(robot) - c0) / eps, atol=1e-5)


@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_the_centre_of_mass_moves_and_the_feet_stay(talos: tq.Robot, scheme: str) -> None:
    """Feet held (top level), the centre of mass 3 cm forward: reached, the soles still."""
    talos.update(talos.home)
    feet = [tq.tasks.Contact.here(talos, f"{side}_sole_link") for side in ("left", "right")]
    soles = [talos.frame_placement(f.frame) for f in feet]
    target = talos.center_of_mass() + np.array([0.03, 0.0, 0.0])
    com = tq.tasks.CenterOfMass(target, gain=5.0)
    stack = tq.Stack([feet, [com], [tq.tasks.Posture(talos, talos.home)]])
    for _ in range(300):  # 3 s at λ = 5 /s: e^-15 of the 3 cm left
        talos.update(talos.integrate(tq.solve(talos, stack, scheme=scheme).qdot, 0.01))
    np.testing.assert_allclose(talos.center_of_mass(), target, atol=1e-6)
    for foot, sole in zip(feet, soles, strict=True):
        moved = pin.log6(sole.actInv(talos.frame_placement(foot.frame))).vector
        assert np.abs(moved).max() < 1e-6, foot.frame


def test_an_unreachable_centre_of_mass_leaves_the_top_level_met(talos: tq.Robot) -> None:
    """The centre of mass asked 1 m up at 5 /s, the feet and the limits above it.

    Its level is infeasible at every step (a fifth of the speed limits does not allow
    5 m/s); the top level is met: the soles still, every joint within its limits.
    """
    talos.update(talos.home)
    feet = [tq.tasks.Contact.here(talos, f"{side}_sole_link") for side in ("left", "right")]
    limits = [tq.tasks.JointLimits(talos), tq.tasks.VelocityLimits(talos, scale=0.2)]
    com = tq.tasks.CenterOfMass(talos.center_of_mass() + np.array([0.0, 0.0, 1.0]), gain=5.0)
    stack = tq.Stack([[*feet, *limits], [com]])
    for _ in range(300):  # at 1 kHz: the joints near their speed limits
        result = tq.solve(talos, stack)
        assert [level.status for level in result.levels] == ["optimal", "infeasible"]
        talos.update(talos.integrate(result.qdot, 1e-3))
    for foot in feet:  # what the soles moved: the Euler steps' second-order drift
        assert np.abs(foot.error(talos)).max() < 1e-4
    q = talos.q[7:]
    assert np.all(q >= talos.lower[7:]) and np.all(q <= talos.upper[7:])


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
        tq.tasks.CenterOfMass(target)  # type: ignore[arg-type]
