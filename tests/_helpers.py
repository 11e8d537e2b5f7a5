"""Helpers shared by the tests: random configurations, finite differences, closed loops."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import taskqp as tq

SEEDS = list(range(10))
HQP_SOLVERS = tq.available_solvers("hqp")
QP_SOLVERS = [s for s in HQP_SOLVERS if s != tq.schemes.NATIVE]


def random_q(robot: tq.Robot, seed: int, margin: float = 0.2) -> np.ndarray:
    return robot.random_configuration(np.random.default_rng(seed), margin=margin)


def numeric_jacobian(task: tq.tasks.Task, robot: tq.Robot, q: np.ndarray, h: float = 1e-6):
    """Central finite differences of ``task.error`` around ``q`` (revolute joints)."""
    cols = []
    for i in range(robot.nv):
        dq = np.zeros(robot.nv)
        dq[i] = h
        robot.update(pin.integrate(robot.model, q, dq))
        e_plus = task.error(robot)
        robot.update(pin.integrate(robot.model, q, -dq))
        e_minus = task.error(robot)
        cols.append((e_plus - e_minus) / (2 * h))
    robot.update(q)
    return np.column_stack(cols)


def closed_loop(robot: tq.Robot, stack: tq.Stack, steps: int, dt: float, **solve_kwargs):
    """Integrate ``q̇`` from ``tq.solve`` for ``steps`` steps; returns the final result."""
    result = None
    for _ in range(steps):
        result = tq.solve(robot, stack, **solve_kwargs)
        robot.update(robot.integrate(result.qdot, dt))
    return result


class RowsTask(tq.tasks.InequalityTask):
    """A task with fixed rows ``lower ≤ A q̇ ≤ upper``: random stacks for the scheme tests."""

    def __init__(self, A, lower, upper, name: str = "rows"):
        super().__init__(1.0, 1.0, name)
        self.A = np.atleast_2d(np.asarray(A, float))
        self.lower = np.asarray(lower, float)
        self.upper = np.asarray(upper, float)
        self.inequality = bool(np.any(self.lower != self.upper))  # type: ignore[misc]

    def linearize(self, robot: tq.Robot) -> tq.tasks.Rows:
        return tq.tasks.Rows(
            self.A.copy(), self.lower.copy(), self.upper.copy(), np.ones(self.A.shape[0])
        )


def equality(A, b, name: str = "eq") -> RowsTask:
    """Rows ``A q̇ = b``."""
    return RowsTask(A, b, b, name)
