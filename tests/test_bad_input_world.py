"""Bad input to the MuJoCo world, its occluders and the scenario settings: named errors.

Each case names the call, the exact error class and a fragment of its message; the scenario
settings are refused when the settings are made, before any model is loaded.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import taskqp as tq
from taskqp.sims import KinematicConfig, SensingConfig
from taskqp.sims.assembly import AssemblyConfig
from taskqp.sims.corner import Structure, make_corner
from taskqp.sims.world import Occluder, World, world_mjcf

NAN = float("nan")


@pytest.fixture(scope="module")
def world() -> World:
    robot = tq.robots.load("lwr4")
    return World(robot.description, make_corner(0.1, 10.0, 0))


def _desc():
    return tq.robots.load("lwr4").description


WORLD_CASES: dict[str, tuple[Callable[[World], object], type[Exception], str]] = {
    "occluder NaN centre": (
        lambda w: Occluder((NAN, 0.0, 0.0), (0.1, 0.1, 0.1)),
        tq.NonFiniteValue,
        "center: expected finite values",
    ),
    "occluder negative size": (
        lambda w: Occluder((0.5, 0.0, 0.5), (-0.1, 0.1, 0.1)),
        tq.InvalidParameter,
        r"size: expected three side lengths > 0 \[m\], got \[-0.1, 0.1, 0.1\]",
    ),
    "occluder 2-D centre": (
        lambda w: Occluder((0.5, 0.0), (0.1, 0.1, 0.1)),
        tq.InvalidShape,
        r"center: expected shape \(3,\), got \(2,\)",
    ),
    "occluder text centre": (
        lambda w: Occluder("here", (0.1, 0.1, 0.1)),
        tq.InvalidType,
        "center: expected real numbers",
    ),
    "world_mjcf tuples as occluders": (
        lambda w: world_mjcf(_desc(), w.corner, occluders=[(1, 2, 3)]),
        tq.InvalidType,
        r"occluders\[0\]: expected an Occluder\(center, size\), got tuple \(1, 2, 3\)",
    ),
    "world_mjcf one occluder, not a list": (
        lambda w: world_mjcf(_desc(), w.corner, occluders=Occluder((0, 0, 0), (1, 1, 1))),
        tq.InvalidType,
        r"occluders: expected a list or tuple of Occluder\(center, size\), got Occluder",
    ),
    "world_mjcf a name for desc": (
        lambda w: world_mjcf("lwr4", w.corner),
        tq.InvalidType,
        "desc: expected a taskqp.robots.ArmDescription, got str",
    ),
    "world_mjcf a pose for corner": (
        lambda w: world_mjcf(_desc(), w.corner.true),
        tq.InvalidType,
        "corner: expected a taskqp.sims.Corner, got SE3",
    ),
    "Structure thickness 0": (
        lambda w: Structure(thickness=0.0),
        tq.InvalidParameter,
        r"thickness: expected a finite number > 0 \[m\], got 0.0",
    ),
    "Structure depth NaN": (
        lambda w: Structure(depth=NAN),
        tq.InvalidParameter,
        "depth: expected a finite number > 0",
    ),
    "set_q of 6": (
        lambda w: w.set_q(np.zeros(6)),
        tq.InvalidShape,
        r"q: expected shape \(7,\), got \(6,\)",
    ),
    "set_q NaN": (lambda w: w.set_q([NAN] * 7), tq.NonFiniteValue, "q: expected finite values"),
    "set_q time NaN": (
        lambda w: w.set_q(np.zeros(7), NAN),
        tq.InvalidParameter,
        r"time: expected a finite number >= 0 \[s\], got nan",
    ),
    "site_pose unknown": (
        lambda w: w.site_pose("camera"),
        tq.InvalidInput,
        "site 'camera' not in the model; sites: .*sensor",
    ),
}


@pytest.mark.parametrize("call, error, message", WORLD_CASES.values(), ids=WORLD_CASES.keys())
def test_world_refuses(world: World, call, error: type[Exception], message: str) -> None:
    """Each bad input raises its named error."""
    with pytest.raises(error, match=message):
        call(world)


CONFIG_CASES: dict[str, tuple[Callable[[], object], type[Exception], str]] = {
    "resolution (80.5, 60)": (
        lambda: SensingConfig(resolution=(80.5, 60)),
        tq.InvalidParameter,
        r"resolution: expected \(width, height\), two integers .* got \(80.5, 60\)",
    ),
    "resolution of one": (
        lambda: SensingConfig(resolution=(80,)),
        tq.InvalidParameter,
        r"resolution: expected \(width, height\)",
    ),
    "resolution as text": (
        lambda: SensingConfig(resolution="80x60"),
        tq.InvalidParameter,
        "resolution: .*got '80x60'",
    ),
    "resolution 640×480": (
        lambda: SensingConfig(resolution=(640, 480)),
        tq.InvalidParameter,
        "up to 320×240",
    ),
    "seed -1": (
        lambda: SensingConfig(seed=-1),
        tq.InvalidParameter,
        "seed: expected an integer >= 0, got -1",
    ),
    "seed 1.5": (lambda: SensingConfig(seed=1.5), tq.InvalidParameter, "seed: .*got 1.5"),
    "seed text": (lambda: SensingConfig(seed="0"), tq.InvalidParameter, "seed: .*got '0'"),
    "kinematic seed -1": (
        lambda: KinematicConfig(seed=-1),
        tq.InvalidParameter,
        "seed: expected an integer >= 0",
    ),
    "occluders of tuples": (
        lambda: SensingConfig(occluders=[(1, 2, 3)]),
        tq.InvalidType,
        r"occluders\[0\]: expected an Occluder\(center, size\), got tuple",
    ),
    "activation (NaN, 2, 4)": (
        lambda: SensingConfig(activation=(NAN, 2.0, 4.0)),
        tq.InvalidParameter,
        r"activation\[0\]: expected a finite number >= 0 \[s\], got nan",
    ),
    "activation decreasing": (
        lambda: SensingConfig(activation=(4.0, 2.0, 0.0)),
        tq.InvalidParameter,
        r"activation\[1\]: expected a time >= activation\[0\] \(4 s\), got 2.0",
    ),
    "activation of two": (
        lambda: KinematicConfig(activation=(0.0, 2.0)),
        tq.InvalidShape,
        r"activation: expected shape \(3,\), got \(2,\)",
    ),
    "activation negative": (
        lambda: KinematicConfig(activation=(-1.0, 2.0, 4.0)),
        tq.InvalidParameter,
        r"activation\[0\]: expected a finite number >= 0",
    ),
    "activation text": (
        lambda: SensingConfig(activation="0, 2, 4"),
        tq.InvalidType,
        "activation: expected real numbers",
    ),
    "dropout NaN": (
        lambda: SensingConfig(dropout=NAN),
        tq.InvalidParameter,
        r"dropout: expected a finite number in \[0, 1\)",
    ),
    "noise unknown": (
        lambda: SensingConfig(noise="gaussian"),
        tq.InvalidInput,
        "noise: expected one of none, kinect",
    ),
    "fov NaN": (lambda: SensingConfig(fov=NAN), tq.InvalidParameter, "fov_deg: expected"),
    "sims.run resolution (80.5, 60)": (
        lambda: tq.sims.run(resolution=(80.5, 60)),
        tq.InvalidParameter,
        "resolution: expected",
    ),
    "known-plane run scheme unknown": (
        lambda: KinematicConfig(scheme="hpq"),
        tq.InvalidInput,
        "scheme: expected one of 'hqp', 'projector', 'weighted', got 'hpq'",
    ),
    "whole-body run scheme weighted": (
        lambda: AssemblyConfig(scheme="weighted"),
        tq.InvalidInput,
        "scheme: expected one of 'hqp', 'projector', got 'weighted'",
    ),
    "arm run solver unknown": (
        lambda: SensingConfig(solver="gurobi"),
        tq.UnknownSolver,
        "QP solver 'gurobi' is not available: expected one of daqp_native, ",
    ),
    "whole-body run solver for the projector's cascade": (
        lambda: AssemblyConfig(scheme="hqp", solver="numpy"),
        tq.UnknownSolver,
        "QP solver 'numpy' is not available",
    ),
    "whole-body run gain 0": (lambda: AssemblyConfig(gain=0.0), tq.InvalidParameter, "gain"),
    "arm run gain -1": (lambda: KinematicConfig(gain=-1.0), tq.InvalidParameter, "gain"),
    "arm run robot None": (
        lambda: KinematicConfig(robot=None),  # type: ignore[arg-type]
        tq.InvalidInput,
        "robot: expected a non-empty name",
    ),
    "sims.run scenario unknown": (
        lambda: tq.sims.run("walk"),
        tq.InvalidInput,
        "scenario: expected one of shelf, redundancy, humanoid, mobile, got 'walk'",
    ),
    "sims.run a setting the run has not": (
        lambda: tq.sims.run("humanoid", noise="none"),
        tq.InvalidInput,
        "settings: expected fields of AssemblyConfig for the humanoid run, got noise",
    ),
    "sims.run a whole-body setting on an arm": (
        lambda: tq.sims.run("shelf", sensor=None),
        tq.InvalidInput,
        "settings: expected fields of SensingConfig for the shelf run, got sensor",
    ),
}


@pytest.mark.parametrize("call, error, message", CONFIG_CASES.values(), ids=CONFIG_CASES.keys())
def test_scenario_settings_refuse(call, error: type[Exception], message: str) -> None:
    """Each bad setting raises its named error when the settings are made."""
    with pytest.raises(error, match=message):
        call()


def test_valid_scenario_settings_beside_the_refused_ones() -> None:
    """All sub-tasks at once, numpy integers, a list resolution and real occluders are fine."""
    occluder = Occluder((0.5, 0.0, 0.5), (0.1, 0.1, 0.1))
    cfg = SensingConfig(
        activation=(0, 0, 0), seed=np.int64(3), resolution=[40, 30], occluders=[occluder]
    )
    assert cfg.activation == (0.0, 0.0, 0.0)
    assert cfg.resolution == (40, 30) and cfg.occluders == (occluder,)
    assert occluder.center == (0.5, 0.0, 0.5)  # stored as floats
    assert KinematicConfig(activation=[0.0, 1.5, 1.5]).activation == (0.0, 1.5, 1.5)


def test_a_world_with_an_occluder_compiles() -> None:
    """The neighbour of the refused occluders: one valid box is in the model, seen by none."""
    robot = tq.robots.load("lwr4")
    w = World(
        robot.description,
        make_corner(0.1, 10.0, 0),
        occluders=(Occluder((0.5, 0.0, 0.5), (0.1, 0.2, 0.3)),),
    )
    np.testing.assert_allclose(w.model.geom("occluder0").size, [0.05, 0.1, 0.15])
    w.set_q(robot.home, time=0.0)
    assert w.site_pose("sensor").shape == (4, 4)
