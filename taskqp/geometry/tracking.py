"""Following named planes from frame to frame: :class:`PlaneTracker`.

The planes a frame gives come in RANSAC's order, which changes between frames: the tracker
matches them to the expected planes by normal direction and position, under gates that keep
only a structure's planes, averages each plane over the frames, and reports a plane with no
match, or too few inliers, as lost instead of inventing one.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .._validation import check_integer, check_name, check_number, check_positive, check_type
from ..exceptions import InvalidType
from .plane import Plane, _one_point
from .plane_fit import PlaneFit


def _project(plane: Plane, point: NDArray[np.float64]) -> NDArray[np.float64]:
    """The projection of a checked point onto a plane (:meth:`Plane.project` unchecked)."""
    return point - (float(plane.normal @ point) + plane.offset) * plane.normal


@dataclass
class TrackedPlane:
    """A plane the tracker follows.

    Attributes:
        plane: Its latest estimate (the expected plane until first seen).
        fit: The fit matched in the latest frame, or None if lost there.
        lost_frames: Consecutive frames without a match.
        matches: Frames with a match so far.
    """

    plane: Plane
    fit: PlaneFit | None = None
    lost_frames: int = 0
    matches: int = 0

    @property
    def lost(self) -> bool:
        """Whether the latest frame had no match for this plane."""
        return self.fit is None


@dataclass
class PlaneTracker:
    """Matches extracted planes to named expected planes, frame after frame.

    A fit is a candidate for a name when it passes the name's gates:

    1. **window**: its normal is within ``max_angle`` [deg] of the current estimate (the
       plane of the last match, or the expected one) and it passes within ``max_offset``
       [m] of the estimate's reference point. At the first match the estimate is the
       expected plane: the window is the calibration's stated uncertainty. The reference
       point starts at ``reference`` (the expected plane's point closest to it) and
       follows the plane;
    2. **continuity** (``max_turn``, ``max_jump``; once the name has been matched): the
       planes are static in their frame (the world, for a moving sensor), so between two
       matches a plane moves only by the error of its estimate: within ``max_turn`` [deg]
       of the estimate and ``max_jump`` [m] of its reference point;
    3. **extent** (``min_extent``): its footprint (:attr:`PlaneFit.extent`) is at least
       ``min_extent`` [m] wide, as a structure's plane is in view and a small object's
       face is not.

    Of the assignments of the candidates (each name one fit or none, each fit one name),
    the frame keeps the one that matches the most names, then with the smallest sum of
    angles to the estimates, among those whose planes fit the structure's model together:

    4. **mutual geometry** (``max_skew``): any two of its planes make the angle of their
       expected planes, within ``max_skew`` [deg];
    5. **contact** (``max_gap``): the planes of the structure meet along their edges (a
       corner's faces do), each on the free side of the others: for planes ``i`` and
       ``j``, the footprint of ``i`` comes up to ``j`` from its free side,
       ``|min_{p ∈ outline_i} δ_j(p)| ≤ max_gap``. A surface in front of the structure (a
       box's top above the shelf: the walls pass below it) or behind it (the floor: the
       walls end above it) fails;
    6. **acquisition** (``acquire_together``): until the first match, only an assignment
       of every name counts, so that a plane is first taken only with the others that
       confirm it (a name's first match is checked by 4–5 against the others).

    In 4 and 5 the other planes are those matched in the frame and the estimates of the
    names matched in an earlier frame and not in this one (in 5, only the matched plane's
    footprint against such an estimate). A name without a match is lost for the frame and
    keeps its estimate; a gate whose setting is None (or ``min_extent`` 0) is not applied.

    Args:
        expected: Name → expected plane.
        max_angle: Largest normal change accepted as the same plane [deg].
        max_offset: Largest distance of a fit from the reference point [m].
        min_inliers: A fit with fewer inliers does not count.
        reference: Where the planes are compared (e.g. the believed corner) [m]; a point far
            from where the planes are seen would turn a small rotation into a large offset.
        smoothing: Weight ``α ∈ (0, 1]`` of a new match in the estimate (1: the latest fit
            alone). For a static structure seen from a moving sensor, a plane in the world
            does not move, so ``α < 1`` averages the noise of successive frames. The first
            match replaces the expected plane whole.
        max_turn: Continuity: largest normal change from the estimate [deg], or None.
        max_jump: Continuity: largest distance of a fit from the estimate's reference point
            [m], or None.
        min_extent: Smallest footprint width of a fit [m] (0: any).
        max_skew: Mutual geometry: largest change of the angle between two planes from the
            angle between their expected planes [deg], or None.
        max_gap: Contact: how far a plane's footprint may stay from, or pass, each other
            plane [m], or None.
        acquire_together: Acquisition: the first match takes every name at once.
    """

    expected: Mapping[str, Plane]
    max_angle: float = 25.0
    max_offset: float = 0.15
    min_inliers: int = 30
    reference: tuple[float, float, float] = (0.0, 0.0, 0.0)
    smoothing: float = 1.0
    max_turn: float | None = None
    max_jump: float | None = None
    min_extent: float = 0.0
    max_skew: float | None = None
    max_gap: float | None = None
    acquire_together: bool = False
    planes: dict[str, TrackedPlane] = field(init=False)
    _points: dict[str, NDArray[np.float64]] = field(init=False)

    def __post_init__(self) -> None:
        check_type("expected", self.expected, Mapping, "a mapping of names to taskqp.Plane")
        for name, plane in self.expected.items():
            check_name("expected (a name)", name)
            check_type(f"expected[{name!r}]", plane, Plane, "a taskqp.Plane")
        self._check_settings()
        reference = _one_point("reference", self.reference)
        self.planes = {name: TrackedPlane(p) for name, p in self.expected.items()}
        self._points = {name: p.project(reference)[0] for name, p in self.expected.items()}

    def _check_settings(self) -> None:
        """The scalar settings, at construction and at each update (they may be set between).

        Raises:
            InvalidParameter: One is not a number (an integer for ``min_inliers``) in its
                range.
        """
        check_positive("max_angle", self.max_angle, unit="deg")
        check_positive("max_offset", self.max_offset, unit="m")
        check_integer("min_inliers", self.min_inliers, 3)
        check_number("smoothing", self.smoothing, 0.0, 1.0, low_open=True)
        check_positive("min_extent", self.min_extent, allow_zero=True, unit="m")
        for name, unit in (
            ("max_turn", "deg"),
            ("max_jump", "m"),
            ("max_skew", "deg"),
            ("max_gap", "m"),
        ):
            if getattr(self, name) is not None:
                check_positive(name, getattr(self, name), unit=unit)

    def _blend(self, tracked: TrackedPlane, measured: Plane, name: str) -> Plane:
        """``(1 − α)·estimate + α·measurement`` of the normal and of the reference point."""
        a = self.smoothing
        if tracked.matches == 0 or a >= 1.0:
            return measured
        old = tracked.plane
        normal = (1.0 - a) * old.normal + a * measured.normal
        norm = math.sqrt(float(normal @ normal))
        if norm < 1e-12:  # opposite normals (never matched: within max_angle < 90°)
            return measured
        normal /= norm
        point = self._points[name]
        on_old = _project(old, point)
        on_new = _project(measured, point)
        return Plane.from_unit(normal, -float(normal @ ((1.0 - a) * on_old + a * on_new)))

    def _candidates(self, name: str, fits: Sequence[PlaneFit]) -> dict[int, float]:
        """Gates 1–3: index → angle to the estimate [deg] of each fit that passes them."""
        tracked = self.planes[name]
        point = self._points[name]
        out = {}
        for j, fit in enumerate(fits):
            angle = _angle(tracked.plane, fit.plane)
            gap = abs(float(fit.plane.normal @ point) + fit.plane.offset)
            if angle > self.max_angle or gap > self.max_offset or fit.extent < self.min_extent:
                continue
            if tracked.matches and (
                (self.max_turn is not None and angle > self.max_turn)
                or (self.max_jump is not None and gap > self.max_jump)
            ):
                continue
            out[j] = angle
        return out

    def _fits_with(self, name: str, fit: PlaneFit, other: str, plane: Plane) -> bool:
        """Gates 4–5 of a fit for ``name`` against the plane of ``other``, one way."""
        if self.max_skew is not None:
            expected = _angle(self.expected[name], self.expected[other])
            if abs(_angle(fit.plane, plane) - expected) > self.max_skew:
                return False
        if self.max_gap is not None:
            if fit.outline is None:
                return False  # no footprint to show the contact
            nearest = float(np.min(fit.outline @ plane.normal)) + plane.offset
            if abs(nearest) > self.max_gap:
                return False
        return True

    def _assign(self, fits: Sequence[PlaneFit]) -> dict[str, int]:
        """The frame's assignment, name → index into ``fits`` (gates 1–6)."""
        names = list(self.planes)
        candidates = {name: self._candidates(name, fits) for name in names}
        seen = [name for name in names if self.planes[name].matches]
        # gates 4–5 for every pair of candidates, both ways, and against the estimates seen
        pair = {
            (a, j, b, k): self._fits_with(a, fits[j], b, fits[k].plane)
            and self._fits_with(b, fits[k], a, fits[j].plane)
            for a, b in itertools.combinations(names, 2)
            for j in candidates[a]
            for k in candidates[b]
            if j != k
        }
        held = {
            (a, j, b): self._fits_with(a, fits[j], b, self.planes[b].plane)
            for a in names
            for j in candidates[a]
            for b in seen
            if b != a
        }
        best: dict[str, int] = {}
        best_key = (0, 0.0)
        for combo in itertools.product(*([None, *candidates[n]] for n in names)):
            chosen = {n: j for n, j in zip(names, combo, strict=True) if j is not None}
            if len(set(chosen.values())) < len(chosen):
                continue  # a fit for two names
            if self.acquire_together and not seen and 0 < len(chosen) < len(names):
                continue
            if not all(
                pair[(a, j, b, k)] for (a, j), (b, k) in itertools.combinations(chosen.items(), 2)
            ):
                continue
            if not all(held[(a, j, b)] for a, j in chosen.items() for b in seen if b not in chosen):
                continue
            key = (len(chosen), -sum(candidates[n][j] for n, j in chosen.items()))
            if key > best_key:
                best, best_key = chosen, key
        return best

    def update(self, fits: Sequence[PlaneFit]) -> dict[str, TrackedPlane]:
        """Match the fits of one frame; unmatched names are marked lost (and keep their plane).

        Raises:
            InvalidType: ``fits`` is not a sequence of :class:`PlaneFit` (as
                :func:`extract_planes` returns); the tracker is left unchanged.
            InvalidParameter: A setting changed since construction is out of its range.
        """
        self._check_settings()
        if isinstance(fits, (str, bytes, PlaneFit)) or not isinstance(fits, Sequence):
            raise InvalidType("fits", "a sequence of PlaneFit (as extract_planes returns)", fits)
        for k, fit in enumerate(fits):
            check_type(f"fits[{k}]", fit, PlaneFit, "a PlaneFit (as extract_planes returns)")
        usable = [f for f in fits if f.count >= self.min_inliers]
        matched = self._assign(usable)
        for name, tracked in self.planes.items():
            if name not in matched:
                tracked.fit = None
                tracked.lost_frames += 1
                continue
            fit = usable[matched[name]]
            tracked.plane = self._blend(tracked, fit.plane, name)
            self._points[name] = _project(tracked.plane, self._points[name])
            tracked.matches += 1
            tracked.fit = fit
            tracked.lost_frames = 0
        return self.planes


def _angle(a: Plane, b: Plane) -> float:
    """The angle between two planes' normals [deg]."""
    return math.degrees(math.acos(min(1.0, max(-1.0, float(a.normal @ b.normal)))))
