"""PlaneToPlane: k points of a face, Jacobians, the paper's 3 + 2 + 1 and 9-distance stacks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _helpers import HQP_SOLVERS, SEEDS, closed_loop, numeric_jacobian, random_q

import taskqp as tq


def _corner(robot: tq.Robot, offsets=(0.05, 0.06, 0.09)) -> list[tq.Plane]:
    """Shelf and two walls around the part at the current pose, each `offset` from its face."""
    T = robot.frame_placement("part")
    part = robot.part
    planes = []
    for face, off in zip(("+z", "+x", "-y"), offsets, strict=True):
        n_world = -(T.rotation @ part.face_normal(face))  # the plane faces the part
        face_point = T.act(part.face_points(face, 1)[0])
        planes.append(tq.Plane.from_point_normal(face_point - off * n_world, n_world))
    return planes


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("k", [1, 2, 3])
def test_jacobian_matches_finite_differences(lwr4: tq.Robot, seed: int, k: int) -> None:
    """Each of the k rows equals finite differences of its point's distance."""
    rng = np.random.default_rng(seed)
    plane = tq.Plane(*rng.normal(size=3), rng.uniform(-1, 1))
    task = tq.tasks.PlaneToPlane("part", lwr4.part.face_points("+x", k), plane, 0.02)
    q = random_q(lwr4, seed)
    lwr4.update(q)
    J = task.jacobian(lwr4)
    assert J.shape == (k, lwr4.nv)
    np.testing.assert_allclose(J, numeric_jacobian(task, lwr4, q), atol=1e-6)


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobian_on_panda(panda: tq.Robot, seed: int) -> None:
    """The rows hold on a URDF robot too (Panda hand frame)."""
    pts = np.array([[0.02, 0.0, 0.1], [-0.02, 0.01, 0.1], [0.0, -0.02, 0.1]])
    task = tq.tasks.PlaneToPlane("panda_hand", pts, tq.Plane(0.2, 0.3, 1.0, -0.1))
    q = random_q(panda, seed)
    panda.update(q)
    np.testing.assert_allclose(task.jacobian(panda), numeric_jacobian(task, panda, q), atol=1e-6)


@pytest.mark.parametrize("solver", HQP_SOLVERS)
def test_paper_stack_places_the_part(lwr4: tq.Robot, solver: str) -> None:
    """3 + 2 + 1 distances in strict priority bring the part to 1, 2 and 7 cm (paper §4)."""
    lwr4.update(lwr4.home)
    shelf, wall1, wall2 = _corner(lwr4)
    part = lwr4.part
    tasks = [
        tq.tasks.PlaneToPlane("part", part.face_points("+z", 3), shelf, 0.01, gain=5.0),
        tq.tasks.PlaneToPlane("part", part.face_points("+x", 2), wall1, 0.02, gain=5.0),
        tq.tasks.PlaneToPlane("part", part.face_points("-y", 1), wall2, 0.07, gain=5.0),
    ]
    limits = [tq.tasks.JointLimits(lwr4), tq.tasks.VelocityLimits(lwr4)]
    stack = tq.Stack([limits, *[[t] for t in tasks]])
    closed_loop(lwr4, stack, steps=200, dt=0.01, scheme="hqp", solver=solver)
    for task in tasks:
        np.testing.assert_allclose(task.error(lwr4), 0.0, atol=1e-5)
    # the part's faces end up parallel to the planes: rotation fully constrained
    R = lwr4.frame_placement("part").rotation
    assert R[:, 2] @ shelf.normal == pytest.approx(-1.0, abs=1e-6)


@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_nine_redundant_distances_converge(lwr4: tq.Robot, scheme: str) -> None:
    """3 + 3 + 3 distances (paper Fig. 3c) are redundant and still converge, in one level too."""
    lwr4.update(lwr4.home)
    planes = _corner(lwr4)
    faces = ("+z", "+x", "-y")
    targets = (0.01, 0.02, 0.07)
    tasks = [
        tq.tasks.PlaneToPlane("part", lwr4.part.face_points(f, 3), p, d, gain=5.0)
        for f, p, d in zip(faces, planes, targets, strict=True)
    ]
    for stack in (tq.Stack([[t] for t in tasks]), tq.Stack([tasks])):
        lwr4.update(lwr4.home)
        result = closed_loop(lwr4, stack, steps=200, dt=0.01, scheme=scheme)
        assert np.all(np.isfinite(result.qdot))
        for task in tasks:
            np.testing.assert_allclose(task.error(lwr4), 0.0, atol=1e-5)


