"""One parameter table per serial arm, from which both the URDF and the MJCF are generated.

Pinocchio reads the URDF, MuJoCo reads the MJCF; both come from the same
:class:`ArmDescription`, so the kinematics, limits and collision capsules cannot disagree.
All joint frames are parallel to the base frame at ``q = 0``; a joint is placed by a
translation from the previous joint and turns about one signed coordinate axis.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import (
    as_rotation,
    as_vector,
    check_integer,
    check_name,
    check_number,
    check_positive,
    check_type,
)
from ..exceptions import InvalidInput, InvalidParameter

Vec3 = tuple[float, float, float]


def _check_all(name: str, value: object, cls: type, what: str) -> None:
    """A tuple of ``cls`` instances.

    Raises:
        InvalidType: Not a tuple, or an entry not a ``cls``.
    """
    check_type(name, value, tuple, f"a tuple of {what}")
    items: tuple[object, ...] = value  # type: ignore[assignment]  # a tuple: checked above
    for k, item in enumerate(items):
        check_type(f"{name}[{k}]", item, cls, what)


@dataclass(frozen=True)
class Capsule:
    """A capsule: the points within ``radius`` [m] of the segment ``a``–``b`` (link frame)."""

    a: Vec3
    b: Vec3
    radius: float

    def __post_init__(self) -> None:
        as_vector("a", self.a, 3)
        as_vector("b", self.b, 3)
        check_positive("radius", self.radius, unit="m")

    @property
    def length(self) -> float:
        """Length of the segment [m]."""
        return float(np.linalg.norm(np.subtract(self.b, self.a)))

    def placement(self) -> pin.SE3:
        """Placement of the capsule's centre, its z axis along ``a → b``."""
        a, b = np.asarray(self.a, float), np.asarray(self.b, float)
        axis = b - a
        length = np.linalg.norm(axis)
        rotation = np.eye(3)
        if length > 1e-12:
            z = axis / length
            rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), z).matrix()
        return pin.SE3(rotation, 0.5 * (a + b))


@dataclass(frozen=True)
class Box:
    """An axis-aligned box of full ``size`` [m] centred at ``center`` (link frame)."""

    size: Vec3
    center: Vec3 = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not np.all(as_vector("size", self.size, 3) > 0):
            raise InvalidParameter("size", self.size, "three side lengths > 0 [m]")
        as_vector("center", self.center, 3)


@dataclass(frozen=True)
class ArmJoint:
    """One revolute joint and the link it moves.

    Attributes:
        name: Joint name.
        link: Name of the child link.
        origin: Translation from the previous joint (or base) frame [m].
        axis: Unit rotation axis in the joint frame, a signed coordinate axis.
        lower: Lower position limit [rad].
        upper: Upper position limit [rad].
        velocity: Velocity limit [rad/s].
        effort: Effort limit [N·m] (informative).
        mass: Link mass [kg] (approximate; kinematics do not depend on it).
        capsules: Collision capsules of the link, in the joint frame.
    """

    name: str
    link: str
    origin: Vec3
    axis: Vec3
    lower: float
    upper: float
    velocity: float
    effort: float
    mass: float
    capsules: tuple[Capsule, ...] = ()

    def __post_init__(self) -> None:
        check_name("name", self.name)
        check_name("link", self.link)
        as_vector("origin", self.origin, 3)
        axis = as_vector("axis", self.axis, 3)
        if sorted(np.abs(axis).tolist()) != [0.0, 0.0, 1.0]:
            raise InvalidParameter("axis", self.axis, "a signed coordinate axis, e.g. (0, -1, 0)")
        lower = check_number("lower", self.lower, unit="rad")
        check_number("upper", self.upper, lower, low_open=True, unit="rad")
        check_positive("velocity", self.velocity, unit="rad/s")
        check_positive("effort", self.effort, allow_zero=True, unit="N·m")
        check_positive("mass", self.mass, unit="kg")
        _check_all("capsules", self.capsules, Capsule, "Capsule")


