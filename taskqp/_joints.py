"""Joint kinds, read from Pinocchio's joint models (shared by the robot and its collision scene)."""

from __future__ import annotations

import pinocchio as pin

REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
LINEAR = REVOLUTE | PRISMATIC
"""The joints whose configuration is a real number: integrating adds ``q̇ dt`` to it."""
ROTATIONS = REVOLUTE | {
    "JointModelRUBX",
    "JointModelRUBY",
    "JointModelRUBZ",
    "JointModelRevoluteUnboundedUnaligned",
}
"""The joints that turn about one axis, bounded or not (unbounded: ``nq = 2``, ``nv = 1``)."""
BASE_RATES = {"JointModelFreeFlyer": ((0, 1, 2), (3, 4, 5)), "JointModelPlanar": ((0, 1), (2,))}
"""A base joint's translation and rotation rates, as offsets in its velocity (its own frame's
``v`` then ``ω``)."""


def is_one_of(joint: pin.JointModel, kinds: set[str]) -> bool:
    """A joint of one of ``kinds`` with ``nq = nv = 1`` (not the unbounded, cos/sin ones)."""
    return joint.nq == 1 and joint.nv == 1 and joint.shortname() in kinds


def is_revolute(joint: pin.JointModel) -> bool:
    """A one-angle revolute joint with ``nq = nv = 1`` (not the unbounded, cos/sin ones)."""
    return is_one_of(joint, REVOLUTE)
