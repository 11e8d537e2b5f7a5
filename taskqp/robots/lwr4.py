"""KUKA LWR4+ with the paper's tool: a parallel-jaw gripper, a held part and a depth sensor.

Kinematics from the published offsets (base→A2 0.3105 m, A2→A4 0.40 m, A4→A6 0.39 m,
A6→flange 0.078 m; axes z, −y, z, y, z, −y, z; A3 and A5 turn about the vertical line
between their neighbours, so where they sit on it does not change the kinematics), limits
±170/±120° and velocity limits 110, 110, 128, 128, 204, 184, 184 °/s (KUKA LWR4+
datasheet). Link capsules are an approximation of the link shells (diameter ≈ 0.13 m). The
tool (gripper, part, sensor) follows the paper's Fig. 1: the part is held rigidly at a known
pose in the flange frame.
"""

from __future__ import annotations

import numpy as np

from .description import (
    ArmDescription,
    Box,
    Capsule,
    FixedFrame,
    PartGeometry,
    vertical_chain,
)

_LIMITS_DEG = (170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0)
_VELOCITY_DEG = (110.0, 110.0, 128.0, 128.0, 204.0, 184.0, 184.0)
_AXES = ((0, 0, 1), (0, -1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1), (0, -1, 0), (0, 0, 1))
_EFFORT = (176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0)
_MASS = (2.7, 2.7, 2.7, 2.7, 1.7, 1.6, 0.3)
# Joint origins along z: A1 at the top of the base, A3 and A5 half-way between A2–A4, A4–A6.
_ORIGINS_Z = (0.11, 0.2005, 0.20, 0.20, 0.20, 0.19, 0.05)
_FLANGE_Z = 0.028  # A7 → flange, so that A6 → flange = 0.078 m
_RADII = (0.07, 0.07, 0.065, 0.065, 0.06, 0.06, 0.045)

# Tool, in the flange frame (z out of the flange).
PART_HALF = (0.06, 0.03, 0.02)  # held part: 12 × 6 × 4 cm box
PART_CENTER = (0.0, 0.0, 0.13)  # part centre [m] in the flange frame
_SENSOR_POSITION = (-0.065, 0.065, 0.04)
_SENSOR_LOOK = (0.55, -0.57, 0.62)  # optical axis (sensor z): toward the corner ahead


def _look_rotation(direction: tuple[float, float, float]) -> tuple:
    """Rotation whose z axis is ``direction`` and x axis lies in the flange x-y plane."""
    z = np.asarray(direction, float)
    z /= np.linalg.norm(z)
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    rotation = np.column_stack([x, y, z])
    return tuple(tuple(float(v) for v in row) for row in rotation)


def description() -> ArmDescription:
    """The LWR4+ parameter table, tool included."""
    joints = vertical_chain(
        _ORIGINS_Z, _FLANGE_Z, _AXES, _LIMITS_DEG, _VELOCITY_DEG, _EFFORT, _MASS, _RADII
    )
    hx, hy, hz = PART_HALF
    cx, cy, cz = PART_CENTER
    finger = (0.05, 0.008, 0.06)  # fingers clamp the part on its ±y faces, ending 5 mm
    finger_z = cz + hz - 0.005 - finger[2] / 2  # short of its +z face (the one that mates)
    frames = (
        FixedFrame("flange", "link7", (0.0, 0.0, _FLANGE_Z)),
        FixedFrame(
            "gripper",
            "flange",
            boxes=(
                Box((0.10, 0.08, 0.07), (0.0, 0.0, 0.035)),
                Box(finger, (0.0, hy + finger[1] / 2, finger_z)),
                Box(finger, (0.0, -hy - finger[1] / 2, finger_z)),
            ),
        ),
        FixedFrame(
            "part",
            "flange",
            (cx, cy, cz),
            boxes=(Box((2 * hx, 2 * hy, 2 * hz)),),
            rgba=(0.2, 0.5, 0.9, 1.0),
        ),
        FixedFrame(
            "sensor",
            "flange",
            _SENSOR_POSITION,
            _look_rotation(_SENSOR_LOOK),
            boxes=(Box((0.06, 0.03, 0.03), (0.0, 0.0, -0.015)),),
            rgba=(0.1, 0.1, 0.1, 1.0),
            camera=True,
        ),
    )
    return ArmDescription(
        name="lwr4",
        base_link="base",
        joints=joints,
        base_capsules=(Capsule((0.0, 0.0, 0.0), (0.0, 0.0, 0.11), 0.08),),
        frames=frames,
        home=(0.0, -0.6, 0.0, 1.4, 0.0, -1.1, 0.0),  # in front of the base, flange down
        part=PartGeometry("part", PART_HALF),
        source="KUKA LWR4+ published kinematics and datasheet limits",
    )
