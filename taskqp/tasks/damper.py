"""The velocity damper of joint limits and collision avoidance (Faverjon & Tournassoud 1987)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._validation import check_positive
from ..exceptions import InvalidInput


def check_damper(gain: float, influence: float, security: float) -> tuple[float, float, float]:
    """Validate ``ξ > 0`` and ``d_i > d_s ≥ 0``."""
    xi = check_positive("gain", gain)
    d_i = check_positive("influence", influence)
    d_s = check_positive("security", security, allow_zero=True)
    if d_i <= d_s:
        raise InvalidInput(f"influence: expected a distance > security ({d_s}), got {d_i}")
    return xi, d_i, d_s


def damper_bound(
    distance: NDArray[np.float64], gain: float, influence: float, security: float
) -> NDArray[np.float64]:
    r"""Lower bound on ``ḋ``: ``−ξ (d − d_s)/(d_i − d_s)`` inside ``d_i``, ``−inf`` outside.

    Below ``d_s`` (a start already too close) the bound turns positive and pushes back out,
    at most at ``ξ``.
    """
    bound = (security - distance) * (gain / (influence - security))
    np.minimum(bound, gain, out=bound)
    bound[distance >= influence] = -np.inf
    return bound
