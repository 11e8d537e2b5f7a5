"""Collision avoidance: a velocity damper on coal distances (robot–environment and self pairs)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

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
        return _distance_rows(robot, [d])[0]

    def linearize(self, robot: Robot) -> Rows:
        """One row per pair closer than ``d_i``."""
        near = [
            d
            for d in robot.distances(self.pairs, max_distance=self.influence)
            if d.distance < self.influence
        ]
        if not near:
            return Rows(np.zeros((0, robot.nv)), np.zeros(0), np.zeros(0), np.zeros(0))
        A = _distance_rows(robot, near)
        dist = np.array([d.distance for d in near])
        lower = damper_bound(dist, self.gain, self.influence, self.security)
        return Rows(A, lower, np.full(len(near), np.inf), self.row_weights(len(near)))


def _distance_rows(robot: Robot, near: list[Distance]) -> np.ndarray:
    """``nᵀ (J_{p₂} − J_{p₁})`` of each distance, ``(m, nv)``.

    A witness point ``p`` on the body of joint ``j`` moves at ``v_j + ω_j × r`` (``r`` from
    the joint to ``p``), so ``n·ṗ = (n, r × n)·(v_j, ω_j)``: one 6-vector times the joint's
    world-aligned Jacobian per moving side.
    """
    A = np.zeros((len(near), robot.nv))
    model, data = robot.model, robot.data
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for i, d in enumerate(near):
        nx, ny, nz = d.normal.tolist()
        for sign, joint, point in ((-1.0, d.joints[0], d.point1), (1.0, d.joints[1], d.point2)):
            if joint == 0:  # fixed in the world
                continue
            ox, oy, oz = data.oMi[joint].translation.tolist()
            px, py, pz = point.tolist()
            rx, ry, rz = px - ox, py - oy, pz - oz
            c = np.array([nx, ny, nz, ry * nz - rz * ny, rz * nx - rx * nz, rx * ny - ry * nx])
            if sign < 0.0:
                c = -c
            A[i] += np.dot(c, pin.getJointJacobian(model, data, joint, frame))
    return A