@dataclass(frozen=True)
class FixedFrame:
    """A frame rigidly attached to a link (flange, tool, sensor, held part).

    Attributes:
        name: Frame (and link) name.
        parent: Link it is attached to.
        translation: Position in the parent frame [m].
        rotation: Rotation matrix (row-major 3×3 tuple) in the parent frame.
        boxes: Collision boxes, in this frame.
        capsules: Collision capsules, in this frame.
        rgba: Colour in the MJCF.
        camera: Also put a MuJoCo camera of the frame's name on it, looking along the
            frame's z with its y down (the optical convention), for rendered depth images.
    """

    name: str
    parent: str
    translation: Vec3 = (0.0, 0.0, 0.0)
    rotation: tuple[Vec3, Vec3, Vec3] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    boxes: tuple[Box, ...] = ()
    capsules: tuple[Capsule, ...] = ()
    rgba: tuple[float, float, float, float] = (0.3, 0.3, 0.35, 1.0)
    camera: bool = False

    def __post_init__(self) -> None:
        check_name("name", self.name)
        check_name("parent", self.parent)
        as_vector("translation", self.translation, 3)
        as_rotation("rotation", self.rotation)
        _check_all("boxes", self.boxes, Box, "Box")
        _check_all("capsules", self.capsules, Capsule, "Capsule")

    def placement(self) -> pin.SE3:
        """``T_parent_frame``."""
        return pin.SE3(np.array(self.rotation, dtype=float), np.array(self.translation))


@dataclass(frozen=True)
class PartGeometry:
    """A held rectangular part: a box of half extents ``half`` [m] centred on its frame.

    Its faces are named by their outward normal in the part frame: ``"+x"``, ``"-x"``,
    ``"+y"``, ``"-y"``, ``"+z"``, ``"-z"``. A plane-to-plane constraint uses points of one face.
    """

    frame: str
    half: Vec3

    FACES = ("+x", "-x", "+y", "-y", "+z", "-z")

    def __post_init__(self) -> None:
        check_name("frame", self.frame)
        if not np.all(as_vector("half", self.half, 3) > 0):
            raise InvalidParameter("half", self.half, "three half extents > 0 [m]")

    def face_normal(self, face: str) -> NDArray[np.float64]:
        """Outward unit normal of a face, in the part frame.

        Raises:
            InvalidInput: ``face`` is not one of :attr:`FACES`.
        """
        axis, sign = self._axis(face)
        normal = np.zeros(3)
        normal[axis] = sign
        return normal

    def face_points(self, face: str, k: int = 3, inset: float = 0.8) -> NDArray[np.float64]:
        """``k`` ∈ {1, 2, 3} non-collinear points of a face, in the part frame, shape ``(k, 3)``.

        One point is the face centre; two lie along the face's longer side; three form a
        triangle. ``inset`` scales them toward the centre (1 = on the edges).

        Raises:
            InvalidInput: ``face`` is not one of :attr:`FACES`.
            InvalidParameter: ``k`` is not 1, 2 or 3, or ``inset`` not in ``(0, 1]``.
        """
        check_integer("k (points per face)", k, 1, 3)
        inset = check_number("inset", inset, 0.0, 1.0, low_open=True)
        axis, sign = self._axis(face)
        others = [i for i in range(3) if i != axis]
        long_ax, short_ax = sorted(others, key=lambda i: -self.half[i])
        centre = np.zeros(3)
        centre[axis] = sign * self.half[axis]
        u = np.zeros(3)
        v = np.zeros(3)
        u[long_ax] = inset * self.half[long_ax]
        v[short_ax] = inset * self.half[short_ax]
        if k == 1:
            return centre[None, :]
        if k == 2:
            return np.array([centre + u, centre - u])
        return np.array([centre + u + v, centre - u + v, centre - v])

    def _axis(self, face: str) -> tuple[int, float]:
        if not isinstance(face, str) or face not in self.FACES:
            raise InvalidInput(f"face: expected one of {', '.join(self.FACES)}, got {face!r}")
        return "xyz".index(face[1]), 1.0 if face[0] == "+" else -1.0


