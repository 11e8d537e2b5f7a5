"""HQP: agreement with the projector, infeasible levels, inequalities, native vs cascade."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import HQP_SOLVERS, QP_SOLVERS, RowsTask, equality, random_q

import taskqp as tq

NV = 7


def _feasible_equality_stack(seed: int) -> tq.Stack:
    """Random full-rank equality levels whose sizes add up to at most nv (always feasible)."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 4, size=rng.integers(2, 5))
    while sizes.sum() > NV:
        sizes = sizes[:-1]
    return tq.Stack(
        [
            [equality(rng.normal(size=(m, NV)), rng.normal(size=m), f"L{k}")]
            for k, m in enumerate(sizes)
        ]
    )


@pytest.mark.parametrize("solver", HQP_SOLVERS)
@pytest.mark.parametrize("seed", range(15))
def test_equals_projector_on_feasible_equality_stacks(
    lwr4: tq.Robot, solver: str, seed: int
) -> None:
    """On feasible equality-only stacks HQP and the projector give the same q̇ (≤ 1e-6)."""
    stack = _feasible_equality_stack(seed)
    hqp = tq.solve(lwr4, stack, scheme="hqp", solver=solver)
    ref = tq.solve(lwr4, stack, scheme="projector")
    np.testing.assert_allclose(hqp.qdot, ref.qdot, atol=1e-6)
    assert all(lv.status == "optimal" for lv in hqp.levels)


@pytest.mark.parametrize("solver", HQP_SOLVERS)
@pytest.mark.parametrize("seed", range(5))
def test_equals_projector_on_the_paper_stack(lwr4: tq.Robot, solver: str, seed: int) -> None:
    """Plane-to-plane levels 3 + 2 + 1 and a joint motion: same q̇ under both schemes."""
    lwr4.update(random_q(lwr4, seed, margin=0.4))
    rng = np.random.default_rng(seed)
    part = lwr4.part  # type: ignore[attr-defined]
    levels = []
    for face, k in (("+z", 3), ("+x", 2), ("-y", 1)):
        plane = tq.Plane(*rng.normal(size=3), rng.uniform(-1, 1))
        levels.append([tq.tasks.PlaneToPlane("part", part.face_points(face, k), plane, 0.01)])
    levels.append([tq.tasks.JointVelocity(lwr4, "A3", 0.3)])
    stack = tq.Stack(levels)
    hqp = tq.solve(lwr4, stack, scheme="hqp", solver=solver)
    ref = tq.solve(lwr4, stack, scheme="projector")
    np.testing.assert_allclose(hqp.qdot, ref.qdot, atol=1e-6)


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_infeasible_level_is_solved_in_least_squares_and_named(lwr4: tq.Robot, solver: str) -> None:
    """A level that contradicts a higher one is reported infeasible; q̇ stays finite."""
    e0 = np.eye(NV)[0]
    stack = tq.Stack(
        [
            [equality(e0, [1.0], "hold")],
            [equality(np.vstack([e0, np.eye(NV)[1]]), [2.0, 0.5], "conflict")],
        ]
    )
    res = tq.solve(lwr4, stack, solver=solver)
    assert res.qdot[0] == pytest.approx(1.0, abs=1e-6)
    assert res.qdot[1] == pytest.approx(0.5, abs=1e-6)  # the compatible part is still met
    assert res.levels[0].status == "optimal"
    assert res.levels[1].status == "infeasible" and res.infeasible_levels == [1]
    assert res.levels[1].residual == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_inequality_at_a_lower_level_is_respected(lwr4: tq.Robot, solver: str) -> None:
    """x0 + x1 = 1 (level 0), x0 ≤ 0.2 (level 1), x = 5 (level 2): q̇ = (0.2, 0.8, 5, ...)."""
    e = np.eye(NV)
    stack = tq.Stack(
        [
            [equality(e[0] + e[1], [1.0])],
            [RowsTask(e[0], [-np.inf], [0.2])],
            [equality(e, np.full(NV, 5.0))],
        ]
    )
    res = tq.solve(lwr4, stack, solver=solver)
    np.testing.assert_allclose(res.qdot, [0.2, 0.8, 5, 5, 5, 5, 5], atol=1e-6)
    assert [lv.status for lv in res.levels] == ["optimal", "optimal", "infeasible"]


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_the_answer_is_the_smallest_q_dot_after_a_qp_level(lwr4: tq.Robot, solver: str) -> None:
    """x0 + x1 ≥ 2 (level 0, a QP: (1, 1, 0…)), then x1 = 3 (level 1, closed form).

    Every q̇ with x1 = 3 and x0 ≥ −1 is optimal for both levels; the answer is the smallest
    one, (0, 3, 0…), not the QP's x0 = 1 carried down (the closed-form step's tie-break).
    """
    e = np.eye(NV)
    stack = tq.Stack([[RowsTask(e[0] + e[1], [2.0], [np.inf])], [equality(e[1], [3.0])]])
    res = tq.solve(lwr4, stack, solver=solver)
    np.testing.assert_allclose(res.qdot, 3.0 * e[1], atol=1e-6)
    assert [lv.status for lv in res.levels] == ["optimal", "optimal"]


