"""The collision scene: coal geometry, obstacles, pair selection, distances, broad phase."""

from .scene import GJK_TOLERANCE, SKIN, CollisionScene, Distance, Pair

__all__ = ["GJK_TOLERANCE", "SKIN", "CollisionScene", "Distance", "Pair"]
