"""Stack: levels, enabling and disabling tasks, validation."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import HQP_SOLVERS, RowsTask, equality

import taskqp as tq


def test_levels_accept_tasks_or_lists() -> None:
    """A bare task is a level of one; order is priority."""
    a, b, c = (equality(np.eye(7)[i], [0.1 * i], f"t{i}") for i in range(3))
    stack = tq.Stack([a, [b, c]])
    assert len(stack) == 2 and stack.levels[0] == [a] and stack.tasks == [a, b, c]
    assert stack.level_of(c) == 1


def test_disabled_task_contributes_no_rows(lwr4: tq.Robot) -> None:
    """Disabling removes a task's rows; enabling brings them back; the level index stays."""
    a = equality(np.eye(7)[0], [0.1], "a")
    b = equality(np.eye(7)[1], [0.2], "b")
    stack = tq.Stack([[a, b]])
    stack.disable(a)
    levels = stack.build(lwr4)
    assert levels[0].rows.size == 1 and levels[0].tasks == [b]
    assert not stack.is_enabled(a)
    stack.enable(a)
    assert stack.build(lwr4)[0].rows.size == 2


def test_activation_changes_the_motion(lwr4: tq.Robot) -> None:
    """A disabled task leaves q̇ as if absent (the paper's delayed sub-tasks)."""
    a = equality(np.eye(7)[0], [0.1], "a")
    b = equality(np.eye(7)[1], [0.2], "b")
    stack = tq.Stack([[a], [b]])
    stack.disable(b)
    assert tq.solve(lwr4, stack).qdot[1] == 0.0
    stack.enable(b)
    assert tq.solve(lwr4, stack).qdot[1] == pytest.approx(0.2)


def test_bad_levels_and_unknown_tasks() -> None:
    """Non-task entries and tasks not in the stack raise InvalidInput."""
    with pytest.raises(tq.InvalidInput, match="Task"):
        tq.Stack([[1.0]])  # type: ignore[list-item]
    stack = tq.Stack([[equality(np.eye(7)[0], [0.0])]])
    other = equality(np.eye(7)[1], [0.0], "other")
    with pytest.raises(tq.InvalidInput, match="not in the stack"):
        stack.disable(other)


