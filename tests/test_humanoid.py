"""The humanoid assembly: Talos and G1 place the part with their feet still and balance kept."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from _helpers import (
    assert_camera_run_placed_the_part,
    assert_passes,
    reach_past_the_part,
    verdict_of,
)

import taskqp as tq
from taskqp.cli import main
from taskqp.sensors import Intrinsics
from taskqp.sims.assembly import PART
from taskqp.sims.camera import SensorSettings
from taskqp.sims.humanoid import (
    G1,
    HUMANOIDS,
    TALOS,
    HumanoidConfig,
    HumanoidResult,
    run_humanoid,
)
from taskqp.sims.structure import add_structure


@pytest.fixture(scope="module", params=["hqp", "projector"])
def run(request: pytest.FixtureRequest) -> HumanoidResult:
    """One run per scheme, the paper's 10 cm / 10° calibration error (seed 0)."""
    return run_humanoid(HumanoidConfig(scheme=request.param))


_STL_TRIANGLE = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
"""A binary STL's triangle record."""

CLOUD_POINTS = 300
"""The points the camera run keeps of each frame, for its replay."""


@pytest.fixture(scope="module")
def seen() -> HumanoidResult:
    """The head's camera measures the planes (Kinect noise, 160×120), hqp, seed 0."""
    return run_humanoid(HumanoidConfig(sensor=SensorSettings(cloud_points=CLOUD_POINTS)))


def test_with_its_head_camera_talos_places_the_part_within_a_millimetre(
    seen: HumanoidResult,
) -> None:
    """The planes measured by the head (never lost at the end): 1, 2, 7 cm to < 1 mm, true.

    The sub-tasks start on the believed planes, 10 cm / 10° off; what the controller
    believes at the end is within 0.5 mm of the truth.
    """
    assert_camera_run_placed_the_part(seen)
    assert seen.sensing is not None
    corner = TALOS.make_corner(seen.config.calib_trans, seen.config.calib_rot, 0)
    for name, believed_plane in corner.planes("believed").items():
        start = seen.sensing.planes[name][0]
        assert start == (0.0, believed_plane)  # held from the start, until the first frame
    summary = seen.summary()
    assert summary["planes"] == "sensor" and summary["frames"] == 181


