"""Damping: the rows q̇ = 0 at weight μ², a level's damped least squares, on every scheme."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import HQP_SOLVERS, RowsTask, equality, random_q

import taskqp as tq

SCHEMES = [("hqp", s) for s in HQP_SOLVERS] + [("projector", None)]


def test_rows_are_still_joints_at_weight_mu_squared(lwr4: tq.Robot) -> None:
    """A = I, bounds 0, weight μ²; setting ``damping`` or ``weight`` keeps the two tied."""
    task = tq.tasks.Damping(lwr4, 0.1)
    rows = task.linearize(lwr4)
    np.testing.assert_array_equal(rows.A, np.eye(7))
    np.testing.assert_array_equal(rows.lower, np.zeros(7))
    np.testing.assert_array_equal(rows.upper, np.zeros(7))
    np.testing.assert_allclose(rows.weight, np.full(7, 0.01))
    task.damping = 0.3
    np.testing.assert_allclose(task.linearize(lwr4).weight, np.full(7, 0.09))
    task.weight = 0.25
    assert task.damping == pytest.approx(0.5)


def test_jacobian_matches_finite_differences_of_the_rates(lwr4: tq.Robot) -> None:
    """The rows ask for q̇ itself: the identity, against finite differences.

    The configuration is moved by the robot's own integration of each unit speed.
    """
    task = tq.tasks.Damping(lwr4, 0.1)
    q = random_q(lwr4, 3)
    lwr4.update(q)
    h = 1e-6
    for j in range(lwr4.nv):
        v = np.zeros(lwr4.nv)
        v[j] = 1.0
        ahead = lwr4.integrate(v, h)
        fd = (ahead - q) / h
        np.testing.assert_allclose(task.jacobian(lwr4) @ v, fd, atol=1e-8)


@pytest.mark.parametrize(("scheme", "solver"), SCHEMES)
def test_level_is_the_damped_least_squares(lwr4: tq.Robot, scheme: str, solver) -> None:
    """Under six fixed rows, the level [q̇_j = ω, μ q̇ = 0] is damped least squares.

    q̇ = α n with α = ω n_j / (n_j² + μ²) along the one free direction n (unit), on every
    scheme and back-end, native DAQP included (it ignores weights, so such a level goes to
    the cascade).
    """
    lwr4.update(random_q(lwr4, 5))
    rng = np.random.default_rng(0)
    A = rng.normal(size=(6, 7))
    n = np.linalg.svd(A)[2][-1]
    omega, mu = -0.3, 0.1
    for j in range(7):
        fixed = equality(A, np.zeros(6), "fixed")
        move = tq.tasks.JointVelocity(lwr4, j, omega)
        stack = tq.Stack([[fixed], [move, tq.tasks.Damping(lwr4, mu)]])
        res = tq.solve(lwr4, stack, scheme=scheme, solver=solver)
        expected = omega * n[j] / (n[j] ** 2 + mu**2) * n
        np.testing.assert_allclose(res.qdot, expected, atol=1e-7, err_msg=f"{scheme} {solver} {j}")
        assert res.levels[1].status == "infeasible"
        if solver == tq.schemes.NATIVE:
            assert res.solver == f"{tq.schemes.NATIVE}+daqp", res.recoveries


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_damped_level_below_an_unmet_level_is_weighed(lwr4: tq.Robot, solver) -> None:
    """x0 ≤ 0.1 (level 0), x0 = 0.3 (level 1, unmet), [q̇_A3 = −0.3, μ q̇ = 0] (level 2).

    The damped level is solved as weighted least squares on every back-end, the native one
    too although the first level it leaves unmet weighs its rows alike: A3 at
    −0.3 / (1 + μ²), the other joints but A1 still.
    """
    e = np.eye(7)
    stack = tq.Stack(
        [
            [RowsTask(e[0], [-np.inf], [0.1])],
            [equality(e[0], [0.3])],
            [tq.tasks.JointVelocity(lwr4, "A3", -0.3), tq.tasks.Damping(lwr4, 0.1)],
        ]
    )
    res = tq.solve(lwr4, stack, solver=solver)
    expected = np.zeros(7)
    expected[0], expected[2] = 0.1, -0.3 / (1 + 0.01)
    np.testing.assert_allclose(res.qdot, expected, atol=1e-7)
    assert [lv.status for lv in res.levels][1:] == ["infeasible", "infeasible"]
    # level 0 is met to feasibility_tol, but for ProxQP, which stops at its own tolerance
    # and leaves the row 1.03e-9 of its scale over (within the cascade's held slack, 1e-10)
    assert res.levels[0].worst <= (1.1e-9 if solver == "proxqp" else 1e-9)


@pytest.mark.parametrize(("scheme", "solver"), SCHEMES)
def test_joint_speed_fades_to_zero_at_the_end_of_its_range(
    lwr4: tq.Robot, scheme: str, solver
) -> None:
    """Where the free direction no longer moves the joint (n_j → 0), the step fades.

    The damped step goes as n_j, where the undamped one would grow as 1/n_j.
    """
    lwr4.update(random_q(lwr4, 7))
    rng = np.random.default_rng(1)
    A = rng.normal(size=(6, 7))
    n = np.linalg.svd(A)[2][-1]
    speeds = []
    for nj in (1e-1, 1e-2, 1e-3, 1e-4):
        # the null direction turned so that its A3 component is nj
        m = n.copy()
        m[2] = 0.0
        m = m / np.linalg.norm(m) * np.sqrt(1 - nj**2)
        m[2] = nj
        basis = np.linalg.svd(m[None, :])[2][1:]  # six rows orthogonal to m
        fixed = equality(basis, np.zeros(6), "fixed")
        move = tq.tasks.JointVelocity(lwr4, "A3", 0.3)
        stack = tq.Stack([[fixed], [move, tq.tasks.Damping(lwr4, 0.1)]])
        res = tq.solve(lwr4, stack, scheme=scheme, solver=solver)
        speeds.append(float(np.linalg.norm(res.qdot)))
        assert speeds[-1] == pytest.approx(0.3 * nj / (nj**2 + 0.01), rel=1e-6, abs=1e-9)
    assert speeds == sorted(speeds, reverse=True)


@pytest.mark.parametrize(
    ("make", "error", "fragment"),
    [
        (lambda r: tq.tasks.Damping(r, 0.0), tq.InvalidInput, "damping"),
        (lambda r: tq.tasks.Damping(r, -1.0), tq.InvalidInput, "damping"),
        (lambda r: tq.tasks.Damping(r, float("nan")), tq.InvalidInput, "damping"),
        (lambda r: tq.tasks.Damping("robot", 0.1), tq.InvalidType, "robot"),
    ],
)
def test_bad_input(lwr4: tq.Robot, make, error, fragment: str) -> None:
    """A damping that is not a finite number > 0, or no robot, is refused by name."""
    with pytest.raises(error, match=fragment):
        make(lwr4)


def test_set_after_construction_is_checked(lwr4: tq.Robot) -> None:
    """Setting ``damping`` later is checked the same way."""
    task = tq.tasks.Damping(lwr4, 0.1)
    with pytest.raises(tq.InvalidInput, match="damping"):
        task.damping = float("inf")
    assert task.damping == pytest.approx(0.1)
