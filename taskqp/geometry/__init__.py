"""Geometry: planes and their transforms."""

from .plane import Plane

__all__ = ["Plane"]
