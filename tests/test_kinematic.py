"""The paper's experiment in the kinematic loop: convergence, priority, redundancy."""

from __future__ import annotations

import numpy as np
import pytest

import taskqp as tq
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import KinematicConfig, run_kinematic
from taskqp.sims.verdict import evaluate

FAST = {"dt": 5e-3, "duration": 6.0}


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("scheme", ["hqp", "projector"])
def test_every_distance_reaches_its_target(scheme: str, seed: int) -> None:
    """From a 10 cm / 10° calibration error, every final distance is within 0.5 mm."""
    result = run_kinematic(KinematicConfig(scheme=scheme, seed=seed, **FAST))
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) < 5e-4, name
    trans, rot = result.corner.error
    assert trans == pytest.approx(0.10) and rot == pytest.approx(10.0)


def test_lower_subtasks_do_not_move_the_shelf() -> None:
    """After wall 1 starts, the shelf distances move by less than 0.1 mm (paper Fig. 4c).

    At the 1 kHz control rate: the drift is a discretization effect while the wall motion
    saturates the joint speeds (0.03 mm here, 0.15 mm at 200 Hz).
    """
    result = run_kinematic(KinematicConfig(seed=0, dt=1e-3, duration=6.0))
    assert result.decoupling() < 1e-4
    # and the wall sub-tasks did move a lot meanwhile
    wall1 = result.distances["wall1"]
    assert np.max(np.abs(wall1[0] - wall1[-1])) > 0.05


def test_limits_hold_during_the_run() -> None:
    """Joint positions and commanded speeds stay within the LWR4+ limits."""
    robot = tq.robots.load("lwr4")
    result = run_kinematic(KinematicConfig(seed=2, **FAST), robot=robot)
    assert np.all(result.q >= robot.lower) and np.all(result.q <= robot.upper)
    assert np.all(np.abs(result.qdot) <= robot.velocity_limits + 1e-6)  # solver tolerance


def test_calibration_error_is_exact() -> None:
    """The true corner is off the believed one by exactly the asked error, any seed."""
    for seed in range(5):
        corner = make_corner(0.07, 4.0, seed)
        trans, rot = corner.error
        assert trans == pytest.approx(0.07) and rot == pytest.approx(4.0)
    with pytest.raises(tq.InvalidParameter):
        make_corner(-0.1, 1.0)


def test_the_arms_approach_counts_its_steps_to_its_pose_and_runs_them_all() -> None:
    """Without ``stop`` the approach runs all its steps, and counts those to its pose.

    The arms' approach runs its 8 s and reports the first step within APPROACH_TOL: the
    step at which one with ``stop`` ends; counting does not change its motion.
    """
    from taskqp.sims.scenario import APPROACH_TOL, approach

    corner = make_corner(0.10, 10.0, 0)
    config = KinematicConfig()
    robot = config.load_robot()
    full = approach(robot, corner, config.approach_standoff, tol=APPROACH_TOL, stop=False)
    end_full = robot.q
    robot.update(robot.home)
    stopped = approach(robot, corner, config.approach_standoff, tol=APPROACH_TOL)
    at_stop = robot.q
    assert full is not None and full == stopped < 400
    robot.update(robot.home)
    assert approach(robot, corner, config.approach_standoff) == 400  # no tol: the steps run
    np.testing.assert_array_equal(robot.q, end_full)  # counting does not change the motion
    assert not np.array_equal(at_stop, end_full)
    result = run_kinematic(KinematicConfig(duration=0.1))
    assert result.approach_steps == full
    # the verdict reads it, and level 0 recorded at each step: met with margin here
    checks = {c.name: c for c in evaluate(result, robot).checks}
    assert checks["approach"].passed is True and checks["approach"].value == full
    assert result.hard_violation.size == result.times.size
    assert checks["hard_level"].passed is True and result.hard_violation.max() < 0.0
