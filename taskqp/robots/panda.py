"""Franka Emika Panda: from example-robot-data's files, or from Franka's published kinematics.

:func:`load` reads the ``example-robot-data`` URDF with its Franka hand (fingers locked):
``tq.robots.load("panda")``. :func:`description` is the arm alone, a parameter table built
from Franka's documentation, "Robot and interface specifications"
(https://frankaemika.github.io/docs/control_parameters.html): its modified
Denavit-Hartenberg table (Craig's convention, flange 0.107 m after joint 7), its joint
limits and its velocity limits (2.175 rad/s for joints 1–4, 2.61 rad/s for 5–7). With
``tool=True`` it carries the paper's tool on its flange instead of the hand
(:mod:`taskqp.robots.tool`): ``tq.robots.load("panda", tool=True)``.

The table is in product-of-exponentials form, as :class:`ArmJoint` expresses it: each
joint's origin and axis at ``q = 0``, all joint frames parallel to the base. Franka's table
puts every joint axis at ``q = 0`` on a signed axis of the base (z, y, z, −y, z, −y, −z), so
the form holds it exactly, with the same joint angles; the flange frame is turned by π
about x (it points down at ``q = 0``). The link masses are the URDF's (informative); the
capsules are fitted around the URDF's collision meshes (each encloses its link's mesh).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..robot import Robot
from .build import example_robot_data_dir, from_urdf
from .description import ArmDescription, ArmJoint, Capsule, FixedFrame
from .tool import with_tool

HOME = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)
"""Home of the URDF model: Franka's "ready" pose, the hand's fingers along the base's y."""

# Franka's modified DH table: per joint (a_{i-1} [m], d_i [m], α_{i-1} [rad]), θ_i = q_i
_DH = (
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -math.pi / 2),
    (0.0, 0.316, math.pi / 2),
    (0.0825, 0.0, math.pi / 2),
    (-0.0825, 0.384, -math.pi / 2),
    (0.0, 0.0, math.pi / 2),
    (0.088, 0.0, math.pi / 2),
)
_FLANGE_D = 0.107  # joint 7 → flange, along joint 7's axis [m]
_LOWER = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
_UPPER = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
_VELOCITY = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)
_EFFORT = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
_MASS = (4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522)
# One capsule per link, in its joint's frame at q = 0 (parallel to the base) [m]
_BASE_CAPSULE = Capsule((-0.055, 0.0, 0.02), (0.0, 0.0, 0.05), 0.107)
_CAPSULES = (
    Capsule((0.0, 0.0, -0.143), (0.0, -0.053, 0.0), 0.077),
    Capsule((0.0, 0.0, 0.146), (0.0, 0.054, 0.0), 0.077),
    Capsule((0.0, 0.0, -0.085), (0.083, 0.043, 0.0), 0.070),
    Capsule((0.0, -0.045, 0.0), (-0.082, 0.0, 0.082), 0.071),
    Capsule((0.0, 0.01, -0.247), (0.0, 0.064, 0.0), 0.069),
    Capsule((-0.01, -0.01, 0.024), (0.088, 0.0, 0.008), 0.075),
    Capsule((-0.005, 0.005, -0.073), (0.033, -0.035, -0.079), 0.050),
)
# The tool on the flange as Franka mounts its hand (panda_hand_joint): turned -45° about z,
# its part then square to the base at HOME, and link 7's housing turned away from both walls
_TOOL_TURN = -math.pi / 4


def load() -> Robot:
    """The Panda arm with its hand, fingers locked open (0.04 m each), offline."""
    share = example_robot_data_dir()
    folder = share / "example-robot-data" / "robots" / "panda_description"
    return from_urdf(
        folder / "urdf" / "panda.urdf",
        package_dirs=[share],
        locked_joints={"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04},
        srdf=folder / "srdf" / "panda.srdf",
        home=HOME,
        name="panda",
    )


def _signed_axes(rotation: np.ndarray) -> np.ndarray:
    """``rotation`` rounded to the signed permutation matrix it is (to 1e-12)."""
    exact = np.round(rotation)
    if not np.allclose(rotation, exact, rtol=0.0, atol=1e-12):
        raise AssertionError(f"Franka's table: expected axes along the base's, got {rotation}")
    return exact + 0.0  # no negative zeros


def _at_zero() -> tuple[list[np.ndarray], list[np.ndarray], pin.SE3]:
    """Each joint's position and axis at ``q = 0`` (base frame), and the flange's placement."""
    placement = pin.SE3.Identity()
    positions, axes = [], []
    for a, d, alpha in _DH:  # T_{i-1,i} = Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i), θ_i = 0
        step = pin.SE3(pin.utils.rotate("x", alpha), np.zeros(3))
        step = step * pin.SE3(np.eye(3), np.array([a, 0.0, d]))
        placement = placement * step
        positions.append(placement.translation.copy())
        axes.append(_signed_axes(placement.rotation)[:, 2])
    flange = placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, _FLANGE_D]))
    return positions, axes, pin.SE3(_signed_axes(flange.rotation), flange.translation.copy())


def _offset(to: np.ndarray, start: np.ndarray) -> tuple[float, float, float]:
    """``to − start`` [m], rounded to 1e-12 m: the table's values, without round-off."""
    x, y, z = (float(v) for v in np.round(to - start, 12) + 0.0)
    return x, y, z


def description(tool: bool = False) -> ArmDescription:
    """The Panda from Franka's published table: its flange frame, and the paper's tool if ``tool``.

    Joints ``panda_joint1…7`` and links ``panda_link0…7`` as in the URDF; the flange is the
    frame ``"flange"`` (the URDF's ``panda_link8``). Its home is Franka's ready pose,
    :data:`HOME`, the flange down in front of the base. The tool is mounted turned by −45°
    about the flange's z, as Franka mounts its hand: at home the part is square to the base,
    and link 7's housing, which stands 8 cm out of the flange's axis, faces away from the
    corner's walls (unturned, it would face wall 1, 8 cm from that axis at the target).
    """
    positions, axes, flange = _at_zero()
    joints = []
    previous = np.zeros(3)
    for i, (position, axis) in enumerate(zip(positions, axes, strict=True)):
        joints.append(
            ArmJoint(
                name=f"panda_joint{i + 1}",
                link=f"panda_link{i + 1}",
                origin=_offset(position, previous),
                axis=_offset(axis, np.zeros(3)),
                lower=_LOWER[i],
                upper=_UPPER[i],
                velocity=_VELOCITY[i],
                effort=_EFFORT[i],
                mass=_MASS[i],
                capsules=(_CAPSULES[i],),
            )
        )
        previous = position
    rotation = tuple(tuple(float(v) for v in row) for row in flange.rotation)
    arm = ArmDescription(
        name="panda",
        base_link="panda_link0",
        joints=tuple(joints),
        base_capsules=(_BASE_CAPSULE,),
        frames=(
            FixedFrame(
                "flange",
                "panda_link7",
                _offset(flange.translation, previous),
                rotation,  # type: ignore[arg-type]  # a 3 × 3 tuple
            ),
        ),
        home=HOME,
        source="Franka Emika Panda published kinematics (modified DH) and limits",
    )
    return with_tool(arm, turn=_TOOL_TURN) if tool else arm
