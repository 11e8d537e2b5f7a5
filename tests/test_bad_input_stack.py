"""Bad input to the stack: levels that are not tasks, a task twice, a robot that is not one.

Each case names the call, the exact error class and a fragment of its message; the good
neighbours beside them (a lone task as a level, an empty stack) still work.
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

import taskqp as tq
from taskqp.tasks import FramePosition, JointLimits

TASK = FramePosition("flange", [0.3, 0.2, 0.5], name="reach")
OTHER = FramePosition("flange", [0.3, 0.2, 0.6], name="other")


def _stack() -> tq.Stack:
    return tq.Stack([[TASK]])


CASES: dict[str, tuple[Callable[[tq.Robot], object], type[Exception], str]] = {
    "Stack(None)": (
        lambda r: tq.Stack(None),
        tq.InvalidType,
        r"levels: expected a sequence of levels \(tasks or lists of tasks\), got NoneType",
    ),
    "Stack(task)": (
        lambda r: tq.Stack(TASK),
        tq.InvalidType,
        "levels: expected a sequence of levels.*got FramePosition",
    ),
    "Stack('abc')": (lambda r: tq.Stack("abc"), tq.InvalidType, "levels: expected a sequence"),
    "a level of 5": (
        lambda r: tq.Stack([5]),
        tq.InvalidType,
        "level 0: expected a Task or a sequence of Task objects, got int 5",
    ),
    "a level as text": (
        lambda r: tq.Stack([[TASK], "reach"]),
        tq.InvalidType,
        "level 1: expected a Task or a sequence of Task objects, got str",
    ),
    "a level holding 5": (
        lambda r: tq.Stack([[TASK, 5]]),
        tq.InvalidType,
        "level 0: expected Task objects, got int 5",
    ),
    "a task in two levels": (
        lambda r: tq.Stack([[TASK], [OTHER, TASK]]),
        tq.InvalidInput,
        "level 1: task 'reach' is already in level 0; expected each task once",
    ),
    "a task twice in a level": (
        lambda r: tq.Stack([[TASK, TASK]]),
        tq.InvalidInput,
        "level 0: task 'reach' is already in level 0",
    ),
    "enable(None)": (
        lambda r: _stack().enable(None),
        tq.InvalidType,
        "task: expected a Task of the stack, got NoneType",
    ),
    "disable a foreign task": (
        lambda r: _stack().disable(OTHER),
        tq.InvalidInput,
        "task 'other' is not in the stack",
    ),
    "is_enabled of a foreign task": (
        lambda r: _stack().is_enabled(OTHER),
        tq.InvalidInput,
        "task 'other' is not in the stack",
    ),
    "level_of 5": (
        lambda r: _stack().level_of(5),
        tq.InvalidType,
        "task: expected a Task of the stack, got int 5",
    ),
    "build(None)": (
        lambda r: _stack().build(None),
        tq.InvalidType,
        "robot: expected a taskqp.Robot, got NoneType",
    ),
    "build on another robot": (
        lambda r: tq.Stack([[JointLimits(r)], [TASK]]).build(tq.robots.load("panda")),
        tq.WrongRobot,
        "task 'JointLimits': built for robot 'lwr4', got robot 'panda'",
    ),
}


@pytest.mark.parametrize("call, error, message", CASES.values(), ids=CASES.keys())
def test_stack_refuses(lwr4: tq.Robot, call, error: type[Exception], message: str) -> None:
    """Each bad input raises its named error."""
    with pytest.raises(error, match=message):
        call(lwr4)


def test_valid_stacks_beside_the_refused_ones(lwr4: tq.Robot) -> None:
    """A lone task as a level, tuples, an empty stack, and the same target in two tasks."""
    lwr4.update(lwr4.home)
    stack = tq.Stack((TASK, (OTHER,)))
    assert [lv.rows.size for lv in stack.build(lwr4)] == [3, 3]
    assert stack.is_enabled(TASK) and stack.level_of(OTHER) == 1
    assert tq.Stack([]).build(lwr4) == []
    twin = FramePosition("flange", [0.3, 0.2, 0.5], name="reach")  # equal, not the same task
    assert len(tq.Stack([[TASK], [twin]]).tasks) == 2
