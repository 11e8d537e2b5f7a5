"""Projector: the corrected eq. 13, damping at singularities, bounds saturated in the null space."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import RowsTask, as_stack, closed_loop, equality, random_q, random_stack

import taskqp as tq
from taskqp import _kernels
from taskqp.schemes import SchemeConfig
from taskqp.schemes.projector import (
    BoundRows,
    DampedInverse,
    Saturation,
    SplitRows,
    first_past,
    pseudo_inverse,
    recursion,
    solve_projector,
    solve_rows,
    split_rows,
)
from taskqp.task import Rows

NV = 7
DEFAULTS = DampedInverse.of(SchemeConfig())
UNDAMPED = SchemeConfig(rank_tol=0.0, singular_damping=0.0)
# how far past a bound still counts as met: a row saturated at its bound is held there, and
# the rounding of the steps after it adds up to 0.7e-9 over these stacks
TOL = 3 * SchemeConfig().feasibility_tol


def compiled_recursion(qdot, P, A, target, ends, settings: DampedInverse):
    """``_kernels.projector_recursion`` called as :func:`recursion` is."""
    c = settings.config
    ends = np.asarray(ends, dtype=np.intp)
    settings_ = c.rank_tol, c.damping, c.singular_threshold, c.singular_damping
    return _kernels.projector_recursion(qdot, P, A, target, ends, *settings_)


def compiled_split_rows(stacked: Rows, sizes: np.ndarray) -> SplitRows:
    """``_kernels.projector_rows`` called as :func:`split_rows` is."""
    return SplitRows(
        *_kernels.projector_rows(stacked.A, stacked.lower, stacked.upper, stacked.weight, sizes)
    )


def compiled_first_past(values, lower, upper, forces, tol) -> int | None:
    """``_kernels.projector_first_past`` called as :func:`first_past` is."""
    first = _kernels.projector_first_past(values, lower, upper, forces, tol)
    return None if first < 0 else first


def moore_penrose(levels: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, float]:
    """The plain recursion with ``np.linalg.pinv``, and the smallest non-zero singular value.

    The reference the damped recursion is held to where no singular value is below its
    threshold.
    """
    qdot, P = np.zeros(NV), np.eye(NV)
    smallest = np.inf
    for J, target in levels:
        JP = J @ P
        s = np.linalg.svd(JP, compute_uv=False)
        cutoff = 1e-9 * max(1.0, s[0])  # the schemes' rank rule
        smallest = min(smallest, s[s > cutoff].min(initial=np.inf))
        JP_pinv = np.linalg.pinv(JP, rcond=cutoff / s[0]) if s[0] > cutoff else 0 * JP.T
        qdot = qdot + JP_pinv @ (target - J @ qdot)
        P = P - JP_pinv @ JP
    return qdot, float(smallest)


def rows_of(stack: tq.Stack, robot: tq.Robot) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each level's equality rows and targets."""
    return [(lv.rows.A, lv.rows.lower) for lv in stack.build(robot) if lv.rows.size]


def velocity_box(limits: np.ndarray, name: str = "speeds") -> RowsTask:
    """``−v ≤ q̇ ≤ v`` as rows (any robot of 7 joints)."""
    return RowsTask(np.eye(NV), -limits, limits, name)


def test_matches_the_two_level_formula(lwr4: tq.Robot) -> None:
    """q̇ = J₁⁺ė₁ + (J₂P₁)⁺(ė₂ − J₂J₁⁺ė₁) (corrected eq. 13) for two random levels."""
    rng = np.random.default_rng(0)
    J1, e1 = rng.normal(size=(3, NV)), rng.normal(size=3)
    J2, e2 = rng.normal(size=(3, NV)), rng.normal(size=3)
    res = tq.solve(lwr4, tq.Stack([[equality(J1, e1)], [equality(J2, e2)]]), scheme="projector")
    J1p = np.linalg.pinv(J1)
    q1 = J1p @ e1
    P1 = np.eye(NV) - J1p @ J1
    expected = q1 + np.linalg.pinv(J2 @ P1) @ (e2 - J2 @ q1)
    np.testing.assert_allclose(res.qdot, expected, atol=1e-10)


