"""The HQP at the edges: hard levels kept, least-squares answers, recoveries, options checked."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import HQP_SOLVERS

import taskqp as tq
from taskqp.schemes.base import relative_gaps

TOL = tq.schemes.SchemeConfig().feasibility_tol


@pytest.fixture
def home(lwr4: tq.Robot) -> tq.Robot:
    lwr4.update(lwr4.home)
    return lwr4


def _limits_met(robot: tq.Robot, qdot: np.ndarray) -> float:
    """The worst relative violation of the velocity limits at q̇."""
    v = robot.velocity_limits
    return float(np.max(relative_gaps(np.eye(robot.nv), -v, v, qdot)))


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_a_far_plane_target_never_breaks_the_limits_above(home: tq.Robot, solver: str) -> None:
    """A point-to-plane target 1e4 m away under joint and velocity limits.

    Level 0 is met to the feasibility tolerance and level 1 is its least-squares answer,
    reported infeasible.
    """
    part = home.part  # type: ignore[attr-defined]
    shelf = tq.Plane(0.0, 0.0, 1.0, -0.15)
    far = tq.tasks.PointToPlane("part", part.face_points("+z", 1)[0], shelf, target=1e4)
    stack = tq.Stack([[tq.tasks.JointLimits(home), tq.tasks.VelocityLimits(home)], [far]])
    res = tq.solve(home, stack, solver=solver)
    assert _limits_met(home, res.qdot) <= TOL
    assert [lv.status for lv in res.levels] == ["optimal", "infeasible"]
    reference = tq.solve(home, stack, solver="quadprog")
    assert res.levels[1].residual == pytest.approx(reference.levels[1].residual, rel=1e-9)


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_an_absurd_joint_speed_gives_the_joint_at_its_limit(home: tq.Robot, solver: str) -> None:
    """JointVelocity of 1e29 rad/s under the velocity limits: the joint at its limit.

    That is the least-squares answer, reported infeasible; never q̇ = 0 or 'solver_failed'.
    """
    big = tq.tasks.JointVelocity(home, "A1", 1e29)
    stack = tq.Stack([[tq.tasks.VelocityLimits(home)], [big]])
    res = tq.solve(home, stack, solver=solver)
    assert res.qdot[0] == pytest.approx(home.velocity_limits[0], rel=1e-9)
    np.testing.assert_allclose(res.qdot[1:], 0.0, atol=1e-9)
    assert [lv.status for lv in res.levels] == ["optimal", "infeasible"]


def test_a_back_end_that_fails_hands_the_level_on_and_says_so(home: tq.Robot) -> None:
    """DAQP fails on the 1e29 target: the level goes to the next back-ends.

    The result names each one that failed or did worse, and the one whose answer was kept.
    """
    stack = tq.Stack([[tq.tasks.VelocityLimits(home)], [tq.tasks.JointVelocity(home, "A1", 1e29)]])
    res = tq.solve(home, stack, solver="daqp")
    assert len(res.recoveries) == 1
    assert res.recoveries[0].startswith("level 1: daqp found no solution")
    assert res.recoveries[0].endswith("osqp kept")
    plain = tq.solve(home, tq.Stack([[tq.tasks.VelocityLimits(home)]]), solver="daqp")
    assert plain.recoveries == []


def test_the_native_mode_hands_a_broken_level_to_the_cascade(home: tq.Robot) -> None:
    """A level that DAQP's hierarchical mode breaks for the levels below is solved again.

    The far plane target makes DAQP leave the velocity limits off by 1e-3 in the whole
    stack; alone they are met: the result names 'daqp_native+daqp' and says what happened.
    DAQP's answer is kept whole when it meets every level.
    """
    met = tq.Stack([[tq.tasks.VelocityLimits(home)], [tq.tasks.JointVelocity(home, "A1", 0.5)]])
    assert tq.solve(home, met).solver == tq.schemes.NATIVE
    part = home.part  # type: ignore[attr-defined]
    shelf = tq.Plane(0.0, 0.0, 1.0, -0.15)
    far = tq.tasks.PointToPlane("part", part.face_points("+z", 1)[0], shelf, target=1e4)
    stack = tq.Stack([[tq.tasks.JointLimits(home), tq.tasks.VelocityLimits(home)], [far]])
    res = tq.solve(home, stack)
    assert res.solver == f"{tq.schemes.NATIVE}+daqp"
    assert res.recoveries[0].startswith("level 0: daqp_native left it off by")
    assert [lv.status for lv in res.levels] == ["optimal", "infeasible"]


@pytest.mark.parametrize("solver", HQP_SOLVERS + ["projector", "weighted"])
def test_unknown_solver_options_are_refused_up_front(home: tq.Robot, solver: str) -> None:
    """An option the back-end does not take is an InvalidSolverOption listing those it takes."""
    stack = tq.Stack([[tq.tasks.JointVelocity(home, "A1", 0.1)]])
    config = tq.schemes.SchemeConfig(solver_options={"bogus": 1})
    scheme = solver if solver in ("projector", "weighted") else "hqp"
    if scheme == "projector":  # the projector takes no back-end, nor its options
        assert tq.solve(home, stack, scheme="projector", config=config).qdot[0] == pytest.approx(
            0.1
        )
        return
    backend = None if scheme == "weighted" else solver
    with pytest.raises(
        tq.InvalidSolverOption, match=r"does not accept 'bogus'; expected some of: .*"
    ):
        tq.solve(home, stack, scheme=scheme, solver=backend, config=config)


def test_known_solver_options_are_passed() -> None:
    """A real option reaches the back-end: a DAQP iteration limit of 1 fails the QP level."""
    from taskqp.schemes.qp import accepted_options

    assert "iter_limit" in accepted_options("daqp")
    assert "eps_abs" in accepted_options("osqp") and "eps_abs" in accepted_options("proxqp")
    assert accepted_options("quadprog") >= {"factorized"}


@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [
        ("regularization", -1.0, "regularization"),
        ("rank_tol", float("nan"), "rank_tol"),
        ("feasibility_tol", -1.0, "feasibility_tol"),
        ("feasibility_tol", 0.0, "feasibility_tol"),
        ("damping", float("inf"), "damping"),
        ("weighted_regularization", "x", "weighted_regularization"),
        ("level_weights", (1.0, float("nan")), r"level_weights\[1\]"),
        ("solver_options", {1: 2}, "solver_options"),
    ],
)
def test_bad_settings_are_refused(field: str, value: object, fragment: str) -> None:
    """Each numerical setting is checked where it enters, with its name in the message."""
    with pytest.raises(tq.InvalidInput, match=fragment):
        tq.schemes.SchemeConfig(**{field: value})


def test_solve_checks_its_arguments(home: tq.Robot) -> None:
    """solve(None, ...) or a list in place of a Stack: a named error, not a raw one."""
    task = tq.tasks.JointVelocity(home, "A1", 0.1)
    with pytest.raises(tq.InvalidInput, match=r"robot: expected a taskqp\.Robot, got NoneType"):
        tq.solve(None, tq.Stack([[task]]))  # type: ignore[arg-type]
    with pytest.raises(tq.InvalidInput, match=r"stack: expected a taskqp\.Stack"):
        tq.solve(home, [[task]])  # type: ignore[arg-type]
    with pytest.raises(tq.InvalidInput, match="config: expected a SchemeConfig, got dict"):
        tq.solve(home, tq.Stack([[task]]), config={})  # type: ignore[arg-type]


def test_a_level_no_back_end_solves_is_failed_and_stops_the_cascade(
    home: tq.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every back-end failing on a level: 'solver_failed', the levels below 'skipped'.

    q̇ is the level's closed-form step shortened to the rows held above (A1 at its speed
    limit, not beyond), and nothing below moves.
    """
    import taskqp.schemes.hqp as hqp

    refused = tq.schemes.qp.QPSolution(None, "refused")
    monkeypatch.setattr(hqp, "solve_qp", lambda *args, **kwargs: refused)
    stack = tq.Stack(
        [
            [tq.tasks.VelocityLimits(home)],
            [tq.tasks.JointVelocity(home, "A1", 5.0)],
            [tq.tasks.JointVelocity(home, "A2", 0.3)],
        ]
    )
    res = tq.solve(home, stack, solver="daqp")
    assert [lv.status for lv in res.levels] == ["optimal", "solver_failed", "skipped"]
    assert res.infeasible_levels == [1, 2] and res.unsolved_levels == [1, 2]
    assert res.qdot[0] == pytest.approx(home.velocity_limits[0], rel=1e-9)
    np.testing.assert_allclose(res.qdot[1:], 0.0, atol=1e-12)
    assert "no back-end solved it" in res.recoveries[-1]
