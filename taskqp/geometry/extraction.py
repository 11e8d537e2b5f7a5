"""Extracting several planes from a cloud: :func:`extract_planes` and its settings.

Planes expected in the cloud (the previous frame's) can be given as hints: each is refitted
on the points near it and takes them first. RANSAC (:mod:`.ransac`) then finds the other
planes one after the other, each on the points the previous ones left, and each is oriented
so that the sensor origin is on its positive (free) side (DESIGN §1). A plane whose points
mostly belong to nearly parallel planes found before it (a second estimate of a surface, or
its noise tail) is not reported. Finally each point goes to its closest plane and the planes
are refitted on their own points (:mod:`.reassignment`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_integer, check_positive, check_type
from ..exceptions import InvalidInput, InvalidType
from .least_squares import DegenerateCloud, _cloud, _fit, _oriented
from .plane import Plane, _one_point
from .plane_fit import PlaneFit, footprint
from .ransac import _ransac
from .reassignment import _Fit, _reassign

_PARALLEL = math.cos(math.radians(30.0))
"""Planes closer than 30° count as one surface for the duplicate rule. A second estimate of a
surface (a noise tail's plane, a mix of its points with a neighbour's) is within a few to
about 10° of it (seen up to 10° at 80 × 60 with Kinect noise); the faces of a structure
meet at larger angles (90° for boxes)."""


def check_search_points(value: int | None) -> int | None:
    """``search_points``: None or an integer of at least 3 (a triplet)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 3:
        raise InvalidInput(f"search_points: expected None or an integer ≥ 3, got {value!r}")
    return int(value)


@dataclass(frozen=True, kw_only=True)
class ExtractionConfig:
    """How :func:`extract_planes` searches a cloud; checked on construction.

    Attributes:
        max_planes: How many planes to look for (an integer ≥ 1).
        threshold: Inlier distance [m] (> 0).
        min_inliers: A plane with fewer inliers is not reported, and the search stops (an
            integer ≥ 3).
        iterations: RANSAC triplets per plane (an integer ≥ 1).
        search_points: If given and the cloud is larger, the planes are searched for on
            every s-th point (s the smallest stride that leaves at most this many; in a
            depth image's row-major order, every row, and every s-th column when s divides
            the width), then each point of the whole cloud goes to its closest plane and
            the planes are refitted on all their points: the search costs the same at any
            resolution, the refit keeps the accuracy of them all. A plane needs
            ``min_inliers / s`` points in the search and ``min_inliers`` in the end (None
            or an integer ≥ 3; None: search every point).

    Raises:
        InvalidParameter: ``max_planes``, ``min_inliers`` or ``iterations`` is not an
            integer in its range, or ``threshold`` not a finite number > 0.
        InvalidInput: ``search_points`` is not None or an integer of at least 3.
    """

    max_planes: int = 3
    threshold: float = 0.005
    min_inliers: int = 30
    iterations: int = 200
    search_points: int | None = None

    def __post_init__(self) -> None:
        checked = {
            "max_planes": check_integer("max_planes", self.max_planes, 1),
            "min_inliers": check_integer("min_inliers", self.min_inliers, 3),
            "iterations": check_integer("iterations", self.iterations, 1),
            "threshold": check_positive("threshold", self.threshold, unit="m"),
            "search_points": check_search_points(self.search_points),
        }
        for name, value in checked.items():  # as plain int and float
            object.__setattr__(self, name, value)


