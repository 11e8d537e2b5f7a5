"""Collision avoidance: a velocity damper on coal distances (robot–environment and self pairs)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from .._validation import RobotBinding, check_type
from ..collision.scene import SAFETY_DISTANCE
from ..exceptions import InvalidInput, InvalidType
from ..robot import Robot
from ..task import Rows, shared_full
from .damper import DamperTask, damper_bound

if TYPE_CHECKING:
    from ..collision import Distance


class CollisionAvoidance(DamperTask):
    r"""Keep collision pairs apart.

    For each pair closer than ``d_i``, with witness points ``p₁``, ``p₂`` and the unit
    normal ``n`` from body 1 to body 2 (coal):

    .. math::

        \dot d = n^T (J_{p_2} − J_{p_1})\,\dot q \;≥\; −ξ\,\frac{d − d_s}{d_i − d_s}

    Pairs of adjacent links are not in the robot's pair list; obstacles are paired with
    every moving robot geometry when they are added.

    Args:
        robot: The robot, with its obstacles already added.
        pairs: ``"all"`` (default), ``"environment"``, ``"self"``, or pairs of geometry names.
        exclude: Geometry names whose pairs are left out (e.g. the held part, meant to
            come close to the structure).
        gain: ``ξ`` [m/s].
        influence: ``d_i`` [m].
        safety_distance: ``d_s`` [m] (:data:`~taskqp.collision.SAFETY_DISTANCE`, 5 mm, by
            default: the loaders leave out the self pairs closer than it at home).
        weight: Weight of the slack within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`, ``pairs`` not a selection
            name nor pairs of names, or ``exclude`` not a collection of names.
        InvalidInput: Unknown selection, geometry names or pairs.
        InvalidParameter: A damper setting is not a finite number in its range.
        WrongRobot: (from :meth:`linearize`) evaluated on another robot than its own.
    """

    def __init__(
        self,
        robot: Robot,
        pairs: str | Iterable[tuple[str, str]] = "all",
        exclude: Iterable[str] = (),
        gain: float = 0.3,
        influence: float = 0.05,
        safety_distance: float = SAFETY_DISTANCE,
        weight: float = 1.0,
        name: str | None = None,
    ):
        check_type("robot", robot, Robot, "a taskqp.Robot")
        super().__init__(gain, influence, safety_distance, weight, name)
        self._pairs = self._select(robot, pairs, _names("exclude", exclude))
        self._binding = RobotBinding(robot, self._pairs)
        self._upper: dict[int, np.ndarray] = {}  # read-only +inf rows, per row count

    @property
    def pairs(self) -> list[int]:
        """Indices of the selected pairs in the robot's pair list (a copy)."""
        return list(self._pairs)

    @staticmethod
    def _select(
        robot: Robot, pairs: str | Iterable[tuple[str, str]], exclude: set[str]
    ) -> list[int]:
        geoms = robot.collision.model.geometryObjects
        known = set(robot.collision.geometry_names) | set(robot.collision.obstacles)
        unknown = exclude - known
        if unknown:
            raise InvalidInput(
                f"exclude: unknown geometries {sorted(unknown)}; valid: {sorted(known)}"
            )
        obstacles = set(robot.collision.obstacles)
        chosen = []
        wanted: set[frozenset[str]] | None = None
        if not isinstance(pairs, str):
            wanted = {frozenset(_names("pairs", p, 2)) for p in _items("pairs", pairs)}
            missing = set(wanted)
        elif pairs not in ("all", "environment", "self"):
            raise InvalidInput(
                f"pairs: expected 'all', 'environment', 'self' or name pairs, got {pairs!r}"
            )
        for k, cp in enumerate(robot.collision.model.collisionPairs):
            a, b = geoms[cp.first].name, geoms[cp.second].name
            if a in exclude or b in exclude:
                continue
            env = a in obstacles or b in obstacles
            if wanted is not None:
                if frozenset((a, b)) in wanted:
                    chosen.append(k)
                    missing.discard(frozenset((a, b)))
            elif pairs == "all" or (pairs == "environment") == env:
                chosen.append(k)
        if wanted is not None and missing:
            raise InvalidInput(
                f"pairs: not collision pairs of the robot: {[tuple(sorted(m)) for m in missing]}"
            )
        return chosen

    def distances(self, robot: Robot) -> list[Distance]:
        """The selected pairs' distances at the current state (all of them)."""
        self._binding.check(robot, self)
        return robot.collision.distances(self._pairs)

    def distance_jacobian(self, robot: Robot, d: Distance) -> np.ndarray:
        """``∂d/∂q = nᵀ (J_{p₂} − J_{p₁})``, shape ``(nv,)``."""
        sides = _Sides()
        n = d.normal.tolist()
        joint1, joint2 = d.joints
        norm = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
        if norm > 1e-12:
            if joint1:
                sides.add(0, -1.0 / norm, n, d.point1, joint1)
            if joint2:
                sides.add(0, 1.0 / norm, n, d.point2, joint2)
        return sides.rows(robot, 1)[0]

    def linearize(self, robot: Robot) -> Rows:
        """One row per pair closer than ``d_i``: ``ḋ ≥ −ξ (d − d_s)/(d_i − d_s)``.

        Raises:
            WrongRobot: ``robot`` is another model than the task was built for.
        """
        self._binding.check(robot, self)
        near = robot.collision.near_pairs(self._pairs, self._influence)
        m = len(near)
        if not m:
            return Rows(np.zeros((0, robot.nv)), np.zeros(0), np.zeros(0), np.zeros(0))
        pairs = robot.collision.pairs
        distances = np.array([distance for _k, distance, _result in near])
        lower = damper_bound(distances, self._gain, self._influence, self._safety_distance)
        sides = _Sides()
        for i, (k, _distance, result) in enumerate(near):
            n = result.normal.tolist()
            norm = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
            if norm <= 1e-12:  # touching exactly: no direction, a zero row
                continue
            _name1, _name2, joint1, joint2 = pairs[k]
            # only the moving sides' witness points are read (coal copies them)
            if joint1:
                sides.add(i, -1.0 / norm, n, result.getNearestPoint1(), joint1)
            if joint2:
                sides.add(i, 1.0 / norm, n, result.getNearestPoint2(), joint2)
        upper = shared_full(self._upper, m, np.inf)
        return Rows(sides.rows(robot, m), lower, upper, self.row_weights(m))


def _items(name: str, value: object) -> list[object]:
    """The entries of a collection given for ``name`` (a list, tuple or set; not a string)."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise InvalidType(name, "a collection (list, tuple, set)", value)
    return list(value)


def _names(name: str, value: object, count: int | None = None) -> set[str]:
    """Geometry names given for ``name``: strings, ``count`` of them if given."""
    items = _items(name, value)
    if (count is not None and len(items) != count) or not all(isinstance(v, str) for v in items):
        what = f"{count} geometry names" if count is not None else "geometry names (strings)"
        raise InvalidType(name, what, value)
    return {str(v) for v in items}


class _Sides:
    """The moving sides of some distances, each ``n·ṗ = (n, p × n)·(v, ω)`` of a joint.

    With ``(v, ω)`` a joint's spatial velocity in the world (Pinocchio's WORLD Jacobian:
    the velocity of the body point at the world origin), a witness point ``p`` of its body
    moves at ``v + ω × p``: one 6-vector per moving side, all of them times the joints'
    Jacobians in one product.
    """

    __slots__ = ("coefficients", "in_order", "indices", "joints")

    def __init__(self) -> None:
        self.indices: list[int] = []  # the distance of each side
        self.coefficients: list[list[float]] = []
        self.joints: list[int] = []
        self.in_order = True  # side k is distance k so far (one moving side each, none skipped)

    def add(self, i: int, scale: float, n: list[float], point: np.ndarray, joint: int) -> None:
        """Side of distance ``i``, with witness point ``point``.

        ``scale·n`` is its signed unit normal (``−n/‖n‖`` for the first geometry, whose
        motion adds ``−n·ṗ₁``).
        """
        sx, sy, sz = n[0] * scale, n[1] * scale, n[2] * scale
        px, py, pz = point.tolist()
        if i != len(self.indices):
            self.in_order = False
        self.indices.append(i)
        self.coefficients.append(
            [sx, sy, sz, py * sz - pz * sy, pz * sx - px * sz, px * sy - py * sx]
        )
        self.joints.append(joint)

    def rows(self, robot: Robot, m: int) -> np.ndarray:
        """``nᵀ (J_{p₂} − J_{p₁})`` of each of ``m`` distances, shape ``(m, nv)``."""
        if not self.indices:
            return np.zeros((m, robot.nv))
        # joint j's WORLD Jacobian is the world Jacobian of every joint (data.J, from
        # computeJointJacobians) on the columns of j's support
        sides = np.dot(self.coefficients, robot.data.J)
        sides *= robot.support_mask.take(self.joints, axis=0)
        if self.in_order and len(self.indices) == m:
            return sides  # one moving side per distance (robot–environment pairs)
        A = np.zeros((m, robot.nv))
        np.add.at(A, self.indices, sides)
        return A