def test_stacked_rows_keep_each_task_rows_apart(lwr4: tq.Robot) -> None:
    """A level's rows stack its tasks' A, bounds and weights in order, each its own array."""
    a = equality(np.eye(7)[:2], [0.1, 0.2], "a")
    b = equality(np.eye(7)[2], [0.3], "b")
    rows = tq.Stack([[a, b]]).build(lwr4)[0].rows
    np.testing.assert_array_equal(rows.A, np.eye(7)[:3])
    np.testing.assert_array_equal(rows.lower, [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(rows.upper, [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(rows.weight, [1.0, 1.0, 1.0])
    rows.lower[0] = -1.0  # one array's entry, not another's
    assert rows.upper[0] == 0.1 and rows.weight[0] == 1.0


def test_a_task_with_bounds_not_one_per_row_is_named() -> None:
    """Rows whose bounds or weights do not match A's rows raise InvalidShape when stacked."""
    from taskqp.stack import LevelRows
    from taskqp.task import Rows

    good = Rows(np.eye(7)[:2], np.zeros(2), np.zeros(2), np.ones(2))
    bad = Rows(np.eye(7)[:2], np.zeros(2), np.zeros(2), np.ones(3))
    level = LevelRows(0, [], [good, bad], 7)  # built without its tasks: named by place
    with pytest.raises(tq.InvalidShape, match=r"level 0, task 1: rows weight: .*got \(3,\)"):
        _ = level.rows


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_a_lone_task_with_bounds_not_one_per_row_is_named(lwr4: tq.Robot, solver: str) -> None:
    """Alone in its stack a task's rows are not concatenated: they are checked all the same.

    (The compiled DAQP assembly would otherwise read past the short bounds.)
    """
    bad = RowsTask(np.eye(7)[:3], np.zeros(1), np.zeros(1))
    with pytest.raises(tq.InvalidShape, match=r"level 0, task 'rows': rows lower: .*\(3,\)"):
        tq.solve(lwr4, tq.Stack([[bad]]), solver=solver)
    narrow = RowsTask(np.eye(5)[:2], np.zeros(2), np.zeros(2))  # 5 columns for 7 joints
    with pytest.raises(
        tq.InvalidShape, match=r"level 0, task 'rows': rows A: .*got shape \(2, 5\)"
    ):
        tq.solve(lwr4, tq.Stack([[narrow]]), solver=solver)


SOLVES = [*(("hqp", s) for s in HQP_SOLVERS), ("projector", None), ("weighted", None)]


@pytest.mark.parametrize(("scheme", "solver"), SOLVES)
def test_a_task_of_weight_0_is_left_out_of_its_level(
    lwr4: tq.Robot, scheme: str, solver: str | None
) -> None:
    """A task of weight 0 is in no level: no row, no name, no residual in the reports."""
    move = tq.tasks.JointVelocity(lwr4, "A1", -0.3)
    damping = tq.tasks.Damping(lwr4, 0.1)
    damping.weight = 0.0
    stack = tq.Stack([[tq.tasks.JointLimits(lwr4)], [move, damping]])
    level = stack.build(lwr4)[1]
    assert level.tasks == [move] and level.size == 1
    result = tq.solve(lwr4, stack, scheme=scheme, solver=solver)
    assert result.levels[1].tasks == [move.name] and result.levels[1].rows == 1
    if scheme != "weighted":  # the weighted scheme's levels are a compromise
        assert result.qdot[0] == pytest.approx(-0.3) and result.infeasible_levels == []


class _Faulty(tq.tasks.Task):
    """A user's equality task whose error or Jacobian is wrong in the way ``fault`` says."""

    def __init__(self, fault: str):
        super().__init__(1.0, 1.0, "faulty")
        self.fault = fault

    def error(self, robot: tq.Robot) -> np.ndarray:
        e = np.zeros(3)
        e[0] = {"inf error": np.inf, "nan error": np.nan}.get(self.fault, 0.0)
        return e

    def jacobian(self, robot: tq.Robot) -> np.ndarray:
        rows, columns = {"short": (2, robot.nv), "wide": (3, robot.nv + 1)}.get(
            self.fault, (3, robot.nv)
        )
        J = np.ones((rows, columns))
        if self.fault == "nan jacobian":
            J[0, 0] = np.nan
        return J


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")  # inf · 0
@pytest.mark.parametrize("fault", ["nan jacobian", "inf error", "nan error", "short", "wide"])
@pytest.mark.parametrize(("scheme", "solver"), SOLVES)
def test_a_task_whose_rows_no_scheme_can_solve_is_named_or_left_unmet(
    lwr4: tq.Robot, scheme: str, solver: str | None, fault: str
) -> None:
    """NaN, inf or a wrong shape from a task: an error naming the task, or the level unmet.

    A scheme that fails on such rows (an exception, a level no back-end solved) raises
    the error of :func:`taskqp.stack.faulty_rows`, a ``TaskQPError`` naming the level and
    the task, never numpy's. A scheme that solves around them (DAQP's hierarchical mode
    leaves rows without a finite bound out) reports their level unmet, level 0 met, ``q̇``
    finite.
    """
    stack = tq.Stack([[tq.tasks.JointLimits(lwr4)], [_Faulty(fault)]])
    expected = tq.InvalidShape if fault in ("short", "wide") else tq.NonFiniteValue
    try:
        result = tq.solve(lwr4, stack, scheme=scheme, solver=solver)
    except tq.TaskQPError as error:
        assert type(error) is expected
        assert str(error).startswith("level 1, task 'faulty': ")
        return
    assert fault not in ("short", "wide")  # a shape is always refused
    assert np.all(np.isfinite(result.qdot))
    assert result.levels[0].status == "optimal" and result.levels[1].status != "optimal"


def test_faulty_rows_finds_a_lower_bound_above_the_upper(lwr4: tq.Robot) -> None:
    """Crossed bounds are named with their row; a scheme that fails on them raises it.

    DAQP (native, cascade and weighted) finds no solution to them; ProxQP and the
    projector solve around them, the level reported unmet.
    """
    from taskqp.stack import faulty_rows

    crossed = RowsTask(np.eye(7)[:2], [0.1, 0.0], [-0.1, 1.0], "crossed")
    stack = tq.Stack([[tq.tasks.JointLimits(lwr4)], [crossed]])
    fault = faulty_rows(stack.build(lwr4), lwr4.nv)
    assert isinstance(fault, tq.InvalidInput)
    message = (
        "level 1, task 'crossed': expected each row's lower bound at most its upper, got "
        "row 0 in [0.1, -0.1]"
    )
    assert str(fault) == message
    for scheme, solver in SOLVES:
        try:
            result = tq.solve(lwr4, stack, scheme=scheme, solver=solver)
        except tq.InvalidInput as error:
            assert str(error) == message
            continue
        assert result.infeasible_levels == [1], (scheme, solver)
    assert faulty_rows(tq.Stack([[tq.tasks.JointLimits(lwr4)]]).build(lwr4), lwr4.nv) is None


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # its residual
@pytest.mark.parametrize(("scheme", "solver"), SOLVES)
def test_a_target_whose_square_overflows_is_named_not_ground_on(
    lwr4: tq.Robot, scheme: str, solver: str | None
) -> None:
    """A position target 1e200 m away asks for a rate no QP can square (1e400 overflows).

    A scheme that fails on it names the task (the cascade before any back-end: ProxQP ran
    30 s to its iteration limit on it); one that solves around it reports the level unmet.
    """
    far = tq.tasks.FramePosition("sensor", [1e200, 0.0, 0.0], name="far")
    stack = tq.Stack([[tq.tasks.JointLimits(lwr4), tq.tasks.VelocityLimits(lwr4)], [far]])
    try:
        result = tq.solve(lwr4, stack, scheme=scheme, solver=solver)
    except tq.InvalidInput as error:
        assert str(error) == (
            "level 1, task 'far': expected rows a QP can square (entries at most 1e+150), got "
            f"{float(np.abs(far.linearize(lwr4).lower).max()):g}"
        )
        return
    assert np.all(np.isfinite(result.qdot)) and result.levels[0].status == "optimal"
    assert result.levels[1].status != "optimal"


def test_a_named_fault_is_not_replaced_by_a_row_solved_around(lwr4: tq.Robot) -> None:
    """The cascade's own named error stands, not replaced by a row the HQP solves around.

    A NaN-bound row of level 0 leaves its level reported unmet, not refused.
    """
    nan_row = RowsTask(np.eye(7)[:1], [np.nan], [1.0], "nan row")
    far = tq.tasks.FramePosition("sensor", [1e200, 0.0, 0.0], name="far")
    base = [tq.tasks.JointLimits(lwr4), tq.tasks.VelocityLimits(lwr4), nan_row]
    result = tq.solve(lwr4, tq.Stack([base]))
    assert result.levels[0].status == "infeasible"  # the NaN row: never met, not refused
    for solver in HQP_SOLVERS:
        with pytest.raises(tq.InvalidInput, match="level 1, task 'far': expected rows a QP"):
            tq.solve(lwr4, tq.Stack([base, [far]]), solver=solver)


def test_faulty_rows_checks_weights_and_columns_and_takes_a_hand_built_level() -> None:
    """Negative or NaN weights and columns out of range are named.

    A level built without its tasks is named by the rows' place.
    """
    from taskqp.stack import LevelRows, faulty_rows
    from taskqp.task import Rows

    A, zeros = np.eye(7)[:2], np.zeros(2)
    for weight in ([1.0, -1.0], [np.nan, 1.0]):
        level = LevelRows(0, [], [Rows(A, zeros, zeros, np.array(weight))], 7)
        assert "level 0, task 0: expected weights >= 0" in str(faulty_rows([level], 7))
    for columns in ([0, 7], [0]):
        rows = Rows(A, zeros, zeros, np.ones(2), np.array(columns, dtype=np.intp))
        fault = faulty_rows([LevelRows(2, [], [rows], 7)], 7)
        assert "level 2, task 0: expected rows.columns, one velocity index in [0, 7)" in str(fault)
    good = Rows(A, zeros, zeros, np.ones(2), np.array([0, 3], dtype=np.intp))
    assert faulty_rows([LevelRows(0, [], [good, good], 7)], 7) is None