@pytest.mark.parametrize("seed", range(20))
def test_well_conditioned_stacks_are_the_moore_penrose_recursion(lwr4: tq.Robot, seed: int) -> None:
    """No singular value below the threshold: the damped recursion is the plain one (1e-9).

    Random levels of 1–4 rows, up to 12 rows in all (the later levels then infeasible).
    """
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 5, size=rng.integers(2, 6))
    stack = tq.Stack(
        [
            [equality(rng.normal(size=(m, NV)), rng.normal(size=m), f"L{k}")]
            for k, m in enumerate(sizes[:5])
        ]
    )
    expected, smallest = moore_penrose(rows_of(stack, lwr4))
    assert smallest > 10 * DEFAULTS.config.singular_threshold  # the stack is well-conditioned
    res = tq.solve(lwr4, stack, scheme="projector")
    np.testing.assert_allclose(
        res.qdot, expected, rtol=0, atol=1e-9 * max(1.0, np.abs(expected).max())
    )


@pytest.mark.parametrize("seed", range(5))
def test_the_paper_stack_is_the_moore_penrose_recursion(lwr4: tq.Robot, seed: int) -> None:
    """Plane-to-plane levels 3 + 2 + 1 and a joint motion at a random state: unchanged (1e-9)."""
    lwr4.update(random_q(lwr4, seed, margin=0.4))
    rng = np.random.default_rng(seed)
    part = lwr4.part  # type: ignore[attr-defined]
    levels: list[list[tq.tasks.Task]] = []
    for face, k in (("+z", 3), ("+x", 2), ("-y", 1)):
        plane = tq.Plane(*rng.normal(size=3), rng.uniform(-1, 1))
        levels.append([tq.tasks.PlaneToPlane("part", part.face_points(face, k), plane, 0.01)])
    levels.append([tq.tasks.JointVelocity(lwr4, "A3", 0.3)])
    stack = tq.Stack(levels)
    expected, smallest = moore_penrose(rows_of(stack, lwr4))
    assert smallest > DEFAULTS.config.singular_threshold
    res = tq.solve(lwr4, stack, scheme="projector")
    np.testing.assert_allclose(
        res.qdot, expected, rtol=0, atol=1e-9 * max(1.0, np.abs(expected).max())
    )


def test_lower_level_does_not_disturb_higher(lwr4: tq.Robot) -> None:
    """The first level is met exactly whatever the second asks (conflicting rows)."""
    rng = np.random.default_rng(1)
    J1, e1 = rng.normal(size=(4, NV)), rng.normal(size=4)
    J2, e2 = rng.normal(size=(6, NV)), rng.normal(size=6)  # 4 + 6 > 7: conflict
    res = tq.solve(lwr4, tq.Stack([[equality(J1, e1)], [equality(J2, e2)]]), scheme="projector")
    np.testing.assert_allclose(J1 @ res.qdot, e1, atol=1e-10)
    assert res.levels[1].status == "infeasible"


def test_redundant_rows_are_handled_by_the_rank_tolerance(lwr4: tq.Robot) -> None:
    """Repeating a level's rows (rank-deficient stack) changes nothing and stays finite."""
    rng = np.random.default_rng(2)
    J, e = rng.normal(size=(3, NV)), rng.normal(size=3)
    once = tq.solve(lwr4, tq.Stack([[equality(J, e)]]), scheme="projector")
    twice = tq.solve(lwr4, tq.Stack([[equality(J, e)], [equality(J, e)]]), scheme="projector")
    np.testing.assert_allclose(once.qdot, twice.qdot, atol=1e-10)
    assert twice.levels[1].status == "optimal"


def test_gains_are_bounded_and_exact_above_the_threshold() -> None:
    """g(σ) = 1/σ for σ ≥ ε; below, g ≤ 1/ε (defaults λ_max = ε) and g → 0 as σ → 0."""
    eps = DEFAULTS.config.singular_threshold
    above = np.geomspace(eps, 1e3, 50)
    np.testing.assert_allclose(DEFAULTS.gains(above), 1.0 / above, rtol=1e-15)
    below = np.geomspace(1e-15, eps, 200)
    gains = DEFAULTS.gains(below)
    assert np.all(gains <= 1.0 / eps * (1 + 1e-12))
    assert gains[0] < 1e-6
    assert np.all(np.diff(gains) > 0)  # no jump: the gain grows with σ up to ε


