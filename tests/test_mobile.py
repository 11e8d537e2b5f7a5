"""The mobile assembly: TIAGo drives to a structure beyond its arm's reach and places the part."""

from __future__ import annotations

import copy
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from _helpers import (
    assert_camera_run_placed_the_part,
    assert_passes,
    reach_past_the_part,
    verdict_of,
)

import taskqp as tq
from taskqp.cli import main
from taskqp.sims.assembly import assemble
from taskqp.sims.camera import Camera, SensorSettings
from taskqp.sims.corner import corner_from_planes
from taskqp.sims.loop import Frames
from taskqp.sims.mobile import (
    TIAGO,
    MobileConfig,
    MobileResult,
    run_mobile,
)
from taskqp.sims.scenario import SUBTASKS


@pytest.fixture(scope="module")
def run() -> MobileResult:
    """The HQP run, the paper's 10 cm / 10° calibration error (seed 0)."""
    return run_mobile(MobileConfig())


@pytest.fixture(scope="module")
def seen() -> MobileResult:
    """The head's depth camera measures the planes (Kinect noise, 160×120), hqp, seed 0."""
    return run_mobile(MobileConfig(sensor=SensorSettings()))


@pytest.fixture(scope="module")
def projector_run() -> MobileResult:
    """The same run under the projector."""
    return run_mobile(MobileConfig(scheme="projector"))


def test_tiago_holds_the_part_on_a_planar_base_with_its_fingers_locked() -> None:
    """A planar base (its angle as (cos, sin)), the part on the tool, no finger joint."""
    robot = TIAGO.load()
    assert robot.model.joints[1].shortname() == "JointModelPlanar"
    assert not [n for n in robot.joint_names if n.startswith("hand_")]
    assert robot.part is not None and robot.part.frame in robot.frame_names
    parent = robot.model.frames[robot.frame_id(TIAGO.hand)].parentJoint
    assert robot.model.frames[robot.frame_id(robot.part.frame)].parentJoint == parent


def test_the_structure_is_beyond_the_arm_and_the_base_drives_to_it(run: MobileResult) -> None:
    """Every sub-task ends within 1 mm, with the base 0.5 m or more from where it stood."""
    assert_passes(run)
    assert run.displacement > 0.5
    for name, error in run.largest_final_errors().items():
        assert error < 1e-3, name


def test_the_base_never_slides_and_keeps_its_speed_limits(run: MobileResult) -> None:
    """Level 0 holds at every step: no sideways speed, forward and turning speeds in limits."""
    qdot = run.log.qdot
    assert np.abs(qdot[:, TIAGO.lateral]).max() < 1e-9
    assert np.abs(qdot[:, 0]).max() <= TIAGO.base_limits[0] * (1 + 1e-9)
    assert np.abs(qdot[:, 2]).max() <= TIAGO.base_limits[2] * (1 + 1e-9)
    assert 0 not in run.log.infeasible


def test_the_verdict_fails_a_base_that_slid_sideways(run: MobileResult) -> None:
    """A sideways speed of 1 mm/s at one step fails the mobile run's ``no_sideways`` alone."""
    assert {c.name: c.passed for c in verdict_of(run).checks}["no_sideways"] is True
    log = copy.copy(run.log)
    log.qdot = run.log.qdot.copy()
    log.qdot[7, TIAGO.lateral] = 1e-3
    slid = verdict_of(replace(run, log=log))
    assert slid.failed == ["no_sideways"]
    detail = {c.name: c.detail for c in slid.checks}["no_sideways"]
    assert detail == "the base slid sideways at 0.001 m/s (bound 1e-06 m/s)"


def test_the_projector_places_the_part_too(projector_run: MobileResult) -> None:
    """Under the projector every sub-task ends within 1 mm and the speeds keep their limits."""
    run = projector_run
    assert max(run.largest_final_errors().values()) < 1e-3 and run.displacement > 0.5
    assert np.abs(run.log.qdot[:, 0]).max() <= TIAGO.base_limits[0] * (1 + 1e-9)
    assert np.abs(run.log.qdot[:, 2]).max() <= TIAGO.base_limits[2] * (1 + 1e-6)


def test_under_the_projector_the_base_never_slides(projector_run: MobileResult) -> None:
    """The level-0 equality holds under the projector as under HQP (to 1e-9 m/s).

    It broke by up to 3.6e-6 m/s at the steps where the posture level drove the turn rate
    onto its limit, before the recursion kept each level's directions within the null
    space of the levels above (``test_projector.py``).
    """
    assert projector_run.sideways < 1e-9
    assert_passes(projector_run)


