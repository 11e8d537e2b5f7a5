"""Helpers shared by the tests: random configurations, finite differences, closed loops."""

from __future__ import annotations

import functools

import coal
import numpy as np
import pinocchio as pin
from _reference import Level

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

    def __init__(self, A, lower, upper, name: str = "rows", weights=None):
        super().__init__(1.0, 1.0, name)
        self.A = np.atleast_2d(np.asarray(A, float))
        self.lower = np.asarray(lower, float)
        self.upper = np.asarray(upper, float)
        self.weights = np.ones(self.A.shape[0]) if weights is None else np.asarray(weights, float)
        self.inequality = bool(np.any(self.lower != self.upper))  # type: ignore[misc]

    def linearize(self, robot: tq.Robot) -> tq.tasks.Rows:
        return tq.tasks.Rows(
            self.A.copy(), self.lower.copy(), self.upper.copy(), self.weights.copy()
        )


def equality(A, b, name: str = "eq", weights=None) -> RowsTask:
    """Rows ``A q̇ = b`` (weights 1 unless given)."""
    return RowsTask(A, b, b, name, weights)


def random_stack(seed: int, harsh: bool = False, nv: int = 7) -> list[Level]:
    """A random stack of 2–5 levels: feasible, infeasible and near-singular ones.

    Rows have unit norm times ``10^U(-0.5, 0.5)``, targets up to 10, nearly parallel rows
    1e-2 apart. ``harsh``: norms from 1e-3 to 1e3, targets up to 1e3, rows 1e-6 apart, where
    the lexicographic optimum itself is ill-conditioned (a change of 1e-9 in a level's
    residual can move the next level's by 1e2), so that only the properties that do not
    depend on it are asked (finite q̇, hard rows, statuses, truncation).
    """
    rng = np.random.default_rng(seed)
    spread, reach, near = (3.0, 3.0, 1e-6) if harsh else (0.5, 1.0, 1e-2)
    levels = []
    for _k in range(int(rng.integers(2, 6))):
        m = int(rng.integers(1, 6))
        A = rng.normal(size=(m, nv))
        A /= np.linalg.norm(A, axis=1, keepdims=True)
        if m > 1 and rng.random() < 0.3:  # nearly parallel rows: a near-singular level
            A[1] = A[0] + near * rng.normal(size=nv)
        if rng.random() < 0.3:
            A *= 10.0 ** rng.uniform(-spread, spread, size=(m, 1))
        scale = 10.0 ** rng.uniform(0, reach) if rng.random() < 0.2 else 1.0  # aggressive
        centre = scale * rng.normal(size=m)
        kind = rng.integers(0, 4, size=m)  # equality, lower bound, upper bound, box
        half = rng.uniform(0.05, 1.0, size=m)
        lower = np.where(kind == 0, centre, np.where(kind == 2, -np.inf, centre - half))
        upper = np.where(kind == 0, centre, np.where(kind == 1, np.inf, centre + half))
        levels.append(Level(A, lower, upper))
    return levels


def as_stack(levels: list[Level]) -> tq.Stack:
    """The levels as a stack, one :class:`RowsTask` each."""
    return tq.Stack([[RowsTask(lv.A, lv.lower, lv.upper, f"L{k}")] for k, lv in enumerate(levels)])


def reach_past_the_part(robot: tq.Robot, prefix: str) -> dict[str, float]:
    """How far the hulls of the geometries named ``prefix…`` reach past the part's faces [m].

    At the robot's configuration, per face that meets a plane (``"+z"`` the shelf, ``"+x"``
    wall 1, ``"-y"`` wall 2): the largest coordinate of a vertex (of a hull, or a box's
    corner) along the face's normal, in the part's frame, less the part's half size (< 0:
    short of the face).
    """
    part = robot.part
    assert part is not None
    placement = robot.frame_placement(part.frame)
    geometry = robot.collision.model
    data = pin.GeometryData(geometry)
    pin.updateGeometryPlacements(robot.model, robot.data, geometry, data)
    axes = {"+z": (2, 1.0), "+x": (0, 1.0), "-y": (1, -1.0)}
    out = dict.fromkeys(axes, -np.inf)
    for k, obj in enumerate(geometry.geometryObjects):
        if not obj.name.startswith(prefix):
            continue
        shape = obj.geometry
        in_part = placement.actInv(data.oMg[k])
        if isinstance(shape, coal.Sphere):  # its extreme points along the part's axes
            axes_both = np.vstack([np.eye(3), -np.eye(3)])
            points = in_part.translation + shape.radius * axes_both
        else:
            if isinstance(shape, coal.Box):  # its eight corners
                signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * 3)).reshape(3, -1).T
                vertices = signs * shape.halfSide
            else:  # a hull's vertices
                vertices = np.asarray(shape.points())
            points = vertices @ in_part.rotation.T + in_part.translation
        for face, (axis, sign) in axes.items():
            reach = float((sign * points[:, axis]).max()) - part.half[axis]
            out[face] = max(out[face], reach)
    return out


@functools.cache
def whole_body_robot(scenario: str, name: str) -> tq.Robot:
    """The robot of a whole-body run, as its profile loads it, loaded once.

    For verdicts only (they read its limits): no run uses it.
    """
    return tq.sims.whole_body_robot(scenario, name).load()


def verdict_of(result) -> tq.sims.verdict.Verdict:
    """The verdict of a whole-body run (:func:`taskqp.sims.verdict.evaluate`)."""
    from taskqp.sims.verdict import evaluate

    return evaluate(result, whole_body_robot(result.scenario, result.robot))


def assert_passes(result) -> None:
    """A whole-body run's verdict passes; its lines are the message if not."""
    outcome = verdict_of(result)
    assert outcome.passed, outcome.text()


def assert_camera_run_placed_the_part(result) -> None:
    """A whole-body run on its head camera's planes placed the part, measured and believed.

    181 depth frames, no plane lost at the end, each sub-task within 1 mm of its target
    (true distances), and what the controller believed at the end within 0.5 mm of them;
    its verdict passes, the true clearances included.
    """
    assert_passes(result)
    assert result.sensing is not None and result.sensing.frames == 181
    assert result.sensing.lost_at_end() == []
    for name, error in result.largest_final_errors().items():
        assert error < 1e-3, name
        believed = result.sensing.measured[name][-1]
        np.testing.assert_allclose(believed, result.distances[name][-1], atol=5e-4)
