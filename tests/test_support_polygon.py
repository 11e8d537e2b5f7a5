"""SupportPolygon: the centre of mass kept over the feet, its rows, the hull, bad polygons."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.tasks.support_polygon import convex_hull

# a rectangle of 20 × 12 cm about each sole frame's origin (assumed, not Talos's datasheet)
SOLE = [[0.10, 0.06, 0.0], [0.10, -0.06, 0.0], [-0.10, -0.06, 0.0], [-0.10, 0.06, 0.0]]
FEET = ["left_sole_link", "right_sole_link"]


def test_the_hull_of_two_feet(talos: tq.Robot) -> None:
    """At half sitting the polygon is the 4 outer corners of the two soles, counter-clockwise."""
    talos.update(talos.home)
    polygon = tq.tasks.SupportPolygon.of_contacts(talos, FEET, SOLE)
    corners = [talos.frame_placement(f).act(np.array(c))[:2] for f in FEET for c in SOLE]
    v = polygon.vertices
    assert v.shape == (4, 2)
    edges = np.roll(v, -1, axis=0) - v
    for corner in corners:  # every corner on the left of every edge, or on it
        to = corner - v
        assert np.all(edges[:, 0] * to[:, 1] - edges[:, 1] * to[:, 0] >= -1e-12)
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    width = np.ptp([c[1] for c in corners])
    assert area == pytest.approx(0.20 * width, rel=1e-6)  # the feet side by side


def test_convex_hull_drops_inner_and_collinear_points() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    extra = np.array([[0.5, 0.5], [0.5, 0.0], [1.0, 0.5]])
    hull = convex_hull(np.vstack([extra, square[::-1]]))
    assert {tuple(p) for p in hull} == {tuple(p) for p in square}
    assert len(hull) == 4


def test_rows_match_finite_differences_of_the_edge_distances(talos: tq.Robot) -> None:
    """−A v ≈ (d(q ⊕ εv) − d(q)) / ε for every edge, on the free flyer."""
    talos.update(talos.home)
    polygon = tq.tasks.SupportPolygon.of_contacts(talos, FEET, SOLE)
    rng = np.random.default_rng(0)
    eps = 1e-7
    for _ in range(5):
        q = talos.random_configuration(rng)
        v = rng.normal(size=talos.nv)
        talos.update(q)
        A, d0 = polygon.linearize(talos).A, polygon.distances(talos)
        talos.update(pin.integrate(talos.model, q, eps * v))
        np.testing.assert_allclose(-A @ v, (polygon.distances(talos) - d0) / eps, atol=1e-5)


def test_bounds_are_the_damper_inside_the_influence() -> None:
    """A unit square, the centre of mass 2 cm inside the +x edge: that edge's bound only."""
    robot = tq.robots.load("lwr4")
    robot.update(robot.home)
    c = robot.center_of_mass()[:2]
    square = c + np.array([[-0.5, -0.5], [0.02, -0.5], [0.02, 0.5], [-0.5, 0.5]])
    polygon = tq.tasks.SupportPolygon(square, gain=0.1, influence=0.03, safety_distance=0.01)
    rows = polygon.linearize(robot)
    d = polygon.distances(robot)
    near = np.flatnonzero(d < 0.03)
    assert near.tolist() == [1]  # the +x edge, second of the counter-clockwise corners
    assert rows.upper[1] == pytest.approx(0.1 * (0.02 - 0.01) / (0.03 - 0.01))
    assert np.all(np.isposinf(np.delete(rows.upper, 1)))
    assert np.all(np.isneginf(rows.lower))


@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_the_centre_of_mass_stays_over_the_feet(talos: tq.Robot, scheme: str) -> None:
    """Asked 30 cm forward below the feet and the polygon: it stops 1 cm inside the front edge."""
    talos.update(talos.home)
    feet = [tq.tasks.Contact.here(talos, f) for f in FEET]
    polygon = tq.tasks.SupportPolygon.of_contacts(talos, FEET, SOLE, safety_distance=0.01)
    com = tq.tasks.CenterOfMass(talos.center_of_mass() + np.array([0.3, 0.0, 0.0]), gain=2.0)
    stack = tq.Stack([[*feet, polygon], [com], [tq.tasks.Posture(talos, talos.home)]])
    smallest = np.inf
    for _ in range(400):
        talos.update(talos.integrate(tq.solve(talos, stack, scheme=scheme).qdot, 0.01))
        smallest = min(smallest, float(polygon.distances(talos).min()))
    assert smallest >= 0.01 - 1e-4  # never closer than the safety distance to an edge
    assert polygon.distances(talos).min() == pytest.approx(0.01, abs=1e-3)  # it got there
    for foot in feet:
        assert np.abs(foot.error(talos)).max() < 1e-4


@pytest.mark.parametrize(
    ("vertices", "error", "message"),
    [
        ([[0.0, 0.0], [1.0, 0.0]], tq.InvalidShape, "vertices: expected shape"),
        ([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]], tq.InvalidInput, "counter-clockwise"),
        ([[0, 0], [2, 0], [1, 0.1], [2, 2], [0, 2]], tq.InvalidInput, "convex polygon"),
        ([[0.0, 0.0], [1.0, 0.0], [np.nan, 1.0]], tq.NonFiniteValue, "vertices"),
        ("abc", tq.InvalidType, "vertices: expected real numbers"),
    ],
)
def test_bad_polygons_are_named(vertices: object, error: type[Exception], message: str) -> None:
    with pytest.raises(error, match=message):
        tq.tasks.SupportPolygon(vertices)  # type: ignore[arg-type]


def test_of_contacts_refuses_one_name_for_its_frames(talos: tq.Robot) -> None:
    """One frame name where a list is expected is refused, not read letter by letter."""
    with pytest.raises(tq.InvalidType, match=r"frames: expected a sequence of frame names"):
        tq.tasks.SupportPolygon.of_contacts(talos, FEET[0], SOLE)
    polygon = tq.tasks.SupportPolygon.of_contacts(talos, [FEET[0]], SOLE)
    assert polygon.distances(talos).size == len(SOLE)  # one sole's rectangle: its 4 edges
