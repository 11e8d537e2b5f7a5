"""Build a :class:`~taskqp.Robot` from an arm description or from a URDF file."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import as_vector, check_number, check_type
from ..collision.scene import SAFETY_DISTANCE, adjacent
from ..exceptions import (
    InvalidInput,
    InvalidJoint,
    InvalidModelFile,
    InvalidType,
    TaskQPError,
    ToolNotSupported,
)
from ..robot import Robot
from .description import ArmDescription, Box, Capsule, PartGeometry, to_mjcf, to_urdf


def from_description(desc: ArmDescription) -> Robot:
    """Robot from a parameter table: kinematics from the generated URDF, capsules from the table.

    The URDF holds each capsule as a cylinder and two spheres (URDF has no capsule); the
    coal geometry uses true capsules of the same table entries.

    Raises:
        InvalidType: ``desc`` is not an :class:`ArmDescription`.
    """
    check_type("desc", desc, ArmDescription, "a taskqp.robots.ArmDescription")
    urdf = to_urdf(desc)
    model = pin.buildModelFromXML(urdf)
    geometry = pin.GeometryModel()

    def attach(link: str, capsules: Sequence[Capsule], boxes: Sequence[Box]) -> None:
        fid = model.getFrameId(link, pin.FrameType.BODY)
        frame = model.frames[fid]
        for k, c in enumerate(capsules):
            shape = coal.Capsule(c.radius, c.length)
            placement = frame.placement * c.placement()
            geometry.addGeometryObject(
                pin.GeometryObject(f"{link}_capsule{k}", frame.parentJoint, fid, placement, shape)
            )
        for k, b in enumerate(boxes):
            placement = frame.placement * pin.SE3(np.eye(3), np.array(b.center))
            geometry.addGeometryObject(
                pin.GeometryObject(
                    f"{link}_box{k}", frame.parentJoint, fid, placement, coal.Box(*b.size)
                )
            )

    attach(desc.base_link, desc.base_capsules, ())
    for joint in desc.joints:
        attach(joint.link, joint.capsules, ())
    for f in desc.frames:
        attach(f.name, f.capsules, f.boxes)
    robot = Robot(
        model,
        geometry,
        name=desc.name,
        home=np.array(desc.home) if desc.home else None,
        source=desc.source,
        mjcf=to_mjcf(desc),
        description=desc,
        urdf=urdf,
    )
    robot.collision.exclude_pairs_in_contact(robot.home, margin=SAFETY_DISTANCE)
    return robot


def example_robot_data_dir() -> Path:
    """``share/`` folder of the example-robot-data files in this environment."""
    candidates = [Path(p) / "cmeel.prefix" / "share" for p in sys.path if p]
    candidates.append(Path(sys.prefix) / "share")
    for share in candidates:
        if (share / "example-robot-data" / "robots").is_dir():
            return share
    raise TaskQPError(
        "example-robot-data files not found: expected "
        "<site-packages>/cmeel.prefix/share/example-robot-data/robots "
        "(pip install example-robot-data)"
    )


def default_package_dirs(urdf: Path) -> list[str]:
    """The folders that resolve a URDF's ``package://`` paths by default: its own and above.

    A ``package://`` path names a package folder the URDF usually lies in
    (example-robot-data's ``robots/talos_data/robots/…``): the URDF's folder and each folder
    above it, nearest first.
    """
    folder = Path(urdf).resolve().parent
    return [str(p) for p in (folder, *folder.parents)]


FLOATING_BASES = (False, True, "free", "planar")
"""Values of ``floating_base``: fixed, a free flyer (``True`` or ``"free"``), a planar joint."""


def root_joint(floating_base: bool | str) -> pin.JointModel | None:
    """The joint between the world and the URDF's root link (None: fixed to the world).

    Raises:
        InvalidInput: ``floating_base`` is not one of :data:`FLOATING_BASES`.
    """
    if floating_base is False:
        return None
    if floating_base is True or floating_base == "free":
        return pin.JointModelFreeFlyer()  # q: position, unit quaternion (x, y, z, w)
    if floating_base == "planar":
        return pin.JointModelPlanar()  # q: x, y, (cos θ, sin θ)
    raise InvalidInput(
        f"floating_base: expected False, True or 'free' (a free flyer), or 'planar', "
        f"got {floating_base!r}"
    )


def unbounded(model: pin.Model) -> None:
    """Set to ±inf the limits the model marks as none (±max double: a free flyer's, say).

    Pinocchio writes "no limit" as the largest double; as ±inf, the limit tasks and the
    schemes see an unbounded row, which they leave out, not a bound of 1.8e308.
    """
    huge = np.finfo(float).max
    for name in ("lowerPositionLimit", "upperPositionLimit", "velocityLimit"):
        values = np.array(getattr(model, name), dtype=float)
        none = np.abs(values) >= huge
        values[none] = np.copysign(np.inf, values[none])
        setattr(model, name, values)


def from_urdf(
    path: str | Path,
    *,
    floating_base: bool | str = False,
    package_dirs: Sequence[str | Path] = (),
    locked_joints: dict[str, float] | None = None,
    srdf: str | Path | None = None,
    reference: str | None = None,
    home: Sequence[float] | None = None,
    name: str | None = None,
    convex: bool = True,
) -> Robot:
    """Robot from a URDF file, with its collision geometry.

    Args:
        path: The URDF file.
        floating_base: How the URDF's root link joins the world: ``False`` fixed, ``True``
            or ``"free"`` a free flyer (6 DoF, ``nq = nv + 1``: its orientation is a unit
            quaternion), ``"planar"`` a planar joint (x, y, yaw; a mobile base).
        package_dirs: Folders that resolve ``package://`` mesh paths (the URDF's folder
            and each folder above it by default).
        locked_joints: Joints to lock, with their fixed value (e.g. gripper fingers).
        srdf: An SRDF file: its ``disable_collisions`` pairs are removed, and its named
            postures (``group_state``) are read into :attr:`Robot.references`.
        reference: The SRDF posture to take as home (``"half_sitting"`` for Talos, say).
        home: Home configuration of the reduced model (``nq`` entries); at most one of
            ``home`` and ``reference``.
        name: Robot name (the URDF file stem by default).
        convex: Replace collision meshes by their convex hulls (fast, robust distances).

    Raises:
        InvalidModelFile: The URDF or SRDF file is missing, malformed or empty, or names a
            mesh that cannot be found (the parser's message is in the error).
        InvalidInput: ``floating_base`` is not one of :data:`FLOATING_BASES`;
            ``reference`` is not a posture of the SRDF (the error lists them), or is given
            without an SRDF or beside ``home``.
        InvalidJoint: A locked joint is not in the model (the error lists them).
        InvalidParameter: A locked joint's value is not a finite number.
        InvalidShape: ``home`` does not have one entry per remaining joint.
    """
    check_type("path", path, (str, Path), "a URDF file path (str or pathlib.Path)")
    path = Path(path)
    if not path.is_file():
        raise InvalidModelFile(str(path), "got no such file")
    if isinstance(package_dirs, (str, Path)):
        raise InvalidType("package_dirs", "a list of folders", package_dirs)
    root = root_joint(floating_base)
    if reference is not None and (srdf is None or home is not None):
        raise InvalidInput(
            f"reference: expected an SRDF posture name with srdf given and no home, got "
            f"reference={reference!r} with srdf={srdf!r} and home "
            f"{'given' if home is not None else 'None'}"
        )
    dirs = [str(p) for p in package_dirs] or default_package_dirs(path)
    try:
        model, collision, _visual = pin.buildModelsFromUrdf(str(path), dirs, root)
    except ValueError as exc:  # pinocchio's error for every parsing and mesh problem
        raise InvalidModelFile(str(path), f"got: {exc}") from exc
    if model.njoints < 2:
        raise InvalidModelFile(str(path), "got a model without joints")
    unbounded(model)
    if locked_joints:
        q_ref = pin.neutral(model)
        ids = []
        for joint, value in locked_joints.items():
            if not isinstance(joint, str) or not model.existJointName(joint):
                raise InvalidJoint(joint, [model.names[j] for j in range(1, model.njoints)])
            jid = model.getJointId(joint)
            ids.append(jid)
            q_ref[model.idx_qs[jid]] = check_number(f"locked_joints[{joint!r}]", value)
        model, (collision,) = pin.buildReducedModel(model, [collision], ids, q_ref)
    if convex:
        for obj in collision.geometryObjects:
            geom = obj.geometry
            if isinstance(geom, coal.BVHModelBase):
                # the hull of the mesh's vertices (qhull, triangulated): coal's GJK finds a
                # support point by climbing the polytope's vertex graph, exact on a convex
                # one only. The mesh's own triangles as a "convex" (buildConvexRepresentation)
                # hold a non-convex mesh's local maxima: on G1 a hull vertex lay up to 24 cm
                # past the plane a distance claimed separates the pair, and the distances
                # changed from call to call with the climb's starting vertex.
                geom.buildConvexHull(False, "Qt")
                obj.geometry = geom.convex
    collision.addAllCollisionPairs()
    geoms = collision.geometryObjects
    neighbours = [  # copies: removing a pair moves the vector's entries
        pin.CollisionPair(cp.first, cp.second)
        for cp in collision.collisionPairs
        if adjacent(model, geoms[cp.first].parentJoint, geoms[cp.second].parentJoint)
    ]
    for cp in neighbours:
        collision.removeCollisionPair(cp)
    references: dict[str, NDArray[np.float64]] = {}
    if srdf is not None:
        if not Path(srdf).is_file():
            raise InvalidModelFile(str(srdf), "got no such file")
        try:
            pin.removeCollisionPairs(model, collision, str(srdf))
            pin.loadReferenceConfigurations(model, str(srdf), False)
        except (ValueError, RuntimeError) as exc:  # pinocchio's parsing errors
            raise InvalidModelFile(str(srdf), f"got: {exc}") from exc
        references = {  # boost.python map entries: key() and data()
            str(entry.key()): np.array(entry.data(), dtype=float)
            for entry in model.referenceConfigurations
        }
    if reference is not None and reference not in references:
        raise InvalidInput(
            f"reference: expected a posture of {Path(str(srdf)).name} "
            f"({', '.join(sorted(references)) or 'it names none'}), got {reference!r}"
        )
    start: NDArray[np.float64] | None = None
    if reference is not None:
        start = references[reference]
    elif home is not None:
        start = as_vector("home", home, model.nq)
    robot = Robot(
        model,
        collision,
        name=name or path.stem,
        home=start,
        self_collision=False,
        source=str(path),
        references=references,
    )
    robot.collision.exclude_pairs_in_contact(robot.home, margin=SAFETY_DISTANCE)
    return robot


def assembly_arm(robot: Robot) -> tuple[ArmDescription, PartGeometry]:
    """The arm description and the held part that the paper's scenarios need.

    Raises:
        ToolNotSupported: The robot holds no part and is none of the arms that carry the
            paper's tool (:data:`taskqp.robots.TOOL_ARMS`, which the error lists).
        InvalidInput: The robot is one of them, loaded without the tool.
    """
    from . import TOOL_ARMS

    description, part = robot.description, robot.part
    if description is not None and part is not None:
        return description, part
    if robot.name not in TOOL_ARMS:
        raise ToolNotSupported(robot.name, TOOL_ARMS)
    raise InvalidInput(
        f"robot {robot.name!r}: expected the arm with the paper's tool (tq.robots.load("
        f"{robot.name!r}, tool=True)), got it without the tool"
    )