def test_pseudo_inverse_properties() -> None:
    """On a well-conditioned rank-2 matrix: the Moore–Penrose inverse, Penrose conditions."""
    rng = np.random.default_rng(3)
    M = rng.normal(size=(4, 2)) @ rng.normal(size=(2, 6))
    Mp = pseudo_inverse(M, DEFAULTS)
    np.testing.assert_allclose(M @ Mp @ M, M, atol=1e-10)
    np.testing.assert_allclose(Mp @ M @ Mp, Mp, atol=1e-10)
    np.testing.assert_allclose(Mp, np.linalg.pinv(M), atol=1e-10)


def _level(rng: np.random.Generator, singular: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``J = U diag(σ) Vᵀ`` of the given singular values, random ``U``, ``V``, and a target."""
    m = len(singular)
    U = np.linalg.qr(rng.normal(size=(m, m)))[0]
    V = np.linalg.qr(rng.normal(size=(NV, m)))[0]
    return (U * singular) @ V.T, rng.normal(size=m)


@pytest.mark.parametrize("seed", range(10))
def test_a_pass_of_the_recursion_is_the_level_by_level_formula(seed: int) -> None:
    """A pass of ``recursion`` is the recursion level by level (1e-9).

    ``q̇ᵢ = q̇ᵢ₋₁ + (JᵢPᵢ₋₁)^# (ėᵢ* − Jᵢq̇ᵢ₋₁)`` and ``Pᵢ = Pᵢ₋₁ − (JᵢPᵢ₋₁)⁺(JᵢPᵢ₋₁)``, damped
    levels and a level without rows among them, from a random ``q̇`` and the projector of two
    random rows, as a pass below held rows starts.
    """
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(2, NV))
    qdot, P = rng.normal(size=NV), np.eye(NV) - np.linalg.pinv(B) @ B
    eps = DEFAULTS.config.singular_threshold
    levels = [
        _level(rng, [1.0, 0.3, 0.5 * eps]),  # one singular value damped
        (np.zeros((0, NV)), np.zeros(0)),
        _level(rng, [2.0, 0.1]),
        _level(rng, [0.2 * eps]),
    ]
    A = np.vstack([J for J, _ in levels])
    targets = np.concatenate([target for _, target in levels])
    ends = np.cumsum([0, *(J.shape[0] for J, _ in levels)])
    for recurse in (recursion, compiled_recursion):
        velocities, projectors = recurse(qdot, P, A, targets, ends, DEFAULTS)
        expected_qdot, expected_P = qdot, P
        for (J, target), velocity, P_i in zip(levels, velocities, projectors, strict=True):
            JP = J @ expected_P
            expected_qdot = expected_qdot + pseudo_inverse(JP, DEFAULTS) @ (
                target - J @ expected_qdot
            )
            if J.shape[0]:
                s = np.linalg.svd(JP, compute_uv=False)
                expected_P = (
                    expected_P - np.linalg.pinv(JP, rcond=1e-9 * max(1.0, s[0]) / s[0]) @ JP
                )
            scale = np.abs(expected_qdot).max()
            np.testing.assert_allclose(velocity, expected_qdot, rtol=0, atol=1e-9 * scale)
            np.testing.assert_allclose(P_i, expected_P, rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", range(20))
def test_a_nearly_dependent_row_leaves_the_levels_above_met(seed: int) -> None:
    """The top level's equality holds to 1e-14 below a row 1e-7 from a higher level's span.

    Level 0 fixes ``q̇₁ = 0``; level 1 has three random rows; level 2 one row 1e-7 from the
    first of them (its singular value is small, and kept); level 3 a full-rank level with
    large targets. The SVD's directions of the small kept ``σ`` stray out of the levels
    above's null space by about ``ε_machine / σ``; the recursion brings them back (without
    that, ``q̇₁`` read up to 9e-9 here).
    """
    rng = np.random.default_rng(seed)
    top = np.eye(NV)[1:2]
    B = rng.normal(size=(3, NV))
    near = B[:1] + 1e-7 * rng.normal(size=(1, NV))
    A = np.vstack([top, B, near, rng.normal(size=(NV, NV))])
    targets = np.concatenate([[0.0], rng.normal(size=3), [1.0], 10.0 * rng.normal(size=NV)])
    ends = np.array([0, 1, 4, 5, 5 + NV])
    for recurse in (recursion, compiled_recursion):
        velocities, _projectors = recurse(np.zeros(NV), np.eye(NV), A, targets, ends, DEFAULTS)
        assert abs(velocities[-1][1]) < 1e-14


def test_the_compiled_split_is_the_numpy_split() -> None:
    """``projector_rows`` and :func:`split_rows` select and scale the same rows, exactly.

    Equalities, one- and two-sided bounds, rows with no finite bound (or a NaN one),
    weights of 0 and random ones, and levels without rows.
    """
    rng = np.random.default_rng(7)
    sizes = np.array([3, 0, 5, 1, 0, 6], dtype=np.intp)
    m = int(sizes.sum())
    lower = rng.normal(size=m)
    upper = lower + rng.uniform(0.1, 1.0, size=m)
    upper[[0, 4, 9]] = lower[[0, 4, 9]]  # equalities
    lower[[1, 5]] = -np.inf  # upper bounds only
    upper[[6, 10]] = np.inf  # lower bounds only
    lower[[7, 11]], upper[[7, 11]] = -np.inf, np.inf  # no bound
    lower[12] = np.nan  # a NaN bound counts as none: the upper one bounds it
    weight = rng.uniform(0.1, 4.0, size=m)
    weight[[2, 13]] = 0.0
    stacked = Rows(rng.normal(size=(m, NV)), lower, upper, weight)
    plain, compiled = split_rows(stacked, sizes), compiled_split_rows(stacked, sizes)
    np.testing.assert_array_equal(plain.rows, [1, 3, 5, 6, 8, 10, 12, 14])
    np.testing.assert_array_equal(plain.equal_ends, [0, 1, 1, 2, 2, 2, 3])
    for field in plain._fields:
        np.testing.assert_array_equal(getattr(compiled, field), getattr(plain, field), field)


@pytest.mark.parametrize("harsh", [False, True])
def test_the_compiled_step_is_the_numpy_lines(lwr4: tq.Robot, harsh: bool) -> None:
    """:func:`compiled_solve_rows` and :func:`solve_rows` give one q̇ on 1000 random stacks.

    To 1e-12 of its size; on the harsh stacks (row norms 1e-3 to 1e3, rows 1e-6 apart) the
    two round apart where a level is ill-conditioned (a saturation decided within rounding
    can then differ, and a scale with it: 0.6532 against 0.6524 in one of them), and the
    compiled q̇ is asked to be finite.
    """
    config = SchemeConfig()
    for seed in range(1000):
        levels = as_stack(random_stack(seed, harsh)).build(lwr4)
        compiled, _ = solve_projector(levels, NV, config)
        plain, _ = solve_projector(levels, NV, config, solve_rows)
        if harsh:
            assert np.all(np.isfinite(compiled)), seed
        else:
            scale = max(1.0, np.abs(plain).max())
            np.testing.assert_allclose(compiled, plain, rtol=0, atol=1e-12 * scale, err_msg=seed)


def test_a_step_that_crosses_a_bound_stops_at_the_bound_itself() -> None:
    """``BoundRows.crossings``: the fraction of a step at which each row reaches its bound.

    The row then stands on its bound to rounding (not ``feasibility_tol`` past it, where
    rounding put it past the tolerance and the level was reported unmet); a row the
    tolerance lets stand just past its bound stops where it stands (fraction 0).
    """
    rng = np.random.default_rng(3)
    m = 200
    lower = rng.normal(size=m)
    upper = lower + rng.uniform(0.1, 2.0, size=m)
    stacked = Rows(np.eye(m, NV), lower, upper, np.ones(m))
    bounds = BoundRows(split_rows(stacked, np.array([m], dtype=np.intp)), [0])
    before = rng.uniform(lower, upper)
    down = rng.random(m) < 0.5
    after = np.where(down, lower - rng.uniform(0.01, 3.0, m), upper + rng.uniform(0.01, 3.0, m))
    fraction = bounds.crossings(before, after, np.ones(m, dtype=bool))
    assert np.all((fraction > 0) & (fraction < 1))
    reached = before + fraction * (after - before)
    bound = np.where(down, lower, upper)
    np.testing.assert_allclose(reached, bound, rtol=0, atol=16 * np.finfo(float).eps)
    # just past a bound, within the tolerance: the step stops there
    tol = SchemeConfig().feasibility_tol
    past = np.where(down, lower - 0.5 * tol, upper + 0.5 * tol)
    assert np.all(bounds.crossings(past, after, np.ones(m, dtype=bool)) == 0.0)


def test_a_row_inside_the_tolerance_band_is_held_there_by_both_steps(lwr4: tq.Robot) -> None:
    """A bound 0.5e-9 above ``q̇ = 0`` (within the tolerance) that a level below pushes past.

    The row is not past its bound at the start (the tolerance lets it stand), and the level
    below would take it 0.5 past: the step reaches it at once (fraction 0), the row is held
    at its bound and the push is met with the other joint. The numpy and the compiled
    steps agree, and level 0 is met.
    """
    config = SchemeConfig()
    tol = config.feasibility_tol
    lower = np.array([0.5 * tol, -np.inf])
    upper = np.array([np.inf, 1.0])
    bound = RowsTask(np.eye(2, NV), lower, upper, "bound")
    push = equality(np.array([[1.0, 1.0] + [0.0] * (NV - 2)]), np.array([-1.0]), "push")
    stack = tq.Stack([[bound], [push]])
    levels = stack.build(lwr4)
    compiled, _ = solve_projector(levels, NV, config)
    plain, _ = solve_projector(levels, NV, config, solve_rows)
    np.testing.assert_allclose(compiled, plain, rtol=0, atol=1e-15)
    assert plain[0] == pytest.approx(lower[0], abs=1e-15) and plain[1] <= upper[1] + tol
    assert plain[:2].sum() == pytest.approx(-1.0, abs=1e-12)
    result = tq.solve(lwr4, stack, scheme="projector")
    assert 0 not in result.infeasible_levels


@pytest.mark.parametrize("past", [first_past, compiled_first_past])
def test_the_first_level_past_a_bound_counts_only_the_rows_in_force(past) -> None:
    """``first_past``: a row past its bound at a level above its own does not count there."""
    A = np.eye(4, NV)
    lower, upper = np.array([-1.0, -1.0, -1.0, 0.5]), np.array([1.0, 1.0, 1.0, 0.5])
    stacked = Rows(A, lower, upper, np.ones(4))  # levels 0 (rows 0, 1) and 1 (rows 2, 3)
    split = split_rows(stacked, np.array([2, 2]))
    assert split.rows.size == 3  # the equality row 3 is no bound
    np.testing.assert_array_equal(split.bound_ends, [0, 2, 3])
    bounds = split.lower, split.upper
    forces = np.array([2, 3, 3])  # at levels 0, 1 and 1 again
    values = np.array([[0.0, 0.5, 5.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.1]])
    assert past(values, *bounds, forces, 1e-9) == 2
    assert past(values[:2], *bounds, forces[:2], 1e-9) is None
    assert past(values[:2], *bounds, np.array([3, 3]), 1e-9) == 0
    assert past(np.zeros((3, 0)), np.zeros(0), np.zeros(0), 0 * forces, 1e-9) is None


def _singular_stack(robot: tq.Robot, joint: int, angle: float) -> tq.Stack:
    """The flange asked to move 5 cm along each axis, at ``q = 0`` with one joint at ``angle``.

    ``q = 0`` is the arm stretched straight up: A4 and A6 near 0 put the elbow and the wrist
    at a singularity.
    """
    q = np.zeros(NV)
    q[joint] = angle
    robot.update(q)
    target = robot.frame_placement("flange").translation + 0.05
    return tq.Stack([[tq.tasks.FramePosition("flange", target, gain=1.0)]])


@pytest.mark.parametrize("joint", [3, 5])
def test_qdot_is_bounded_at_singular_configurations(lwr4: tq.Robot, joint: int) -> None:
    """Toward a singularity ‖q̇‖ stays under ‖ė*‖/ε, where the plain inverse grows without bound."""
    for angle in (1e-2, 1e-4, 1e-6, 1e-8):
        stack = _singular_stack(lwr4, joint, angle)
        rate = np.linalg.norm(stack.build(lwr4)[0].rows.lower)
        damped = tq.solve(lwr4, stack, scheme="projector")
        assert np.all(np.isfinite(damped.qdot))
        assert np.linalg.norm(damped.qdot) <= rate / DEFAULTS.config.singular_threshold
    plain = tq.solve(lwr4, stack, scheme="projector", config=UNDAMPED)
    assert np.linalg.norm(plain.qdot) > 1e4  # the bound is the damping's, not the stack's


@pytest.mark.parametrize("joint", [3, 5])
def test_qdot_is_within_the_velocity_limits_at_singular_configurations(
    lwr4: tq.Robot, joint: int
) -> None:
    """With the velocity limits in level 0, |q̇| ≤ v_max at and near a singularity."""
    for angle in (0.0, 1e-4, 1e-8):
        stack = _singular_stack(lwr4, joint, angle)
        limited = tq.Stack([[tq.tasks.VelocityLimits(lwr4)], *stack.levels])
        res = tq.solve(lwr4, limited, scheme="projector")
        assert np.all(np.abs(res.qdot) <= lwr4.velocity_limits + TOL)


def _rank_deficient_level(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """``(J, ė*)``: ``m`` rows of rank ``r < m``, blurred by noise of 1e-12 to 1e-3."""
    m = int(rng.integers(2, 5))
    r = int(rng.integers(1, m))
    J = rng.normal(size=(m, r)) @ rng.normal(size=(r, NV))
    J += 10.0 ** rng.uniform(-12, -3) * rng.normal(size=(m, NV))
    return J, 10.0 * rng.normal(size=m)


@pytest.mark.parametrize("seed", range(30))
def test_random_rank_deficient_stacks_give_a_finite_bounded_qdot(lwr4: tq.Robot, seed: int) -> None:
    """Nearly rank-deficient levels: q̇ finite, under the bound the damping guarantees.

    Each level adds at most ``‖ė* − J q̇‖ / ε ≤ (‖ė*‖ + ‖J‖ ‖q̇‖) / ε`` to ``‖q̇‖``; with the
    velocity limits on top, |q̇| ≤ v.
    """
    rng = np.random.default_rng(seed)
    levels = [_rank_deficient_level(rng) for _ in range(int(rng.integers(1, 4)))]
    stack = tq.Stack([[equality(J, e, f"L{k}")] for k, (J, e) in enumerate(levels)])
    res = tq.solve(lwr4, stack, scheme="projector")
    bound = 0.0
    for J, e in levels:
        bound += (
            np.linalg.norm(e) + np.linalg.norm(J, 2) * bound
        ) / DEFAULTS.config.singular_threshold
    assert np.all(np.isfinite(res.qdot)) and np.linalg.norm(res.qdot) <= bound
    v = rng.uniform(0.5, 2.0, size=NV)
    limited = tq.solve(lwr4, tq.Stack([[velocity_box(v)], *stack.levels]), scheme="projector")
    assert np.all(np.abs(limited.qdot) <= v + TOL)


def test_inactive_bounds_change_nothing(lwr4: tq.Robot) -> None:
    """Limits far from reached: the same q̇ as without them, and as HQP (1e-6)."""
    lwr4.update(lwr4.home)
    reach = tq.tasks.FramePosition("flange", lwr4.frame_placement("flange").translation + 0.02)
    posture = tq.tasks.Posture(lwr4)
    limits = [tq.tasks.JointLimits(lwr4), tq.tasks.VelocityLimits(lwr4)]
    stack = tq.Stack([limits, [reach], [posture]])
    res = tq.solve(lwr4, stack, scheme="projector")
    free = tq.solve(lwr4, tq.Stack([[reach], [posture]]), scheme="projector")
    np.testing.assert_allclose(res.qdot, free.qdot, atol=1e-12)
    np.testing.assert_allclose(res.qdot, tq.solve(lwr4, stack).qdot, atol=1e-6)
    assert res.levels[0].raw_status is None  # nothing saturated, nothing scaled


def test_a_saturated_joint_is_held_at_its_bound(lwr4: tq.Robot) -> None:
    """A1 asked at 5 rad/s under its 1.92 rad/s limit: held at the limit, A2's level met."""
    lwr4.update(lwr4.home)
    first = tq.tasks.JointVelocity(lwr4, "A1", 5.0)
    second = tq.tasks.JointVelocity(lwr4, "A2", 0.5)
    stack = tq.Stack([[tq.tasks.VelocityLimits(lwr4)], [first], [second]])
    res = tq.solve(lwr4, stack, scheme="projector")
    v = lwr4.velocity_limits
    np.testing.assert_allclose(res.qdot, [v[0], 0.5, 0, 0, 0, 0, 0], atol=1e-12)
    assert res.levels[1].raw_status == Saturation(((0, 0),), 1.0)  # at level 1, A1's row
    assert [lv.status for lv in res.levels] == ["optimal", "infeasible", "optimal"]


