"""The collision scene: coal geometry, obstacles, pair selection, distances, broad phase."""

from .scene import (
    GJK_TOLERANCE,
    SAFETY_DISTANCE,
    SKIN,
    CollisionScene,
    Distance,
    Pair,
    adjacent,
)

__all__ = [
    "GJK_TOLERANCE",
    "SAFETY_DISTANCE",
    "SKIN",
    "CollisionScene",
    "Distance",
    "Pair",
    "adjacent",
]
