"""KUKA LBR iiwa 14 R820 from its published kinematics.

Offsets base→A2 0.36 m, A2→A4 0.42 m, A4→A6 0.40 m, A6→flange 0.126 m; axes z y z −y z y z;
limits ±170 ±120 ±170 ±120 ±170 ±120 ±175°; velocity 85 85 100 75 130 135 135 °/s
(KUKA LBR iiwa datasheet). A3, A5 and A7 sit at the published intermediate offsets
(0.2045, 0.1845, 0.081 m after A2, A4, A6). With ``tool=True`` it carries the paper's tool
on its flange (:mod:`taskqp.robots.tool`).
"""

from __future__ import annotations

from .description import ArmDescription, Capsule, FixedFrame, vertical_chain
from .tool import with_tool

_LIMITS_DEG = (170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0)
_VELOCITY_DEG = (85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0)
_AXES = ((0, 0, 1), (0, 1, 0), (0, 0, 1), (0, -1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1))
_EFFORT = (320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0)
_MASS = (4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3)
_ORIGINS_Z = (0.1575, 0.2025, 0.2045, 0.2155, 0.1845, 0.2155, 0.081)
_FLANGE_Z = 0.045  # A7 → flange: A6 → flange = 0.081 + 0.045 = 0.126 m
_RADII = (0.08, 0.08, 0.07, 0.07, 0.065, 0.06, 0.05)


def description(tool: bool = False) -> ArmDescription:
    """The iiwa 14 parameter table: its flange frame, and the paper's tool if ``tool``.

    Its home holds the flange down in front of the base (the LWR4+'s home, mirrored by the
    iiwa's opposite signs of A2, A4 and A6).
    """
    arm = ArmDescription(
        name="iiwa14",
        base_link="base",
        joints=vertical_chain(
            _ORIGINS_Z, _FLANGE_Z, _AXES, _LIMITS_DEG, _VELOCITY_DEG, _EFFORT, _MASS, _RADII
        ),
        base_capsules=(Capsule((0.0, 0.0, 0.0), (0.0, 0.0, 0.1575), 0.09),),
        frames=(FixedFrame("flange", "link7", (0.0, 0.0, _FLANGE_Z)),),
        home=(0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0),
        source="KUKA LBR iiwa 14 R820 published kinematics and datasheet limits",
    )
    return with_tool(arm) if tool else arm