def test_with_its_head_camera_a_run_writes_what_the_camera_gave(
    seen: HumanoidResult, tmp_path: Path
) -> None:
    """``summary.json`` names the planes' source, the frames and the steps each was lost."""
    files = seen.write(tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["planes"] == "sensor" and summary["lost_at_end"] == []
    assert set(summary["lost_steps"]) == {"shelf", "wall1", "wall2"}
    assert summary["config"]["sensor"]["resolution"] == [160, 120]
    assert all(e < 5e-4 for e in summary["final_measured_errors_m"].values())
    pngs = {"distances.png", "part_path.png", "joints.png", "balance.png"}
    assert {f.name for f in files} == {"summary.json", "trajectory.npz", *pngs}
    with np.load(tmp_path / "trajectory.npz") as npz:  # what the camera gave, for the plots
        assert {"measured_shelf", "lost_shelf"} <= set(npz.files)


def test_with_its_head_camera_the_replay_shows_the_planes_and_the_clouds(
    seen: HumanoidResult,
) -> None:
    """The replay draws each sub-task's measured planes and the frames' points, as the arm's.

    One cloud per frame, at most ``cloud_points`` points each, most of them on a measured
    plane (coloured as it); the patches start with the believed planes, at time 0.
    """
    from taskqp import replay

    assert seen.sensing is not None and len(seen.sensing.clouds) == seen.sensing.frames
    view = replay.assembly_replay(seen)
    tracks = {o.name: o for o in view.objects if isinstance(o, replay.PlaneTrack)}
    assert set(tracks) == {"shelf_measured", "wall1_measured", "wall2_measured"}
    assert all(track.times[0] == 0.0 for track in tracks.values())
    (clouds,) = [o for o in view.objects if isinstance(o, replay.CloudTrack)]
    assert len(clouds.clouds) == seen.sensing.frames
    assert all(0 < len(c) <= CLOUD_POINTS for c in clouds.clouds)
    assert clouds.colors is not None
    color = replay.COLORS["points"]  # 0xRRGGBB: the points on no plane
    grey = np.array([(color >> 16) & 255, (color >> 8) & 255, color & 255])
    on_planes = np.mean([np.mean(np.any(c != grey, axis=1)) for c in clouds.colors])
    assert on_planes > 0.5


def test_with_its_head_camera_the_feet_and_the_balance_hold(seen: HumanoidResult) -> None:
    """Level 0 holds while the camera's planes move the sub-tasks: soles still, CoM inside."""
    for sole in TALOS.feet:
        assert seen.feet_drift[sole].max() < 1e-4, sole
    assert seen.com_margin.min() > 0.009


def test_the_camera_settings_are_checked() -> None:
    """Out-of-range camera settings raise the project's errors, naming the setting."""
    with pytest.raises(tq.InvalidParameter, match="smoothing"):
        SensorSettings(smoothing=1.5)
    with pytest.raises(tq.InvalidParameter, match="far"):
        SensorSettings(far=0.0)
    with pytest.raises(tq.InvalidInput, match="none, kinect"):
        SensorSettings(noise="gaussian")
    with pytest.raises(tq.InvalidInput, match="sensor: expected None or a SensorSettings"):
        HumanoidConfig(sensor="kinect")  # type: ignore[arg-type]


def test_talos_holds_the_part_in_its_right_hand() -> None:
    """The part frame rides on the right gripper; the robot floats (nq = nv + 1)."""
    robot = TALOS.load()
    assert (robot.nq, robot.nv) == (39, 38) and robot.part is PART
    J = robot.frame_jacobian(PART.frame)
    hand = robot.model.frames[robot.frame_id("gripper_right_base_link")].parentJoint
    assert robot.model.frames[robot.frame_id(PART.frame)].parentJoint == hand
    assert np.abs(J[:, 6:]).max() > 0 and J.shape == (6, 38)


def test_the_gripper_ends_short_of_the_faces_that_meet_the_shelf_and_wall_1() -> None:
    """Held 14 cm out of the palm, the part's faces lead: the fingers end 8 mm short.

    Toward wall 2 the gripper passes the part's face, by less than the 7 cm the part
    keeps from it. (Held 10 cm out, the fingertips reached 3.2 cm past the shelf face and
    entered the shelf.)
    """
    reach = reach_past_the_part(TALOS.load(), "gripper_right")
    assert -0.010 < reach["+z"] < -0.005 and reach["+x"] < -0.005
    assert 0.0 < reach["-y"] < 0.07 - 0.01


def test_every_sub_task_ends_within_a_millimetre(run: HumanoidResult) -> None:
    """1, 2 and 7 cm reached to < 1 mm, feet still, centre of mass in: the run passes."""
    assert_passes(run)
    for name, error in run.largest_final_errors().items():
        assert error < 1e-3, name
        signed = run.final_errors()[name]  # one per point, as the arm's runs give them
        np.testing.assert_array_equal(signed, run.distances[name][-1] - run.targets[name])
        assert error == np.abs(signed).max()


def test_the_robot_keeps_clear_of_the_true_structure_and_of_itself(run: HumanoidResult) -> None:
    """Level 0 keeps the robot 3 mm from the shelf and walls, its own geometries 1 mm apart.

    The planes are known here, and the structure's boxes stand where they truly are: the
    true clearance, every 20 ms, keeps the collision tasks' safety distances (less a
    control step's drift); the part keeps its 1 cm from the shelf.
    """
    smallest = run.smallest_clearance()
    assert smallest["links_structure"] > 0.0029
    assert smallest["self"] > 0.0009
    assert 0.009 < smallest["part_structure"] < 0.011
    assert verdict_of(run).passed


def test_the_feet_do_not_move_and_the_centre_of_mass_stays_inside(run: HumanoidResult) -> None:
    """Level 0 holds: each sole within 0.1 mm of its start, the CoM ≥ 9 mm inside its polygon.

    The polygon task keeps 1 cm (its safety distance); its damper lets the margin reach it,
    not cross it, up to the step's discretization.
    """
    for sole in TALOS.feet:
        assert run.feet_drift[sole].max() < 1e-4, sole
    assert run.com_margin.min() > 0.009


def test_the_sub_tasks_act_in_their_order(run: HumanoidResult) -> None:
    """At 2 s (wall 1's release) the shelf is placed; wall 2 still waits, at its start distance.

    Released one by one (0, 2, 4 s), each sub-task closes its error in its turn; before its
    release a sub-task's distance is held where the approach left it.
    """
    i2 = int(np.searchsorted(run.times, 2.0))
    error = {n: np.abs(d - run.targets[n]).max(axis=1) for n, d in run.distances.items()}
    assert error["shelf"][i2] < 0.1 * error["shelf"][0]
    assert error["wall2"][i2] > 0.5 * error["wall2"][0]
    assert error["wall2"][-1] < 1e-3


def test_a_run_writes_its_summary_and_plots(run: HumanoidResult, tmp_path: Path) -> None:
    """``summary.json`` carries the figures and the verdict; the plots are PNGs."""
    files = run.write(tmp_path, verdict=verdict_of(run))
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["verdict"]["passed"] is True and summary["scenario"] == "humanoid"
    assert summary["verdict"]["failed"] == []
    checks = summary["verdict"]["checks"]
    assert checks["approach"]["passed"] is True and checks["approach"]["value"] > 0
    # level 0 recorded at every step, met to rounding (HQP) or exactly (the projector)
    assert checks["hard_level"]["passed"] is True and checks["hard_level"]["value"] <= 1e-9
    assert np.isfinite(run.hard_violation).all() and run.hard_violation.size == run.times.size
    assert checks["feet_held"]["passed"] is True and checks["balance"]["passed"] is True
    assert summary["closest_pairs"]["links_structure"][1].startswith("structure_")
    assert set(summary["clearance_min_m"]) == {"self", "links_structure", "part_structure"}
    assert set(summary["final_errors_m"]) == {"shelf", "wall1", "wall2"}
    pngs = {"distances.png", "part_path.png", "joints.png", "balance.png"}
    assert {f.name for f in files} == {"summary.json", "trajectory.npz", *pngs}
    for f in files:
        if f.suffix == ".png":
            assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # taskqp plot redraws the arm runs' plots from the two files, Talos's 32 joints named
    redrawn = tmp_path / "redrawn"
    assert main(["plot", str(tmp_path), "--out", str(redrawn)]) == 0
    assert {f.name for f in redrawn.iterdir()} == {"distances.png", "part_path.png", "joints.png"}
    with np.load(tmp_path / "trajectory.npz") as npz:
        assert npz["q"].shape == (run.times.size, 39)  # the free flyer's 7, its 32 joints
        assert len(npz["joint_names"]) == npz["joint_q_columns"].size == 32


def test_bad_settings_are_named() -> None:
    """A non-positive duration or a negative calibration error raises InvalidParameter."""
    with pytest.raises(tq.InvalidParameter, match="duration"):
        HumanoidConfig(duration=0.0)
    with pytest.raises(tq.InvalidParameter, match="calib_trans"):
        HumanoidConfig(calib_trans=-0.1)


def test_the_command_says_a_failed_run_failed_and_refuses_sensor_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A run too short to place the part exits 1 with its failures; a sensor option exits 2."""
    out = tmp_path / "humanoid"
    args = ["run", "humanoid", "--quiet", "--no-plots", "--duration", "0.3", "--out", str(out)]
    assert main(args) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["verdict"]["passed"] is False and summary["verdict"]["failed"] == ["converged"]
    assert "shelf" in summary["verdict"]["checks"]["converged"]["detail"]
    assert "verdict: FAILED" in capsys.readouterr().out
    assert main(["run", "humanoid", "--quiet", "--pipeline", "parallel"]) == 2
    assert "--pipeline" in capsys.readouterr().err
    known = ["run", "mobile", "--quiet", "--kinematic", "--noise", "none"]
    assert main(known) == 2  # known planes: no camera to take the option
    assert "--noise" in capsys.readouterr().err


@pytest.fixture(scope="module", params=["known", "camera"])
def g1(request: pytest.FixtureRequest) -> HumanoidResult:
    """G1's runs, hqp, seed 0: on known planes, and on its head camera's."""
    sensor = G1.sensor if request.param == "camera" else None
    return run_humanoid(HumanoidConfig(robot="g1", sensor=sensor))


def test_g1_stands_on_its_soles_holding_the_part_in_its_right_hand() -> None:
    """The stance puts the soles' corners on z = 0, within the joint limits; nq = nv + 1.

    The part rides on the right wrist; the camera's optical frame looks along the D435's x
    axis (tilted down); the hand's cover box is checked against the structure, its mesh's
    bounds inside it, and ends short of the part's shelf, wall-1 and wall-2 faces.
    """
    robot = G1.load()
    assert (robot.nq, robot.nv) == (36, 35) and robot.part is PART
    assert robot.q is not None and np.array_equal(robot.q, robot.home)
    lowest = [robot.frame_placement(sole).act(c)[2] for sole in G1.feet for c in G1.footprint]
    np.testing.assert_allclose(lowest, 0.0, atol=1e-9)  # level feet, both on the floor
    model = robot.model
    inside = (robot.home[7:] > model.lowerPositionLimit[7:]) & (
        robot.home[7:] < model.upperPositionLimit[7:]
    )
    assert inside.all()
    wrist = model.frames[robot.frame_id("right_wrist_yaw_link")].parentJoint
    assert model.frames[robot.frame_id(PART.frame)].parentJoint == wrist
    optical = robot.frame_placement("d435_optical_frame").rotation
    link = robot.frame_placement("d435_link").rotation
    np.testing.assert_allclose(optical[:, 2], link[:, 0], atol=1e-12)  # z along the axis
    np.testing.assert_allclose(optical[:, 1], -link[:, 2], atol=1e-12)  # y down
    assert optical[2, 2] < -0.6  # it looks down, 47.6 deg
    reach = reach_past_the_part(robot, "right_rubber_hand_cover")
    assert -0.010 < reach["+z"] < -0.005  # 7 mm above the shelf face
    assert reach["+x"] < -0.03 and -0.03 < reach["-y"] < -0.01
    names = robot.collision.geometry_names
    assert "right_rubber_hand_cover" in names
    cover = robot.collision.model.geometryObjects[names.index("right_rubber_hand_cover")]
    assert cover.parentJoint == wrist
    # the box holds every vertex of the hand's mesh (binary STL), in the hand's frame
    mesh = Path(robot.source).parents[1] / "meshes" / "right_rubber_hand.STL"
    data = mesh.read_bytes()
    count = int(np.frombuffer(data[80:84], np.uint32)[0])
    triangles = np.frombuffer(data[84 : 84 + 50 * count], dtype=_STL_TRIANGLE)
    vertices = triangles["vertices"].reshape(-1, 3).astype(float)
    hand = model.frames[robot.frame_id("right_rubber_hand")].placement
    in_box = (hand.inverse() * cover.placement).inverse()  # hand frame -> box frame
    local = vertices @ in_box.rotation.T + in_box.translation
    assert np.all(np.abs(local) <= cover.geometry.halfSide + 1e-6)
    # and level 0 keeps it 1 cm from the torso, as the arm
    arm = next(t for t in G1.level_zero(robot) if t.name == "arm")
    assert isinstance(arm, tq.tasks.CollisionAvoidance)
    chosen = {
        tuple(sorted((robot.collision.pairs[k].name1, robot.collision.pairs[k].name2)))
        for k in arm.pairs
    }
    assert ("right_rubber_hand_cover", "torso_link_0") in chosen


def test_g1_places_the_part_within_a_millimetre(g1: HumanoidResult) -> None:
    """On known planes and on its camera's: the verdict passes, true clearance included.

    The feet still (< 0.1 mm), the centre of mass 1 cm inside, the robot 3 mm from the
    structure and 1 mm from itself; the hand's cover box among the links.
    """
    assert_passes(g1)
    assert g1.robot == "g1"
    for name, error in g1.largest_final_errors().items():
        assert error < 1e-3, name
    for sole in G1.feet:
        assert g1.feet_drift[sole].max() < 1e-4, sole
    assert g1.com_margin.min() > 0.009
    smallest = g1.smallest_clearance()
    assert smallest["links_structure"] > 0.0025 and smallest["self"] > 0.0009
    assert g1.summary()["robot"] == "g1"
    if g1.sensing is not None:
        assert_camera_run_placed_the_part(g1)


def test_the_humanoid_run_takes_its_robot_by_name(capsys: pytest.CaptureFixture[str]) -> None:
    """``--robot g1`` runs G1 (its name in the title); a robot the run has not is refused.

    The command's names are the scenario's (:data:`HUMANOIDS`), Talos by default.
    """
    from taskqp.cli import parser
    from taskqp.robots import TOOL_ARMS
    from taskqp.sims.mobile import MOBILES, run_mobile

    run = next(a for a in parser()._actions if a.dest == "command").choices["run"]  # type: ignore[attr-defined]
    robot = next(a for a in run._actions if a.dest == "robot")
    assert robot.choices == [*TOOL_ARMS, *HUMANOIDS, *MOBILES]
    assert next(iter(HUMANOIDS.values())) is TALOS
    args = ["run", "humanoid", "--robot", "g1", "--kinematic", "--quiet", "--duration", "0.05"]
    assert main(args) == 1  # too short to place the part: a failed run, the approach done
    out = capsys.readouterr().out
    assert out.startswith("taskqp run humanoid: G1, feet held")
    assert "verdict: FAILED (converged)\n" in out and "off target: shelf" in out
    assert main(["run", "humanoid", "--robot", "panda", "--quiet"]) == 2
    assert "expected one of 'talos', 'g1' for the humanoid run, got 'panda'" in (
        capsys.readouterr().err
    )
    assert main(["run", "shelf", "--robot", "g1", "--kinematic", "--quiet"]) == 2
    assert "lwr4, iiwa14, panda" in capsys.readouterr().err
    with pytest.raises(tq.InvalidInput, match="expected 'tiago' for the mobile run"):
        run_mobile(HumanoidConfig(robot="talos"))


def test_the_verdict_fails_a_moved_sole_and_a_centre_of_mass_outside(run: HumanoidResult) -> None:
    """A sole 2 mm off its start fails ``feet_held``, a CoM outside fails ``balance``.

    The humanoid's own checks; the assembly's checks still pass.
    """
    assert {c.name: c.passed for c in verdict_of(run).checks}["feet_held"] is True
    drift = dict(run.feet_drift)
    sole = TALOS.feet[0]
    drift[sole] = drift[sole].copy()
    drift[sole][-1] = 2e-3
    margin = run.com_margin.copy()
    margin[5] = -4e-3
    moved = verdict_of(replace(run, feet_drift=drift, com_margin=margin))
    assert moved.failed == ["feet_held", "balance"]
    checks = {c.name: c for c in moved.checks}
    assert checks["feet_held"].detail == f"{sole} drifted 2.00 mm (bound 1 mm)"
    assert checks["balance"].detail == "centre of mass 4.0 mm outside the feet's polygon"


def test_a_run_takes_a_fresh_robot_of_its_profile_only() -> None:
    """Another robot, or one whose collision scene a run has filled, is refused, named."""
    expected = r"expected 'talos' as AssemblyRobot.load gives it, got robot 'lwr4'"
    with pytest.raises(tq.InvalidInput, match=expected):
        run_humanoid(HumanoidConfig(), robot=tq.robots.load("lwr4"))
    used = TALOS.load()
    corner = TALOS.make_corner(0.10, 10.0, 0)
    add_structure(used, corner.believed, corner.structure)
    with pytest.raises(tq.InvalidInput, match="a robot a run has used"):
        run_humanoid(HumanoidConfig(), robot=used)


def test_g1_measures_with_its_d435s_field_of_view(tmp_path: Path) -> None:
    """G1's camera is its D435's, 87° wide (16:9), where Talos's is 58°; the command takes it.

    The D435's depth view is 87° × 58° ± 3° (Intel RealSense D400 series datasheet): the
    240 × 135 image is 56° high, and has Talos's 160 × 120 pixels a degree. ``taskqp run``
    runs G1 with it (``--resolution`` changing its image alone), and ``tq.sims.run`` too.
    """
    assert (G1.sensor.fov, G1.sensor.resolution) == (87.0, (240, 135))
    assert TALOS.sensor == SensorSettings() and TALOS.sensor.fov == 58.0
    K = Intrinsics.from_fov(*G1.sensor.resolution, G1.sensor.fov)
    assert 2 * math.degrees(math.atan(0.5 * K.height / K.fy)) == pytest.approx(58.0, abs=3.0)
    assert G1.sensor.resolution[0] / 87.0 == pytest.approx(160 / 58.0, rel=0.01)
    out = tmp_path / "g1"
    base = ["run", "humanoid", "--robot", "g1", "--quiet", "--no-plots", "--duration", "0.05"]
    main([*base, "--resolution", "160x90", "--out", str(out)])
    sensor = json.loads((out / "summary.json").read_text())["config"]["sensor"]
    assert sensor["fov"] == 87.0 and sensor["resolution"] == [160, 90]
    run = tq.sims.run("humanoid", robot="g1", duration=0.05)
    assert run.config.sensor == G1.sensor


def test_the_command_keeps_a_robot_s_own_camera_settings_it_is_not_given(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A camera option given replaces the robot's setting; those not given keep the robot's.

    A G1 whose camera has no noise and drops 10 % of its pixels, run with ``--outliers``
    alone, keeps both and takes the outliers.
    """
    own = replace(G1.sensor, noise="none", dropout=0.1)
    monkeypatch.setitem(HUMANOIDS, "g1", replace(G1, sensor=own))
    out = tmp_path / "g1"
    args = ["run", "humanoid", "--robot", "g1", "--quiet", "--no-plots", "--duration", "0.05"]
    assert main([*args, "--outliers", "0.01", "--out", str(out)]) == 1  # not converged in 0.05 s
    sensor = json.loads((out / "summary.json").read_text())["config"]["sensor"]
    assert (sensor["noise"], sensor["dropout"], sensor["outliers"]) == ("none", 0.1, 0.01)
    assert sensor["resolution"] == list(G1.sensor.resolution)


def test_the_balance_checks_see_a_nan_and_are_not_run_without_data(
    run: HumanoidResult, tmp_path: Path
) -> None:
    """A NaN drift of the second sole fails ``feet_held``; a NaN margin fails ``balance``.

    A result without either reports them not run; its ``summary.json`` stays strict JSON
    (a NaN written as null).
    """
    sole = TALOS.feet[1]
    drift = {**run.feet_drift, sole: np.full(run.times.size, np.nan)}
    margin = run.com_margin.copy()
    margin[3] = np.nan
    broken = replace(run, feet_drift=drift, com_margin=margin)
    outcome = verdict_of(broken)
    assert {"feet_held", "balance"} <= set(outcome.failed)
    out = tmp_path / "broken"
    broken.write(out, plots=False, verdict=outcome)
    summary = json.loads((out / "summary.json").read_text())  # strict: no NaN token
    assert summary["feet_drift_max_m"][sole] is None
    assert summary["verdict"]["checks"]["balance"]["value"] is None
    empty = verdict_of(replace(run, feet_drift={}, com_margin=np.zeros(0)))
    states = {c.name: c.passed for c in empty.checks}
    assert states["feet_held"] is None and states["balance"] is None
