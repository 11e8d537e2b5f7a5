"""A MuJoCo world for a robot of any model: the true structure, and the robot posed from Pinocchio.

The arm's world (:class:`~taskqp.sims.world.World`) compiles the arm's own body tree. A robot
loaded from a URDF (Talos, TIAGo) is put in MuJoCo geometry by geometry instead: each of its
collision geometries (a mesh, read by MuJoCo from the same STL or OBJ file, or, from a file
MuJoCo cannot read such as COLLADA, the convex hull of Pinocchio's collision model; a
cylinder, a box, a sphere or a capsule) is a mocap body, placed where Pinocchio puts that
geometry at each ``q``, and the depth sensor's site is a mocap body at the camera frame.
MuJoCo only casts the sensor's rays here; the robot is driven kinematically, as in the
arm's world.

Geom groups: the structure and the floor in :data:`~taskqp.sims.world.STRUCTURE_GROUP` (0),
the robot and the part it holds in :data:`ROBOT_GROUP` (3). The sensor sees both: the robot
hides the structure behind it. Its returns on the robot are dropped
(``DepthSensor(filtered_groups=(ROBOT_GROUP,))``), as a self filter does with the robot's
model. The geometries on the camera's own link (the head that carries it) are left out: the
rays start inside them.
"""

from __future__ import annotations

from pathlib import Path

import coal
import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import check_positive, check_type
from ..exceptions import InvalidInput
from ..robot import Robot
from ..robots.description import PartGeometry
from .corner import Corner
from .world import STRUCTURE_GROUP

MUJOCO_MESH_FILES = (".stl", ".obj", ".msh")
"""The mesh files MuJoCo reads: a geometry from one is the file's mesh, as on disk."""

ROBOT_GROUP = 3
"""The geom group of the robot and its part: seen by the sensor, their returns filtered."""

SENSOR_GEOMGROUP = (1, 0, 0, 1, 0, 0)
"""The groups the sensor's rays see in a posed world: the structure and the robot."""


