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
    """Rows whose bounds or weights do not match A's rows raise InvalidInput when stacked."""
    from taskqp.stack import LevelRows
    from taskqp.task import Rows

    good = Rows(np.eye(7)[:2], np.zeros(2), np.zeros(2), np.ones(2))
    bad = Rows(np.eye(7)[:2], np.zeros(2), np.zeros(2), np.ones(3))
    level = LevelRows(0, [], [good, bad], 7)
    with pytest.raises(tq.InvalidInput, match="one lower bound, upper bound and weight per row"):
        _ = level.rows


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_a_lone_task_with_bounds_not_one_per_row_is_named(lwr4: tq.Robot, solver: str) -> None:
    """Alone in its stack a task's rows are not concatenated: they are checked all the same.

    (The compiled DAQP assembly would otherwise read past the short bounds.)
    """
    bad = RowsTask(np.eye(7)[:3], np.zeros(1), np.zeros(1))
    with pytest.raises(tq.InvalidInput, match="one lower bound, upper bound and weight per row"):
        tq.solve(lwr4, tq.Stack([[bad]]), solver=solver)
    narrow = RowsTask(np.eye(5)[:2], np.zeros(2), np.zeros(2))  # 5 columns for 7 joints
    with pytest.raises(tq.InvalidInput, match=r"expected A \(2, 7\)"):
        tq.solve(lwr4, tq.Stack([[narrow]]), solver=solver)
