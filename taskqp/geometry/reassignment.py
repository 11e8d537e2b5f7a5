"""The closest-plane reassignment: each point to its closest plane, each plane refitted.

The planes of an extraction are found one after the other, each on the points the previous
ones left: the first takes the strip of its neighbours' points within the threshold along
their common edges. Once all are found, each point within the threshold of a plane goes to
the closest one and each plane is refitted (:mod:`.least_squares`) on its own points.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .least_squares import DegenerateCloud, _fit, _oriented

# A plane inside the extraction: unit normal, offset, the indices of its points, rms [m].
# Plain tuples: the Plane and PlaneFit records are made once, for the planes reported.
_Fit = tuple[NDArray[np.float64], float, NDArray[np.intp], float]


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
