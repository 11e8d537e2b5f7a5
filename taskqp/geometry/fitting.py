"""Plane extraction from point clouds: RANSAC, a least-squares refit, orientation, tracking.

The clouds come from a depth sensor, in its frame. A plane is found by RANSAC on triplets
of points, refitted by SVD on its inliers (the normal is the singular vector of the
smallest singular value of the centred inliers) over a band set by the noise (three
robust standard deviations of the residuals), and oriented so that the sensor origin is
on its positive (free) side (DESIGN §1). Several planes are found one after the other, each
on the points the previous ones left; finally each point goes to its closest plane and the
planes are refitted on their own points. A plane whose points mostly belong to nearly
parallel planes found before it (a second estimate of a surface, or its noise tail) is not
reported. Planes expected in the cloud (the previous frame's) can be given as hints: each
is refitted on the points near it and takes them first, and RANSAC searches only what the
hints leave. :class:`PlaneTracker` matches the planes of a frame to the expected ones by
normal direction (RANSAC's order changes between frames) and reports a plane with too few
inliers as lost instead of inventing one.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import (
    as_points,
    check_integer,
    check_name,
    check_number,
    check_positive,
    check_type,
    real_array,
)
from ..exceptions import (
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    InvalidType,
    NonFiniteValue,
)
from .plane import Plane

MAX_COORDINATE = 1e12
"""Largest coordinate [m] of a cloud's point: far beyond any sensor's range, and small
enough that the fits' sums of squares and cross products of cross products stay finite."""


class DegenerateCloud(InvalidInput):
    """A point cloud that defines no plane: empty, too few points, or collinear.

    Attributes:
        reason: What is wrong with it.
        count: Number of points received.
    """

    def __init__(self, reason: str, count: int):
        self.reason = reason
        self.count = count
        super().__init__(f"point cloud of {count} points: {reason}")


OUTLINE_DIRECTIONS = 8
"""In-plane directions of a fit's footprint (its outer inliers both ways along each, evenly
spread over 180°): the smallest width they give is within ``1 − cos(90°/8)`` (2 %) of the
footprint's smallest width."""

PATCH_CELL = 0.03
"""Cell of the grid on which a fit's footprint is its largest connected patch [m]: wider
than the gaps between a depth image's neighbouring points on a surface seen at a slant.
A plane's inliers are the points near the whole infinite plane, which holds stray points of
other surfaces where they cross it (the floor beside a wall's foot), apart from its patch."""


@dataclass(frozen=True)
class PlaneFit:
    """A plane fitted to points.

    Attributes:
        plane: The plane (normal toward the sensor origin when extracted).
        inliers: Indices of the points within the threshold, into the cloud given.
        rms: Root-mean-square distance of the inliers to the plane [m].
        outline: ``(2m, 3)`` inliers that bound the footprint, in the plane's frame (see
            :func:`footprint`); None when not known. An affine function of the points (a
            signed distance to another plane) is smallest and largest over the footprint's
            convex hull at its vertices, which the outline samples.
        extent: The footprint's smallest width [m] (see :func:`footprint`; 0 when not
            known).
    """

    plane: Plane
    inliers: NDArray[np.intp]
    rms: float
    outline: NDArray[np.float64] | None = None
    extent: float = 0.0

    @property
    def count(self) -> int:
        """Number of inliers."""
        return int(self.inliers.size)

    def transformed(self, transform: pin.SE3) -> PlaneFit:
        """The fit in another frame (``T_ab`` maps this fit's frame ``b`` to ``a``)."""
        outline = None
        if self.outline is not None:  # p_a = R p_b + t
            outline = self.outline @ transform.rotation.T + transform.translation
        plane = self.plane.transformed(transform)
        return PlaneFit(plane, self.inliers, self.rms, outline, self.extent)