def test_both_schemes_start_their_loop_from_the_same_approach(
    run: MobileResult, projector_run: MobileResult
) -> None:
    """The approach is the HQP's whatever the scheme: both loops start at the same ``q``."""
    np.testing.assert_array_equal(projector_run.log.q[0], run.log.q[0])
    assert projector_run.approach_steps == run.approach_steps


def test_under_the_projector_the_camera_keeps_the_planes_and_the_run_passes() -> None:
    """From the HQP's approach pose the projector's loop keeps wall 2 in view, and passes.

    (With the approach under the projector too, it ended 1.84 m from the start, where
    the camera lost wall 2 from 2.4 s on, and the run failed.)
    """
    seen_projector = run_mobile(MobileConfig(scheme="projector", sensor=SensorSettings()))
    assert_camera_run_placed_the_part(seen_projector)
    assert seen_projector.sensing is not None
    assert all(not lost.any() for lost in seen_projector.sensing.lost.values())


def test_sims_run_runs_the_mobile_scenario_on_its_camera() -> None:
    """``tq.sims.run("mobile")`` is the command's run: TIAGo, its head camera by default."""
    result = tq.sims.run("mobile", duration=0.05)
    assert isinstance(result, MobileResult) and result.robot == "tiago"
    assert result.config.sensor == SensorSettings() and result.sensing is not None
    assert result.sensing.frames == 2  # at 0 and 33 ms
    known = tq.sims.run("mobile", sensor=None, duration=0.01, scheme="projector")
    assert known.sensing is None and known.config.scheme == "projector"


def test_the_hand_ends_short_of_the_faces_that_meet_the_shelf_and_wall_1() -> None:
    """Held 25 cm out of the tool frame, the part's faces lead the hand's.

    The hand ends 2.2 cm short of the shelf face and 6.5 cm short of wall 1's; toward
    wall 2 the little finger passes the part's face, by less than the 7 cm the part keeps
    from it. (Held 10 cm out, inside the hand, the hand's safety box entered the shelf by
    8 cm.)
    """
    reach = reach_past_the_part(TIAGO.load(), "hand_")
    assert reach["+z"] < -0.02 and reach["+x"] < -0.06
    assert 0.0 < reach["-y"] < 0.07 - 0.01


def test_the_robot_keeps_clear_of_the_true_structure_and_of_itself(run: MobileResult) -> None:
    """Level 0 keeps the robot 3 mm from the structure where it truly is (known planes).

    The self pairs keep their 1 mm (those under 5 mm at home are not in the list); the
    part keeps its 1 cm from the shelf.
    """
    smallest = run.smallest_clearance()
    assert smallest["links_structure"] > 0.0029
    assert smallest["self"] > 0.0009
    assert 0.009 < smallest["part_structure"] < 0.011
    assert verdict_of(run).passed


def test_a_run_writes_its_summary_and_plots(run: MobileResult, tmp_path: Path) -> None:
    """``summary.json`` carries the base's figures and the verdict; the plots are PNGs."""
    files = run.write(tmp_path, verdict=verdict_of(run))
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["verdict"]["passed"] is True and summary["scenario"] == "mobile"
    assert summary["verdict"]["failed"] == []
    assert summary["verdict"]["checks"]["no_sideways"]["passed"] is True
    assert summary["closest_pairs"]["links_structure"][1].startswith("structure_")
    assert set(summary["clearance_min_m"]) == {"self", "links_structure", "part_structure"}
    assert summary["base_displacement_m"] == pytest.approx(run.displacement)
    pngs = {"distances.png", "part_path.png", "joints.png", "base.png"}
    assert {f.name for f in files} == {"summary.json", "trajectory.npz", *pngs}
    for f in files:
        if f.suffix == ".png":
            assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_command_says_a_failed_run_failed(tmp_path: Path) -> None:
    """A run too short to place the part exits 1; a bad seed exits 2; bad settings are named."""
    out = tmp_path / "mobile"
    args = ["run", "mobile", "--quiet", "--no-plots", "--duration", "0.3", "--out", str(out)]
    assert main(args) == 1
    assert json.loads((out / "summary.json").read_text())["verdict"]["passed"] is False
    with pytest.raises(SystemExit) as exit_info:
        main(["run", "mobile", "--seed", "-1"])
    assert exit_info.value.code == 2
    with pytest.raises(tq.InvalidParameter, match="calib_rot"):
        MobileConfig(calib_rot=-1.0)
    with pytest.raises(tq.InvalidInput, match="scheme: expected one of 'hqp', 'projector', got"):
        MobileConfig(scheme="weighted")