def test_saturation_below_a_level_leaves_it_as_it_was(lwr4: tq.Robot) -> None:
    """A bound reached because of level 2 is saturated for level 2: level 1 is unchanged.

    Strict priority under saturation (SNS, per level): level 1's residual with level 2 in
    the stack equals its residual without it.
    """
    lwr4.update(lwr4.home)
    target = lwr4.frame_placement("flange").translation + [0.05, -0.03, 0.02]
    reach = tq.tasks.FramePosition("flange", target, gain=2.0)
    speeds = tq.tasks.VelocityLimits(lwr4)
    alone = tq.solve(lwr4, tq.Stack([[speeds], [reach]]), scheme="projector")
    push = tq.tasks.JointVelocity(lwr4, "A2", 10.0)
    both = tq.solve(lwr4, tq.Stack([[speeds], [reach], [push]]), scheme="projector")
    assert alone.levels[1].residual < 1e-10
    assert both.levels[1].residual < 1e-10
    assert alone.levels[1].raw_status is None
    assert both.levels[2].raw_status is not None  # a joint was saturated at level 2
    assert np.all(np.abs(both.qdot) <= lwr4.velocity_limits + TOL)


def test_an_inequality_at_a_lower_level_bounds_the_levels_below(lwr4: tq.Robot) -> None:
    """x0 + x1 = 1 (level 0), x0 ≤ 0.2 (level 1), x = 5 (level 2): q̇ = (0.2, 0.8, 5, …), as HQP."""
    e = np.eye(NV)
    stack = tq.Stack(
        [
            [equality(e[0] + e[1], [1.0], "sum")],
            [RowsTask(e[0], [-np.inf], [0.2], "cap")],
            [equality(e, np.full(NV, 5.0), "far")],
        ]
    )
    res = tq.solve(lwr4, stack, scheme="projector")
    np.testing.assert_allclose(res.qdot, [0.2, 0.8, 5, 5, 5, 5, 5], atol=1e-12)
    np.testing.assert_allclose(res.qdot, tq.solve(lwr4, stack).qdot, atol=1e-6)


