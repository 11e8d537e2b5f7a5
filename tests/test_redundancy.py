"""The paper's second experiment (Fig. 5): the 4th sub-task, its start, its end, its report.

The kinematic loop (true planes) for the properties, the sensor loop for one noisy run per
scheme; ``python benchmarks/redundancy_seeds.py`` runs 20 seeds of each.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import taskqp as tq
from taskqp.cli import main
from taskqp.sims import SensingConfig, run_sensing
from taskqp.sims.kinematic import KinematicConfig, paper_stack, run_kinematic
from taskqp.sims.redundancy import STOPPED
from taskqp.sims.scenario import SUBTASKS

SCHEMES = ["hqp", "projector"]


def free_direction(robot: tq.Robot, result) -> np.ndarray:
    """The unit joint direction the three sub-tasks leave free at the run's last state."""
    _stack, subtasks, _ = paper_stack(tq.robots.load("lwr4"), result.corner, KinematicConfig())
    robot.update(result.q[-1])
    J = np.vstack([task.jacobian(robot) for task in subtasks.values()])
    return np.linalg.svd(J)[2][-1]


@pytest.fixture(scope="module", params=SCHEMES)
def kinematic(request: pytest.FixtureRequest):
    config = KinematicConfig(redundancy=True, scheme=request.param, seed=0, duration=9.0)
    return run_kinematic(config)


def test_starts_once_the_three_hold_the_part(kinematic) -> None:
    """Not before wall 2's release (4 s), and only with every distance within 0.5 mm."""
    jm = kinematic.joint_motion
    assert jm is not None and jm.start is not None
    assert jm.start >= kinematic.activation["wall2"]
    i = int(np.searchsorted(kinematic.times, jm.start - 1e-12))
    for name in SUBTASKS:
        err = np.abs(kinematic.distances[name][i] - kinematic.targets[name])
        assert np.max(err) <= 5e-4 + 1e-9, name
    # before it, A1 moved only as the positioning asked; after it, at the damped speed
    j = jm.index
    after = kinematic.qdot[i : i + 50, j]
    assert np.all(after < 0.0) and np.max(np.abs(after)) <= abs(jm.speed) + 1e-9


def test_ends_at_the_end_of_the_joints_self_motion_range(kinematic) -> None:
    """The hierarchy ends it: A1 no longer moves in the one direction the part leaves.

    At the last state the free direction's A1 entry is near zero (an extremum of A1 along
    the self-motion), A1 and every joint are still, and the part is in place.
    """
    jm = kinematic.joint_motion
    assert jm.ended_by == "hierarchy" and jm.limits == ()
    robot = tq.robots.load("lwr4")
    n = free_direction(robot, kinematic)
    assert abs(n[jm.index]) < 0.01
    assert abs(jm.final_speed) < STOPPED * abs(jm.speed)
    assert np.max(np.abs(kinematic.qdot[-1])) < 1e-3
    for name, err in kinematic.final_errors().items():
        assert np.max(np.abs(err)) < 1e-5, name


def test_keeps_the_positioning_while_it_moves(kinematic) -> None:
    """The shelf moves by less than 0.5 mm after the 4th sub-task starts (0.02 mm here)."""
    jm = kinematic.joint_motion
    assert kinematic.moved_after("shelf", jm.start) < 5e-4
    assert np.ptp(kinematic.q[kinematic.times >= jm.start, jm.index]) > 0.05  # it did move


def test_turns_the_elbow_away_from_wall_2(kinematic) -> None:
    """A1 negative swings the elbow (link 4) away from wall 2, the surface nearest the arm."""
    from taskqp.sims.structure import with_structure

    jm = kinematic.joint_motion
    corner = kinematic.corner
    truth = with_structure(tq.robots.load("lwr4"), corner.true, corner.structure)

    def elbow_to_wall2(q: np.ndarray) -> float:
        truth.update(q)
        return min(
            d.distance
            for d in truth.collision.distances(max_distance=1.0)
            if set(d.names) == {"link4_capsule0", "structure_wall2"}
        )

    i = int(np.searchsorted(kinematic.times, jm.start - 1e-12))
    assert elbow_to_wall2(kinematic.q[-1]) > elbow_to_wall2(kinematic.q[i]) + 0.01


def test_a_limit_that_ends_it_is_named() -> None:
    """A7 driven negative reaches its lower limit first: a limit ends it, JointLimits."""
    result = run_kinematic(
        KinematicConfig(redundancy=True, joint="A7", joint_speed=-0.3, seed=0, duration=8.0)
    )
    jm = result.joint_motion
    assert jm.ended_by == "limit", jm
    assert "JointLimits" in jm.limits
    assert abs(jm.free_speed) >= STOPPED * 0.3  # without the limits it would still move
    robot = tq.robots.load("lwr4")
    assert result.q[-1, 6] - robot.lower[6] < 0.05


def test_self_collision_that_ends_it_is_named() -> None:
    """A3 driven positive folds the forearm onto the tool: the self-collision rows end it.

    The self pairs' task (``"self"``) is named, and the robot's own clearance comes to the
    1 mm it keeps (``SELF_SAFETY_DISTANCE``), and no less.
    """
    from taskqp.sims.structure import SELF_SAFETY_DISTANCE

    result = run_kinematic(
        KinematicConfig(redundancy=True, joint="A3", joint_speed=0.3, seed=0, duration=8.0)
    )
    jm = result.joint_motion
    assert jm.ended_by == "limit" and jm.limits == ("self",), jm
    own = result.clearance["self"]
    assert own[-1] == pytest.approx(SELF_SAFETY_DISTANCE, abs=2e-4)
    assert float(own.min()) >= SELF_SAFETY_DISTANCE - 1e-5


