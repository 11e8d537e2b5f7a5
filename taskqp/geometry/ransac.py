"""The robust fit of one plane: RANSAC on triplets of points, then a least-squares refit.

Hypotheses are the planes of random triplets of the cloud (half of them of neighbours in
the cloud's order), scored on a subset of the points; the best is refitted by least squares
(:mod:`.least_squares`) on the points within a band set by the noise (three robust standard
deviations of the residuals, between a quarter of the threshold and the threshold), a few
times, so that the points of a neighbouring plane near their common edge do not tilt it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_positive
from .least_squares import _cloud, _fit, fit_plane
from .plane import Plane
from .plane_fit import PlaneFit, footprint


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
