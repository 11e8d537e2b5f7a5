"""Robot: a Pinocchio model and data, coal collision geometry, the configuration ``q``."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, NamedTuple, Union

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ._validation import (
    as_vector,
    check_name,
    check_positive,
    check_type,
)
from .exceptions import InvalidFrame, InvalidInput, InvalidJoint

if TYPE_CHECKING:
    from .robots.description import ArmDescription, PartGeometry
from ._joints import LINEAR, is_one_of
from .collision import CollisionScene

_REFERENCES = {
    "local": pin.ReferenceFrame.LOCAL,
    "world": pin.ReferenceFrame.WORLD,
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}
Reference = Union[str, "pin.ReferenceFrame"]


class LimitedJoint(NamedTuple):
    """A joint with position limits (:attr:`Robot.limited_joints`)."""

    name: str
    index_q: int
    """Its coordinate's index in ``q``."""
    index_v: int
    """Its velocity's index in ``q̇``."""


class FrameState(NamedTuple):
    """A frame's kinematics at the robot's current configuration (read-only arrays).

    Attributes:
        transform: ``T_wf``, the frame's placement in the world, as a 4×4 matrix.
        jacobian: Its LOCAL Jacobian ``(6, nv)``: the frame's twist ``(v, ω)`` in its own
            axes as a function of ``q̇``.
    """

    transform: NDArray[np.float64]
    jacobian: NDArray[np.float64]