def test_held_sub_tasks_keep_their_distance_until_released() -> None:
    """Held (the paper's reading), wall 2 stays put before 4 s; enabled, it drifts."""
    held = run_kinematic(KinematicConfig(seed=0, dt=1e-3, activation_mode="held"))
    enabled = run_kinematic(KinematicConfig(seed=0, dt=1e-3, activation_mode="enabled"))
    before = held.times < 4.0
    drift_held = np.ptp(held.distances["wall2"][before])
    drift_enabled = np.ptp(enabled.distances["wall2"][before])
    assert drift_held < 1e-4
    assert drift_enabled > 0.05
    for result in (held, enabled):  # both still converge
        for name, err in result.final_errors().items():
            assert np.max(np.abs(err)) < 5e-4, name


@pytest.mark.parametrize("scheme", SCHEMES)
def test_with_the_sensor_and_kinect_noise(scheme: str) -> None:
    """One noisy run per scheme: started, ended by the hierarchy, within 1 mm, planes held."""
    result = run_sensing(SensingConfig(scenario="redundancy", scheme=scheme, seed=0, duration=8.0))
    jm = result.joint_motion
    assert jm.start is not None and jm.ended_by == "hierarchy", jm
    assert result.moved_after("shelf", jm.start) < 5e-4
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) < 1e-3, name
        assert not result.lost[name][-1], name
    assert min(float(v.min()) for v in result.clearance.values()) > 0.0


def test_cli_reports_what_ended_it_and_starts_all_together(tmp_path) -> None:
    """``--together`` starts the sub-tasks at 0 s; the summary names what ended the motion."""
    out = tmp_path / "run"
    code = main(
        ["run", "redundancy", "--kinematic", "--together", "--duration", "6", "--quiet",
         "--out", str(out)]
    )  # fmt: skip
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [summary["subtasks"][n]["activation_s"] for n in SUBTASKS] == [0.0, 0.0, 0.0]
    # started together, the shelf's motion after wall 1 starts is its own approach: none
    assert summary["shelf_motion_after_wall1_activation_mm"] is None
    assert summary["activation_mode"] == "held"
    motion = summary["joint_motion"]
    assert motion["joint"] == "A1" and motion["ended_by"] == "hierarchy"
    assert motion["shelf_motion_after_start_mm"] < 0.5
    assert (out / "fig5.png").stat().st_size > 10_000


def test_releases_hold_lost_and_waiting_sub_tasks_in_both_modes() -> None:
    """Gain 0 until the release and while the plane is lost; in the stack or out of it."""
    from taskqp.sims.corner import make_corner
    from taskqp.sims.scenario import Releases

    corner = make_corner(0.1, 10.0, 0)
    robot = tq.robots.load("lwr4")  # paper_stack adds the structure to its robot
    for mode in ("held", "enabled"):
        stack, subtasks, _ = paper_stack(robot, corner, KinematicConfig())
        releases = Releases(stack, subtasks, {"shelf": 0.0, "wall1": 2.0, "wall2": 4.0}, mode, 5.0)
        wall1 = subtasks["wall1"]
        # held: in the stack with gain 0; enabled: out of it (its gain acts on nothing)
        assert stack.is_enabled(wall1) == (mode == "held")
        assert wall1.gain == 0.0 or mode == "enabled"
        releases.hold("wall1", True)  # lost before its release
        releases.at(2.0)
        assert stack.is_enabled(wall1) and wall1.gain == 0.0  # released, but lost: holds
        assert subtasks["shelf"].gain == 5.0 and not releases.all_released
        releases.hold("wall1", False)  # seen again
        assert wall1.gain == 5.0
        assert not releases.released("wall2")
        assert stack.is_enabled(subtasks["wall2"]) == (mode == "held")
        releases.at(4.0)
        assert releases.all_released and subtasks["wall2"].gain == 5.0


def test_what_ended_leaves_the_stack_as_it_was() -> None:
    """A disabled top-level task stays disabled, the others enabled, whatever it solves."""
    from taskqp.sims.corner import make_corner
    from taskqp.sims.redundancy import what_ended

    robot = tq.robots.load("lwr4")  # paper_stack adds the structure to its robot
    config = KinematicConfig(redundancy=True)
    stack, _subtasks, motion = paper_stack(robot, make_corner(0.1, 10.0, 0), config)
    top = stack.levels[0]
    stack.disable(top[1])
    before = [stack.is_enabled(task) for task in stack.tasks]
    jm = what_ended(robot, stack, motion[0], "A1", 1.0, "hqp", None)
    assert [stack.is_enabled(task) for task in stack.tasks] == before
    assert jm.ended_by in ("hierarchy", "limit", "still moving")


def test_bad_settings_are_named() -> None:
    """An unknown activation mode, a zero damping, a negative tolerance: named errors."""
    with pytest.raises(tq.InvalidInput, match="activation_mode: expected one of held, enabled"):
        KinematicConfig(activation_mode="later")
    with pytest.raises(tq.InvalidInput, match="joint_damping"):
        KinematicConfig(joint_damping=0.0)
    with pytest.raises(tq.InvalidInput, match="hold_tol"):
        SensingConfig(hold_tol=-1.0)
    with pytest.raises(tq.InvalidInput, match="joint_speed"):
        KinematicConfig(joint_speed=float("nan"))
