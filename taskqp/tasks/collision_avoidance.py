"""Collision avoidance: a velocity damper on coal distances (robot–environment and self pairs)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..exceptions import InvalidInput
from ..task import InequalityTask, Rows
from .damper import check_damper, damper_bound

if TYPE_CHECKING:
    from ..robot import Distance, Robot


class CollisionAvoidance(InequalityTask):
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
        security: ``d_s`` [m].
        weight: Weight of the slack within the level.
        name: Name in reports.
    """

    def __init__(
        self,
        robot: Robot,
        pairs: str | Iterable[tuple[str, str]] = "all",
        exclude: Iterable[str] = (),
        gain: float = 0.3,
        influence: float = 0.05,
        security: float = 0.005,
        weight: float = 1.0,
        name: str | None = None,
    ):
        xi, d_i, d_s = check_damper(gain, influence, security)
        super().__init__(xi, weight, name)
        self.influence = d_i
        self.security = d_s
        self.pairs = self._select(robot, pairs, set(exclude))

    @staticmethod
    def _select(
        robot: Robot, pairs: str | Iterable[tuple[str, str]], exclude: set[str]
    ) -> list[int]:
        geoms = robot.collision_model.geometryObjects
        known = set(robot.geometry_names) | set(robot.obstacles)
        unknown = exclude - known
        if unknown:
            raise InvalidInput(
                f"exclude: unknown geometries {sorted(unknown)}; valid: {sorted(known)}"
            )
        obstacles = set(robot.obstacles)
        chosen = []
        wanted: set[frozenset[str]] | None = None
        if not isinstance(pairs, str):
            wanted = {frozenset(p) for p in pairs}
            missing = set(wanted)
        elif pairs not in ("all", "environment", "self"):
            raise InvalidInput(
                f"pairs: expected 'all', 'environment', 'self' or name pairs, got {pairs!r}"
            )
        for k, cp in enumerate(robot.collision_model.collisionPairs):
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
        return robot.distances(self.pairs)

    def distance_jacobian(self, robot: Robot, d: Distance) -> np.ndarray:
        """``∂d/∂q = nᵀ (J_{p₂} − J_{p₁})``, shape ``(nv,)``."""
        return _distance_rows(robot, [(d.normal, d.point1, d.point2, *d.joints)])[0]

    def linearize(self, robot: Robot) -> Rows:
        """One row per pair closer than ``d_i``."""
        near = robot.near_pairs(self.pairs, self.influence)
        if not near:
            return Rows(np.zeros((0, robot.nv)), np.zeros(0), np.zeros(0), np.zeros(0))
        pairs = robot._pairs
        A = _distance_rows(
            robot,
            [
                (r.normal, r.getNearestPoint1(), r.getNearestPoint2(), *pairs[k][2:])
                for k, _d, r in near
            ],
        )
        dist = np.array([distance for _k, distance, _result in near])
        lower = damper_bound(dist, self.gain, self.influence, self.security)
        return Rows(A, lower, np.full(len(near), np.inf), self.row_weights(len(near)))


_Side = tuple[np.ndarray, np.ndarray, np.ndarray, int, int]


def _distance_rows(robot: Robot, near: Sequence[_Side]) -> np.ndarray:
    """``nᵀ (J_{p₂} − J_{p₁})`` of each ``(normal, point1, point2, joint1, joint2)``.

    With ``(v, ω)`` a joint's spatial velocity in the world (Pinocchio's WORLD Jacobian:
    the velocity of the body point at the world origin), a witness point ``p`` of its body
    moves at ``v + ω × p``, so ``n·ṗ = (n, p × n)·(v, ω)``: one 6-vector per moving side,
    all of them times the joints' Jacobians in one product. Shape ``(m, nv)``.
    """
    rows: list[int] = []  # per moving side: its distance, coefficients and joint
    coefficients: list[list[float]] = []
    joints: list[int] = []
    for i, (normal, point1, point2, joint1, joint2) in enumerate(near):
        nx, ny, nz = normal.tolist()
        norm = math.sqrt(nx * nx + ny * ny + nz * nz)
        if norm <= 1e-12:  # touching exactly: no direction, no row
            continue
        for scale, joint, point in ((-1.0 / norm, joint1, point1), (1.0 / norm, joint2, point2)):
            if joint == 0:  # fixed in the world
                continue
            # the signed unit normal (−n for the first geometry, whose motion adds −n·ṗ₁)
            sx, sy, sz = nx * scale, ny * scale, nz * scale
            px, py, pz = point.tolist()
            rows.append(i)
            coefficients.append(
                [sx, sy, sz, py * sz - pz * sy, pz * sx - px * sz, px * sy - py * sx]
            )
            joints.append(joint)
    m = len(near)
    if not rows:
        return np.zeros((m, robot.nv))
    # joint j's WORLD Jacobian is the world Jacobian of every joint (data.J, from
    # computeJointJacobians) on the columns of j's support
    sides = np.dot(coefficients, robot.data.J)
    sides *= robot._support[joints]
    if rows == list(range(m)):  # one moving side per distance (robot–environment pairs)
        return sides
    A = np.zeros((m, robot.nv))
    np.add.at(A, rows, sides)
    return A