def test_points_are_validated() -> None:
    """K outside {1, 2, 3}, repeated or collinear points are refused with InvalidInput."""
    plane = tq.Plane(0, 0, 1, 0)
    with pytest.raises(tq.InvalidInput, match="1, 2 or 3"):
        tq.tasks.PlaneToPlane("part", np.zeros((4, 3)), plane)
    with pytest.raises(tq.InvalidInput, match="distinct"):
        tq.tasks.PlaneToPlane("part", np.zeros((2, 3)), plane)
    with pytest.raises(tq.InvalidInput, match="collinear"):
        tq.tasks.PlaneToPlane("part", [[0, 0, 0], [1, 0, 0], [2, 0, 0]], plane)
    with pytest.raises(tq.InvalidShape):
        tq.tasks.PlaneToPlane("part", np.zeros((3, 2)), plane)


def test_error_is_zero_at_target(lwr4: tq.Robot) -> None:
    """Placing the plane exactly d* beyond the face gives zero error on every point."""
    lwr4.update(random_q(lwr4, 2))
    T = lwr4.frame_placement("part")
    outward = T.rotation @ lwr4.part.face_normal("+z")
    face = T.act(lwr4.part.face_points("+z", 1)[0])
    plane = tq.Plane.from_point_normal(face + 0.03 * outward, -outward)
    task = tq.tasks.PlaneToPlane("part", lwr4.part.face_points("+z", 3), plane, 0.03)
    np.testing.assert_allclose(task.error(lwr4), 0.0, atol=1e-12)


def test_points_set_later_are_checked_and_used(lwr4: tq.Robot) -> None:
    """``points`` set after construction go through the same checks and drive the rows."""
    lwr4.update(random_q(lwr4, 2))
    plane = tq.Plane(0.0, 0.0, 1.0, -0.1)
    task = tq.tasks.PlaneToPlane("part", [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]], plane)
    task.points = [[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.02, 0.0]]
    assert task.linearize(lwr4).A.shape == (3, lwr4.nv)
    world = [lwr4.frame_placement("part").act(m) for m in task.points]
    np.testing.assert_allclose(task.distance(lwr4), [p[2] - 0.1 for p in world], atol=1e-14)
    with pytest.raises(tq.InvalidInput, match="non-collinear"):
        task.points = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.02, 0.0, 0.0]]
    single = tq.tasks.PointToPlane("part", [0.0, 0.0, 0.0], plane)
    with pytest.raises(tq.InvalidInput, match="one point"):
        single.points = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]]
    assert task.points.shape == (3, 3) and single.points.shape == (1, 3)


FACE_POINTS = np.array([[0.02, 0.01, 0.1], [-0.03, 0.02, 0.12], [0.01, -0.04, 0.09]])


@pytest.mark.parametrize("seed", SEEDS[:5])
def test_plane_rows_are_the_interaction_matrix_times_the_frame_jacobian(
    lwr4: tq.Robot, seed: int
) -> None:
    """δ = n·M + d in the world and ∂δ/∂q = L · J_F, with L from numpy (k = 1, 2, 3)."""
    rng = np.random.default_rng(seed)
    lwr4.update(random_q(lwr4, seed))
    plane = tq.Plane(*rng.normal(size=3), rng.uniform(-0.5, 0.5))
    J = lwr4.frame_jacobian("sensor", pin.ReferenceFrame.LOCAL)
    for k in (1, 2, 3):
        task = tq.tasks.PlaneToPlane("sensor", FACE_POINTS[:k], plane, target=0.01)
        world = np.array([lwr4.frame_placement("sensor").act(m) for m in FACE_POINTS[:k]])
        np.testing.assert_allclose(
            task.distance(lwr4), world @ plane.normal + plane.offset, atol=1e-14
        )
        np.testing.assert_allclose(
            task.jacobian(lwr4), task.interaction_matrix(lwr4) @ J, atol=1e-14
        )
