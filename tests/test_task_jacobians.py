"""Every equality task's Jacobian against finite differences, on every shipped robot.

The fixed-base arms and the floating bases (Talos, G1 and Go2 on a free flyer, TIAGo on a
planar joint) alike: the differences are taken on the manifold (``pin.integrate``), so the
Jacobian's columns are those of ``q̇``, ``nv`` of them, not ``nq``. The tasks are built
from what any model has: its most distal frame, a frame near the root, its centre of mass,
its home posture and, on a floating base, its base.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
import pytest
from _helpers import numeric_jacobian

import taskqp as tq
from taskqp.tasks.base_orientation import has_floating_base

ROBOTS = tq.robots.KNOWN


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> tq.Robot:
    return tq.robots.load(request.param)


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


def test_every_shipped_task_kind_is_checked_here() -> None:
    """The list above holds every equality task with a position error of :mod:`taskqp.tasks`.

    The velocity tasks (no position error: ``AngularMomentum``, ``Damping``,
    ``JointVelocity``) and the inequality tasks (their rows have tests of their own) are
    the others.
    """
    velocity = {"AngularMomentum", "Damping", "JointVelocity"}
    equality = {
        name
        for name in tq.tasks.__all__
        if isinstance(getattr(tq.tasks, name), type)
        and issubclass(getattr(tq.tasks, name), tq.tasks.Task)
        and not getattr(tq.tasks, name).inequality
        and getattr(tq.tasks, name) is not tq.tasks.Task
    }
    assert equality - velocity == {kind.split(" ")[0] for kind in TASKS}
