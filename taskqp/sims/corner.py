"""The paper's structure: a room corner of three orthogonal planes (a shelf and two walls).

The controller believes the corner is at its nominal pose; the true corner differs by a
calibration error (translation up to 10 cm, rotation up to ±10° in the paper, §4). Targets
are defined in the believed frame; only a sensor, or here the kinematic loop, sees the truth.
The planes are faces of three boxes (:class:`Structure`), of one size wherever the corner
stands.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import check_positive
from ..exceptions import InvalidInput
from ..geometry.plane import Plane

# Believed corner: the shelf top at z = 0.30 m, wall 1 at x = 0.65 m, wall 2 at y = 0.30 m, in
# front of and to the left of the arm's base, the same for every arm of the scenarios (each of
# taskqp.robots.TOOL_ARMS reaches it from its home); normals point back toward the robot (free
# side).
NOMINAL_CORNER = pin.SE3(np.eye(3), np.array([0.65, 0.30, 0.30]))
# Plane normals in the corner frame: shelf up, wall 1 toward −x, wall 2 toward −y.
CORNER_NORMALS = {
    "shelf": np.array([0.0, 0.0, 1.0]),
    "wall1": np.array([-1.0, 0.0, 0.0]),
    "wall2": np.array([0.0, -1.0, 0.0]),
}
# The part face that mates with each plane, and how many distances each sub-task uses
# (paper Fig. 3b: 3 + 2 + 1) and its target [m] (paper §4: 1, 2 and 7 cm).
MATES = {"shelf": ("+z", 3, 0.01), "wall1": ("+x", 2, 0.02), "wall2": ("-y", 1, 0.07)}


@dataclass(frozen=True)
class Structure:
    """The sizes of the shelf and the two walls whose faces are the corner's planes [m].

    In the corner frame the free region is ``x < 0, y < 0, z > 0``: the shelf's top is the
    plane ``z = 0``, wall 1 the plane ``x = 0``, wall 2 the plane ``y = 0``. The shelf
    reaches ``depth`` from wall 1 and ``width`` from wall 2; the walls rise ``height`` above
    it; each is ``thickness`` thick. The defaults are the arms' scenarios' structure.

    Raises:
        InvalidParameter: A size is not a finite number > 0.
    """

    thickness: float = 0.03
    depth: float = 0.35
    width: float = 0.5
    height: float = 0.5

    def __post_init__(self) -> None:
        for name in ("thickness", "depth", "width", "height"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name), unit="m"))

    def boxes(self) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """Centre and half sizes of the shelf and the two walls, in the corner frame [m].

        Computed once per size (read-only arrays).
        """
        return _boxes(self)


@functools.cache
def _boxes(structure: Structure) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """:meth:`Structure.boxes`."""
    t, D, W, H = structure.thickness, structure.depth, structure.width, structure.height
    boxes = {
        "shelf": (
            np.array([-(D - t) / 2, -(W - t) / 2, -t / 2]),
            np.array([(D + t) / 2, (W + t) / 2, t / 2]),
        ),
        "wall1": (
            np.array([t / 2, -(W - t) / 2, (H - t) / 2]),
            np.array([t / 2, (W + t) / 2, (H + t) / 2]),
        ),
        "wall2": (
            np.array([-D / 2, t / 2, (H - t) / 2]),
            np.array([D / 2, t / 2, (H + t) / 2]),
        ),
    }
    for centre, half in boxes.values():
        centre.setflags(write=False)
        half.setflags(write=False)
    return boxes


@dataclass(frozen=True)
class Corner:
    """The corner's believed and true placements, its three planes and its boxes' sizes."""

    believed: pin.SE3
    true: pin.SE3
    structure: Structure = field(default_factory=Structure)

    def planes(self, which: str = "true") -> dict[str, Plane]:
        """The three planes (world frame) of the believed or the true corner."""
        T = self.true if which == "true" else self.believed
        out = {}
        for name, normal in CORNER_NORMALS.items():
            out[name] = Plane.from_point_normal(T.translation, T.rotation @ normal)
        return out

    @property
    def error(self) -> tuple[float, float]:
        """Calibration error: translation [m] and rotation [deg] of true w.r.t. believed."""
        delta = self.believed.actInv(self.true)
        angle = float(np.linalg.norm(pin.log3(delta.rotation)))
        return float(np.linalg.norm(delta.translation)), float(np.degrees(angle))


def calibration_error(translation: float, rotation_deg: float, seed: int | None = 0) -> pin.SE3:
    """A rigid error of exactly ``translation`` [m] and ``rotation_deg`` [deg], random axes.

    The rotation is about the corner point; ``seed`` draws the directions.
    """
    t = check_positive("calib_trans", translation, allow_zero=True)
    r = check_positive("calib_rot", rotation_deg, allow_zero=True)
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return pin.SE3(pin.exp3(np.radians(r) * axis), t * direction)


def make_corner(
    translation: float = 0.10, rotation_deg: float = 10.0, seed: int | None = 0
) -> Corner:
    """The nominal corner and a true corner offset from it by a calibration error."""
    return Corner(
        NOMINAL_CORNER, NOMINAL_CORNER * calibration_error(translation, rotation_deg, seed)
    )


def part_target(corner_frame: pin.SE3, half: NDArray[np.float64], standoff: float = 0.0) -> pin.SE3:
    """Placement of the part frame that puts its faces at 1, 2 and 7 cm of the corner planes.

    The part's +z face faces the shelf, +x wall 1, −y wall 2 (flange pointing down).
    ``standoff`` [m] is added to every distance (an approach pose that stays clear of a
    structure whose true pose is off by up to that much).
    """
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    d_shelf, d_wall1, d_wall2 = (MATES[k][2] + standoff for k in ("shelf", "wall1", "wall2"))
    centre = np.array(
        [-(d_wall1 + half[0]), -(d_wall2 + half[1]), d_shelf + half[2]]
    )  # in the corner frame: inside the free region
    return corner_frame * pin.SE3(rotation, centre)


def corner_from_planes(shelf: Plane, wall1: Plane, wall2: Plane) -> pin.SE3:
    """The corner frame of three measured planes.

    The origin is at their intersection, z is the shelf normal exactly (so the shelf box's
    top is the measured shelf), and x points toward wall 1.

    Raises:
        InvalidInput: The planes do not meet in one point (their normals' triple product
            is under 1e-9; the tracker's planes are near the believed, orthogonal ones).
    """
    a, b, c = shelf.normal.tolist(), wall1.normal.tolist(), wall2.normal.tolist()
    bc, ca, ab = _cross(b, c), _cross(c, a), _cross(a, b)
    det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2]  # a · (b × c)
    if abs(det) < 1e-9:
        raise InvalidInput("planes: expected three planes that meet in one point")
    # Cramer's rule for n_i · o = −d_i
    d1, d2, d3 = -shelf.offset / det, -wall1.offset / det, -wall2.offset / det
    origin = [d1 * bc[k] + d2 * ca[k] + d3 * ab[k] for k in range(3)]
    z = a
    along = b[0] * z[0] + b[1] * z[1] + b[2] * z[2]
    x = [along * z[k] - b[k] for k in range(3)]  # −n₁ without its part along z
    norm = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    x = [v / norm for v in x]
    y = _cross(z, x)
    return pin.SE3(np.array((x, y, z)).T, np.array(origin))


def _cross(u: list[float], v: list[float]) -> list[float]:
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