class Robot:
    """A kinematic tree and its current configuration, with its collision scene.

    Args:
        model: Pinocchio model (a fixed base, or a floating one: a free flyer or planar root
            joint, with ``nq ≠ nv``).
        collision_model: coal geometries of the links, or None for no collision geometry.
        name: Human-readable name.
        home: A reference configuration (defaults to the neutral one).
        self_collision: Add the self-collision pairs of non-adjacent links.
        source: Where the model comes from.
        mjcf: The MJCF text of the same robot, if it has one (for the MuJoCo worlds).
        references: Named reference configurations (an SRDF's ``group_state`` postures).
        description: The arm description the model was built from, if any.
        urdf: The URDF text the model was built from, if the loader keeps it.
        part: The part the robot holds (the description's, if None and it has one).

    The robot holds ``q``; :meth:`update` sets it and recomputes frame placements and
    Jacobians, which every task then reads (:meth:`frame_state`, once per update).

    Attributes:
        model: The Pinocchio model.
        data: Its data, at the current ``q``.
        collision: The :class:`~taskqp.collision.CollisionScene`: the links' geometry, the
            obstacles added to it (``robot.collision.add_box``…), the pairs and distances.
        description: The arm description the model was built from, if any.
        urdf: The URDF text the model was built from, if the loader kept it.

    Raises:
        InvalidType: ``model`` is not a ``pin.Model``, ``collision_model`` not a
            ``pin.GeometryModel``, or ``name`` not a string.
        InvalidShape: ``home`` or a reference does not have ``nq`` entries.
        NonFiniteValue: ``home`` or a reference holds NaN or inf.
        InvalidInput: ``home`` or a reference holds a quaternion (a free flyer's, say)
            that is not of unit norm.
    """

    def __init__(
        self,
        model: pin.Model,
        collision_model: pin.GeometryModel | None = None,
        *,
        name: str = "robot",
        home: ArrayLike | None = None,
        self_collision: bool = True,
        source: str = "",
        mjcf: str | None = None,
        references: Mapping[str, ArrayLike] | None = None,
        description: ArmDescription | None = None,
        urdf: str | None = None,
        part: PartGeometry | None = None,
    ):
        check_type("model", model, pin.Model, "a pinocchio.Model")
        self.model = model
        self.data = model.createData()
        self._nq = int(model.nq)  # the model is fixed: read once
        self._nv = int(model.nv)
        # per joint, 1 on the velocity columns of the joints that move it: joint j's WORLD
        # Jacobian is data.J times this mask
        support = np.zeros((model.njoints, self._nv))
        # every joint a one-angle revolute or a prismatic one: q lives in a vector space
        self._vector_space = all(is_one_of(j, LINEAR) for j in model.joints[1:])
        for j in range(1, model.njoints):
            for s in model.supports[j]:
                if s > 0:
                    joint = model.joints[s]
                    support[j, joint.idx_v : joint.idx_v + joint.nv] = 1.0
        support.setflags(write=False)
        self._support = support
        self.name = check_name("name", name)
        self.source = source
        self.mjcf = mjcf
        self.description = description
        self.urdf = urdf
        self._part = part if part is not None or description is None else description.part
        self._frame_names = [f.name for f in model.frames]
        # first frame of each name, as model.getFrameId returns
        self._frame_ids: dict[str, int] = {}
        for i, frame_name in enumerate(self._frame_names):
            self._frame_ids.setdefault(frame_name, i)
        self._joint_names = [model.names[j] for j in range(1, model.njoints)]
        self._references = {
            check_name("references", key): self.check_configuration(value, f"references[{key!r}]")
            for key, value in (references or {}).items()
        }
        self.home = pin.neutral(model) if home is None else home
        self._q = self.home.copy()
        self._frames: dict[str, FrameState] = {}
        self.collision = CollisionScene(self, collision_model, self_collision)
        self.update(self._q)

    # ----------------------------------------------------------------- state
    @property
    def home(self) -> NDArray[np.float64]:
        """A reference configuration ``(nq,)`` [rad] (a copy).

        Set: checked and copied.

        Raises:
            InvalidShape: Set to something other than ``nq`` entries.
            NonFiniteValue: Set to values holding NaN or inf.
        """
        return self._home.copy()

    @home.setter
    def home(self, value: ArrayLike) -> None:
        self._home = self.check_configuration(value, "home")

    @property
    def references(self) -> dict[str, NDArray[np.float64]]:
        """Named reference configurations ``(nq,)`` each, from the SRDF (a copy)."""
        return {key: value.copy() for key, value in self._references.items()}

    def check_configuration(self, value: ArrayLike, name: str = "q") -> NDArray[np.float64]:
        """``value`` as a configuration of this robot (a copy), checked.

        ``nq`` finite numbers, and unit quaternions where due: a free flyer's orientation is
        a unit quaternion and an unbounded revolute or planar joint's angle a (cos, sin)
        pair; ``pin.isNormalized`` checks them to 1e-6. Every configuration the robot or a
        task takes (``q``, ``home``, the references, a posture's target) is checked here.

        Args:
            value: The configuration ``(nq,)``.
            name: Its name in the error messages.

        Raises:
            InvalidType: ``value`` is not real numbers.
            InvalidShape: ``value`` does not have ``nq`` entries.
            NonFiniteValue: ``value`` holds NaN or inf.
            InvalidInput: A quaternion or a (cos, sin) pair is not of unit norm.
        """
        q = as_vector(name, value, self._nq)
        if not self._vector_space and not pin.isNormalized(self.model, q, 1e-6):
            raise InvalidInput(
                f"{name}: expected unit quaternions and (cos, sin) pairs in the joints that "
                f"have them (a free flyer's q[3:7], say; pin.normalize makes them so), got "
                f"{np.array2string(q, precision=4)}"
            )
        return q

    @property
    def q(self) -> NDArray[np.float64]:
        """Current configuration (a copy) [rad]."""
        return self._q.copy()

    @property
    def nq(self) -> int:
        """Dimension of the configuration."""
        return self._nq

    @property
    def nv(self) -> int:
        """Dimension of the velocity (number of degrees of freedom)."""
        return self._nv

    def update(self, q: ArrayLike | None = None) -> None:
        """Set ``q`` (if given) and recompute frame placements and joint Jacobians.

        Raises:
            InvalidType: ``q`` is not real numbers (text, complex).
            InvalidShape: ``q`` does not have ``nq`` entries.
            NonFiniteValue: ``q`` holds NaN or inf.
            InvalidInput: ``q`` holds a quaternion or a (cos, sin) pair not of unit norm.
        """
        if q is not None:
            self._q = self.check_configuration(q)
        pin.computeJointJacobians(self.model, self.data, self._q)
        pin.updateFramePlacements(self.model, self.data)
        if self._frames:
            self._frames = {}
        self._com: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self._centroidal: NDArray[np.float64] | None = None
        self.collision.moved()

    def frame_state(self, name: str) -> FrameState:
        """The frame's placement and LOCAL Jacobian at the current ``q``, shared and read-only.

        Computed on first use after each :meth:`update` and handed to every task on the
        frame: the arrays are read-only (copy one before writing to it).

        Raises:
            InvalidFrame: The model has no such frame (the error lists them).
        """
        state = self._frames.get(name) if isinstance(name, str) else None
        if state is None:
            fid = self.frame_id(name)  # raises InvalidFrame for an unknown name
            T = self.data.oMf[fid].homogeneous
            J = pin.getFrameJacobian(self.model, self.data, fid, pin.ReferenceFrame.LOCAL)
            T.setflags(write=False)
            J.setflags(write=False)
            state = self._frames[name] = FrameState(T, J)
        return state

    def integrate(self, qdot: ArrayLike, dt: float) -> NDArray[np.float64]:
        """Configuration reached from ``q`` by ``qdot`` [rad/s] applied for ``dt`` [s].

        Raises:
            InvalidType: ``qdot`` is not real numbers.
            InvalidShape: ``qdot`` does not have ``nv`` entries.
            NonFiniteValue: ``qdot`` holds NaN or inf.
            InvalidParameter: ``dt`` is not a finite number > 0.
        """
        step = check_positive("dt", dt, unit="s")
        v = as_vector("qdot", qdot, self.nv)  # a copy
        v *= step
        if self._vector_space:  # pin.integrate's result for such joints, without its call
            v += self._q
            return v
        return pin.integrate(self.model, self._q, v)

    def neutral(self) -> NDArray[np.float64]:
        """The neutral configuration of the model."""
        return pin.neutral(self.model)

    def random_configuration(
        self, rng: np.random.Generator, margin: float = 0.0
    ) -> NDArray[np.float64]:
        """A configuration drawn uniformly within the joint limits shrunk by ``margin`` [rad].

        Each coordinate is drawn within its limits clipped to ±π, shrunk by ``margin``. On a
        floating base, the free flyer's or planar joint's position is drawn within ±1 m of
        the origin (its limits are none), and an orientation or an unbounded angle uniformly
        (a unit quaternion from a normal 4-vector; ``(cos θ, sin θ)`` of a uniform ``θ``).

        Raises:
            InvalidType: ``rng`` is not a ``numpy.random.Generator``.
            InvalidInput: ``margin`` is not a finite number between 0 and half the smallest
                joint range.
        """
        check_type("rng", rng, np.random.Generator, "a numpy.random.Generator")
        margin = check_positive("margin", margin, allow_zero=True, unit="rad")
        lower = np.maximum(self.lower, -np.pi) + margin
        upper = np.minimum(self.upper, np.pi) - margin
        if np.any(lower > upper):
            raise InvalidInput(
                f"margin: expected 0 ≤ margin ≤ half the smallest joint range, got {margin}"
            )
        q = rng.uniform(lower, upper)
        if self._vector_space:
            return q
        for joint in self.model.joints[1:]:  # the coordinates that are no angle of a range
            i, kind = joint.idx_q, joint.shortname()
            if kind == "JointModelFreeFlyer":
                q[i : i + 3] = rng.uniform(-1.0, 1.0, 3)
                quaternion = rng.normal(size=4)
                q[i + 3 : i + 7] = quaternion / np.linalg.norm(quaternion)
            elif kind == "JointModelPlanar":
                angle = rng.uniform(-np.pi, np.pi)
                q[i : i + 4] = [*rng.uniform(-1.0, 1.0, 2), math.cos(angle), math.sin(angle)]
            elif joint.nq == 2 and joint.nv == 1:  # an unbounded revolute joint
                angle = rng.uniform(-np.pi, np.pi)
                q[i : i + 2] = [math.cos(angle), math.sin(angle)]
        return self.check_configuration(q)  # a joint of another kind is refused here

    # ---------------------------------------------------------------- limits
    @property
    def lower(self) -> NDArray[np.float64]:
        """Lower joint position limits [rad]."""
        return np.array(self.model.lowerPositionLimit, dtype=float)

    @property
    def upper(self) -> NDArray[np.float64]:
        """Upper joint position limits [rad]."""
        return np.array(self.model.upperPositionLimit, dtype=float)

    @property
    def velocity_limits(self) -> NDArray[np.float64]:
        """Joint velocity limits [rad/s]."""
        return np.array(self.model.velocityLimit, dtype=float)

    # ---------------------------------------------------------------- frames
    @property
    def frame_names(self) -> list[str]:
        """Every frame name of the model."""
        return list(self._frame_names)

    @property
    def joint_names(self) -> list[str]:
        """Names of the joints (excluding the universe), in velocity order."""
        return list(self._joint_names)

    @property
    def limited_joints(self) -> tuple[LimitedJoint, ...]:
        """The joints with position limits, in velocity order.

        A one-coordinate joint (revolute or prismatic, ``nq = nv = 1``) whose lower and
        upper limits are both finite. A free flyer, a planar base and an unbounded revolute
        joint ((cos, sin) in ``q``) have none.
        """
        lower, upper = self.model.lowerPositionLimit, self.model.upperPositionLimit
        return tuple(
            LimitedJoint(self.model.names[j], joint.idx_q, joint.idx_v)
            for j, joint in enumerate(self.model.joints)
            if j > 0
            and joint.nq == 1
            and joint.nv == 1
            and math.isfinite(lower[joint.idx_q])
            and math.isfinite(upper[joint.idx_q])
        )

    @property
    def velocity_names(self) -> list[str]:
        """The name of each coordinate of ``q̇``, in order.

        Its joint's name, with ``[i]`` on a joint of several (a free flyer's six, a planar
        base's three).
        """
        names = []
        for j in range(1, self.model.njoints):
            nv = self.model.nvs[j]
            names += (
                [self.model.names[j]]
                if nv == 1
                else [f"{self.model.names[j]}[{i}]" for i in range(nv)]
            )
        return names

    def frame_id(self, name: str) -> int:
        """Index of a frame. Raises :class:`InvalidFrame` with the valid names."""
        try:
            return self._frame_ids[name]
        except (KeyError, TypeError):
            raise InvalidFrame(str(name), self._frame_names) from None

    def joint_velocity_index(self, joint: str | int) -> int:
        """Index in ``q̇`` of a one-degree-of-freedom joint given by name or by that index."""
        if isinstance(joint, (int, np.integer)) and not isinstance(joint, bool):
            if 0 <= int(joint) < self.nv:
                return int(joint)
            raise InvalidJoint(int(joint), self._joint_names)
        if isinstance(joint, str) and joint in self._joint_names:
            jid = self.model.getJointId(joint)
            if self.model.nvs[jid] != 1:
                raise InvalidInput(f"joint {joint!r}: expected a 1-DoF joint")
            return int(self.model.idx_vs[jid])
        raise InvalidJoint(joint, self._joint_names)

    def center_of_mass(self) -> NDArray[np.float64]:
        """The centre of mass ``c(q)`` [m], world frame, shape ``(3,)`` (a copy)."""
        return self._center_of_mass()[0].copy()

    def center_of_mass_jacobian(self) -> NDArray[np.float64]:
        """``∂c/∂q`` ``(3, nv)``: the centre of mass's velocity as a function of ``q̇`` (a copy)."""
        return self._center_of_mass()[1].copy()

    def _center_of_mass(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(c, J_c)`` at the current ``q``, computed once per update."""
        if self._com is None:
            J = np.array(pin.jacobianCenterOfMass(self.model, self.data, self._q, False))
            self._com = (np.array(self.data.com[0]), J)
        return self._com

    def centroidal_map(self) -> NDArray[np.float64]:
        """``A_g`` ``(6, nv)``: the centroidal momentum ``h = (p, L) = A_g q̇`` (read-only).

        ``p`` is the linear momentum [kg m/s] and ``L`` the angular momentum about the centre
        of mass [kg m²/s], both in world axes (Pinocchio's ``computeCentroidalMap``; Orin &
        Goswami 2008). Computed once per update.
        """
        if self._centroidal is None:
            A = np.array(pin.computeCentroidalMap(self.model, self.data, self._q))
            A.setflags(write=False)
            self._centroidal = A
        return self._centroidal

    def frame_placement(self, name: str) -> pin.SE3:
        """``T_wf``: the frame's placement in the world (a copy)."""
        return pin.SE3(self.data.oMf[self.frame_id(name)])

    def frame_jacobian(self, name: str, reference: Reference = "local") -> NDArray[np.float64]:
        """The frame Jacobian ``(6, nv)``: twist ``(v, ω)`` of the frame as a function of ``q̇``.

        Args:
            name: Frame name.
            reference: ``"local"`` (default), ``"world"`` or ``"local_world_aligned"``,
                or a ``pin.ReferenceFrame``.
        """
        fid = self.frame_id(name)
        return pin.getFrameJacobian(self.model, self.data, fid, _reference(reference))

    def point_jacobian(self, joint: int, point: ArrayLike) -> NDArray[np.float64]:
        """``(3, nv)`` Jacobian of the world velocity of a point rigidly attached to a joint.

        Args:
            joint: Pinocchio joint index, ``0 ≤ joint < model.njoints`` (0, the world,
                gives zeros).
            point: The point, world coordinates [m].

        Raises:
            InvalidJoint: ``joint`` is not an integer index of a joint of the model (the
                error lists them).
            InvalidShape: ``point`` is not 3 coordinates.
            NonFiniteValue: ``point`` holds NaN or inf.
        """
        count = self.model.njoints
        if (
            isinstance(joint, (bool, np.bool_))
            or not isinstance(joint, (int, np.integer))
            or not 0 <= joint < count
        ):
            names = [f"{j} ({self.model.names[j]})" for j in range(count)]
            raise InvalidJoint(joint, names)
        p = as_vector("point", point, 3)
        joint = int(joint)
        if joint == 0:
            return np.zeros((3, self.nv))
        jac = pin.getJointJacobian(
            self.model, self.data, joint, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        r = p - self.data.oMi[joint].translation
        # v_point = v_origin + ω × r = v_origin − [r]× ω
        return jac[:3] - pin.skew(r) @ jac[3:]

    @property
    def part(self) -> PartGeometry | None:
        """The part the robot holds (its frame and size), if any; the description's by default."""
        return self._part

    @property
    def support_mask(self) -> NDArray[np.float64]:
        """``(njoints, nv)``, row ``j`` is 1 on the velocity columns of the joints moving ``j``.

        Joint ``j``'s WORLD Jacobian is ``data.J`` times row ``j`` (``data.J`` holds every
        joint's columns after :meth:`update`). Read-only.
        """
        return self._support

    def __repr__(self) -> str:
        scene = self.collision
        return (
            f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, "
            f"{len(scene.geometry_names)} geometries, {len(scene.obstacles)} obstacles)"
        )


def _reference(reference: Reference) -> pin.ReferenceFrame:
    if isinstance(reference, pin.ReferenceFrame):
        return reference
    try:
        return _REFERENCES[str(reference).lower()]
    except KeyError:
        raise InvalidInput(
            f"reference: expected one of {', '.join(_REFERENCES)}, got {reference!r}"
        ) from None