def test_conflicting_bounds_scale_qdot_keeping_its_direction(lwr4: tq.Robot) -> None:
    """ḋ = q̇₀ + q̇₁ ≥ 10 under |q̇| ≤ 1 cannot be met: the level's step is scaled into the limits.

    The rows are saturated in turn (the distance, then q̇₀ and q̇₁, past their limits once
    the distance is held), as one equality block solved in the least-squares sense; the
    step toward that solution is cut where the first limit is reached (SNS's task scaling).
    """
    e = np.eye(NV)
    v = np.ones(NV)
    stack = tq.Stack([[RowsTask(e[0] + e[1], [10.0], [np.inf], "distance"), velocity_box(v)]])
    res = tq.solve(lwr4, stack, scheme="projector")
    record = res.levels[0].raw_status
    assert isinstance(record, Saturation) and record.rows[0] == (0, 0)
    assert set(record.rows[1:]) == {(0, 1), (0, 2)}  # q̇₀ and q̇₁ past as far: either first
    held = np.vstack([e[0] + e[1], e[1], e[0]])
    unscaled = np.linalg.lstsq(held, [10.0, 1.0, 1.0], rcond=None)[0]  # (11/3, 11/3, 0…)
    np.testing.assert_allclose(res.qdot, record.scale * unscaled, atol=1e-12)
    assert record.scale == pytest.approx(3 / 11)
    assert np.all(np.abs(res.qdot) <= v + TOL)
    assert res.levels[0].status == "infeasible"


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_joint_limit_is_never_crossed(lwr4: tq.Robot, side: float) -> None:
    """A lower-priority push toward either limit stops before it, at q_lim ∓ d_s."""
    q = lwr4.home.copy()
    q[2] = (lwr4.upper[2] - 0.3) if side > 0 else (lwr4.lower[2] + 0.3)
    lwr4.update(q)
    limits = tq.tasks.JointLimits(lwr4, gain=0.5, influence=0.15, safety_distance=0.01)
    push = tq.tasks.JointVelocity(lwr4, "A3", side * 1.0)
    stack = tq.Stack([[limits, tq.tasks.VelocityLimits(lwr4)], [push]])
    path = []
    for _ in range(150):
        res = tq.solve(lwr4, stack, scheme="projector")
        lwr4.update(lwr4.integrate(res.qdot, 0.01))
        path.append(lwr4.q[2])
    margin = (lwr4.upper[2] - np.max(path)) if side > 0 else (np.min(path) - lwr4.lower[2])
    assert margin >= 0.01 - 1e-6
    assert margin < 0.02  # it did get close: the check is not vacuous


