"""Closed-loop scenarios of the paper's experiments.

- :func:`run`: the depth sensor in the loop, in MuJoCo: an arm's (``"shelf"``,
  ``"redundancy"``) or a whole-body robot's head camera (``"humanoid"``, ``"mobile"``);
- :func:`run_kinematic`: the arm's stack against known planes, no sensor.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import TYPE_CHECKING, Any

from ..exceptions import InvalidInput
from .corner import Corner, make_corner
from .kinematic import KinematicConfig, run_kinematic
from .record import KinematicResult
from .sensing import SCENARIOS, SensingConfig, SensingResult, run_sensing

if TYPE_CHECKING:
    from .assembly import AssemblyRobot

WHOLE_BODY = ("humanoid", "mobile")
"""The whole-body scenarios (:mod:`taskqp.sims.humanoid`, :mod:`taskqp.sims.mobile`)."""


def whole_body_robot(scenario: str, name: str | None = None) -> AssemblyRobot:
    """The robot ``name`` of a whole-body scenario, its profile (None: the scenario's first).

    :data:`taskqp.sims.humanoid.HUMANOIDS` for ``"humanoid"``,
    :data:`taskqp.sims.mobile.MOBILES` for ``"mobile"``.

    Raises:
        InvalidInput: ``scenario`` is not one of :data:`WHOLE_BODY`, or ``name`` is none
            of its robots (the error lists them).
    """
    from .assembly import pick
    from .humanoid import HUMANOIDS
    from .mobile import MOBILES

    robots: dict[str, Mapping[str, AssemblyRobot]] = {"humanoid": HUMANOIDS, "mobile": MOBILES}
    if scenario not in robots:
        raise InvalidInput(f"scenario: expected one of {', '.join(robots)}, got {scenario!r}")
    return pick(robots[scenario], name, scenario)


def run(scenario: str = "shelf", progress: Any = None, **settings: Any) -> Any:
    """Run a scenario with the sensor in the loop.

    Args:
        scenario: ``"shelf"`` or ``"redundancy"`` (an arm and its tool's depth sensor), or
            ``"humanoid"`` or ``"mobile"`` (a whole-body robot and its head's camera).
        progress: Optional ``progress(t, duration)`` callback.
        **settings: Fields of :class:`SensingConfig` for an arm (``robot``, ``scheme``,
            ``noise``, ``calib_trans``, ``calib_rot``, ``seed``, ``duration``…), of
            :class:`~taskqp.sims.assembly.AssemblyConfig` for a whole-body robot
            (``robot``, ``scheme``, ``seed``…; ``sensor``, the camera's
            :class:`~taskqp.sims.camera.SensorSettings`, the robot's own if not given
            (:attr:`~taskqp.sims.assembly.AssemblyRobot.sensor`), None for known planes).

    Returns:
        An arm's :class:`SensingResult` (the times, q, measured and true distances, lost
        planes, timings), or the whole-body run's result
        (:class:`~taskqp.sims.humanoid.HumanoidResult`,
        :class:`~taskqp.sims.mobile.MobileResult`).

    Raises:
        InvalidInput: ``scenario`` is none of the four (the error lists them), or a
            setting is not one of the run's.
    """
    if scenario in WHOLE_BODY:
        from .assembly import AssemblyConfig
        from .humanoid import run_humanoid
        from .mobile import run_mobile

        settings.setdefault("sensor", whole_body_robot(scenario, settings.get("robot")).sensor)
        whole_body = AssemblyConfig(**_fields(AssemblyConfig, settings, scenario))
        runner = run_humanoid if scenario == "humanoid" else run_mobile
        return runner(whole_body, progress=progress)
    if scenario not in SCENARIOS:
        raise InvalidInput(
            f"scenario: expected one of {', '.join((*SCENARIOS, *WHOLE_BODY))}, got {scenario!r}"
        )
    config = SensingConfig(**_fields(SensingConfig, {"scenario": scenario, **settings}, scenario))
    return run_sensing(config, progress=progress)


def _fields(kind: type, settings: dict[str, Any], scenario: str) -> dict[str, Any]:
    """``settings``, checked to be fields of the dataclass ``kind`` (a named error if not)."""
    known = {f.name for f in fields(kind)}
    unknown = sorted(set(settings) - known)
    if unknown:
        raise InvalidInput(
            f"settings: expected fields of {kind.__name__} for the {scenario} run, got "
            f"{', '.join(unknown)}"
        )
    return settings


__all__ = [
    "SCENARIOS",
    "WHOLE_BODY",
    "Corner",
    "KinematicConfig",
    "KinematicResult",
    "SensingConfig",
    "SensingResult",
    "make_corner",
    "run",
    "run_kinematic",
    "run_sensing",
    "whole_body_robot",
]