@dataclass(frozen=True)
class ArmDescription:
    """A serial arm: base, revolute joints, fixed frames, home configuration, held part."""

    name: str
    base_link: str
    joints: tuple[ArmJoint, ...]
    base_capsules: tuple[Capsule, ...] = ()
    frames: tuple[FixedFrame, ...] = ()
    home: tuple[float, ...] = ()
    part: PartGeometry | None = None
    source: str = ""
    links: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        check_name("name", self.name)
        check_name("base_link", self.base_link)
        _check_all("joints", self.joints, ArmJoint, "ArmJoint")
        if not self.joints:
            raise InvalidInput("joints: expected at least one ArmJoint, got none")
        _check_all("base_capsules", self.base_capsules, Capsule, "Capsule")
        _check_all("frames", self.frames, FixedFrame, "FixedFrame")
        names = [self.base_link] + [j.link for j in self.joints] + [f.name for f in self.frames]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise InvalidInput(f"links: expected unique link and frame names, got {repeated} twice")
        joints = [j.name for j in self.joints]
        if len(set(joints)) != len(joints):
            raise InvalidInput(f"joints: expected unique joint names, got {joints}")
        for f in self.frames:
            if f.parent not in names:
                raise InvalidInput(
                    f"frames: {f.name!r} is attached to {f.parent!r}; expected one of {names}"
                )
        if self.home:
            as_vector("home", self.home, len(self.joints))
        if self.part is not None:
            check_type("part", self.part, PartGeometry, "a PartGeometry or None")
        object.__setattr__(self, "links", tuple(j.link for j in self.joints))


def vertical_chain(
    origins_z: tuple[float, ...],
    flange_z: float,
    axes: tuple[tuple[int, int, int], ...],
    limits_deg: tuple[float, ...],
    velocity_deg: tuple[float, ...],
    effort: tuple[float, ...],
    mass: tuple[float, ...],
    radii: tuple[float, ...],
) -> tuple[ArmJoint, ...]:
    """Joints ``A1…An`` of an arm whose joints all lie on one vertical line at ``q = 0``.

    Joint ``i`` sits ``origins_z[i]`` [m] above joint ``i − 1`` (or the base); the last link
    ends ``flange_z`` [m] after the last joint. Each link gets one capsule along its segment.
    Limits are symmetric, ``±limits_deg`` [deg], and velocity limits are in [deg/s].

    Raises:
        InvalidInput: The per-joint tables do not all have one entry per joint.
    """
    deg = np.pi / 180.0
    n = len(origins_z)
    tables = {
        "axes": axes,
        "limits_deg": limits_deg,
        "velocity_deg": velocity_deg,
        "effort": effort,
        "mass": mass,
        "radii": radii,
    }
    uneven = {name: len(t) for name, t in tables.items() if len(t) != n}
    if uneven:
        raise InvalidInput(
            f"vertical_chain: expected {n} entries (one per origin) in every table, got {uneven}"
        )
    joints = []
    for i in range(n):
        length = origins_z[i + 1] if i < n - 1 else flange_z
        joints.append(
            ArmJoint(
                name=f"A{i + 1}",
                link=f"link{i + 1}",
                origin=(0.0, 0.0, origins_z[i]),
                axis=(float(axes[i][0]), float(axes[i][1]), float(axes[i][2])),
                lower=-limits_deg[i] * deg,
                upper=limits_deg[i] * deg,
                velocity=velocity_deg[i] * deg,
                effort=effort[i],
                mass=mass[i],
                capsules=(Capsule((0.0, 0.0, 0.0), (0.0, 0.0, length), radii[i]),),
            )
        )
    return tuple(joints)


def _fmt(values: object) -> str:
    return " ".join(f"{float(v):.9g}" for v in values)  # type: ignore[attr-defined]


