"""Ground truth of a run: how close the robot and its part came to the true structure.

The controller avoids the structure where the sensor measured it; this module places the
*true* structure boxes (the MuJoCo world's, :func:`~taskqp.sims.world.structure_boxes` at
the true corner) beside a fresh robot and replays a trajectory against them, after the run.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..robot import Robot
from .corner import Corner
from .world import structure_boxes


def true_structure_robot(corner: Corner, thickness: float = 0.03) -> tuple[Robot, list[int]]:
    """A fresh LWR4+ with the true structure boxes, and its robot–structure pairs.

    Args:
        corner: The run's corner (its ``true`` placement is used).
        thickness: Thickness of the shelf and walls [m] (the scenarios' 3 cm by default).

    Returns:
        The robot and the indices of every pair of one of its geometries (links, gripper,
        sensor and held part) with a structure box.
    """
    from .. import robots

    robot = robots.load("lwr4")
    names = []
    for name, (centre, half) in structure_boxes(thickness).items():
        placement = corner.true * pin.SE3(np.eye(3), centre)
        names.append(f"true_{name}")
        robot.add_box(names[-1], 2 * half, placement)
    pairs = [d.pair for d in robot.distances() if d.names[0] in names or d.names[1] in names]
    return robot, pairs


def true_clearance(
    corner: Corner, q: NDArray[np.float64], thickness: float = 0.03
) -> NDArray[np.float64]:
    """The smallest signed distance [m] of the robot and its part to the true structure.

    Args:
        corner: The run's corner.
        q: ``(N, nv)`` configurations of the run.
        thickness: Thickness of the shelf and walls [m].

    Returns:
        ``(N,)`` distances, negative where a geometry penetrates the structure.
    """
    robot, pairs = true_structure_robot(corner, thickness)
    out = np.empty(len(q))
    for i, qi in enumerate(q):
        robot.update(qi)
        out[i] = min(d.distance for d in robot.distances(pairs))
    return out
