"""Robot: a Pinocchio model and data, coal collision geometry, the configuration ``q``."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple, Union

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ._validation import (
    as_se3,
    as_vector,
    check_name,
    check_number,
    check_positive,
    check_type,
)
from .exceptions import InvalidFrame, InvalidInput, InvalidJoint, InvalidParameter
from .geometry.plane import Plane

_REFERENCES = {
    "local": pin.ReferenceFrame.LOCAL,
    "world": pin.ReferenceFrame.WORLD,
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}
GJK_TOLERANCE = 1e-10
Reference = Union[str, "pin.ReferenceFrame"]


@dataclass(slots=True)
class Distance:
    """The distance between the two geometries of a collision pair, world frame.

    Attributes:
        pair: Index of the pair in ``robot.collision_model.collisionPairs``.
        names: Names of the two geometries.
        distance: Signed distance [m] (negative when they penetrate).
        point1: Witness point on the first geometry [m].
        point2: Witness point on the second geometry [m].
        normal: Unit vector from the first geometry to the second.
        joints: Parent joints of the two geometries (0 = fixed in the world).
    """

    pair: int
    names: tuple[str, str]
    distance: float
    point1: NDArray[np.float64]
    point2: NDArray[np.float64]
    normal: NDArray[np.float64]
    joints: tuple[int, int]


class FrameState(NamedTuple):
    """A frame's kinematics at the robot's current configuration (read-only arrays).

    Attributes:
        transform: ``T_wf``, the frame's placement in the world, as a 4×4 matrix.
        jacobian: Its LOCAL Jacobian ``(6, nv)``: the frame's twist ``(v, ω)`` in its own
            axes as a function of ``q̇``.
    """

    transform: NDArray[np.float64]
    jacobian: NDArray[np.float64]


SKIN = 0.1
"""Margin [m] of the cached broad phase of :meth:`Robot.distances` (see there)."""


class _Candidates:
    """A broad phase's result, and bounds that say which pairs need no narrow phase.

    The broad phase stands while the motion bound since it was made stays within
    ``skin``. ``slack[j]`` is pair ``j``'s last exact distance less the motion bounds of the
    calls since, summed (a sum of per-call bounds bounds the whole motion, by the triangle
    inequality): a lower bound on its distance now, so its narrow phase is skipped only
    where it cannot have come within reach.
    """

    def __init__(self, q: NDArray[np.float64], travel: float, pairs: list[int], skin: float):
        self.q = q  # at the broad phase
        self.travel = travel  # the obstacles' travel bound then
        self.skin = skin  # the margin it was made with
        self.pairs = pairs
        self.slack = np.full(len(pairs), -np.inf)  # no exact distance yet
        self.last_q = q  # at the previous call
        self.last_travel = travel


_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}


# the joints whose configuration is a real number: integrating adds q̇ dt to it
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
_LINEAR = _REVOLUTE | _PRISMATIC


def _is_one_of(joint: pin.JointModel, kinds: set[str]) -> bool:
    """A joint of one of ``kinds`` with ``nq = nv = 1`` (not the unbounded, cos/sin ones)."""
    return joint.nq == 1 and joint.nv == 1 and joint.shortname() in kinds


def _is_revolute(joint: pin.JointModel) -> bool:
    """A one-angle revolute joint with ``nq = nv = 1`` (not the unbounded, cos/sin ones)."""
    return _is_one_of(joint, _REVOLUTE)


class Robot:
    """A kinematic tree with collision geometry and a current configuration.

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

    The robot holds ``q``; :meth:`update` sets it and recomputes frame placements and
    Jacobians, which every task then reads. Obstacles added with :meth:`add_box` or
    :meth:`add_plane` are paired with every robot geometry that moves.

    Raises:
        InvalidType: ``model`` is not a ``pin.Model``, ``collision_model`` not a
            ``pin.GeometryModel``, or ``name`` not a string.
        InvalidShape: ``home`` or a reference does not have ``nq`` entries.
        NonFiniteValue: ``home`` or a reference holds NaN or inf.
        InvalidInput: ``home`` holds a quaternion (a free flyer's, say) that is not of
            unit norm.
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
    ):
        check_type("model", model, pin.Model, "a pinocchio.Model")
        if collision_model is not None:
            check_type("collision_model", collision_model, pin.GeometryModel, "a pin.GeometryModel")
        self.model = model
        self.data = model.createData()
        self._nq = int(model.nq)  # the model is fixed: read once
        self._nv = int(model.nv)
        # per joint, 1 on the velocity columns of the joints that move it: joint j's WORLD
        # Jacobian is data.J times this mask
        self._support = np.zeros((model.njoints, self._nv))
        # every joint a one-angle revolute or a prismatic one: q lives in a vector space
        self._vector_space = all(_is_one_of(j, _LINEAR) for j in model.joints[1:])
        for j in range(1, model.njoints):
            for s in model.supports[j]:
                if s > 0:
                    joint = model.joints[s]
                    self._support[j, joint.idx_v : joint.idx_v + joint.nv] = 1.0
        self.name = check_name("name", name)
        self.source = source
        self.mjcf = mjcf
        self.collision_model = (
            collision_model if collision_model is not None else pin.GeometryModel()
        )
        self._robot_geometries = list(range(len(self.collision_model.geometryObjects)))
        self._obstacle_ids: dict[str, int] = {}  # name → geometry id, in order of addition
        self.excluded_pairs: list[tuple[str, str]] = []
        self._frame_names = [f.name for f in model.frames]
        # first frame of each name, as model.getFrameId returns
        self._frame_ids: dict[str, int] = {}
        for i, frame_name in enumerate(self._frame_names):
            self._frame_ids.setdefault(frame_name, i)
        self._joint_names = [model.names[j] for j in range(1, model.njoints)]
        self._references = {
            check_name("references", key): as_vector(f"references[{key!r}]", value, self._nq)
            for key, value in (references or {}).items()
        }
        self.home = pin.neutral(model) if home is None else home
        self._q = self.home.copy()
        self._frames: dict[str, FrameState] = {}
        if self_collision:
            self._add_self_pairs()
        self._new_collision_data()
        self.update(self._q)

    # ----------------------------------------------------------------- state
    @property
    def home(self) -> NDArray[np.float64]:
        """A reference configuration ``(nq,)`` [rad] (a copy); set: checked and copied.

        Raises:
            InvalidShape: Set to something other than ``nq`` entries.
            NonFiniteValue: Set to values holding NaN or inf.
        """
        return self._home.copy()

    @home.setter
    def home(self, value: ArrayLike) -> None:
        self._home = self._configuration("home", value)

    @property
    def references(self) -> dict[str, NDArray[np.float64]]:
        """Named reference configurations ``(nq,)`` each, from the SRDF (a copy)."""
        return {key: value.copy() for key, value in self._references.items()}

    def _configuration(self, name: str, value: ArrayLike) -> NDArray[np.float64]:
        """``value`` as a configuration: ``nq`` finite numbers, unit quaternions where due.

        A free flyer's orientation is a unit quaternion and an unbounded revolute or planar
        joint's angle a (cos, sin) pair: ``pin.isNormalized`` checks them to 1e-6.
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
            self._q = self._configuration("q", q)
        pin.computeJointJacobians(self.model, self.data, self._q)
        pin.updateFramePlacements(self.model, self.data)
        self._geometry_stale = True
        if self._frames:
            self._frames = {}
        self._com: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self._centroidal: NDArray[np.float64] | None = None

    def frame_state(self, name: str) -> FrameState:
        """The frame's placement and LOCAL Jacobian at the current ``q``, shared and read-only.

        Computed on first use after each :meth:`update` and handed to every task on the
        frame: the arrays are read-only (copy one before writing to it).

        Raises:
            InvalidFrame: The model has no such frame (the error lists them).
        """
        state = self._frames.get(name)
        if state is None:
            fid = self.frame_id(name)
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
        return self._configuration("q", q)  # a joint of another kind is refused here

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

    # ------------------------------------------------------------- collision
    def _add_self_pairs(self) -> None:
        """Pair the robot's geometries two by two, skipping those on adjacent links."""
        geoms = self.collision_model.geometryObjects
        parents = self.model.parents
        for i in self._robot_geometries:
            for j in self._robot_geometries:
                if j <= i:
                    continue
                ji, jj = geoms[i].parentJoint, geoms[j].parentJoint
                if ji == jj or parents[ji] == jj or parents[jj] == ji:
                    continue
                self.collision_model.addCollisionPair(pin.CollisionPair(i, j))

    def exclude_pairs_in_contact(self, q: ArrayLike, margin: float = 0.0) -> list[tuple[str, str]]:
        """Remove the self pairs of links closer than ``margin`` [m] at ``q`` (overlap by design).

        Every pair between two links found touching is removed, whichever of their
        geometries touched.

        Returns:
            The names of the removed pairs (also appended to ``excluded_pairs``).

        Raises:
            InvalidShape: ``q`` does not have ``nq`` entries.
            NonFiniteValue: ``q`` holds NaN or inf.
            InvalidParameter: ``margin`` is not a finite number.
        """
        margin = check_number("margin", margin, unit="m")
        saved = self.q
        self.update(q)
        geoms = self.collision_model.geometryObjects
        obstacles = set(self._obstacle_ids.values())
        touching: set[frozenset[int]] = set()  # pairs of links (frames), not of geometries
        for d in self.distances():
            cp = self.collision_model.collisionPairs[d.pair]
            if cp.first in obstacles or cp.second in obstacles or d.distance >= margin:
                continue
            touching.add(frozenset((geoms[cp.first].parentFrame, geoms[cp.second].parentFrame)))
        # a link made of several geometries (a URDF capsule: cylinder + spheres) overlaps its
        # neighbour through other pieces at other configurations: drop every pair of the links
        removed = []
        for k in reversed(range(len(self.collision_model.collisionPairs))):
            cp = self.collision_model.collisionPairs[k]
            frames = frozenset((geoms[cp.first].parentFrame, geoms[cp.second].parentFrame))
            if frames in touching:
                removed.append((geoms[cp.first].name, geoms[cp.second].name))
                self.collision_model.removeCollisionPair(cp)
        removed.reverse()
        self.excluded_pairs.extend(removed)
        self._new_collision_data()
        self.update(saved)
        return removed

    def _new_collision_data(self) -> None:
        """Fresh coal data after the pairs changed, with a tight GJK tolerance and no warm start.

        The default tolerance (1e-6) leaves witness points and distances noisy at the
        1e-8 m level, enough to blur the distance derivative on flat features. GJK starts
        from its default guess at every call, not from the previous call's answer: where
        the witness points are not unique (a capsule parallel to a face) a warm start
        returns other points, so the distances, witness points and normals, and the rows
        built from them, are a function of the current placements alone.
        """
        self.collision_data = pin.GeometryData(self.collision_model)
        for request in self.collision_data.distanceRequests:
            request.gjk_tolerance = GJK_TOLERANCE
            request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
            with warnings.catch_warnings():  # the flag is deprecated, and still read by coal
                warnings.simplefilter("ignore", DeprecationWarning)
                request.enable_cached_gjk_guess = False
        self._geometry_stale = True
        # what distances() needs of each pair and geometry, read once from the models
        geoms = self.collision_model.geometryObjects
        self._pairs = []
        pair_geoms = []
        for cp in self.collision_model.collisionPairs:
            a, b = geoms[cp.first], geoms[cp.second]
            self._pairs.append((a.name, b.name, int(a.parentJoint), int(b.parentJoint)))
            pair_geoms.append((cp.first, cp.second))
        self._bounds = []
        for obj in geoms:
            shape = obj.geometry
            shape.computeLocalAABB()
            self._bounds.append((np.array(shape.aabb_center), float(shape.aabb_radius)))
        self._radii = np.array([r for _c, r in self._bounds])  # inf for half-spaces
        self._box_half = [
            np.array(obj.geometry.halfSide) if isinstance(obj.geometry, coal.Box) else None
            for obj in geoms
        ]
        self._is_box = np.array([h is not None for h in self._box_half], dtype=bool)
        self._halves = np.array([h if h is not None else np.zeros(3) for h in self._box_half])
        self._pair_geoms = np.array(pair_geoms, dtype=int).reshape(-1, 2)
        self._reach = self._joint_reach()
        self._candidates: dict[tuple[tuple[int, ...], float], _Candidates] = {}
        self._travel = 0.0  # bound on how far any obstacle point has moved, summed [m]

    def _joint_reach(self) -> NDArray[np.float64] | None:
        """Per velocity index, a bound ``ρ_i`` on the distance of any robot point to joint i.

        A point's displacement over a joint motion ``Δq`` is then at most ``Σ ρ_i |Δq_i|``
        along the whole straight path (revolute joints: speed ``|q̇_i| ‖p − o_i‖``). The
        bound sums the joint offsets down the chain, the geometry's placement and its
        bounding sphere. None if a joint is not revolute (no such bound is kept).
        """
        model = self.model
        if any(not _is_revolute(model.joints[j]) for j in range(1, model.njoints)):
            return None
        reach = np.zeros(self.nv)
        for obj, (centre, radius) in zip(
            self.collision_model.geometryObjects, self._bounds, strict=True
        ):
            j = int(obj.parentJoint)
            if j == 0:
                continue
            if not math.isfinite(radius):  # an unbounded shape on the robot: no bound at all
                return None
            extent = float(np.linalg.norm(obj.placement.translation) + np.linalg.norm(centre))
            extent += radius
            while j != 0:  # up the chain: joint j moves the geometry at most this far out
                index = model.joints[j].idx_v
                reach[index] = max(reach[index], extent)
                extent += float(np.linalg.norm(model.jointPlacements[j].translation))
                j = model.parents[j]
        return reach

    def _add_obstacle(self, name: str, shape: coal.CollisionGeometry, placement: pin.SE3) -> int:
        check_name("name", name)
        if self.collision_model.existGeometryName(name):
            raise InvalidInput(f"obstacle {name!r}: a geometry of that name already exists")
        obj = pin.GeometryObject(name, 0, 0, placement, shape)
        gid = self.collision_model.addGeometryObject(obj)
        for i in self._robot_geometries:
            if self.collision_model.geometryObjects[i].parentJoint != 0:  # both fixed: no pair
                self.collision_model.addCollisionPair(pin.CollisionPair(i, gid))
        self._obstacle_ids[name] = int(gid)
        self._new_collision_data()
        return int(gid)

    def add_box(self, name: str, size: ArrayLike, placement: pin.SE3 | None = None) -> int:
        """Add a box obstacle fixed in the world.

        Args:
            name: Unique geometry name.
            size: Full side lengths ``(x, y, z)`` [m], each > 0.
            placement: ``T_w_box`` of the box centre, a ``pin.SE3`` or a 4×4 homogeneous
                matrix (identity if None).

        Returns:
            The geometry index.

        Raises:
            InvalidType: ``name`` is not a non-empty string, or ``placement`` neither a
                ``pin.SE3`` nor a matrix.
            InvalidInput: A geometry of that name exists, or ``placement`` is not a rigid
                transform.
            InvalidShape: ``size`` is not 3 lengths, or ``placement`` not 4×4.
            NonFiniteValue: ``size`` or ``placement`` holds NaN or inf.
            InvalidParameter: A side length is not > 0.
        """
        s = as_vector("size", size, 3)
        if not np.all(s > 0):
            raise InvalidParameter("size", s.tolist(), "three side lengths > 0 [m]")
        T = pin.SE3.Identity() if placement is None else as_se3("placement", placement)
        return self._add_obstacle(name, coal.Box(*s), T)

    def add_plane(self, name: str, plane: Plane) -> int:
        """Add a half-space obstacle: the material side (``δ < 0``) of ``plane``.

        Raises:
            InvalidType: ``name`` is not a non-empty string, or ``plane`` not a Plane.
            InvalidInput: A geometry of that name exists.
        """
        check_type("plane", plane, Plane, "a taskqp.Plane")
        shape = coal.Halfspace(np.asarray(plane.normal, float), -plane.offset)
        return self._add_obstacle(name, shape, pin.SE3.Identity())

    def move_obstacle(self, name: str, placement: pin.SE3 | NDArray[np.float64]) -> None:
        """Place an obstacle anew in the world (e.g. where a sensor now sees it).

        Args:
            name: The obstacle's name.
            placement: Its new ``T_w_obstacle``, a ``pin.SE3`` or a 4×4 homogeneous matrix.

        Raises:
            InvalidInput: Unknown obstacle, or ``placement`` is not a rigid transform.
            InvalidShape: ``placement`` is a matrix that is not 4×4.
            NonFiniteValue: ``placement`` holds NaN or inf.
        """
        gid = self._obstacle_ids.get(name) if isinstance(name, str) else None
        if gid is None:
            raise InvalidInput(f"obstacle {name!r}: expected one of {self.obstacles}")
        placement = as_se3("placement", placement)
        R, t = placement.rotation, placement.translation
        obj = self.collision_model.geometryObjects[gid]
        before = pin.SE3(obj.placement)  # (the attribute is a reference into the model)
        obj.placement = placement  # copied in
        self._geometry_stale = True
        centre, radius = self._bounds[gid]
        if not math.isfinite(radius):  # a half-space: no bound on how far it moved
            self._candidates.clear()
            return
        # a point within ‖c‖ + r of the origin moves by at most ‖Δt‖ + θ (‖c‖ + r)
        angle = math.hypot(*pin.log3(before.rotation.T.dot(R)).tolist())
        extent = math.hypot(*centre.tolist()) + radius
        self._travel += math.hypot(*(t - before.translation).tolist()) + angle * extent

    @property
    def obstacles(self) -> list[str]:
        """Names of the obstacles added to the robot."""
        return list(self._obstacle_ids)

    @property
    def geometry_names(self) -> list[str]:
        """Names of the robot's own collision geometries."""
        return [self.collision_model.geometryObjects[g].name for g in self._robot_geometries]

    @property
    def pair_names(self) -> list[tuple[str, str]]:
        """The two geometry names of each collision pair, in pair index order."""
        return [(name1, name2) for name1, name2, _j1, _j2 in self._pairs]

    def _check_pairs(self, indices: Sequence[int]) -> list[int]:
        """The indices as Python ints, each checked to be in ``[0, number of pairs)``.

        Raises:
            InvalidInput: One is not (the error says which, and the valid range).
        """
        count = len(self._pairs)
        expected = f"collision pair indices, integers in [0, {count - 1}]"
        try:
            flat = not isinstance(indices, (str, bytes)) and np.ndim(indices) == 1
        except ValueError:  # a ragged nesting
            flat = False
        if not flat:
            raise InvalidParameter("pairs", indices, expected)
        for k in indices:
            if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)):
                raise InvalidParameter("pairs", k, expected)
            if not 0 <= k < count:
                raise InvalidParameter("pairs", k, expected)
        return [int(k) for k in indices]

    def distances(
        self, pairs: Iterable[int] | None = None, max_distance: float | None = None
    ) -> list[Distance]:
        """Signed distances, witness points and normals of collision pairs at the current ``q``.

        Args:
            pairs: Pair indices, integers in ``[0, number of pairs)`` (all pairs if None).
            max_distance: If given, only the pairs closer than this [m] are returned, and a
                broad phase skips the pairs whose geometries' bounds are farther apart.

        Raises:
            InvalidParameter: A pair index is not one of the robot's pairs, or
                ``max_distance`` is not a finite number.

        With ``max_distance``, the broad phase keeps the pairs within ``max_distance +
        SKIN`` and reuses that list while the robot's motion since it was made (bounded by
        ``Σ ρ_i |Δq_i|`` per geometry, see :meth:`_joint_reach`) cannot have closed the
        skin; a kept pair is computed again only once the motion bounds of the calls since
        its last computation, summed, could have brought it from that distance to within
        ``max_distance``. Obstacles moved with :meth:`move_obstacle` add how far any of
        their points went to the bounds. The
        result is the same as a fresh computation of every pair, at a fraction of the cost.
        """
        if pairs is None:
            indices: Sequence[int] = range(len(self._pairs))
        else:
            check_type("pairs", pairs, Iterable, "an iterable of pair indices")
            indices = self._check_pairs(list(pairs))
        if max_distance is not None:
            return [self._distance(*near) for near in self.near_pairs(indices, max_distance)]
        self._update_geometry()
        out = []
        for k in indices:
            result = pin.computeDistance(self.collision_model, self.collision_data, k)
            out.append(self._distance(k, float(result.min_distance), result))
        return out

    def _update_geometry(self) -> None:
        """Place the collision geometries at the current ``q`` (once per update)."""
        if self._geometry_stale:
            pin.updateGeometryPlacements(
                self.model, self.data, self.collision_model, self.collision_data
            )
            self._geometry_stale = False

    def _distance(self, k: int, distance: float, result: coal.DistanceResult) -> Distance:
        name1, name2, joint1, joint2 = self._pairs[k]
        view = result.normal  # a view into coal's result, which the next call overwrites
        nx, ny, nz = view.tolist()
        norm = math.sqrt(nx * nx + ny * ny + nz * nz)
        return Distance(
            k,
            (name1, name2),
            distance,
            result.getNearestPoint1(),  # copies
            result.getNearestPoint2(),
            view * (1.0 / norm) if norm > 1e-12 else np.zeros(3),
            (joint1, joint2),
        )

    def near_pairs(
        self, indices: Sequence[int], max_distance: float
    ) -> list[tuple[int, float, coal.DistanceResult]]:
        """``(pair, distance, coal result)`` of the pairs closer than ``max_distance`` [m].

        What :meth:`distances` builds its records from, for callers that read coal's
        results directly (the collision task's rows). A result is valid until the pair's
        distance is computed again. A candidate whose last exact distance, less twice the
        motion bound since, is still beyond ``max_distance`` is not computed again (it
        cannot have come closer).

        Raises:
            InvalidParameter: A pair index is not one of the robot's pairs, or
                ``max_distance`` is not a finite number (checked when the pair list and
                the distance are new: the candidates kept for them stand for the check).
        """
        self._update_geometry()
        out: list[tuple[int, float, coal.DistanceResult]] = []
        reach = self._reach
        if reach is None:  # no motion bound: a fresh broad phase each time
            max_distance = check_number("max_distance", max_distance, unit="m")
            self._check_pairs(indices)
            for k in self._broad_phase(np.asarray(indices, dtype=int), max_distance):
                result = pin.computeDistance(self.collision_model, self.collision_data, k)
                if result.min_distance < max_distance:
                    out.append((k, float(result.min_distance), result))
            return out
        try:
            key = (tuple(indices), max_distance)
            cached = self._candidates.get(key)
        except TypeError:  # not an iterable of hashable values: refused just below
            cached = None
        if cached is None:  # a new pair list or distance: checked once
            max_distance = check_number("max_distance", max_distance, unit="m")
            self._check_pairs(indices)
            key = (tuple(indices), max_distance)
        q = self._q  # replaced, never written in place, by update: safe to keep
        travel = self._travel
        # written so that a NaN anywhere rebuilds (and recomputes) rather than skips
        if cached is None or not (
            2.0 * float(np.dot(np.abs(q - cached.q), reach)) + (travel - cached.travel)
            < cached.skin
        ):
            pairs = self._broad_phase(np.asarray(indices, dtype=int), max_distance + SKIN)
            if len(self._candidates) >= 32:  # callers with many pair lists: keep it small
                self._candidates.clear()
            cached = self._candidates[key] = _Candidates(q, travel, pairs, SKIN)
        elif cached.pairs:
            # both geometries of a pair may move (twice the largest robot point
            # displacement), and the obstacles may have been moved since
            step = 2.0 * float(np.dot(np.abs(q - cached.last_q), reach))
            cached.slack -= step + (travel - cached.last_travel)
        cached.last_q, cached.last_travel = q, travel
        if not cached.pairs:
            return []
        slack = cached.slack
        # the pairs that may have come within reach (a NaN slack is computed, not skipped;
        # a list's loop over a few dozen floats costs less than numpy's four calls)
        computed = [j for j, s in enumerate(slack.tolist()) if not s >= max_distance]
        model, data = self.collision_model, self.collision_data
        pairs = cached.pairs
        for j in computed:
            k = pairs[j]
            result = pin.computeDistance(model, data, k)
            distance = float(result.min_distance)
            slack[j] = distance
            if distance < max_distance:
                out.append((k, distance, result))
        return out

    def _broad_phase(self, indices: NDArray[np.intp], max_distance: float) -> list[int]:
        """The pairs that may be within ``max_distance`` [m]: a lower bound on each distance.

        The bound is the gap between bounding spheres, or, when one geometry is a box, the
        distance from the other's bounding sphere to the box itself (much tighter for the
        large boxes of a structure). Unbounded shapes (half-spaces) are never skipped.
        """
        first, second = self._pair_geoms[indices, 0], self._pair_geoms[indices, 1]
        used = np.unique(np.concatenate([first, second]))
        oMg = self.collision_data.oMg
        n = len(self._bounds)
        centres = np.zeros((n, 3))
        rotations = np.zeros((n, 3, 3))
        origins = np.zeros((n, 3))
        for g in used.tolist():  # the boost vector takes Python ints, not numpy ones
            if math.isfinite(self._radii[g]):
                placement = oMg[g]
                centres[g] = placement.act(self._bounds[g][0])
                if self._box_half[g] is not None:
                    rotations[g] = placement.rotation
                    origins[g] = placement.translation
        with np.errstate(invalid="ignore"):  # inf − inf for two half-spaces: keep the pair
            bound = (
                np.linalg.norm(centres[first] - centres[second], axis=1)
                - self._radii[first]
                - self._radii[second]
            )
            for box, other in ((second, first), (first, second)):
                is_box = self._is_box[box] & np.isfinite(self._radii[other])
                if np.any(is_box):
                    b, o = box[is_box], other[is_box]
                    local = np.einsum("kji,kj->ki", rotations[b], centres[o] - origins[b])
                    outside = np.maximum(np.abs(local) - self._halves[b], 0.0)
                    to_box = np.linalg.norm(outside, axis=1) - self._radii[o]
                    bound[is_box] = np.maximum(bound[is_box], to_box)
            clear = bound > max_distance
        return indices[~clear].tolist()

    def __repr__(self) -> str:
        return (
            f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, "
            f"{len(self._robot_geometries)} geometries, {len(self._obstacle_ids)} obstacles)"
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