def test_with_its_head_camera_tiago_places_the_part_within_a_millimetre(
    seen: MobileResult,
) -> None:
    """TIAGo's head camera measures the planes (never lost at the end): < 1 mm, true.

    The sub-tasks start on the believed planes, 10 cm / 10° off; what the controller
    believes at the end is within 0.5 mm of the truth; the base still never slides, and the
    camera is TIAGo's own (its head's depth frame).
    """
    assert_camera_run_placed_the_part(seen)
    assert seen.sensing is not None
    assert seen.sideways < 1e-12
    assert TIAGO.camera in {frame.name for frame in TIAGO.load().model.frames}
    summary = seen.summary()
    assert summary["planes"] == "sensor" and summary["frames"] == 181


def test_with_its_head_camera_the_command_runs_it_and_kinematic_knows_the_planes(
    tmp_path: Path,
) -> None:
    """``taskqp run mobile`` uses the camera, ``--kinematic`` the known planes."""
    out = tmp_path / "mobile"
    base = ["run", "mobile", "--quiet", "--no-plots", "--duration", "0.3"]
    assert main([*base, "--resolution", "80x60", "--out", str(out)]) == 1  # too short to pass
    summary = json.loads((out / "summary.json").read_text())
    assert summary["planes"] == "sensor" and summary["config"]["sensor"]["resolution"] == [80, 60]
    assert main([*base, "--kinematic", "--out", str(out)]) == 1
    assert json.loads((out / "summary.json").read_text())["planes"] == "known"


def _shelf_at(robot: tq.Robot) -> pin.SE3:
    """Where the robot's collision scene holds the structure's shelf box."""
    geometry = robot.collision.model
    return pin.SE3(geometry.geometryObjects[geometry.getGeometryId("structure_shelf")].placement)


def _shelf_of(corner_frame: pin.SE3, structure) -> pin.SE3:
    """Where the shelf box of ``structure`` stands for a corner at ``corner_frame``."""
    centre, _half = structure.boxes()["shelf"]
    return corner_frame * pin.SE3(np.eye(3), centre)


def test_the_structure_task_waits_for_the_camera_and_its_boxes_follow_the_measured_corner(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Level 0's structure task is off until the camera has seen the three planes.

    Then the boxes stand at the measured corner (within 1 cm of the true one, 10 cm from the
    believed one) and the task is on; on known planes the boxes stand at the true corner.
    """
    corner = TIAGO.make_corner(0.10, 10.0, 0)
    robot = TIAGO.load()
    gaze = tq.tasks.Gaze(TIAGO.camera, corner.believed.translation, gain=1.0, name="gaze")
    posture = tq.tasks.Posture(robot, robot.home, gain=0.5, name="posture")
    before_frames: list[bool] = []
    take = Frames.__call__

    def first_frame(frames: Frames, step: int, t: float, robot: tq.Robot) -> None:
        if frames.frames == 0:
            before_frames.append(frames.feedback.stack.is_enabled(frames.feedback.avoidance))
        take(frames, step, t, robot)

    monkeypatch.setattr(Frames, "__call__", first_frame)
    config = MobileConfig(sensor=SensorSettings(resolution=(80, 60)), duration=0.1)
    camera = Camera(TIAGO.camera, gaze)
    run = assemble(robot, corner, TIAGO.level_zero, [[gaze], [posture]], config, None, camera)
    avoidance = run.first[-1]
    assert isinstance(avoidance, tq.tasks.CollisionAvoidance)
    assert run.sensing is not None and run.sensing.feedback.avoidance is avoidance
    assert before_frames == [False]
    assert run.sensing.feedback.stack.is_enabled(avoidance)
    held = {name: run.sensing.feedback.held[name][-1][1] for name in SUBTASKS}
    measured = corner_from_planes(*(held[name] for name in SUBTASKS))
    shelf = _shelf_at(robot)
    assert shelf.isApprox(_shelf_of(measured, corner.structure), 1e-9)
    true = _shelf_of(corner.true, corner.structure).translation
    believed = _shelf_of(corner.believed, corner.structure).translation
    assert np.linalg.norm(shelf.translation - true) < 0.01
    assert np.linalg.norm(shelf.translation - believed) > 0.05
    known = TIAGO.load()
    assemble(known, corner, TIAGO.level_zero, [[posture]], MobileConfig(duration=0.01))
    assert _shelf_at(known).isApprox(_shelf_of(corner.true, corner.structure), 1e-12)


def test_a_whole_body_scenario_names_its_robots() -> None:
    """``tq.sims.whole_body_robot``: a scenario's profile by name (its first by default)."""
    assert tq.sims.whole_body_robot("mobile") is TIAGO
    assert tq.sims.whole_body_robot("humanoid", "g1").name == "g1"
    with pytest.raises(tq.InvalidInput, match="scenario: expected one of humanoid, mobile"):
        tq.sims.whole_body_robot("walk")
    with pytest.raises(tq.InvalidInput, match="robot: expected 'tiago' for the mobile run"):
        tq.sims.whole_body_robot("mobile", "talos")
