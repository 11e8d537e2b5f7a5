"""The scenarios' structure as the robot's obstacles, and the clearances a run keeps from it.

The shelf and walls are boxes of the robot's collision scene (:func:`add_structure`), placed
at the believed corner and moved to the measured one when the sensor sees it
(:func:`move_structure`). The collision tasks keep the robot, its tool and the held part
clear of them and of the robot itself (:func:`structure_avoidance`, :func:`self_avoidance`).
The approach pose is checked against the true structure (:func:`check_approach`), and after
a run the true clearance of each pair category is computed from its trajectory
(:func:`true_clearance`), on a twin robot that holds the true structure
(:func:`with_structure`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..exceptions import TaskQPError
from ..robot import Robot
from ..robots.build import assembly_arm
from ..tasks import CollisionAvoidance
from .corner import Corner, Structure

CLEARANCE_RANGE = 0.1
"""Clearances are resolved up to this distance [m]; a larger one is recorded as this value."""

STRUCTURE_SAFETY_DISTANCE = 0.003
"""Safety distance of the robot, its tool and the held part from the structure [m].

Below the part's nearest target (1 cm), so that the damper never pushes the part back from
a plane it approaches. The sensor loop avoids the structure where it measures it, and the
margin covers part of that measurement's error.
"""

SELF_SAFETY_DISTANCE = 0.001
"""Safety distance of the robot and its tool from themselves [m].

Smaller than :data:`STRUCTURE_SAFETY_DISTANCE`: the robot's own geometry is known exactly (it moves
with the kinematics the controller uses), where the structure's is measured. At 3 mm the
target of seed 1 (10 cm / 10°) leaves no elbow swing in which the sensor box clears the
link-5 capsule (1.3 mm at best, ``tests/test_scenario_collision.py``), and the part stops
short of wall 2.
"""


PREFIX = "structure_"
"""The name prefix of the structure's boxes among a robot's obstacles."""


def has_structure(robot: Robot) -> bool:
    """Whether :func:`add_structure` has put the structure among the robot's obstacles."""
    return any(name.startswith(PREFIX) for name in robot.collision.obstacles)


def _structure_placements(
    corner_frame: pin.SE3, structure: Structure
) -> list[tuple[str, pin.SE3, NDArray[np.float64]]]:
    """``(geometry name, placement in the world, half sizes)`` of each structure box."""
    R, p = corner_frame.rotation, corner_frame.translation
    return [
        (f"{PREFIX}{name}", pin.SE3(R, p + R.dot(centre)), half)
        for name, (centre, half) in structure.boxes().items()
    ]


def add_structure(robot: Robot, corner_frame: pin.SE3, structure: Structure) -> list[str]:
    """Add the shelf and wall boxes at ``corner_frame`` as the robot's obstacles; their names."""
    names = []
    for name, placement, half in _structure_placements(corner_frame, structure):
        robot.collision.add_box(name, 2 * half, placement)
        names.append(name)
    return names


def move_structure(robot: Robot, corner_frame: pin.SE3, structure: Structure) -> None:
    """Move the structure boxes :func:`add_structure` added to ``corner_frame``."""
    for name, placement, _half in _structure_placements(corner_frame, structure):
        robot.collision.move_obstacle(name, placement)


def structure_avoidance(robot: Robot) -> CollisionAvoidance:
    """The scenarios' collision task against the structure, :data:`STRUCTURE_SAFETY_DISTANCE` clear.

    It pairs the robot, its tool and the held part with the structure's boxes, which must
    be added first.
    """
    return CollisionAvoidance(
        robot,
        pairs="environment",
        influence=0.02,
        safety_distance=STRUCTURE_SAFETY_DISTANCE,
        gain=0.3,
    )


def self_avoidance(
    robot: Robot, pairs: str | Sequence[tuple[str, str]] = "self"
) -> CollisionAvoidance:
    """The scenarios' collision task of the robot against itself, ``SELF_SAFETY_DISTANCE`` clear.

    Named ``"self"``. The pairs of adjacent links and those closer than
    :data:`~taskqp.collision.SAFETY_DISTANCE` at home are not in the robot's list;
    ``pairs`` may name a subset of the others (those another task keeps further apart
    left out).
    """
    return CollisionAvoidance(
        robot,
        pairs=pairs,
        influence=0.02,
        safety_distance=SELF_SAFETY_DISTANCE,
        gain=0.3,
        name="self",
    )


