"""The paper's experiments with the depth sensor in the loop (fast settings for CI)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.sims import SensingConfig, run_sensing

FAST = {"dt": 5e-3, "resolution": (40, 30), "duration": 6.0}
# Kinect noise at the default 80×60 image: at 40×30 the shelf estimate is biased by ~2.5 mm
NOISY = {**FAST, "resolution": (80, 60)}


def closest_to_true_structure(result: tq.sims.SensingResult, every: int = 10) -> float:
    """Smallest distance [m] from any robot geometry (part included) to the true structure."""
    robot = tq.robots.load("lwr4")
    for name, (centre, half) in result.corner.structure.boxes().items():
        robot.collision.add_box(name, 2 * half, result.corner.true * pin.SE3(np.eye(3), centre))
    closest = np.inf
    for q in result.q[::every]:
        robot.update(q)
        dists = [
            d.distance
            for d in robot.collision.distances()
            if d.names[1] in ("shelf", "wall1", "wall2")
        ]
        closest = min(closest, min(dists))
    return float(closest)


@pytest.mark.parametrize("seed", range(20))
def test_twenty_calibration_errors_converge_noise_free(seed: int) -> None:
    """From 10 cm / 10° errors in 20 directions, every true distance ends within 0.5 mm."""
    result = run_sensing(SensingConfig(noise="none", seed=seed, **FAST))
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) < 5e-4, (name, err)
    assert not any(lost[-1] for lost in result.lost.values())


@pytest.mark.parametrize("seed", range(3))
def test_kinect_noise_converges_within_two_millimetres(seed: int) -> None:
    """With Kinect-like noise the true distances end within 2 mm, without contact or limits."""
    robot = tq.robots.load("lwr4")
    result = run_sensing(SensingConfig(noise="kinect", seed=seed, **NOISY))
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) < 2e-3, (name, err)
    assert np.all(result.q >= robot.lower) and np.all(result.q <= robot.upper)
    assert np.all(np.abs(result.qdot) <= robot.velocity_limits + 1e-6)
    assert closest_to_true_structure(result) > 0.0


def test_lower_subtasks_leave_the_shelf_still_noise_free() -> None:
    """After wall 1 starts, the shelf distances move by less than 0.1 mm (paper Fig. 4c).

    At the 1 kHz control rate (0.05 mm): the drift is a discretization effect, first order
    in the control period (0.24 mm at 5 ms, wall 2 held while wall 1 moves the part).
    """
    result = run_sensing(SensingConfig(noise="none", seed=0, **{**FAST, "dt": 1e-3}))
    assert result.decoupling() < 1e-4
    assert np.ptp(result.distances["wall1"][:, 0]) > 0.05  # while wall 1 moved a lot


def test_projector_scheme_runs_the_experiment() -> None:
    """The reference scheme (under the same limits and collision level) converges too."""
    result = run_sensing(SensingConfig(scheme="projector", noise="none", seed=2, **FAST))
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) < 5e-4, name


def test_measured_distances_follow_the_true_ones() -> None:
    """What the controller believes ends within 2 mm of the truth under Kinect noise."""
    result = run_sensing(SensingConfig(noise="kinect", seed=4, **NOISY))
    for name in result.distances:
        gap = np.abs(result.measured[name][-1] - result.distances[name][-1])
        assert np.max(gap) < 2e-3, name
    assert result.frames == pytest.approx(6.0 * 30, abs=2)


def test_bad_settings_are_named() -> None:
    """Unknown scenarios, schemes or noise models raise InvalidInput."""
    with pytest.raises(tq.InvalidInput, match="shelf, redundancy"):
        SensingConfig(scenario="peg")
    with pytest.raises(
        tq.InvalidInput, match="scheme: expected one of 'hqp', 'projector', got 'weighted'"
    ):
        SensingConfig(scheme="weighted")
    with pytest.raises(tq.InvalidInput, match="none, kinect"):
        run_sensing(SensingConfig(noise="perfect", duration=0.01))


def test_lost_planes_hold_their_tasks() -> None:
    """With almost every depth pixel dropped, every plane is lost and its task holds still.

    The tasks keep the rate they ask at zero, so the distances to their last estimates (here
    the believed planes, never replaced) stay where they were, to the drift of the discrete
    loop, instead of chasing planes that are not there.
    """
    config = SensingConfig(noise="none", dropout=0.997, seed=0, **{**FAST, "duration": 4.5})
    result = run_sensing(config)
    for name, lost in result.lost.items():
        assert lost.all(), name
    moved = False
    for name, d in result.measured.items():
        start = int(np.searchsorted(result.times, result.activation[name]))
        assert np.max(np.abs(d[start:] - d[start])) < 5e-4, name
        moved |= bool(np.ptp(result.distances[name]) > 1e-3)
    assert moved  # the lower levels did move the robot: the hold is not a frozen arm


def test_the_true_distances_are_the_structures_not_the_controllers() -> None:
    """``result.distances`` are the part's distances to the true corner's faces.

    Checked against geometry apart from the controller's planes: the part's site and the
    structure's faces in the MuJoCo world (:func:`taskqp.sims.world.true_distances`), at
    every 20th logged configuration. The measured distances differ from them (noise).
    """
    from taskqp.sims.world import true_distances

    result = run_sensing(SensingConfig(noise="kinect", seed=3, **{**FAST, "duration": 2.0}))
    steps = slice(None, None, 20)
    truth = true_distances(result.q[steps], result.corner)
    for name, d in result.distances.items():
        np.testing.assert_allclose(d[steps], truth[name], atol=1e-6, err_msg=name)
        assert np.max(np.abs(result.measured[name][steps] - truth[name])) > 1e-5, name