def _capsule_inertia(mass: float, capsules: tuple[Capsule, ...]) -> tuple[Vec3, float]:
    """Centre of mass and a diagonal inertia value of a link approximated as a rod."""
    if not capsules:
        return (0.0, 0.0, 0.0), 1e-4
    c = capsules[0]
    com = tuple(0.5 * (np.asarray(c.a) + np.asarray(c.b)))
    inertia = mass * (3 * c.radius**2 + c.length**2) / 12.0
    return (float(com[0]), float(com[1]), float(com[2])), max(float(inertia), 1e-4)


def _urdf_capsule(c: Capsule) -> str:
    """A capsule in URDF, which has no capsule type: a cylinder and two end spheres."""
    placement = c.placement()
    rpy = pin.rpy.matrixToRpy(placement.rotation)
    parts = [
        f'<collision><origin xyz="{_fmt(placement.translation)}" rpy="{_fmt(rpy)}"/>'
        f'<geometry><cylinder radius="{c.radius:.9g}" length="{c.length:.9g}"/></geometry>'
        "</collision>"
    ]
    for end in (c.a, c.b):
        parts.append(
            f'<collision><origin xyz="{_fmt(end)}"/>'
            f'<geometry><sphere radius="{c.radius:.9g}"/></geometry></collision>'
        )
    return "".join(parts)


def _urdf_box(b: Box) -> str:
    return (
        f'<collision><origin xyz="{_fmt(b.center)}"/>'
        f'<geometry><box size="{_fmt(b.size)}"/></geometry></collision>'
    )


