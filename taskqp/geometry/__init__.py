"""Geometry: planes, their transforms, and plane extraction from point clouds.

One module per step: :mod:`.plane` (the plane), :mod:`.plane_fit` (a fitted plane and its
footprint), :mod:`.least_squares` (a cloud's checks and its least-squares plane),
:mod:`.ransac` (the robust fit of one plane), :mod:`.extraction` (several planes of a cloud),
:mod:`.reassignment` (each point to its closest plane) and :mod:`.tracking` (named planes from
frame to frame).
"""

from .extraction import ExtractionConfig, extract_planes
from .least_squares import DegenerateCloud, fit_plane
from .plane import Plane
from .plane_fit import PlaneFit
from .ransac import ransac_plane
from .tracking import PlaneTracker, TrackedPlane

__all__ = [
    "DegenerateCloud",
    "ExtractionConfig",
    "Plane",
    "PlaneFit",
    "PlaneTracker",
    "TrackedPlane",
    "extract_planes",
    "fit_plane",
    "ransac_plane",
]