@pytest.mark.parametrize("solver", QP_SOLVERS)
@pytest.mark.parametrize("seed", range(8))
def test_native_and_cascade_agree(lwr4: tq.Robot, solver: str, seed: int) -> None:
    """DAQP's hierarchical mode and the cascade on each back-end give the same q̇.

    The rows have unit norm: DAQP scales rows to unit norm internally, which changes the
    least-squares compromise of an infeasible level otherwise (documented in hqp.py).
    """
    rng = np.random.default_rng(seed)
    box = rng.uniform(0.1, 0.5, NV)
    levels = [[RowsTask(np.eye(NV), -box, box, "box")]]
    for k in range(3):
        m = int(rng.integers(1, 4))
        A = rng.normal(size=(m, NV))
        A /= np.linalg.norm(A, axis=1, keepdims=True)
        levels.append([equality(A, rng.normal(size=m), f"L{k}")])
    stack = tq.Stack(levels)
    native = tq.solve(lwr4, stack, solver=tq.schemes.NATIVE)
    cascade = tq.solve(lwr4, stack, solver=solver)
    np.testing.assert_allclose(native.residuals, cascade.residuals, atol=1e-5)
    np.testing.assert_allclose(native.qdot, cascade.qdot, atol=1e-5)
    assert np.all(np.abs(cascade.qdot) <= box + 1e-7)


def test_empty_and_disabled_levels_are_reported(lwr4: tq.Robot) -> None:
    """A level with every task disabled is kept, empty, so indices stay stable."""
    a = equality(np.eye(NV)[0], [0.3], "a")
    b = equality(np.eye(NV)[1], [0.4], "b")
    stack = tq.Stack([[a], [b]])
    stack.disable(a)
    res = tq.solve(lwr4, stack)
    assert [lv.status for lv in res.levels] == ["empty", "optimal"]
    assert res.qdot[0] == 0.0 and res.qdot[1] == pytest.approx(0.4)


def test_unknown_scheme_and_solver(lwr4: tq.Robot) -> None:
    """Unknown names raise errors that list the valid ones."""
    stack = tq.Stack([[equality(np.eye(NV)[0], [0.0])]])
    with pytest.raises(tq.UnknownScheme, match="hqp, projector, weighted"):
        tq.solve(lwr4, stack, scheme="magic")
    with pytest.raises(tq.UnknownSolver, match="daqp"):
        tq.solve(lwr4, stack, solver="cplex")
    with pytest.raises(tq.UnknownSolver):
        tq.solve(lwr4, stack, scheme="weighted", solver=tq.schemes.NATIVE)


@pytest.mark.parametrize("scheme", ["hqp", "weighted"])
@pytest.mark.parametrize("seed", range(8))
def test_infeasible_levels_agree_with_the_reports(lwr4: tq.Robot, scheme: str, seed: int) -> None:
    """The fast infeasible_levels (read first) names the levels the full reports judge not met."""
    rng = np.random.default_rng(seed)
    levels = []
    for k in range(4):
        m = int(rng.integers(0, 5))
        A = rng.normal(size=(m, NV))
        lower = rng.normal(size=m) - (1.0 if k % 2 else 0.0)
        upper = lower + (rng.uniform(0.0, 1.0, size=m) if k % 2 else 0.0)
        levels.append([RowsTask(A, lower, upper, f"level{k}")])
    levels.append([equality(np.eye(NV)[:2], [1e3, -1e3], "far")])  # never met by weighted
    stack = tq.Stack(levels)
    fast = tq.solve(lwr4, stack, scheme=scheme).infeasible_levels
    result = tq.solve(lwr4, stack, scheme=scheme)
    bad = ("infeasible", "solver_failed", "skipped")
    assert fast == [lv.index for lv in result.levels if lv.status in bad]
    # the violations read without the reports are the reports' worst rows
    violations = tq.solve(lwr4, stack, scheme=scheme).violations
    assert violations == pytest.approx({lv.index: lv.worst for lv in result.levels if lv.rows})


def test_a_nan_row_is_never_met(lwr4: tq.Robot) -> None:
    """A row with NaN bounds counts as not met, in the fast path as in the reports."""
    stack = tq.Stack(
        [[equality(np.eye(NV)[:1], [0.5])], [RowsTask(np.eye(NV)[1:2], [np.nan], [np.nan])]]
    )
    for scheme in ("hqp", "weighted"):
        fast = tq.solve(lwr4, stack, scheme=scheme).infeasible_levels
        result = tq.solve(lwr4, stack, scheme=scheme)
        assert 1 in fast and result.levels[1].status == "infeasible"
        assert fast == [lv.index for lv in result.levels if lv.status != "optimal"]