def to_urdf(desc: ArmDescription) -> str:
    """URDF text of the arm, for Pinocchio (capsules as cylinder + spheres).

    Raises:
        InvalidType: ``desc`` is not an :class:`ArmDescription`.
    """
    check_type("desc", desc, ArmDescription, "a taskqp.robots.ArmDescription")
    out = [f'<?xml version="1.0"?>\n<robot name="{desc.name}">']
    out.append(f'<link name="{desc.base_link}">')
    out.append(
        '<inertial><mass value="4"/><inertia ixx="0.01" iyy="0.01" izz="0.01" '
        'ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    out.extend(_urdf_capsule(c) for c in desc.base_capsules)
    out.append("</link>")
    parent = desc.base_link
    for j in desc.joints:
        com, inertia = _capsule_inertia(j.mass, j.capsules)
        out.append(f'<link name="{j.link}">')
        out.append(
            f'<inertial><origin xyz="{_fmt(com)}"/><mass value="{j.mass:.9g}"/>'
            f'<inertia ixx="{inertia:.9g}" iyy="{inertia:.9g}" izz="{inertia:.9g}" '
            'ixy="0" ixz="0" iyz="0"/></inertial>'
        )
        out.extend(_urdf_capsule(c) for c in j.capsules)
        out.append("</link>")
        out.append(
            f'<joint name="{j.name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{j.link}"/><origin xyz="{_fmt(j.origin)}"/>'
            f'<axis xyz="{_fmt(j.axis)}"/>'
            f'<limit lower="{j.lower:.12g}" upper="{j.upper:.12g}" '
            f'velocity="{j.velocity:.12g}" effort="{j.effort:.9g}"/></joint>'
        )
        parent = j.link
    for f in desc.frames:
        rpy = pin.rpy.matrixToRpy(np.array(f.rotation, dtype=float))
        out.append(f'<link name="{f.name}">')
        out.extend(_urdf_box(b) for b in f.boxes)
        out.extend(_urdf_capsule(c) for c in f.capsules)
        out.append("</link>")
        out.append(
            f'<joint name="{f.name}_joint" type="fixed"><parent link="{f.parent}"/>'
            f'<child link="{f.name}"/><origin xyz="{_fmt(f.translation)}" rpy="{_fmt(rpy)}"/>'
            "</joint>"
        )
    out.append("</robot>\n")
    return "\n".join(out)


def _quat(rotation: NDArray[np.float64]) -> str:
    q = pin.Quaternion(rotation)
    return _fmt((q.w, q.x, q.y, q.z))


ROBOT_GROUP = 1  # MuJoCo geom group of the robot (the simulated depth sensor skips it)


def to_mjcf_body(desc: ArmDescription, prefix: str = "") -> str:
    """The arm as an MJCF ``<body>`` tree (to insert in a ``<worldbody>``).

    Joints get ``prefix + name``; fixed frames become welded bodies holding a site of the
    frame's name, so ``data.site(name)`` gives the same pose as Pinocchio's frame. Every
    geom is in group ``ROBOT_GROUP``.

    Raises:
        InvalidType: ``desc`` is not an :class:`ArmDescription`, or ``prefix`` not a string.
    """
    check_type("desc", desc, ArmDescription, "a taskqp.robots.ArmDescription")
    check_type("prefix", prefix, str, "a string")
    children: dict[str, list[FixedFrame]] = {}
    for f in desc.frames:
        children.setdefault(f.parent, []).append(f)

    def geoms(capsules: tuple[Capsule, ...], boxes: tuple[Box, ...], rgba: str) -> list[str]:
        lines = [
            f'<geom type="capsule" fromto="{_fmt((*c.a, *c.b))}" size="{c.radius:.9g}" '
            f'rgba="{rgba}" group="{ROBOT_GROUP}"/>'
            for c in capsules
        ]
        lines += [
            f'<geom type="box" pos="{_fmt(b.center)}" size="{_fmt(np.array(b.size) / 2)}" '
            f'rgba="{rgba}" group="{ROBOT_GROUP}"/>'
            for b in boxes
        ]
        return lines

    def fixed(link: str) -> list[str]:
        lines: list[str] = []
        for f in children.get(link, []):
            lines.append(
                f'<body name="{prefix}{f.name}" pos="{_fmt(f.translation)}" '
                f'quat="{_quat(np.array(f.rotation, dtype=float))}">'
            )
            lines.append(f'<site name="{prefix}{f.name}" size="0.005"/>')
            if f.camera:  # MuJoCo cameras look along −z with y up: turn π about x
                lines.append(f'<camera name="{prefix}{f.name}" quat="0 1 0 0" fovy="45"/>')
            lines += geoms(f.capsules, f.boxes, _fmt(f.rgba))
            lines += fixed(f.name)
            lines.append("</body>")
        return lines

    arm_rgba = "0.95 0.55 0.1 1"
    out = [f'<body name="{prefix}{desc.base_link}">']
    out += geoms(desc.base_capsules, (), "0.3 0.3 0.3 1")
    out += fixed(desc.base_link)
    for j in desc.joints:
        com, inertia = _capsule_inertia(j.mass, j.capsules)
        out.append(f'<body name="{prefix}{j.link}" pos="{_fmt(j.origin)}">')
        out.append(
            f'<inertial pos="{_fmt(com)}" mass="{j.mass:.9g}" '
            f'diaginertia="{inertia:.9g} {inertia:.9g} {inertia:.9g}"/>'
        )
        out.append(
            f'<joint name="{prefix}{j.name}" type="hinge" axis="{_fmt(j.axis)}" '
            f'range="{j.lower:.12g} {j.upper:.12g}" limited="true"/>'
        )
        out += geoms(j.capsules, (), arm_rgba)
        out += fixed(j.link)
    out += ["</body>"] * (len(desc.joints) + 1)
    return "\n".join(out)


def to_mjcf(desc: ArmDescription) -> str:
    """A complete MJCF model of the arm alone on the ground, angles in radians.

    Raises:
        InvalidType: ``desc`` is not an :class:`ArmDescription`.
    """
    return "\n".join(
        [
            f'<mujoco model="{desc.name}">',
            '<compiler angle="radian" autolimits="true"/>',
            '<option timestep="0.001" gravity="0 0 -9.81"/>',
            "<worldbody>",
            '<light pos="0 0 3" dir="0 0 -1"/>',
            '<geom name="floor" type="plane" size="2 2 0.1" rgba="0.8 0.8 0.8 1"/>',
            to_mjcf_body(desc),
            "</worldbody>",
            "</mujoco>\n",
        ]
    )
