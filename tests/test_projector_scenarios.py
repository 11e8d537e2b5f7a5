"""The projector in the sensor loop: limits, speeds and the true structure kept, every run.

Kinect noise and the default settings of ``taskqp run`` (80×60 depth image, 1 kHz control);
the ground truth comes from the trajectory after the run, against the *true* structure
boxes, not the measured ones the controller avoided. ``benchmarks/projector_seeds.py``
runs the same criteria over 20 seeds.
"""

from __future__ import annotations

import numpy as np
import pytest

import taskqp as tq
from taskqp.schemes import SchemeConfig
from taskqp.sims import SensingConfig, SensingResult, run_sensing

TOL = SchemeConfig().feasibility_tol * (1 + 1e-6)  # how far past a bound still counts as met


@pytest.fixture(scope="module")
def robot() -> tq.Robot:
    return tq.robots.load("lwr4")


def assert_safe(result: SensingResult, robot: tq.Robot) -> None:
    """No joint past its limit, |q̇| ≤ v_max, no geometry in the true structure, at any step."""
    assert np.all(result.q >= robot.lower) and np.all(result.q <= robot.upper)
    assert np.all(np.abs(result.qdot) <= robot.velocity_limits + TOL)
    structure = ("links_structure", "part_structure")  # recorded after the run, true boxes
    assert min(result.clearance[name].min() for name in structure) >= 0.0


def assert_converged(result: SensingResult, tol: float = 1e-3) -> None:
    """Every true distance within ``tol`` [m] of its target at the end."""
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) <= tol, (name, err)


@pytest.mark.parametrize("seed", [0, 1, 5])
def test_shelf_under_the_projector_is_safe_and_converges(robot: tq.Robot, seed: int) -> None:
    """``taskqp run shelf --scheme projector``: within every limit, clear, within 1 mm.

    Seed 1 is the paper's 10 cm / 10° case where an undamped step once broke the shelf
    level; seed 5 one where the gaze level, without its speed box, swung the part into
    wall 1 before wall 1's sub-task started.
    """
    config = SensingConfig(scenario="shelf", scheme="projector", noise="kinect", seed=seed)
    result = run_sensing(config)
    assert_safe(result, robot)
    assert_converged(result)


def test_redundancy_under_the_projector_is_safe_and_converges(robot: tq.Robot) -> None:
    """``taskqp run redundancy --scheme projector``: A1 driven until the hierarchy stops it.

    Safe all along, and the damped projector brings the joint to rest where its motion
    becomes incompatible with the positioning, as the HQP does.
    """
    config = SensingConfig(scenario="redundancy", scheme="projector", noise="kinect", seed=0)
    result = run_sensing(config)
    assert_safe(result, robot)
    assert_converged(result)
    jm = result.joint_motion
    assert jm is not None and jm.ended_by == "hierarchy", jm
