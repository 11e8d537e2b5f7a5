"""The collision scene of a robot: its coal geometry, obstacles, pairs and distances.

A :class:`CollisionScene` holds the robot's geometries (placed by the robot's kinematics at
each update), the obstacles fixed in the world, the pairs to check (self pairs of
non-adjacent links, every moving geometry against every obstacle) and a broad phase that
skips the pairs that cannot have come within reach. The robot's :attr:`~taskqp.Robot.collision`
is one; the collision task reads its distances.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._joints import BASE_RATES, PRISMATIC, ROTATIONS, is_one_of
from .._validation import as_se3, as_vector, check_name, check_number, check_type
from ..exceptions import InvalidInput, InvalidParameter
from ..geometry.plane import Plane

if TYPE_CHECKING:
    from ..robot import Robot

GJK_TOLERANCE = 1e-10

SAFETY_DISTANCE = 0.005
"""The distance [m] a collision pair keeps by default (``CollisionAvoidance``'s ``d_s``).

The loaders remove the self pairs of links closer than this at the robot's home: links
that rest within it by design (a hand's finger phalanges, an arm's shoulder against its
torso column) would otherwise hold level 0 infeasible from the first step.
"""


def adjacent(model: pin.Model, joint1: int, joint2: int) -> bool:
    """Whether two joints' links are one link or neighbours: their pairs are never checked."""
    return joint1 == joint2 or model.parents[joint1] == joint2 or model.parents[joint2] == joint1


@dataclass(slots=True)
class Distance:
    """The distance between the two geometries of a collision pair, world frame.

    Attributes:
        pair: Index of the pair in ``robot.collision.model.collisionPairs``.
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


class Pair(NamedTuple):
    """A collision pair: its two geometries' names and parent joints (0 = fixed in the world)."""

    name1: str
    name2: str
    joint1: int
    joint2: int


SKIN = 0.1
"""Margin [m] of the cached broad phase of :meth:`CollisionScene.distances` (see there)."""


class Candidates:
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


class CollisionScene:
    """The coal geometry of a robot and of the obstacles around it, and their distances.

    Args:
        robot: The robot whose kinematics place the geometries (its ``model`` and ``data``
            after each :meth:`~taskqp.Robot.update`).
        model: coal geometries of the robot's links, or None for none.
        self_collision: Add the self-collision pairs of non-adjacent links.

    Obstacles added with :meth:`add_box` or :meth:`add_plane` are paired with every robot
    geometry that moves.

    Attributes:
        model: The ``pin.GeometryModel`` (the robot's geometries, then the obstacles).
        data: Its ``pin.GeometryData``.
        excluded_pairs: The self pairs removed by :meth:`exclude_pairs_in_contact`.
    """

    def __init__(
        self, robot: Robot, model: pin.GeometryModel | None = None, self_collision: bool = True
    ):
        if model is not None:
            check_type("collision_model", model, pin.GeometryModel, "a pin.GeometryModel")
        self._robot = robot
        self.model = model if model is not None else pin.GeometryModel()
        self._robot_geometries = list(range(len(self.model.geometryObjects)))
        self._obstacle_ids: dict[str, int] = {}  # name → geometry id, in order of addition
        self.excluded_pairs: list[tuple[str, str]] = []
        if self_collision:
            self._add_self_pairs()
        self._new_collision_data()

    def moved(self) -> None:
        """The robot moved: place the geometries anew before the next distance."""
        self._geometry_stale = True

    @property
    def pairs(self) -> tuple[Pair, ...]:
        """Every collision pair, in pair index order."""
        return self._pairs

    def _add_self_pairs(self) -> None:
        """Pair the robot's geometries two by two, skipping those on adjacent links."""
        geoms = self.model.geometryObjects
        model = self._robot.model
        for i in self._robot_geometries:
            for j in self._robot_geometries:
                if j > i and not adjacent(model, geoms[i].parentJoint, geoms[j].parentJoint):
                    self.model.addCollisionPair(pin.CollisionPair(i, j))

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
        robot = self._robot
        saved = robot.q
        robot.update(q)
        geoms = self.model.geometryObjects
        obstacles = set(self._obstacle_ids.values())
        touching: set[frozenset[int]] = set()  # pairs of links (frames), not of geometries
        for d in self.distances():
            cp = self.model.collisionPairs[d.pair]
            if cp.first in obstacles or cp.second in obstacles or d.distance >= margin:
                continue
            touching.add(frozenset((geoms[cp.first].parentFrame, geoms[cp.second].parentFrame)))
        # a link made of several geometries (a URDF capsule: cylinder + spheres) overlaps its
        # neighbour through other pieces at other configurations: drop every pair of the links
        removed = []
        for k in reversed(range(len(self.model.collisionPairs))):
            cp = self.model.collisionPairs[k]
            frames = frozenset((geoms[cp.first].parentFrame, geoms[cp.second].parentFrame))
            if frames in touching:
                removed.append((geoms[cp.first].name, geoms[cp.second].name))
                self.model.removeCollisionPair(cp)
        removed.reverse()
        self.excluded_pairs.extend(removed)
        self._new_collision_data()
        robot.update(saved)
        return removed

    def _new_collision_data(self) -> None:
        """Fresh coal data after the pairs changed, with a tight GJK tolerance and no warm start.

        The default tolerance (1e-6) leaves witness points and distances noisy at the
        1e-8 m level, enough to blur the distance derivative on flat features. GJK starts
        from its default guess at every call, not from the previous call's answer: where
        the witness points are not unique (a capsule parallel to a face) a warm start
        returns other points, so the distances, witness points and normals, and the rows
        built from them, are a function of the current placements alone. On a convex
        hull of many vertices (a mesh's), coal's support search still starts from the
        vertex the pair's last call ended at: the distance then moves with it within GJK's
        convergence, by up to 0.5 µm on G1's hulls of 2000 vertices.
        """
        self.data = pin.GeometryData(self.model)
        for request in self.data.distanceRequests:
            request.gjk_tolerance = GJK_TOLERANCE
            request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
            with warnings.catch_warnings():  # the flag is deprecated, and still read by coal
                warnings.simplefilter("ignore", DeprecationWarning)
                request.enable_cached_gjk_guess = False
        self._geometry_stale = True
        # what distances() needs of each pair and geometry, read once from the models
        geoms = self.model.geometryObjects
        pairs = []
        pair_geoms = []
        for cp in self.model.collisionPairs:
            a, b = geoms[cp.first], geoms[cp.second]
            pairs.append(Pair(a.name, b.name, int(a.parentJoint), int(b.parentJoint)))
            pair_geoms.append((cp.first, cp.second))
        self._pairs = tuple(pairs)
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
        self._strokes = self._prismatic_strokes()
        self._reach = self._joint_reach()
        self._candidates: dict[tuple[tuple[int, ...], float], Candidates] = {}
        self._travel = 0.0  # bound on how far any obstacle point has moved, summed [m]

    def _joint_reach(self) -> NDArray[np.float64] | None:
        """Per velocity index, a bound ``ρ_i`` on how fast any robot point moves per unit of q̇_i.

        A point's displacement between two configurations is then at most ``Σ ρ_i |Δ_i|``,
        ``Δ = difference(q₀, q₁)``: along ``integrate(q₀, t Δ)`` every joint moves at a
        constant rate (a free flyer or a planar base at a constant twist in its own frame),
        and a point's speed is at most ``Σ ρ_i |Δ_i|``. For a rotation (a revolute joint,
        bounded or not, and the angular rates of a base) ``ρ_i`` bounds the point's distance
        to the joint's origin: the joint offsets down the chain, the
        geometry's placement and its bounding sphere; for a translation (a prismatic joint,
        a base's linear rates) it is 1. A prismatic joint lengthens the offsets above it by
        its largest ``|q|`` within its limits (:meth:`_prismatic_strokes`), so the bound
        holds while every prismatic joint is within them (:meth:`near_pairs` trusts no bound
        at a call where one is not). None (no such bound is kept) for a joint of another
        kind, a base joint below the root, a prismatic joint without finite limits, or an
        unbounded shape on the robot.
        """
        model = self._robot.model
        motions = []  # per joint: (its translation rates, its rotation rates), as v indices
        for j in range(1, model.njoints):
            joint = model.joints[j]
            kind = BASE_RATES.get(joint.shortname())
            if kind is not None and model.parents[j] == 0:
                linear, angular = kind
            elif joint.nv == 1 and joint.shortname() in ROTATIONS:
                linear, angular = (), (0,)
            elif is_one_of(joint, PRISMATIC):
                linear, angular = (0,), ()
            else:
                return None
            motions.append(([joint.idx_v + k for k in linear], [joint.idx_v + k for k in angular]))
        strokes = self._strokes
        if strokes is None:
            return None
        reach = np.zeros(model.nv)
        for obj, (centre, radius) in zip(self.model.geometryObjects, self._bounds, strict=True):
            j = int(obj.parentJoint)
            if j == 0:
                continue
            if not math.isfinite(radius):  # an unbounded shape on the robot: no bound at all
                return None
            extent = float(np.linalg.norm(obj.placement.translation) + np.linalg.norm(centre))
            extent += radius
            while j != 0:  # up the chain: joint j moves the geometry at most this fast
                moves, turns = motions[j - 1]
                for index in moves:
                    reach[index] = max(reach[index], 1.0)
                for index in turns:
                    reach[index] = max(reach[index], extent)
                extent += float(np.linalg.norm(model.jointPlacements[j].translation))
                extent += strokes[j][1] if j in strokes else 0.0  # a prismatic joint's stroke
                j = model.parents[j]
        return reach

    def _add_obstacle(self, name: str, shape: coal.CollisionGeometry, placement: pin.SE3) -> int:
        check_name("name", name)
        if self.model.existGeometryName(name):
            raise InvalidInput(f"obstacle {name!r}: a geometry of that name already exists")
        obj = pin.GeometryObject(name, 0, 0, placement, shape)
        gid = self.model.addGeometryObject(obj)
        for i in self._robot_geometries:
            if self.model.geometryObjects[i].parentJoint != 0:  # both fixed: no pair
                self.model.addCollisionPair(pin.CollisionPair(i, gid))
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
        obj = self.model.geometryObjects[gid]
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
        return [self.model.geometryObjects[g].name for g in self._robot_geometries]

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
        ``Σ ρ_i |Δ_i|`` per geometry, ``Δ`` the joint motion, see :meth:`_joint_reach`)
        cannot have closed the skin; a kept pair is computed again only once the motion
        bounds of the calls since its last computation, summed, could have brought it from
        that distance to within ``max_distance``. Obstacles moved with :meth:`move_obstacle`
        add how far any of their points went to the bounds. The result is the same as a
        fresh computation of every pair, at a fraction of the cost; on a robot whose joints
        give no bound (:meth:`_joint_reach`), the broad phase runs at every call.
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
            result = pin.computeDistance(self.model, self.data, k)
            out.append(self._distance(k, float(result.min_distance), result))
        return out

    def _update_geometry(self) -> None:
        """Place the collision geometries at the current ``q`` (once per update)."""
        if self._geometry_stale:
            pin.updateGeometryPlacements(self._robot.model, self._robot.data, self.model, self.data)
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
        q = self._robot.q  # a copy: safe to keep
        reach = self._reach
        if reach is not None and not self._within_strokes(q):
            reach = None  # a prismatic joint past its limits: the bound does not hold here
        if reach is None:  # no motion bound: a fresh broad phase each time
            max_distance = check_number("max_distance", max_distance, unit="m")
            self._check_pairs(indices)
            for k in self._broad_phase(np.asarray(indices, dtype=int), max_distance):
                result = pin.computeDistance(self.model, self.data, k)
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
        travel = self._travel
        # written so that a NaN anywhere rebuilds (and recomputes) rather than skips
        if cached is None or not (
            2.0 * float(np.dot(np.abs(self._motion(cached.q, q)), reach)) + (travel - cached.travel)
            < cached.skin
        ):
            pairs = self._broad_phase(np.asarray(indices, dtype=int), max_distance + SKIN)
            if len(self._candidates) >= 32:  # callers with many pair lists: keep it small
                self._candidates.clear()
            cached = self._candidates[key] = Candidates(q, travel, pairs, SKIN)
        elif cached.pairs:
            # both geometries of a pair may move (twice the largest robot point
            # displacement), and the obstacles may have been moved since
            step = 2.0 * float(np.dot(np.abs(self._motion(cached.last_q, q)), reach))
            cached.slack -= step + (travel - cached.last_travel)
        cached.last_q, cached.last_travel = q, travel
        if not cached.pairs:
            return []
        slack = cached.slack
        # the pairs that may have come within reach (a NaN slack is computed, not skipped;
        # a list's loop over a few dozen floats costs less than numpy's four calls)
        computed = [j for j, s in enumerate(slack.tolist()) if not s >= max_distance]
        model, data = self.model, self.data
        pairs = cached.pairs
        for j in computed:
            k = pairs[j]
            result = pin.computeDistance(model, data, k)
            distance = float(result.min_distance)
            slack[j] = distance
            if distance < max_distance:
                out.append((k, distance, result))
        return out

    def _prismatic_strokes(self) -> dict[int, tuple[int, float]] | None:
        """Per prismatic joint, its index in ``q`` and its largest ``|q|`` within its limits.

        None if one has an infinite limit (no lever above it is bounded).
        """
        model = self._robot.model
        out = {}
        for j in range(1, model.njoints):
            joint = model.joints[j]
            if is_one_of(joint, PRISMATIC):
                low = model.lowerPositionLimit[joint.idx_q]
                high = model.upperPositionLimit[joint.idx_q]
                if not (math.isfinite(low) and math.isfinite(high)):
                    return None
                out[j] = (joint.idx_q, max(abs(low), abs(high)))
        return out

    def _within_strokes(self, q: NDArray[np.float64]) -> bool:
        """Every prismatic joint within the stroke :meth:`_joint_reach` bounds its levers by."""
        strokes = self._strokes or {}
        return all(abs(q[index]) <= length for index, length in strokes.values())

    def _motion(self, start: NDArray[np.float64], end: NDArray[np.float64]) -> NDArray[np.float64]:
        """The joint motion the reach bounds apply to: ``difference(start, end)``.

        On revolute and prismatic joints, ``end − start``.
        """
        return pin.difference(self._robot.model, start, end)

    def _broad_phase(self, indices: NDArray[np.intp], max_distance: float) -> list[int]:
        """The pairs that may be within ``max_distance`` [m]: a lower bound on each distance.

        The bound is the gap between bounding spheres, or, when one geometry is a box, the
        distance from the other's bounding sphere to the box itself (much tighter for the
        large boxes of a structure). Unbounded shapes (half-spaces) are never skipped.
        """
        first, second = self._pair_geoms[indices, 0], self._pair_geoms[indices, 1]
        used = np.unique(np.concatenate([first, second]))
        oMg = self.data.oMg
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
            f"CollisionScene({len(self._robot_geometries)} robot geometries, "
            f"{len(self._obstacle_ids)} obstacles, {len(self._pairs)} pairs)"
        )
