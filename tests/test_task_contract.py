"""The task contract: an equality task gives its error and Jacobian, the base class its rows."""

from __future__ import annotations

import importlib.util
import itertools
from pathlib import Path

import numpy as np
import pytest
from _helpers import random_q

import taskqp as tq
from taskqp.task import Task


def _task_classes() -> list[type[tq.tasks.Task]]:
    return [
        cls
        for name in tq.tasks.__all__
        if isinstance(cls := getattr(tq.tasks, name), type)
        and issubclass(cls, Task)
        and cls not in (Task, tq.tasks.InequalityTask)
    ]


def test_no_built_in_equality_task_has_a_second_path_to_its_rows() -> None:
    """``linearize`` is the base class's for every equality task; inequality tasks give rows."""
    for cls in _task_classes():
        if cls.inequality:  # its rows are its own: linearize defined below InequalityTask
            own = itertools.takewhile(lambda c: c is not tq.tasks.InequalityTask, cls.__mro__)
            assert any("linearize" in vars(c) for c in own), cls.__name__
        else:
            assert cls.linearize is Task.linearize, cls.__name__


class Height(Task):
    """A user's task: the height of a frame's origin toward ``z*`` (``e = z − z*``)."""

    def __init__(self, frame: str, height: float, gain: float = 1.0):
        super().__init__(gain)
        self.frame, self.height = frame, height

    def error(self, robot: tq.Robot) -> np.ndarray:
        """``z − z*`` [m], shape ``(1,)``."""
        return robot.frame_state(self.frame).transform[2:3, 3] - self.height

    def jacobian(self, robot: tq.Robot) -> np.ndarray:
        """``∂z/∂q``, shape ``(1, nv)``."""
        T, J = robot.frame_state(self.frame)
        return T[2:3, :3] @ J[:3]  # the world z of the LOCAL linear velocity


def test_the_rows_are_minus_gain_times_error_plus_feedforward(lwr4: tq.Robot) -> None:
    """``J q̇ = ė_d − λ e``, capped at ``max_rate``; ``box`` where the Jacobian is the identity."""
    lwr4.update(random_q(lwr4, 3))
    task = Height("sensor", 0.3, gain=2.0)
    rows = task.linearize(lwr4)
    np.testing.assert_array_equal(rows.A, task.jacobian(lwr4))
    np.testing.assert_allclose(rows.lower, -2.0 * task.error(lwr4), rtol=1e-15)
    np.testing.assert_array_equal(rows.upper, rows.lower)
    assert not rows.box
    task.max_rate = 1e-3
    assert np.abs(task.linearize(lwr4).lower).max() == pytest.approx(1e-3)
    speed = tq.tasks.JointVelocity(lwr4, 2, 0.25).linearize(lwr4)
    assert speed.lower.tolist() == [0.25] and speed.A[0].tolist() == np.eye(7)[2].tolist()
    assert tq.tasks.Posture(lwr4).linearize(lwr4).box
    assert tq.tasks.Damping(lwr4, 0.1).linearize(lwr4).box
    lwr4.update(lwr4.home)


def test_a_users_task_is_the_built_in_one_of_the_same_math(lwr4: tq.Robot) -> None:
    """The user's height rows are the built-in FramePosition's z row, and solve the same."""
    lwr4.update(random_q(lwr4, 5))
    mine = Height("sensor", 0.3)
    position = lwr4.frame_placement("sensor").translation.copy()
    position[2] = 0.3
    built_in = tq.tasks.FramePosition("sensor", position)
    ours, theirs = mine.linearize(lwr4), built_in.linearize(lwr4)
    np.testing.assert_allclose(ours.A, theirs.A[2:], atol=1e-15)
    np.testing.assert_allclose(ours.lower, theirs.lower[2:], atol=1e-15)
    posture = tq.tasks.Posture(lwr4)
    qdot = tq.solve(lwr4, tq.Stack([[mine], [posture]])).qdot
    assert float((ours.A @ qdot)[0]) == pytest.approx(float(ours.lower[0]), abs=1e-9)
    lwr4.update(lwr4.home)


@pytest.mark.parametrize("name", ["lwr4", "talos"])
def test_the_benchmarks_user_tasks_give_the_built_in_rows(name: str) -> None:
    """``benchmarks/user_tasks.py`` times like against like: its twins give the same rows.

    Each user's task there (one short class on the public contract) gives its built-in
    twin's rows at random states.
    """
    path = Path(__file__).parent.parent / "benchmarks" / "user_tasks.py"
    spec = importlib.util.spec_from_file_location("user_tasks", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    robot = tq.robots.load(name)
    frame = "sensor" if name == "lwr4" else "arm_right_7_link"
    cases = bench.pairs(robot, frame)
    assert len(cases) == 6
    for seed in range(3):
        robot.update(random_q(robot, seed))
        for label, built_in, user in cases:
            assert type(user).__module__ == "user_tasks"
            bench.check_same_rows(robot, built_in, user, label)  # SystemExit if not
            assert user.linearize(robot).A.shape == built_in.linearize(robot).A.shape
