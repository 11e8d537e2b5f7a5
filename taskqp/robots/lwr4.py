"""KUKA LWR4+, the paper's arm, with the paper's tool (:mod:`taskqp.robots.tool`).

Kinematics from the published offsets (base→A2 0.3105 m, A2→A4 0.40 m, A4→A6 0.39 m,
A6→flange 0.078 m; axes z, −y, z, y, z, −y, z; A3 and A5 turn about the vertical line
between their neighbours, so where they sit on it does not change the kinematics), limits
±170/±120° and velocity limits 110, 110, 128, 128, 204, 184, 184 °/s (KUKA LWR4+
datasheet). Link capsules are an approximation of the link shells (diameter ≈ 0.13 m). The
tool (gripper, part, sensor) follows the paper's Fig. 1: the part is held rigidly at a known
pose in the flange frame.
"""

from __future__ import annotations

from .description import ArmDescription, Capsule, FixedFrame, vertical_chain
from .tool import with_tool

_LIMITS_DEG = (170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0)
_VELOCITY_DEG = (110.0, 110.0, 128.0, 128.0, 204.0, 184.0, 184.0)
_AXES = ((0, 0, 1), (0, -1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1), (0, -1, 0), (0, 0, 1))
_EFFORT = (176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0)
_MASS = (2.7, 2.7, 2.7, 2.7, 1.7, 1.6, 0.3)
# Joint origins along z: A1 at the top of the base, A3 and A5 half-way between A2–A4, A4–A6.
_ORIGINS_Z = (0.11, 0.2005, 0.20, 0.20, 0.20, 0.19, 0.05)
_FLANGE_Z = 0.028  # A7 → flange, so that A6 → flange = 0.078 m
_RADII = (0.07, 0.07, 0.065, 0.065, 0.06, 0.06, 0.045)


def description(tool: bool = True) -> ArmDescription:
    """The LWR4+ parameter table, with the paper's tool on its flange unless ``tool=False``.

    Its home holds the flange down in front of the base (the approach of the paper's
    scenarios starts there).
    """
    arm = ArmDescription(
        name="lwr4",
        base_link="base",
        joints=vertical_chain(
            _ORIGINS_Z, _FLANGE_Z, _AXES, _LIMITS_DEG, _VELOCITY_DEG, _EFFORT, _MASS, _RADII
        ),
        base_capsules=(Capsule((0.0, 0.0, 0.0), (0.0, 0.0, 0.11), 0.08),),
        frames=(FixedFrame("flange", "link7", (0.0, 0.0, _FLANGE_Z)),),
        home=(0.0, -0.6, 0.0, 1.4, 0.0, -1.1, 0.0),  # in front of the base, flange down
        source="KUKA LWR4+ published kinematics and datasheet limits",
    )
    return with_tool(arm) if tool else arm