def test_start_outside_returns_inside(lwr4: tq.Robot) -> None:
    """Starting 0.02 rad beyond a limit, the joint comes back within the limits."""
    q = lwr4.home.copy()
    q[0] = lwr4.upper[0] + 0.02
    lwr4.update(q)
    stack = tq.Stack([[tq.tasks.JointLimits(lwr4), tq.tasks.VelocityLimits(lwr4)]])
    closed_loop(lwr4, stack, 100, 0.01, scheme="projector")
    assert lwr4.q[0] <= lwr4.upper[0]


def test_the_arm_stops_before_the_wall() -> None:
    """A position target behind a wall: the collision rows keep d ≥ d_s; without them, contact."""
    robot = tq.robots.load("lwr4")
    robot.collision.add_box(
        "wall", [0.05, 1.0, 1.0], pin.SE3(np.eye(3), np.array([0.75, 0.0, 0.6]))
    )
    avoid = tq.tasks.CollisionAvoidance(
        robot, pairs="environment", influence=0.08, safety_distance=0.01, gain=0.3
    )
    reach = tq.tasks.FramePosition("flange", [1.0, 0.0, 0.6], gain=3.0)
    limits = [tq.tasks.JointLimits(robot), tq.tasks.VelocityLimits(robot)]
    for top, reaches_it in (([*limits, avoid], False), (limits, True)):
        robot.update(robot.home)
        closest = np.inf
        for _ in range(300):
            res = tq.solve(robot, tq.Stack([top, [reach]]), scheme="projector")
            robot.update(robot.integrate(res.qdot, 0.01))
            closest = min(closest, min(d.distance for d in avoid.distances(robot)))
        if reaches_it:
            assert closest < 0.0
        else:
            assert 0.01 - 2e-3 <= closest < 0.03  # pressed toward the wall, kept off it