def _ending_in_a_full_rank_level(seed: int, weighed: bool) -> tq.Stack:
    """A box, two feasible levels of 2 unit rows, and a last level of nv rows of full rank."""
    rng = np.random.default_rng(seed)
    box = rng.uniform(1.0, 2.0, NV)
    levels = [[RowsTask(np.eye(NV), -box, box, "box")]]
    for _ in range(2):
        A = rng.normal(size=(2, NV))
        A /= np.linalg.norm(A, axis=1, keepdims=True)
        levels.append([equality(A, 0.1 * rng.normal(size=2))])
    weights = rng.uniform(0.1, 10.0, NV) if weighed else None
    levels.append([equality(rng.normal(size=(NV, NV)), rng.normal(size=NV), "last", weights)])
    return tq.Stack(levels)


@pytest.mark.parametrize("solver", QP_SOLVERS)
@pytest.mark.parametrize("weighed", [False, True])
@pytest.mark.parametrize("seed", range(6))
def test_a_full_rank_last_level_is_the_native_objective(
    lwr4: tq.Robot, solver: str, weighed: bool, seed: int
) -> None:
    """A last level of nv equality rows (never met) gets the cascade's weighted optimum.

    DAQP's answer is kept whole (no recovery), rows weighed differently included: the level
    is DAQP's QP objective, where as a soft level its weights would be ignored. (Where a
    level above is infeasible, DAQP's compromise for it is not the cascade's, with or
    without the objective: the checks of ``test_native_and_cascade_agree`` hold there.)
    """
    stack = _ending_in_a_full_rank_level(seed, weighed)
    native = tq.solve(lwr4, stack, solver=tq.schemes.NATIVE)
    cascade = tq.solve(lwr4, stack, solver=solver)
    assert native.solver == tq.schemes.NATIVE and not native.recoveries
    assert native.levels[-1].status == "infeasible"
    np.testing.assert_allclose(native.residuals, cascade.residuals, atol=1e-6)
    np.testing.assert_allclose(native.qdot, cascade.qdot, atol=1e-6)


def test_the_objective_is_only_a_full_rank_equality_level(lwr4: tq.Robot) -> None:
    """``H = AᵀWA + εI`` and ``f = −AᵀWb`` where the level has full rank; None otherwise."""
    from taskqp.schemes.hqp import _objective

    config = tq.schemes.SchemeConfig()
    rng = np.random.default_rng(0)
    A, b, w = rng.normal(size=(NV, NV)), rng.normal(size=NV), rng.uniform(0.5, 2.0, NV)

    def level(*tasks: RowsTask) -> tq.stack.LevelRows:
        return tq.Stack([list(tasks)]).build(lwr4)[0]

    objective = _objective(level(equality(A, b, weights=w)), NV, config)
    assert objective is not None
    H, f = objective
    np.testing.assert_allclose(H, A.T @ np.diag(w) @ A + config.regularization * np.eye(NV))
    np.testing.assert_allclose(f, -A.T @ (w * b))
    rank_deficient = np.vstack([A[:3], A[:3], A[:1]])  # nv rows, rank 3
    assert _objective(level(equality(rank_deficient, b)), NV, config) is None
    assert _objective(level(equality(A[:5], b[:5])), NV, config) is None  # fewer rows than nv
    assert _objective(level(RowsTask(A, b - 1.0, b + 1.0)), NV, config) is None  # inequalities
    mixed = level(equality(A, b), RowsTask(A[:1], [-1.0], [1.0]))
    assert _objective(mixed, NV, config) is None


def test_a_posture_below_a_whole_body_stack_is_the_cascades(talos: tq.Robot) -> None:
    """Talos, feet held, a hand on a target, then a posture: DAQP's answer is the cascade's."""
    q = talos.home.copy()
    talos.update(q)
    feet = [tq.tasks.Contact.here(talos, f) for f in ("left_sole_link", "right_sole_link")]
    hand = talos.frame_placement("arm_left_7_link").copy()
    hand.translation += np.array([0.1, 0.05, 0.1])
    stack = tq.Stack(
        [
            [*feet, tq.tasks.JointLimits(talos), tq.tasks.VelocityLimits(talos)],
            [tq.tasks.FramePose("arm_left_7_link", hand, gain=5.0)],
            [tq.tasks.FrameOrientation("torso_2_link", np.eye(3))],
            [tq.tasks.Posture(talos, talos.home, weight=1e-3)],
        ]
    )
    talos.update(talos.integrate(np.random.default_rng(1).normal(size=talos.nv), 0.05))
    native = tq.solve(talos, stack, solver=tq.schemes.NATIVE)
    cascade = tq.solve(talos, stack, solver="daqp")
    assert native.solver == tq.schemes.NATIVE and not native.recoveries
    assert [lv.status for lv in native.levels[:3]] == ["optimal"] * 3
    np.testing.assert_allclose(native.qdot, cascade.qdot, atol=1e-6)