def pair_categories(robot: Robot) -> dict[str, list[int]]:
    """The robot's collision pairs by category, as indices into its pair list.

    ``"self"``: two geometries of the robot (with its tool and part); ``"links_structure"``:
    a link, the gripper or the sensor with a ``structure_*`` obstacle; ``"part_structure"``:
    the held part (geometries named after its frame) with one. Pairs with other obstacles
    (occluders the robot is given) are in no category.
    """
    part = robot.part.frame if robot.part is not None else assembly_arm(robot)[1].frame
    own = set(robot.collision.geometry_names)
    out: dict[str, list[int]] = {"self": [], "links_structure": [], "part_structure": []}
    for k, (first, second) in enumerate(robot.collision.pair_names):
        if first in own and second in own:
            out["self"].append(k)
            continue
        mine, other = (first, second) if first in own else (second, first)
        if other.startswith(PREFIX):
            held = mine.startswith(f"{part}_")
            out["part_structure" if held else "links_structure"].append(k)
    return out


def with_structure(robot: Robot, corner_frame: pin.SE3, structure: Structure) -> Robot:
    """A second robot of the same model and geometry, with ``structure`` at ``corner_frame``.

    It has the robot's own geometries and self pairs (the pairs filtered out of the robot's
    list stay out) and none of its obstacles; the structure boxes are paired with every
    moving geometry. The robot itself is not changed.
    """
    source = robot.collision.model
    geometry = pin.GeometryModel()
    ids = {}
    for name in robot.collision.geometry_names:
        ids[name] = geometry.addGeometryObject(
            source.geometryObjects[source.getGeometryId(name)].copy()
        )
    for first, second in robot.collision.pair_names:
        if first in ids and second in ids:
            geometry.addCollisionPair(pin.CollisionPair(ids[first], ids[second]))
    twin = Robot(
        robot.model,
        geometry,
        name=robot.name,
        home=robot.home,
        self_collision=False,
        description=robot.description,
        part=robot.part,
    )
    add_structure(twin, corner_frame, structure)
    return twin


def true_clearance(robot: Robot, q: NDArray[np.float64], corner: Corner) -> dict[str, NDArray]:
    """Per pair category (:func:`pair_categories`), the smallest true clearance at each step.

    Computed from the logged configurations ``q`` ``(N, nq)`` against the TRUE structure
    (not the one the controller measured), after the run: ``(N,)`` signed distances [m],
    negative where two geometries penetrate, capped at :data:`CLEARANCE_RANGE`.
    """
    return closest_pairs(robot, q, corner)[0]


def closest_pairs(
    robot: Robot, q: NDArray[np.float64], corner: Corner
) -> tuple[dict[str, NDArray[np.float64]], dict[str, tuple[str, str]]]:
    """:func:`true_clearance`, and per category the pair closest over the whole run.

    A category none of whose pairs came within :data:`CLEARANCE_RANGE` names no pair.
    """
    truth = with_structure(robot, corner.true, corner.structure)
    categories = pair_categories(truth)
    of_pair = {k: name for name, pairs in categories.items() for k in pairs}
    out = {name: np.full(len(q), CLEARANCE_RANGE) for name in categories}
    closest: dict[str, tuple[float, tuple[str, str]]] = {}
    for i, qi in enumerate(q):
        truth.update(qi)
        for d in truth.collision.distances(max_distance=CLEARANCE_RANGE):
            category = of_pair.get(d.pair)
            if category is None:  # a pair of no category (an occluder's)
                continue
            values = out[category]
            values[i] = min(values[i], d.distance)
            if d.distance < closest.get(category, (np.inf, ("", "")))[0]:
                closest[category] = (d.distance, d.names)
    return out, {name: names for name, (_d, names) in closest.items()}


class ApproachInCollision(TaskQPError):
    """The approach pose puts two geometries in contact: the run does not start.

    Attributes:
        names: The two geometry names.
        distance: Their signed distance [m] (< 0: penetration).
    """

    def __init__(self, names: tuple[str, str], distance: float):
        self.names = names
        self.distance = distance
        super().__init__(
            f"approach pose in collision: {names[0]} and {names[1]} at "
            f"{distance * 1e3:.1f} mm (the calibration error exceeds the standoff, or the "
            "arm folds onto itself); refusing to start"
        )


def check_approach(robot: Robot, corner: Corner, clearance: float = 0.0) -> None:
    """Refuse an approach pose closer than ``clearance`` [m] to itself or the true structure.

    Raises:
        ApproachInCollision: A pair is closer (the closest such pair is named).
    """
    truth = with_structure(robot, corner.true, corner.structure)
    truth.update(robot.q)
    closest = min(truth.collision.distances(), key=lambda d: d.distance)
    if closest.distance < clearance:
        raise ApproachInCollision(closest.names, closest.distance)
