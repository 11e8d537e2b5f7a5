"""The velocity damper of joint limits and collision avoidance (Faverjon & Tournassoud 1987)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._validation import check_positive
from ..exceptions import InvalidParameter
from ..task import InequalityTask


def check_damper(
    gain: float, influence: float, safety_distance: float
) -> tuple[float, float, float]:
    """Validate ``ξ > 0`` and ``d_i > d_s ≥ 0``.

    Raises:
        InvalidParameter: One is not a finite number in its range, or ``d_i ≤ d_s``.
    """
    xi = check_positive("gain", gain)
    d_i = check_positive("influence", influence)
    d_s = check_positive("safety_distance", safety_distance, allow_zero=True)
    if d_i <= d_s:
        raise InvalidParameter("influence", d_i, f"a distance > safety_distance ({d_s})")
    return xi, d_i, d_s


class DamperTask(InequalityTask):
    """An inequality task in velocity-damper form, with its three settings.

    ``gain`` ``ξ``, ``influence`` ``d_i`` and ``safety_distance`` ``d_s`` are checked whenever one
    is set (``ξ > 0``, ``d_i > d_s ≥ 0``).

    Args:
        gain: ``ξ`` (the rate at ``d_i``).
        influence: ``d_i``, the distance at which the damper starts acting.
        safety_distance: ``d_s``, the distance kept.
        weight: Weight of the slack within the level.
        name: Name in reports.

    Raises:
        InvalidParameter: A setting is not a finite number in its range, or ``d_i ≤ d_s``.
    """

    def __init__(
        self,
        gain: float,
        influence: float,
        safety_distance: float,
        weight: float = 1.0,
        name: str | None = None,
    ):
        xi, self._influence, self._safety_distance = check_damper(gain, influence, safety_distance)
        super().__init__(xi, weight, name)

    @property
    def gain(self) -> float:
        """``ξ > 0``, the rate allowed toward the limit at ``d_i``."""
        return self._gain

    @gain.setter
    def gain(self, value: float) -> None:
        self._gain = check_positive("gain", value)

    @property
    def influence(self) -> float:
        """``d_i > d_s``: the distance at which the damper starts acting."""
        return self._influence

    @influence.setter
    def influence(self, value: float) -> None:
        d_i = check_positive("influence", value)
        if d_i <= self._safety_distance:
            raise InvalidParameter(
                "influence", d_i, f"a distance > safety_distance ({self._safety_distance})"
            )
        self._influence = d_i

    @property
    def safety_distance(self) -> float:
        """``0 ≤ d_s < d_i``: the distance kept."""
        return self._safety_distance

    @safety_distance.setter
    def safety_distance(self, value: float) -> None:
        d_s = check_positive("safety_distance", value, allow_zero=True)
        if d_s >= self._influence:
            raise InvalidParameter(
                "safety_distance", d_s, f"a distance >= 0 and < influence ({self._influence})"
            )
        self._safety_distance = d_s


def damper_bound(
    distance: NDArray[np.float64],
    gain: float,
    influence: float | NDArray[np.float64],
    safety_distance: float | NDArray[np.float64],
) -> NDArray[np.float64]:
    r"""Lower bound on ``ḋ``: ``−ξ (d − d_s)/(d_i − d_s)`` inside ``d_i``, ``−inf`` outside.

    Below ``d_s`` (a start already too close) the bound turns positive and pushes back out,
    at most at ``ξ``. ``d_i`` and ``d_s`` are one value, or one per distance.
    """
    bound = (safety_distance - distance) * (gain / (influence - safety_distance))
    np.minimum(bound, gain, out=bound)
    bound[distance >= influence] = -np.inf
    return bound