def extract_planes(
    points: ArrayLike,
    config: ExtractionConfig = ExtractionConfig(),
    *,
    origin: ArrayLike = (0.0, 0.0, 0.0),
    rng: np.random.Generator | None = None,
    hints: Sequence[Plane] = (),
) -> list[PlaneFit]:
    """Up to ``config.max_planes`` planes, the largest first, each oriented toward ``origin``.

    Args:
        points: ``(k, 3)`` cloud [m], in the sensor frame.
        config: How the cloud is searched: how many planes, the inlier distance, the fewest
            inliers of a plane, RANSAC's iterations and the search's share of the cloud.
        origin: The sensor origin in the cloud's frame: each normal points toward it.
        rng: Random generator (``numpy.random.Generator``; a seeded default if None).
        hints: Planes expected in the cloud, in its frame (e.g. the previous frame's,
            taken to the sensor's new pose). Each, in order, is refitted on the points
            within ``threshold`` of it (a hint a little off a surface becomes that
            surface's plane) and takes the points near the refit if they are enough for a
            plane and not a duplicate; RANSAC then searches the points left for the others,
            and every plane is refitted on its points (the closest-plane reassignment). A
            hint out of view finds too few points and is dropped: the planes reported are
            fitted on this cloud only.

    Raises:
        DegenerateCloud: The cloud is empty.
        InvalidType: ``points`` is not real numbers, ``config`` not an
            :class:`ExtractionConfig`, ``rng`` not a generator, or ``hints`` not a
            sequence of planes.
        NonFiniteValue: A coordinate is NaN or infinite.
        InvalidParameter: A coordinate is beyond ``MAX_COORDINATE``.
        InvalidInput: A hint is not a :class:`Plane`.
        InvalidShape: ``origin`` is not one point.
    """
    P = _cloud(points, minimum=1)
    check_type("config", config, ExtractionConfig, "a taskqp.geometry.ExtractionConfig")
    if rng is not None:
        check_type("rng", rng, np.random.Generator, "a numpy.random.Generator or None")
    o = _one_point("origin", origin)
    rng = rng if rng is not None else np.random.default_rng(0)
    t, min_inliers, search_points = config.threshold, config.min_inliers, config.search_points
    n = P.shape[0]
    stride = 1 if search_points is None or n <= search_points else -(-n // search_points)
    S = np.ascontiguousarray(P[::stride]) if stride > 1 else P
    # the search's share of min_inliers: a plane of min_inliers points has ~1/stride of them
    least = min_inliers if stride == 1 else math.ceil(min_inliers / stride)
    remaining = np.arange(S.shape[0])
    found: list[_Fit] = []
    for hint in _check_hints(hints):
        if len(found) == config.max_planes or remaining.size < max(least, 3):
            break
        cloud = S.take(remaining, axis=0)
        near = np.flatnonzero(np.abs(np.dot(cloud, hint.normal) + hint.offset) < t)
        if near.size < max(least, 3):
            continue  # not in view
        # refitted on the points near it, as a RANSAC hypothesis is: a hint a little off a
        # surface (tilted across it, or shifted) becomes that surface's plane
        try:
            normal, offset, rms = _fit(cloud.take(near, axis=0))
        except DegenerateCloud:
            continue
        near = np.flatnonzero(np.abs(np.dot(cloud, normal) + offset) < t)
        if near.size >= least and not _duplicate(S, normal, offset, t, near.size, found):
            found.append((*_oriented(normal, offset, o), remaining[near], rms))
            remaining = np.delete(remaining, near)
    hinted = bool(found)  # then refitted on this cloud below, even alone
    for _ in range(config.max_planes - len(found)):
        if remaining.size < max(least, 3):
            break
        cloud = S.take(remaining, axis=0)
        try:
            best = _ransac(cloud, t, config.iterations, rng)
            if best is None:  # no triplet spans a plane: a line (raises) or a point
                best = _fit(cloud)
        except DegenerateCloud:
            break
        normal, offset, rms = best
        inliers = np.flatnonzero(np.abs(np.dot(cloud, normal) + offset) < t)
        if inliers.size < least:
            break
        if _duplicate(S, normal, offset, t, inliers.size, found):
            remaining = np.delete(remaining, inliers)  # left to the reassignment
            continue
        found.append((*_oriented(normal, offset, o), remaining[inliers], rms))
        remaining = np.delete(remaining, inliers)
    if len(found) >= 2 or hinted:  # on the search's points (once if the whole cloud follows)
        found = _reassign(S, found, t, o, rounds=2 if stride == 1 else 1)
    if stride > 1 and found:  # the whole cloud: every point to its plane, each refitted
        found = _reassign(P, found, t, o, rounds=1)
    # a plane left with too few points of its own after the reassignment is not reported;
    # the largest first (the hinted ones were taken first)
    found.sort(key=lambda f: -f[2].size)
    return [
        PlaneFit(Plane.from_unit(nrm, off), inl, rms, *footprint(P.take(inl, axis=0), nrm))
        for nrm, off, inl, rms in found
        if inl.size >= min_inliers
    ]


def _duplicate(
    S: NDArray[np.float64],
    normal: NDArray[np.float64],
    offset: float,
    t: float,
    free: int,
    found: list[_Fit],
) -> bool:
    """Whether most points within ``t`` of a plane belong to nearly parallel planes found before.

    ``free`` of them belong to none. Such a plane is another estimate of a surface already
    found, or the noise tail beyond ``t`` of one: reported, it would split that surface's
    points with it (and as a hint, keep splitting them frame after frame). A plane at a
    larger angle (a narrow face beside a wide one, whose points lie within ``t`` of both) is
    not.
    """
    parallel = [f[2] for f in found if abs(float(f[0] @ normal)) > _PARALLEL]
    if not parallel:
        return False
    near = np.abs(np.dot(S, normal) + offset) < t
    shared = sum(int(np.count_nonzero(near.take(points))) for points in parallel)
    return shared > free


def _check_hints(hints: Sequence[Plane]) -> list[Plane]:
    if isinstance(hints, (str, bytes, Plane)) or not isinstance(hints, Sequence):
        raise InvalidType("hints", "a sequence of taskqp.Plane", hints)
    out = list(hints)
    for k, hint in enumerate(out):
        if not isinstance(hint, Plane):
            raise InvalidInput(f"hints[{k}]: expected a taskqp.Plane, got {type(hint).__name__}")
    return out