def _quat(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """MuJoCo's ``(w, x, y, z)`` of a rotation matrix."""
    q = pin.Quaternion(rotation)
    return np.array([q.w, q.x, q.y, q.z])


class PosedWorld:
    """The true structure and ``robot`` posed from Pinocchio, with a sensor site at a frame.

    Args:
        robot: The robot (its model and collision geometries are read, not changed).
        corner: Believed and true corner (the world holds the true one, of its structure's
            sizes).
        camera: The frame of the depth sensor (z along the optical axis, x right, y down:
            a ROS optical frame).
        part: The part the robot holds, a box at its frame (None: none).

    Attributes:
        model: The compiled MuJoCo model (the site ``"sensor"`` at ``camera``).
        data: Its data, at the last :meth:`set_q`.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot` or ``corner`` not a
            :class:`~taskqp.sims.Corner`.
        InvalidFrame: The robot has no frame ``camera`` or the part's frame.
        InvalidInput: A collision geometry is of a kind this world cannot show (the error
            names it and the kinds it can), or MuJoCo cannot read its mesh file.
    """

    def __init__(
        self,
        robot: Robot,
        corner: Corner,
        camera: str,
        part: PartGeometry | None = None,
    ):
        check_type("robot", robot, Robot, "a taskqp.Robot")
        check_type("corner", corner, Corner, "a taskqp.sims.Corner")
        self.corner = corner
        self._model = robot.model
        self._data = robot.model.createData()
        self._camera = robot.frame_id(camera)  # raises InvalidFrame with the frame names
        self._part = None if part is None else robot.frame_id(part.frame)
        head = robot.model.frames[self._camera].parentJoint
        # the robot's own geometries (not the obstacles its collision scene holds), but the
        # camera's link's: each posed from its joint, so that obstacles added later change
        # nothing here
        geometry = robot.collision.model
        own = (
            geometry.geometryObjects[geometry.getGeometryId(name)]
            for name in robot.collision.geometry_names
        )
        # the held part, if given, is drawn as its own body below (its box, coloured)
        held = None if part is None else f"{part.frame}_"
        shown = [
            obj
            for obj in own
            if obj.parentJoint != head and not (held and obj.name.startswith(held))
        ]
        spec = mujoco.MjSpec()
        spec.modelname = f"{robot.name}_corner"
        world = spec.worldbody
        world.add_light(pos=[0.5, 0.0, 3.0], dir=[0.0, 0.0, -1.0])
        world.add_geom(
            name="floor",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[3.0, 3.0, 0.1],
            rgba=[0.85, 0.85, 0.85, 1.0],
            group=STRUCTURE_GROUP,
        )
        T = corner.true
        for name, (centre, half) in corner.structure.boxes().items():
            world.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                pos=T.act(centre),
                quat=_quat(T.rotation),
                size=half,
                rgba=[0.75, 0.6, 0.45, 1.0],
                group=STRUCTURE_GROUP,
            )
        for obj in shown:
            body = world.add_body(name=obj.name, mocap=True)
            self._add_geom(spec, body, obj)
        if part is not None:
            body = world.add_body(name=part.frame, mocap=True)
            body.add_geom(
                name=f"{part.frame}_box",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=np.asarray(part.half, dtype=float),
                rgba=[0.9, 0.5, 0.1, 1.0],
                group=ROBOT_GROUP,
            )
        sensor = world.add_body(name="sensor_body", mocap=True)
        sensor.add_site(name="sensor")
        try:
            self.model = spec.compile()
        except ValueError as error:  # a mesh file MuJoCo cannot read, say
            raise InvalidInput(f"{robot.name}'s geometries in MuJoCo: {error}") from None
        self.data = mujoco.MjData(self.model)
        # each posed geometry: its mocap slot, its joint and its placement on the joint
        self._posed = [
            (self._slot(obj.name), int(obj.parentJoint), pin.SE3(obj.placement)) for obj in shown
        ]
        self._sensor_slot = self._slot("sensor_body")
        self._part_slot = None if part is None else self._slot(part.frame)
        self._robot = robot  # checks each configuration set_q is given
        self.set_q(robot.q)

    def _slot(self, body: str) -> int:
        """The mocap index of a body of the compiled model."""
        return int(self.model.body(body).mocapid[0])

    @staticmethod
    def _add_geom(spec: mujoco.MjSpec, body: mujoco.MjsBody, obj: pin.GeometryObject) -> None:
        """One collision geometry as a geom of ``body``, in the robot's group."""
        shape = obj.geometry
        kind = type(shape).__name__
        common = {"name": obj.name, "group": ROBOT_GROUP, "rgba": [0.6, 0.6, 0.65, 1.0]}
        convex = isinstance(shape, coal.ConvexBase)  # a mesh's hull (the loaders make one)
        if (convex or kind == "BVHModelOBBRSS") and Path(obj.meshPath).suffix.lower() in (
            MUJOCO_MESH_FILES
        ):
            mesh = spec.add_mesh(name=obj.name, file=obj.meshPath, scale=obj.meshScale)
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name, **common)
        elif convex:  # a file MuJoCo cannot read (COLLADA, say): the convex hull
            # Pinocchio's collision model holds, from its vertices (MuJoCo makes their hull)
            vertices = np.asarray(shape.points(), dtype=float)
            mesh = spec.add_mesh(name=obj.name, uservert=vertices.ravel().tolist())
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name, **common)
        elif kind == "Cylinder":
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                size=[shape.radius, shape.halfLength, 0.0],
                **common,
            )
        elif kind == "Box":
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=shape.halfSide, **common)
        elif kind == "Sphere":
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[shape.radius, 0, 0], **common)
        elif kind == "Capsule":
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[shape.radius, shape.halfLength, 0.0],
                **common,
            )
        else:
            raise InvalidInput(
                f"geometry {obj.name!r}: expected a mesh from a file, a cylinder, a box, a "
                f"sphere or a capsule, got {kind}"
            )

    def _place(self, slot: int, placement: pin.SE3) -> None:
        self.data.mocap_pos[slot] = placement.translation
        self.data.mocap_quat[slot] = _quat(placement.rotation)

    def set_q(self, q: ArrayLike, time: float | None = None) -> None:
        """Pose the robot at ``q`` and update the world's kinematics.

        Raises:
            InvalidShape: ``q`` does not have ``nq`` entries.
            NonFiniteValue: ``q`` holds NaN or inf.
            InvalidInput: ``q`` holds a quaternion or a (cos, sin) pair not of unit norm.
            InvalidParameter: ``time`` is not a finite number >= 0.
        """
        configuration = self._robot.check_configuration(q)
        model, data = self._model, self._data
        pin.forwardKinematics(model, data, configuration)
        pin.updateFramePlacements(model, data)
        for slot, joint, placement in self._posed:  # as pin.updateGeometryPlacements does
            self._place(slot, data.oMi[joint] * placement)
        self._place(self._sensor_slot, data.oMf[self._camera])
        if self._part is not None and self._part_slot is not None:
            self._place(self._part_slot, data.oMf[self._part])
        if time is not None:
            self.data.time = check_positive("time", time, allow_zero=True, unit="s")
        mujoco.mj_kinematics(self.model, self.data)
