"""The paper's tool: a parallel-jaw gripper, the held part and a depth sensor, on a flange.

The tool follows the paper's Fig. 1: the part is held rigidly at a known pose in the flange
frame (z out of the flange), clamped on its ±y faces by two fingers that end 5 mm short of
its +z face (the face that mates with the shelf), and the depth sensor sits beside the
gripper, its optical axis toward the corner ahead. Every arm that carries the tool has it at
the same pose in its flange frame, so the part, its faces and the sensor's view of the part
are the same on every arm.

:func:`with_tool` attaches it to an arm description; ``tq.robots.load(name, tool=True)``
loads an arm with it (:data:`taskqp.robots.TOOL_ARMS` lists the arms that carry it).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

from .._validation import check_name, check_number, check_type
from ..exceptions import InvalidInput
from .description import ArmDescription, Box, FixedFrame, PartGeometry, Vec3

Rotation = tuple[Vec3, Vec3, Vec3]
_IDENTITY: Rotation = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))

PART_HALF = (0.06, 0.03, 0.02)
"""Half extents of the held part [m]: a 12 × 6 × 4 cm box."""
PART_CENTER = (0.0, 0.0, 0.13)
"""Centre of the part in the flange frame [m]."""
PART = PartGeometry("part", PART_HALF)
"""The held part: its frame is ``"part"``, its faces give the constraint points."""
SENSOR_POSITION = (-0.065, 0.065, 0.04)
"""Origin of the depth sensor's frame in the flange frame [m]."""
SENSOR_LOOK = (0.55, -0.57, 0.62)
"""The sensor's optical axis (its z) in the flange frame: toward the corner ahead."""
_FINGER = (0.05, 0.008, 0.06)  # full size of each finger [m]


def _look_rotation(direction: tuple[float, float, float]) -> tuple:
    """Rotation whose z axis is ``direction`` and x axis lies in the flange x-y plane."""
    z = np.asarray(direction, float)
    z /= np.linalg.norm(z)
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    rotation = np.column_stack([x, y, z])
    return tuple(tuple(float(v) for v in row) for row in rotation)


def _turned(turn: float, translation: Vec3, rotation: Rotation = _IDENTITY) -> dict:
    """A frame's placement in the flange frame, turned by ``turn`` [rad] about the flange's z.

    Untouched at ``turn = 0``: the numbers are the tool's own.
    """
    if turn == 0.0:
        return {"translation": translation, "rotation": rotation}
    placement = pin.SE3(pin.utils.rotate("z", turn), np.zeros(3)) * pin.SE3(
        np.array(rotation), np.array(translation)
    )
    x, y, z = (float(v) for v in placement.translation)
    return {
        "translation": (x, y, z),
        "rotation": tuple(tuple(float(v) for v in row) for row in placement.rotation),
    }


def tool_frames(
    flange: str = "flange", turn: float = 0.0
) -> tuple[FixedFrame, FixedFrame, FixedFrame]:
    """The tool's frames, ``"gripper"``, ``"part"`` and ``"sensor"``, attached to ``flange``.

    Each has its collision boxes; the sensor frame also carries a MuJoCo camera
    (``camera=True``) looking along its z. ``turn`` [rad] turns the whole tool about the
    flange's z axis (as an adapter plate would mount it).

    Raises:
        InvalidType: ``flange`` is not a non-empty string.
        InvalidParameter: ``turn`` is not a finite number.
    """
    check_name("flange", flange)
    turn = check_number("turn", turn, unit="rad")
    hx, hy, hz = PART_HALF
    cx, cy, cz = PART_CENTER
    finger_z = cz + hz - 0.005 - _FINGER[2] / 2  # 5 mm short of the part's +z face
    return (
        FixedFrame(
            "gripper",
            flange,
            **_turned(turn, (0.0, 0.0, 0.0)),
            boxes=(
                Box((0.10, 0.08, 0.07), (0.0, 0.0, 0.035)),
                Box(_FINGER, (0.0, hy + _FINGER[1] / 2, finger_z)),
                Box(_FINGER, (0.0, -hy - _FINGER[1] / 2, finger_z)),
            ),
        ),
        FixedFrame(
            "part",
            flange,
            **_turned(turn, (cx, cy, cz)),
            boxes=(Box((2 * hx, 2 * hy, 2 * hz)),),
            rgba=(0.2, 0.5, 0.9, 1.0),
        ),
        FixedFrame(
            "sensor",
            flange,
            **_turned(turn, SENSOR_POSITION, _look_rotation(SENSOR_LOOK)),
            boxes=(Box((0.06, 0.03, 0.03), (0.0, 0.0, -0.015)),),
            rgba=(0.1, 0.1, 0.1, 1.0),
            camera=True,
        ),
    )


def with_tool(desc: ArmDescription, flange: str = "flange", turn: float = 0.0) -> ArmDescription:
    """``desc`` with the tool's frames attached to its frame ``flange`` and :data:`PART` held.

    The tool's frames come after the description's own, in the order of
    :func:`tool_frames`.

    Args:
        desc: An arm description without a part.
        flange: The frame (or link) of ``desc`` the tool is mounted on.
        turn: The tool's turn about the flange's z axis [rad] (:func:`tool_frames`).

    Raises:
        InvalidType: ``desc`` is not an :class:`ArmDescription`, or ``flange`` not a
            non-empty string.
        InvalidInput: ``desc`` already holds a part, ``flange`` is none of its frames or
            links (the error lists them), or a tool frame's name is taken.
        InvalidParameter: ``turn`` is not a finite number.
    """
    check_type("desc", desc, ArmDescription, "a taskqp.robots.ArmDescription")
    check_name("flange", flange)
    if desc.part is not None:
        raise InvalidInput(
            f"desc: expected an arm without a part to mount the tool on, got {desc.name!r} "
            f"holding {desc.part.frame!r}"
        )
    mounts = [desc.base_link, *desc.links, *(f.name for f in desc.frames)]
    if flange not in mounts:
        raise InvalidInput(f"flange: expected one of {mounts} of {desc.name!r}, got {flange!r}")
    return dataclasses.replace(desc, frames=desc.frames + tool_frames(flange, turn), part=PART)
