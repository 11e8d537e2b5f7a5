"""Closed-loop scenarios of the paper's experiments.

- :func:`run`: the depth sensor in the loop, in MuJoCo (``"shelf"``, ``"redundancy"``);
- :func:`run_kinematic`: the same stack against known planes, no sensor.
"""

from __future__ import annotations

from typing import Any

from .corner import Corner, make_corner
from .kinematic import KinematicConfig, run_kinematic
from .record import KinematicResult
from .sensing import SCENARIOS, SensingConfig, SensingResult, run_sensing


def run(scenario: str = "shelf", progress: Any = None, **settings: Any) -> SensingResult:
    """Run a scenario with the sensor in the loop.

    Args:
        scenario: ``"shelf"`` or ``"redundancy"``.
        progress: Optional ``progress(t, duration)`` callback.
        **settings: Fields of :class:`SensingConfig` (``scheme``, ``noise``,
            ``calib_trans``, ``calib_rot``, ``seed``, ``duration``…).

    Returns:
        The trajectory: times, q, measured and true distances, lost planes, timings.
    """
    return run_sensing(SensingConfig(scenario=scenario, **settings), progress=progress)


__all__ = [
    "SCENARIOS",
    "Corner",
    "KinematicConfig",
    "KinematicResult",
    "SensingConfig",
    "SensingResult",
    "make_corner",
    "run",
    "run_kinematic",
    "run_sensing",
]
