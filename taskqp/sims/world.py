"""The MuJoCo world of the paper's experiment, generated from the robot's own table.

The arm's body tree comes from the same :class:`~taskqp.robots.ArmDescription` as the
Pinocchio model (no second hand-written copy). The structure is the *true* corner: a shelf
and two walls, the boxes of the corner's :class:`~taskqp.sims.corner.Structure`, static,
in geom group 0 where the depth sensor sees them. The robot's geoms are in group 1 (the
sensor does not see them), occluders in group 2.

Joints are driven kinematically: each control step writes ``q`` and runs
``mj_kinematics``, as a joint-position interface at the 1 kHz FRI rate would; the
experiment is about kinematics and sensing, not dynamics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector, check_name, check_positive, check_type
from ..exceptions import InvalidInput, InvalidParameter, InvalidType
from ..robots.build import assembly_arm
from ..robots.description import ArmDescription, to_mjcf_body
from .corner import Corner

STRUCTURE_GROUP = 0
OCCLUDER_GROUP = 2
# the free face of each structure box: (box axis, sign) of its outward normal
STRUCTURE_FACES = {"shelf": (2, 1.0), "wall1": (0, -1.0), "wall2": (1, -1.0)}


@dataclass(frozen=True)
class Occluder:
    """A box that hides part of the scene from the sensor (seen by it, not by the robot).

    Attributes:
        center: Centre in the world [m] (stored as three floats).
        size: Full side lengths [m], each > 0 (stored as three floats).

    Raises:
        InvalidType: ``center`` or ``size`` is not real numbers.
        InvalidShape: One is not three numbers.
        NonFiniteValue: One holds NaN or inf.
        InvalidParameter: A side length is not > 0.
    """

    center: tuple[float, float, float]
    size: tuple[float, float, float]

    def __post_init__(self) -> None:
        center = as_vector("center", self.center, 3)
        size = as_vector("size", self.size, 3)
        if not np.all(size > 0):
            raise InvalidParameter("size", size.tolist(), "three side lengths > 0 [m]")
        object.__setattr__(self, "center", tuple(center.tolist()))
        object.__setattr__(self, "size", tuple(size.tolist()))


def check_occluders(name: str, value: object) -> tuple[Occluder, ...]:
    """A collection of :class:`Occluder`, as a tuple.

    Raises:
        InvalidType: Not a collection of Occluder objects (the error names the entry).
    """
    if isinstance(value, (str, bytes, Occluder)) or not isinstance(value, (list, tuple)):
        raise InvalidType(name, "a list or tuple of Occluder(center, size)", value)
    for k, occ in enumerate(value):
        check_type(f"{name}[{k}]", occ, Occluder, "an Occluder(center, size)")
    return tuple(value)


def _quat(rotation: NDArray[np.float64]) -> str:
    q = pin.Quaternion(rotation)
    return f"{q.w:.12g} {q.x:.12g} {q.y:.12g} {q.z:.12g}"


def _vec(v: ArrayLike) -> str:
    return " ".join(f"{float(x):.12g}" for x in np.asarray(v, dtype=float))


def world_mjcf(
    desc: ArmDescription,
    corner: Corner,
    occluders: Sequence[Occluder] = (),
) -> str:
    """MJCF text of the robot, the true corner structure, a floor and optional occluders.

    Raises:
        InvalidType: ``desc`` is not an ArmDescription, ``corner`` not a Corner, or
            ``occluders`` not a collection of :class:`Occluder`.
    """
    check_type("desc", desc, ArmDescription, "a taskqp.robots.ArmDescription")
    check_type("corner", corner, Corner, "a taskqp.sims.Corner")
    occluders = check_occluders("occluders", occluders)
    T = corner.true
    lines = [
        f'<mujoco model="{desc.name}_corner">',
        '<compiler angle="radian" autolimits="true"/>',
        '<option timestep="0.001"/>',
        "<worldbody>",
        '<light pos="0.5 0 2" dir="0 0 -1"/>',
        f'<geom name="floor" type="plane" size="3 3 0.1" rgba="0.85 0.85 0.85 1" '
        f'group="{STRUCTURE_GROUP}"/>',
        to_mjcf_body(desc),
    ]
    for name, (centre, half) in corner.structure.boxes().items():
        lines.append(
            f'<geom name="{name}" type="box" pos="{_vec(T.act(centre))}" '
            f'quat="{_quat(T.rotation)}" size="{_vec(half)}" rgba="0.75 0.6 0.45 1" '
            f'group="{STRUCTURE_GROUP}"/>'
        )
    for k, occ in enumerate(occluders):
        lines.append(
            f'<geom name="occluder{k}" type="box" pos="{_vec(occ.center)}" '
            f'size="{_vec(np.asarray(occ.size) / 2)}" rgba="0.2 0.2 0.8 0.6" '
            f'group="{OCCLUDER_GROUP}" contype="0" conaffinity="0"/>'
        )
    lines += ["</worldbody>", "</mujoco>\n"]
    return "\n".join(lines)


class World:
    """A compiled MuJoCo world with the robot driven kinematically.

    Args:
        desc: The robot's parameter table.
        corner: Believed and true corner (the world holds the true one, of its structure's
            sizes).
        occluders: Boxes the sensor sees but the robot does not.
    """

    def __init__(
        self,
        desc: ArmDescription,
        corner: Corner,
        occluders: Sequence[Occluder] = (),
    ):
        self.xml = world_mjcf(desc, corner, occluders)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self.corner = corner
        self._qadr = np.array([self.model.joint(j.name).qposadr[0] for j in desc.joints], dtype=int)

    def set_q(self, q: ArrayLike, time: float | None = None) -> None:
        """Write the joint configuration and update the kinematics.

        Raises:
            InvalidShape: ``q`` does not have one entry per joint.
            NonFiniteValue: ``q`` holds NaN or inf.
            InvalidParameter: ``time`` is not a finite number >= 0.
        """
        self.data.qpos[self._qadr] = as_vector("q", q, self._qadr.size)
        if time is not None:
            self.data.time = check_positive("time", time, allow_zero=True, unit="s")
        mujoco.mj_kinematics(self.model, self.data)

    def site_pose(self, name: str) -> NDArray[np.float64]:
        """``T_w_site`` as a 4×4 matrix.

        Raises:
            InvalidInput: No site of that name (the error lists them).
        """
        check_name("name", name)
        if mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, name) < 0:
            names = [self.model.site(i).name for i in range(self.model.nsite)]
            raise InvalidInput(f"site {name!r} not in the model; sites: {', '.join(names)}")
        site = self.model.site(name)
        T = np.eye(4)
        T[:3, :3] = self.data.site_xmat[site.id].reshape(3, 3)
        T[:3, 3] = self.data.site_xpos[site.id]
        return T

    def structure_faces(self) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """``(unit normal, point)`` of the free face of each structure box, in the world.

        Read from the compiled model (each box's position, orientation and half sizes; the
        boxes are geoms of the world body): the ground truth the sensor sees, apart from
        the code that builds the controller's planes.
        """
        faces = {}
        for name, (axis, sign) in STRUCTURE_FACES.items():
            geom = self.model.geom(name)
            rotation = np.zeros(9)
            mujoco.mju_quat2Mat(rotation, geom.quat)
            normal = sign * rotation.reshape(3, 3)[:, axis]
            faces[name] = (normal, geom.pos + geom.size[axis] * normal)
        return faces


def true_distances(
    q: NDArray[np.float64],
    corner: Corner,
    occluders: Sequence[Occluder] = (),
    robot: str = "lwr4",
) -> dict[str, NDArray[np.float64]]:
    """Per sub-task, ``(N, k)`` distances of the part's points to the true structure's faces.

    Ground truth apart from the controller: the part's pose is MuJoCo's (its site in the
    world model, at each ``q`` of a run of the arm ``robot`` with its tool), and each face
    is the model's (:meth:`World.structure_faces`), not a :class:`~taskqp.Plane` of the
    tasks.

    Raises:
        ToolNotSupported: ``robot`` cannot carry the paper's tool.
    """
    from .. import robots
    from .corner import MATES

    description, part = assembly_arm(robots.load(robot, tool=True))
    world = World(description, corner, occluders=occluders)
    faces = world.structure_faces()
    points = {n: part.face_points(face, k) for n, (face, k, _target) in MATES.items()}
    out = {n: np.zeros((q.shape[0], p.shape[0])) for n, p in points.items()}
    for i, qi in enumerate(q):
        world.set_q(qi)
        T = world.site_pose(part.frame)
        for name, (normal, on_face) in faces.items():
            out[name][i] = (points[name] @ T[:3, :3].T + T[:3, 3] - on_face) @ normal
    return out
