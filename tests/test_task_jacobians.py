"""Every task's Jacobian against finite differences, on every shipped robot.

The fixed-base arms (the iiwa 14 and the Panda with the assembly tool too) and the floating
bases (Talos, G1 and Go2 on a free flyer, TIAGo on a planar joint) alike: the differences
are taken on the manifold (``pin.integrate``), so the Jacobian's columns are those of
``q̇``, ``nv`` of them, not ``nq``. The tasks are built from what any model has: its most
distal frame, a frame near the root, its centre of mass, its home posture and, on a
floating base, its base. An inequality task's rows bound the rate of a quantity (a joint's
coordinate, a pair's distance, the centre of mass's distance inside an edge): their ``A`` is
checked against the differences of that quantity.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
import pytest
from _helpers import numeric_jacobian

import taskqp as tq
from taskqp.tasks.base_orientation import has_floating_base

ROBOTS = [*tq.robots.KNOWN, "iiwa14 with the tool", "panda with the tool"]


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> tq.Robot:
    name, _, tool = request.param.partition(" with the ")
    return tq.robots.load(name, tool=True) if tool else tq.robots.load(name)


def distal_frame(robot: tq.Robot) -> str:
    """The frame with the most joints between it and the world (a hand, a foot, a tool)."""
    model = robot.model
    return max(model.frames, key=lambda f: len(model.supports[f.parentJoint])).name


def root_frame(robot: tq.Robot) -> str:
    """A body frame of the first moving joint (the floating base's, on a humanoid)."""
    model = robot.model
    return next(f.name for f in model.frames if f.parentJoint == 1 and f.type == pin.BODY)


def _plane_facing(robot: tq.Robot, frame: str) -> tq.Plane:
    """A plane 10 cm below the frame's origin, tilted so that no row is trivial."""
    origin = robot.frame_placement(frame).translation
    return tq.Plane.from_point_normal(origin - [0.0, 0.0, 0.1], [0.2, -0.3, 1.0])


TASKS: dict[str, Callable[[tq.Robot], tq.tasks.Task]] = {
    "FramePose": lambda r: tq.tasks.FramePose(
        distal_frame(r), pin.SE3(pin.exp3(np.array([0.3, -0.2, 0.1])), np.array([0.4, 0.1, 0.6]))
    ),
    "FramePosition": lambda r: tq.tasks.FramePosition(distal_frame(r), [0.4, 0.1, 0.6]),
    "FrameOrientation": lambda r: tq.tasks.FrameOrientation(
        distal_frame(r), pin.exp3(np.array([0.3, -0.2, 0.1]))
    ),
    "Gaze": lambda r: tq.tasks.Gaze(
        distal_frame(r), r.frame_placement(distal_frame(r)).translation + [1.0, 0.5, 0.3]
    ),
    "PointToPlane": lambda r: tq.tasks.PointToPlane(
        distal_frame(r), [0.02, -0.01, 0.05], _plane_facing(r, distal_frame(r)), target=0.02
    ),
    "PlaneToPlane": lambda r: tq.tasks.PlaneToPlane(
        distal_frame(r),
        [[0.02, 0.01, 0.1], [-0.03, 0.02, 0.12], [0.01, -0.04, 0.09]],
        _plane_facing(r, distal_frame(r)),
        target=0.01,
    ),
    "Posture": lambda r: tq.tasks.Posture(r),
    "CenterOfMass": lambda r: tq.tasks.CenterOfMass([0.1, 0.0, 0.5]),
    "Contact": lambda r: tq.tasks.Contact(distal_frame(r), pin.SE3.Identity()),
    "Contact (point)": lambda r: tq.tasks.Contact(distal_frame(r), pin.SE3.Identity(), point=True),
    "RelativeFramePose": lambda r: tq.tasks.RelativeFramePose(
        distal_frame(r), root_frame(r), pin.SE3(np.eye(3), np.array([0.1, 0.2, 0.3]))
    ),
    "BaseOrientation": lambda r: tq.tasks.BaseOrientation(r, pin.exp3(np.array([0.3, -0.2, 0.1]))),
    "BaseOrientation (upright)": lambda r: tq.tasks.BaseOrientation(
        r, pin.exp3(np.array([0.3, -0.2, 0.1])), upright=True
    ),
}
FLOATING_BASE_ONLY = {"BaseOrientation"}  # refused by a fixed-base arm: skipped there


@pytest.mark.parametrize("kind", TASKS)
def test_every_jacobian_is_the_derivative_of_its_error(robot: tq.Robot, kind: str) -> None:
    """``J`` equals central differences of ``e`` along each velocity coordinate, to 1e-6."""
    if kind.split(" ")[0] in FLOATING_BASE_ONLY and not has_floating_base(robot):
        pytest.skip(f"{kind} needs a floating base")
    rng = np.random.default_rng(len(kind))
    for _ in range(2):
        q = robot.random_configuration(rng, margin=0.05)
        robot.update(q)
        task = TASKS[kind](robot)
        J = task.jacobian(robot)
        assert J.shape == (task.error(robot).size, robot.nv)
        np.testing.assert_allclose(J, numeric_jacobian(task, robot, q), atol=1e-6, err_msg=kind)
    robot.update(robot.home)


def joint_coordinates(robot: tq.Robot, q: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """The coordinate in ``q`` of each one-coordinate joint whose velocity is a column."""
    index = {j.idx_v: j.idx_q for j in robot.model.joints[1:] if j.nq == j.nv == 1}
    return q[[index[int(c)] for c in columns]]


def collision_distances(robot: tq.Robot, pairs: list[int]) -> np.ndarray:
    return np.array([d.distance for d in robot.collision.distances(pairs)])


def square_about_the_com(robot: tq.Robot) -> tq.tasks.SupportPolygon:
    """A 30 cm square about the centre of mass, off-centre: every edge's row is non-trivial."""
    x, y = robot.center_of_mass()[:2] + [0.05, -0.03]
    corners = [
        [x - 0.15, y - 0.15],
        [x + 0.15, y - 0.15],
        [x + 0.15, y + 0.15],
        [x - 0.15, y + 0.15],
    ]
    return tq.tasks.SupportPolygon(corners, influence=1.0)


def rated_quantities(
    robot: tq.Robot, kind: str
) -> tuple[tq.tasks.Task, Callable[[np.ndarray], np.ndarray], float]:
    """The task, the quantity its rows bound the rate of as a function of ``q``, a sign.

    The rows are ``sign · ∂(quantity)/∂q``: ``+1`` for a lower bound on the rate, ``-1``
    for the polygon, whose rows bound ``−ḋ`` from above.
    """
    q = robot.q
    if kind == "JointLimits":
        task = tq.tasks.JointLimits(robot)
        columns = np.asarray(task.linearize(robot).columns)
        return task, lambda x: joint_coordinates(robot, x, columns), 1.0
    if kind == "CollisionAvoidance":
        task = tq.tasks.CollisionAvoidance(robot, influence=0.3)
        # the pairs its rows are for, in their order, less those touching (a distance is
        # not differentiable where it reaches 0); at most 40 of them, spread over the list
        near = [k for k, d, _ in robot.collision.near_pairs(task.pairs, 0.3) if d > 1e-3]
        kept = near[:: max(1, len(near) // 40)]
        task = tq.tasks.CollisionAvoidance(
            robot, pairs=[robot.collision.pair_names[k] for k in kept], influence=0.3
        )
        robot.update(q)
        return task, lambda x: (robot.update(x), collision_distances(robot, task.pairs))[1], 1.0
    task = square_about_the_com(robot)
    return task, lambda x: (robot.update(x), task.distances(robot))[1], -1.0


INEQUALITY = ("JointLimits", "CollisionAvoidance", "SupportPolygon")


@pytest.mark.parametrize("kind", INEQUALITY)
def test_every_inequality_row_is_the_derivative_of_its_quantity(robot: tq.Robot, kind: str) -> None:
    """Each row of ``A`` equals central differences of the quantity it bounds, to 1e-6."""
    rng = np.random.default_rng(len(kind))
    checked = 0
    for _ in range(2):
        q = robot.random_configuration(rng, margin=0.05)
        robot.update(q)
        task, quantity, sign = rated_quantities(robot, kind)
        rows = task.linearize(robot)
        value = quantity(q)
        assert rows.A.shape == (value.size, robot.nv)
        # 10 µm steps for the distances: GJK's answer holds 1e-10 m of noise
        h = 1e-5 if kind == "CollisionAvoidance" else 1e-6
        columns = []
        for i in range(robot.nv):
            dq = np.zeros(robot.nv)
            dq[i] = h
            columns.append(
                (
                    quantity(pin.integrate(robot.model, q, dq))
                    - quantity(pin.integrate(robot.model, q, -dq))
                )
                / (2 * h)
            )
        robot.update(q)
        np.testing.assert_allclose(
            rows.A,
            sign * np.column_stack(columns),
            atol=2e-5 if kind == "CollisionAvoidance" else 1e-6,
            err_msg=kind,
        )
        checked += value.size
    assert checked > 0
    robot.update(robot.home)


def test_every_shipped_task_kind_is_checked_here() -> None:
    """The lists above hold every task of :mod:`taskqp.tasks` with a position quantity.

    The others are the velocity tasks: no position error (``AngularMomentum``,
    ``Damping``, ``JointVelocity``), and ``VelocityLimits``, whose rows bound ``q̇`` itself.
    """
    velocity = {"AngularMomentum", "Damping", "JointVelocity", "VelocityLimits"}
    kinds = {
        name
        for name in tq.tasks.__all__
        if isinstance(getattr(tq.tasks, name), type)
        and issubclass(getattr(tq.tasks, name), tq.tasks.Task)
        and getattr(tq.tasks, name) not in (tq.tasks.Task, tq.tasks.InequalityTask)
    }
    checked = {kind.split(" ")[0] for kind in TASKS} | set(INEQUALITY)
    assert kinds - velocity == checked
