"""Geometry: planes, their transforms, and plane extraction from point clouds."""

from .fitting import (
    DegenerateCloud,
    PlaneFit,
    PlaneTracker,
    TrackedPlane,
    extract_planes,
    fit_plane,
    ransac_plane,
)
from .plane import Plane

__all__ = [
    "DegenerateCloud",
    "Plane",
    "PlaneFit",
    "PlaneTracker",
    "TrackedPlane",
    "extract_planes",
    "fit_plane",
    "ransac_plane",
]