def footprint(
    points: NDArray[np.float64], normal: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """``(outline, extent)`` of a planar cloud: its patch's outer points, its smallest width.

    The patch is the largest 8-connected set of occupied cells of a grid of
    :data:`PATCH_CELL` in the plane (:func:`_largest_patch`). With ``(u, v)`` an
    orthonormal basis of the plane and ``e_k = cos θ_k u + sin θ_k v``, ``θ_k = kπ/m``
    (``m`` = :data:`OUTLINE_DIRECTIONS`), row ``k`` of the outline is the patch's point of
    largest ``e_k·p`` and row ``m + k`` its point of smallest; the extent is
    ``min_k (max e_k·p − min e_k·p)`` over the patch [m].

    Args:
        points: ``(k, 3)`` points of the plane, ``k ≥ 1``.
        normal: The plane's unit normal.
    """
    u = np.cross(normal, (1.0, 0.0, 0.0) if abs(normal[0]) < 0.9 else (0.0, 1.0, 0.0))
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    patch = points[_largest_patch(points @ np.array((u, v)).T, PATCH_CELL)]
    theta = np.pi * np.arange(OUTLINE_DIRECTIONS) / OUTLINE_DIRECTIONS
    directions = np.outer(np.cos(theta), u) + np.outer(np.sin(theta), v)  # (m, 3)
    along = patch @ directions.T  # (k, m)
    widths = along.max(axis=0) - along.min(axis=0)
    outer = np.concatenate((along.argmax(axis=0), along.argmin(axis=0)))
    return patch[outer], float(widths.min())


def _largest_patch(coords: NDArray[np.float64], cell: float) -> NDArray[np.bool_]:
    """Which 2-D points lie in the largest 8-connected patch of occupied ``cell`` cells.

    Each occupied cell starts with its own label and takes the largest label among its
    occupied neighbours until none changes: the labels are then the connected patches'.
    A cloud wider than 256 cells takes cells of its width over 256 (a bounded grid).
    """
    low = coords.min(axis=0)
    cell = max(cell, float(np.max(coords.max(axis=0) - low)) / 256)
    ij = ((coords - low) // cell).astype(np.intp)
    shape = tuple(ij.max(axis=0) + 1)
    occupied = np.zeros(shape, dtype=bool)
    occupied[ij[:, 0], ij[:, 1]] = True
    labels = np.where(occupied, np.arange(occupied.size).reshape(shape), -1)
    while True:
        padded = np.pad(labels, 1, constant_values=-1)
        spread = labels.copy()
        for di in (0, 1, 2):
            for dj in (0, 1, 2):
                np.maximum(spread, padded[di : di + shape[0], dj : dj + shape[1]], out=spread)
        spread[~occupied] = -1
        if np.array_equal(spread, labels):
            break
        labels = spread
    counts = np.bincount(labels[ij[:, 0], ij[:, 1]])
    return labels[ij[:, 0], ij[:, 1]] == counts.argmax()


def _cloud(points: ArrayLike, minimum: int = 3) -> NDArray[np.float64]:
    """The cloud as a ``(k, 3)`` float array: real, finite, within ``MAX_COORDINATE``.

    Raises:
        InvalidType: Not real numbers (text, complex).
        InvalidShape: Not ``(k, 3)``.
        NonFiniteValue: A coordinate is NaN or infinite.
        InvalidParameter: A coordinate is beyond ``MAX_COORDINATE``.
        DegenerateCloud: Fewer than ``minimum`` points.
    """
    if type(points) is np.ndarray and points.dtype == np.float64:
        P = points  # a sensor's cloud: no copy
    else:
        P = real_array("points", points, ("k", 3))
    if P.ndim != 2 or P.shape[1] != 3:
        raise InvalidShape("points", ("k", 3), P.shape)
    largest = float(np.abs(P).max()) if P.size else 0.0
    if not largest <= MAX_COORDINATE:  # NaN compares False
        if not np.isfinite(P).all():
            raise NonFiniteValue("points")
        raise InvalidParameter("points", largest, f"coordinates within ±{MAX_COORDINATE:g} [m]")
    if P.shape[0] < minimum:
        raise DegenerateCloud(f"expected at least {minimum} points", P.shape[0])
    return P


def fit_plane(points: ArrayLike, collinear_tol: float = 1e-6) -> PlaneFit:
    """Least-squares plane through points: the normal is the direction of least scatter.

    Total least squares, from the eigenvectors of the 3×3 scatter matrix; the points count as
    collinear when the middle singular value is below ``collinear_tol`` times the largest.

    Raises:
        DegenerateCloud: Fewer than 3 points, or all on one line.
        NonFiniteValue: A coordinate is NaN or infinite.
    """
    P = _cloud(points)
    normal, offset, rms = _fit(P, collinear_tol)
    return PlaneFit(
        Plane.from_unit(normal, offset), np.arange(P.shape[0]), rms, *footprint(P, normal)
    )


_PARALLEL = math.cos(math.radians(30.0))
"""Planes closer than 30° count as one surface for the duplicate rule. A second estimate of a
surface (a noise tail's plane, a mix of its points with a neighbour's) is within a few to
about 10° of it (seen up to 10° at 80 × 60 with Kinect noise); the faces of a structure
meet at larger angles (90° for boxes)."""

# A plane inside the extraction: unit normal, offset, the indices of its points, rms [m].
# Plain tuples: the Plane and PlaneFit records are made once, for the planes reported.
_Fit = tuple[NDArray[np.float64], float, NDArray[np.intp], float]


def _fit(
    P: NDArray[np.float64], collinear_tol: float = 1e-6
) -> tuple[NDArray[np.float64], float, float]:
    """``(normal, offset, rms)`` of the least-squares plane of a checked cloud.

    The scatter matrix comes from the moments about the first point ``p₀``:
    ``QᵀQ − k c cᵀ`` with ``Q = P − p₀`` and ``c`` the mean of ``Q`` (the cancellation is
    at the scale of the cloud's spread, not of its distance). Its six entries are dot
    products of ``Q``'s three columns, each contiguous: for a few thousand points, several
    times faster than one matrix product of a ``(k, 3)`` array.

    Raises:
        DegenerateCloud: The points are collinear.
    """
    k = P.shape[0]
    # moments about one of the points, not the origin: no cancellation however far the
    # cloud lies (a collinear cloud 100 m away is still found collinear)
    origin = P[0]
    x, y, z = np.subtract(P.T, origin[:, None], order="C")  # Q's columns
    mx, my, mz = float(x.sum()) / k, float(y.sum()) / k, float(z.sum()) / k
    scatter = np.array(
        (
            (x.dot(x) - k * mx * mx, x.dot(y) - k * mx * my, x.dot(z) - k * mx * mz),
            (0.0, y.dot(y) - k * my * my, y.dot(z) - k * my * mz),
            (0.0, 0.0, z.dot(z) - k * mz * mz),
        )
    )
    eigenvalues, vectors = np.linalg.eigh(scatter, UPLO="U")
    s = np.sqrt(np.maximum(eigenvalues, 0.0)).tolist()  # singular values, ascending
    if s[1] <= collinear_tol * max(1.0, s[2]):
        raise DegenerateCloud("the points are collinear", k)
    normal = vectors[:, 0]  # unit length, from eigh
    nx, ny, nz = normal.tolist()
    offset = -float(normal @ origin) - (nx * mx + ny * my + nz * mz)
    return normal, offset, s[0] / math.sqrt(k)


def _oriented(
    normal: NDArray[np.float64], offset: float, point: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """The plane flipped if needed so that ``point`` is on its positive side."""
    return (normal, offset) if float(normal @ point) + offset >= 0.0 else (-normal, -offset)


def ransac_plane(
    points: ArrayLike,
    threshold: float = 0.005,
    iterations: int = 200,
    rng: np.random.Generator | None = None,
    score_points: int = 800,
) -> PlaneFit:
    """The plane with the most inliers among random triplets, refitted on its inliers.

    Args:
        points: ``(k, 3)`` cloud [m].
        threshold: Inlier distance [m].
        iterations: Number of triplets tried.
        rng: Random generator (seeded default if None: results are reproducible).
        score_points: Hypotheses are scored on at most this many points, drawn at random.

    Raises:
        DegenerateCloud: No triplet of the cloud spans a plane.
    """
    P = _cloud(points)
    t = check_positive("threshold", threshold)
    rng = rng if rng is not None else np.random.default_rng(0)
    found = _ransac(P, t, iterations, rng, score_points)
    if found is None:  # no triplet spans a plane: a fit on the whole cloud says why
        return fit_plane(P)
    normal, offset, rms = found
    inliers = np.flatnonzero(np.abs(np.dot(P, normal) + offset) < t)
    if not inliers.size:
        return PlaneFit(Plane.from_unit(normal, offset), inliers, rms)
    return PlaneFit(
        Plane.from_unit(normal, offset), inliers, rms, *footprint(P.take(inliers, 0), normal)
    )


def _ransac(
    P: NDArray[np.float64],
    t: float,
    iterations: int,
    rng: np.random.Generator,
    score_points: int = 800,
) -> tuple[NDArray[np.float64], float, float] | None:
    """:func:`ransac_plane` on a checked cloud: ``(normal, offset, rms)``, or None.

    None when no triplet spans a plane, or none has 3 inliers.

    Raises:
        DegenerateCloud: The refit's points are collinear.
    """
    n = P.shape[0]
    # Half the triplets are drawn anywhere, half near their first point in the cloud's
    # order (a depth image's pixels are row-major, so neighbours in order are neighbours in
    # space): a plane that holds 10 % of the points then still gets hypotheses of its own.
    picks = rng.integers(0, n, size=(3, iterations))
    half = iterations // 2
    window = max(8, min(n // 10, 400))
    steps = rng.integers(-window, window + 1, size=(2, half))
    local = picks[1:, :half]
    np.add(picks[0, :half], steps, out=local)
    np.maximum(local, 0, out=local)
    np.minimum(local, n - 1, out=local)
    corners = P.take(picks, axis=0)  # (3 points, iterations, 3 coordinates)
    a = corners[0]
    ux, uy, uz = (corners[1] - a).T
    vx, vy, vz = (corners[2] - a).T
    normals = np.array((uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx))  # (3, m)
    norms = np.sqrt(np.einsum("ij,ij->j", normals, normals))
    degenerate = norms <= 1e-12  # repeated or collinear points (near the cloud's ends)
    if degenerate.all():
        return None
    norms[degenerate] = np.inf  # a zero normal, whose offset is made infinite below
    normals /= norms
    offsets = -np.einsum("ij,ji->i", a, normals)
    offsets[degenerate] = np.inf  # no point is within any distance of it
    # score on a random subset of the points: the refit below uses them all
    scored = P if n <= score_points else P.take(rng.integers(0, n, size=score_points), 0)
    # preemptive scoring: every hypothesis on a quarter of the points (every fourth: spread
    # over the whole image, whose pixels come row by row), the best eighth of them on all the
    # scored points (a plane's share shows on a quarter already)
    first = scored[::4] if scored.shape[0] >= 12 else scored
    votes = np.count_nonzero(np.abs(np.dot(first, normals) + offsets) < t, axis=0)
    top = np.argsort(-votes, kind="stable")[: max(8, iterations // 8)]
    counts = np.count_nonzero(np.abs(np.dot(scored, normals[:, top]) + offsets[top]) < t, axis=0)
    if counts.max() < 3:
        return None
    best = int(top[counts.argmax()])
    normal, offset = normals[:, best], float(offsets[best])
    # Refit on a band set by the noise (3 robust σ of the residuals, between t/4 and t),
    # a few times: near the edge where two planes meet, the other plane's points fall
    # within the full threshold and would tilt a single least-squares refit.
    distance = np.abs(np.dot(P, normal) + offset)
    band = t
    core = np.flatnonzero(distance < band)
    normal, offset, rms = _fit(P.take(core, axis=0))
    for _ in range(4):
        distance = np.abs(np.dot(P, normal) + offset)
        within = distance[distance < band]
        # the noise scale from at most ~500 residuals (evenly strided): a median is enough
        sample = within[:: max(1, within.size // 500)]
        middle = sample.size // 2  # the (upper) median: a partition, not a sort
        sigma = 1.4826 * float(np.partition(sample, middle)[middle]) if sample.size else 0.0
        band = min(max(3.0 * sigma, t / 4), t)
        previous, core = core, np.flatnonzero(distance < band)
        if core.size < 3 or np.array_equal(core, previous):
            break
        normal, offset, rms = _fit(P.take(core, axis=0))
    return normal, offset, rms


def extract_planes(
    points: ArrayLike,
    max_planes: int = 3,
    threshold: float = 0.005,
    min_inliers: int = 30,
    iterations: int = 200,
    origin: ArrayLike = (0.0, 0.0, 0.0),
    rng: np.random.Generator | None = None,
    search_points: int | None = None,
    hints: Sequence[Plane] = (),
) -> list[PlaneFit]:
    """Up to ``max_planes`` planes, the largest first, each oriented toward ``origin``.

    Args:
        points: ``(k, 3)`` cloud [m], in the sensor frame.
        max_planes: How many planes to look for.
        threshold: Inlier distance [m].
        min_inliers: A plane with fewer inliers is not reported (and the search stops).
        iterations: RANSAC triplets per plane.
        origin: The sensor origin in the cloud's frame: each normal points toward it.
        rng: Random generator (``numpy.random.Generator``; a seeded default if None).
        search_points: If given and the cloud is larger, the planes are searched for on
            every s-th point (s the smallest stride that leaves at most this many; in a
            depth image's row-major order, every row, and every s-th column when s divides
            the width), then each point of the whole cloud goes to its closest plane and
            the planes are refitted on all their points: the search costs the same at any
            resolution, the refit keeps the accuracy of them all. A plane needs
            ``min_inliers / s`` points in the search and ``min_inliers`` in the end.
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
        InvalidType: ``points`` is not real numbers, ``rng`` not a generator, or
            ``hints`` not a sequence of planes.
        NonFiniteValue: A coordinate is NaN or infinite.
        InvalidParameter: A coordinate is beyond ``MAX_COORDINATE``; ``max_planes``,
            ``min_inliers`` or ``iterations`` is not an integer in its range (≥ 1, ≥ 3,
            ≥ 1), or ``threshold`` not a finite number > 0.
        InvalidInput: ``search_points`` is not None or an integer of at least 3, or a hint
            is not a :class:`Plane`.
        InvalidShape: ``origin`` is not one point.
    """
    P = _cloud(points, minimum=1)
    check_integer("max_planes", max_planes, 1)
    check_integer("min_inliers", min_inliers, 3)
    check_integer("iterations", iterations, 1)
    if rng is not None:
        check_type("rng", rng, np.random.Generator, "a numpy.random.Generator or None")
    t = check_positive("threshold", threshold, unit="m")
    o = as_points("origin", origin)
    if o.shape[0] != 1:
        raise InvalidShape("origin", (3,), np.shape(origin))
    o = o[0]
    rng = rng if rng is not None else np.random.default_rng(0)
    check_search_points(search_points)
    n = P.shape[0]
    stride = 1 if search_points is None or n <= search_points else -(-n // search_points)
    S = np.ascontiguousarray(P[::stride]) if stride > 1 else P
    # the search's share of min_inliers: a plane of min_inliers points has ~1/stride of them
    least = min_inliers if stride == 1 else math.ceil(min_inliers / stride)
    remaining = np.arange(S.shape[0])
    found: list[_Fit] = []
    for hint in _check_hints(hints):
        if len(found) == max_planes or remaining.size < max(least, 3):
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
    for _ in range(max_planes - len(found)):
        if remaining.size < max(least, 3):
            break
        cloud = S.take(remaining, axis=0)
        try:
            best = _ransac(cloud, t, iterations, rng)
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


def check_search_points(value: int | None) -> int | None:
    """``search_points``: None or an integer of at least 3 (a triplet)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 3:
        raise InvalidInput(f"search_points: expected None or an integer ≥ 3, got {value!r}")
    return int(value)


def _reassign(
    P: NDArray[np.float64],
    fits: list[_Fit],
    threshold: float,
    origin: NDArray[np.float64],
    rounds: int,
) -> list[_Fit]:
    """Give each point to its closest plane and refit each plane on its own points.

    The sequential search hands the first plane the strip of its neighbours that lies within
    the threshold along their common edge, which tilts it; the closest plane is the right
    owner of those points. A plane keeps its fit when its points are too few for one (or
    when they did not change, after the first round); its points are always its own.
    """
    PT = np.ascontiguousarray(P.T)  # (3, points): the planes' distances come row by row
    for round_ in range(rounds):
        normals = np.array([f[0] for f in fits])  # (planes, 3)
        offsets = np.array([[f[1]] for f in fits])
        distance = np.dot(normals, PT)
        distance += offsets
        np.abs(distance, out=distance)
        closest = distance.min(axis=0)
        free = closest < threshold  # the points near a plane not yet given to one
        refitted: list[_Fit] = []
        for k, old in enumerate(fits):
            own = free & (distance[k] == closest)  # a tie goes to the first plane
            free &= ~own
            mine = np.flatnonzero(own)
            if round_ > 0 and np.array_equal(mine, old[2]):
                refitted.append(old)  # an unchanged share means an unchanged fit
                continue
            try:
                if mine.size < 3:
                    raise DegenerateCloud("too few points", mine.size)
                normal, offset, rms = _fit(P.take(mine, axis=0))
            except DegenerateCloud:
                refitted.append((old[0], old[1], mine, old[3]))
                continue
            refitted.append((*_oriented(normal, offset, origin), mine, rms))
        fits = refitted
    return fits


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
        reference = as_points("reference", self.reference)
        if reference.shape[0] != 1:
            raise InvalidShape("reference", (3,), reference.shape)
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