def test_zero_gain_task_holds_its_error(lwr4: tq.Robot) -> None:
    """A zero-gain task asks ė = 0: the motion keeps its error constant to first order."""
    lwr4.update(lwr4.home)
    hold = tq.tasks.FramePosition("flange", [0.3, 0.2, 0.5], gain=0.0)
    move = tq.tasks.JointVelocity(lwr4, "A1", 0.5)
    res = tq.solve(lwr4, tq.Stack([[hold], [move]]), scheme="projector")
    np.testing.assert_allclose(hold.jacobian(lwr4) @ res.qdot, 0.0, atol=1e-12)
    assert np.linalg.norm(res.qdot) > 0.1
    with pytest.raises(tq.InvalidParameter):
        tq.tasks.FramePosition("flange", [0, 0, 0], gain=-0.1)


@pytest.mark.parametrize(
    ("setting", "value", "message"),
    [
        ("damping", -0.1, "damping: expected a finite number >= 0, got -0.1"),
        ("damping", np.inf, "damping: expected a finite number >= 0, got inf"),
        ("singular_threshold", np.nan, "singular_threshold: expected a finite number > 0, got nan"),
        ("singular_threshold", 0.0, "singular_threshold: expected a finite number > 0, got 0.0"),
        ("singular_damping", -1e-3, "singular_damping: expected a finite number >= 0, got -0.001"),
        ("rank_tol", np.nan, "rank_tol: expected a finite number >= 0, got nan"),
        ("feasibility_tol", -1.0, "feasibility_tol: expected a finite number > 0, got -1.0"),
    ],
)
def test_bad_settings_are_named(lwr4: tq.Robot, setting: str, value: float, message: str) -> None:
    """A setting out of range raises InvalidParameter naming it, its range and the value."""
    with pytest.raises(tq.InvalidParameter) as info:
        SchemeConfig(**{setting: value})
    assert str(info.value) == message
    assert info.value.name == setting
