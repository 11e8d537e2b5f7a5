"""The paper's scenarios on every arm that carries its tool: the tool, the arms, the runs."""

from __future__ import annotations

import json
from pathlib import Path

import coal
import mujoco
import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.cli import main
from taskqp.robots import tool
from taskqp.sims import KinematicConfig, SensingConfig, run_kinematic, run_sensing
from taskqp.sims.world import true_distances

ARMS = tq.robots.TOOL_ARMS
# The tool's turn about each arm's flange z [rad]: the Panda's is -45°, as Franka mounts its
# hand (its link 7's housing then faces the open side of the corner, away from both walls).
TURN = {"lwr4": 0.0, "iiwa14": 0.0, "panda": -np.pi / 4}
FAST = {"dt": 5e-3, "duration": 6.0}
# Worst final error of the short kinematic runs (FAST, 10 cm / 10°), seeds 0–4, both schemes,
# every arm: 0.034 mm (seed 1, wall 2 still closing at 6 s). A threefold margin:
KINEMATIC_TOL = 1e-4  # [m]


@pytest.fixture(scope="module", params=ARMS)
def carrier(request: pytest.FixtureRequest) -> tq.Robot:
    """Each arm with the paper's tool."""
    return tq.robots.load(request.param, tool=True)


# ------------------------------------------------------------------------------- the tool
def test_tool_arms_are_the_shipped_arms() -> None:
    """The three shipped arms carry the tool; the LWR4+ carries it unless told otherwise."""
    assert ARMS == ("lwr4", "iiwa14", "panda")
    assert tq.robots.load("lwr4").part is not None
    assert tq.robots.load("lwr4", tool=False).part is None
    assert tq.robots.load("iiwa14").part is None
    assert tq.robots.load("iiwa14", tool=False).part is None


def test_lwr4_tool_is_where_the_paper_puts_it(lwr4: tq.Robot) -> None:
    """On the LWR4+ the part's centre is 13 cm out of the flange and the sensor beside it.

    The numbers of the LWR4+'s tool before it was factored out of ``lwr4.py``.
    """
    lwr4.update(lwr4.home)
    flange = lwr4.frame_placement("flange")
    part = flange.actInv(lwr4.frame_placement("part"))
    sensor = flange.actInv(lwr4.frame_placement("sensor"))
    np.testing.assert_allclose(part.translation, [0.0, 0.0, 0.13], atol=1e-12)
    np.testing.assert_allclose(part.rotation, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(sensor.translation, [-0.065, 0.065, 0.04], atol=1e-12)
    look = np.array([0.55, -0.57, 0.62])
    np.testing.assert_allclose(sensor.rotation[:, 2], look / np.linalg.norm(look), atol=1e-12)
    assert lwr4.part.half == (0.06, 0.03, 0.02)
    assert lwr4.description == tool.with_tool(tq.robots.lwr4.description(tool=False))


def test_every_arm_holds_the_tool_alike(carrier: tq.Robot) -> None:
    """The gripper, part and sensor frames sit at one placement in each arm's flange frame.

    The same placement turned by the arm's mounting turn about the flange's z; the part and
    its geometry are the tool's.
    """
    carrier.update(carrier.home)
    turn = pin.SE3(pin.utils.rotate("z", TURN[carrier.name]), np.zeros(3))
    flange = carrier.frame_placement("flange")
    reference = {f.name: f.placement() for f in tool.tool_frames()}
    for name, placement in reference.items():
        actual = flange.actInv(carrier.frame_placement(name))
        expected = turn * placement
        np.testing.assert_allclose(actual.translation, expected.translation, atol=1e-12)
        np.testing.assert_allclose(actual.rotation, expected.rotation, atol=1e-12)
    assert carrier.part == tool.PART


def test_tool_sites_and_geometry_agree_in_mujoco(carrier: tq.Robot) -> None:
    """The MJCF's tool sites equal Pinocchio's frames, and its boxes coal's, at random q.

    Positions to 1e-9 m; rotations to 1e-8, the MJCF writing each quaternion with 9
    significant digits (the Panda's tool is turned by 45°, whose quaternion they round).
    """
    model = mujoco.MjModel.from_xml_string(carrier.mjcf)
    data = mujoco.MjData(model)
    boxes = [
        k
        for k, obj in enumerate(carrier.collision.model.geometryObjects)
        if isinstance(obj.geometry, coal.Box)
    ]
    mj_boxes = [i for i in range(model.ngeom) if model.geom_type[i] == mujoco.mjtGeom.mjGEOM_BOX]
    assert len(boxes) == len(mj_boxes) == 5  # the gripper's three, the part, the sensor
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = carrier.random_configuration(rng, margin=0.1)
        carrier.update(q)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for site in ("flange", "gripper", "part", "sensor"):
            placement = carrier.frame_placement(site)
            np.testing.assert_allclose(data.site(site).xpos, placement.translation, atol=1e-9)
            np.testing.assert_allclose(  # the MJCF's quaternions have 9 digits: 45° turns
                data.site(site).xmat.reshape(3, 3), placement.rotation, atol=1e-8
            )
        pin.updateGeometryPlacements(
            carrier.model, carrier.data, carrier.collision.model, carrier.collision.data
        )
        for k, i in zip(boxes, mj_boxes, strict=True):
            np.testing.assert_allclose(
                carrier.collision.data.oMg[k].translation, data.geom_xpos[i], atol=1e-9
            )


def test_with_tool_refuses_what_it_cannot_mount() -> None:
    """A description that holds a part already, or a flange it does not have: named errors."""
    with pytest.raises(tq.InvalidInput, match="without a part"):
        tool.with_tool(tq.robots.lwr4.description())
    with pytest.raises(tq.InvalidInput, match="flange: expected one of"):
        tool.with_tool(tq.robots.iiwa14.description(), flange="wrist")
    with pytest.raises(tq.InvalidParameter, match="turn"):
        tool.with_tool(tq.robots.iiwa14.description(), turn=float("nan"))


@pytest.mark.parametrize("name", ["talos", "tiago", "g1"])
def test_an_arm_without_the_tool_is_named(name: str) -> None:
    """``tool=True`` for a robot not in TOOL_ARMS raises ToolNotSupported listing them."""
    with pytest.raises(tq.ToolNotSupported) as info:
        tq.robots.load(name, tool=True)
    assert info.value.robot == name
    assert info.value.supported == list(ARMS)
    assert "lwr4, iiwa14, panda" in str(info.value)


def test_a_urdf_path_carries_no_tool(tmp_path: Path) -> None:
    """A URDF path cannot be given the tool either (even the iiwa's own URDF), nor tool=1."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(tq.robots.load("iiwa14").urdf)
    with pytest.raises(tq.ToolNotSupported, match=r"arm\.urdf"):
        tq.robots.load(urdf, tool=True)
    with pytest.raises(tq.InvalidType, match="tool"):
        tq.robots.load("iiwa14", tool=1)  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- the runs
@pytest.mark.parametrize("scheme", ["hqp", "projector"])
@pytest.mark.parametrize("robot", ARMS)
def test_each_arm_places_the_part(robot: str, scheme: str) -> None:
    """From a 10 cm / 10° calibration error, each arm brings every distance to its target.

    Known planes, 200 Hz: within :data:`KINEMATIC_TOL` (three times the worst measured), with
    the arm's own limits kept and no contact with the true structure.
    """
    arm = tq.robots.load(robot, tool=True)
    result = run_kinematic(KinematicConfig(robot=robot, scheme=scheme, seed=1, **FAST), arm)
    assert result.robot == robot
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) < KINEMATIC_TOL, (name, err)
    assert np.all(result.q >= arm.lower) and np.all(result.q <= arm.upper)
    assert np.all(np.abs(result.qdot) <= arm.velocity_limits + 1e-6)
    assert min(float(c.min()) for c in result.clearance.values()) > 0.0


@pytest.mark.parametrize("robot", ["iiwa14", "panda"])
def test_each_arm_places_the_part_by_its_sensor(robot: str) -> None:
    """With the depth sensor (no noise), each arm ends within 0.5 mm, as the LWR4+ does.

    The true distances are checked against the MuJoCo world of that arm (its sites), apart
    from the controller's planes.
    """
    config = SensingConfig(robot=robot, noise="none", seed=0, resolution=(40, 30), **FAST)
    result = run_sensing(config)
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) < 5e-4, (name, err)
    assert not any(lost[-1] for lost in result.lost.values())
    steps = slice(None, None, 100)
    truth = true_distances(result.q[steps], result.corner, robot=robot)
    for name, d in result.distances.items():
        np.testing.assert_allclose(d[steps], truth[name], atol=1e-6, err_msg=name)


@pytest.mark.parametrize("robot", ARMS)
def test_the_fourth_subtask_turns_each_arm_s_first_joint(robot: str) -> None:
    """The redundancy scenario moves the arm's first joint until the hierarchy stops it."""
    config = KinematicConfig(robot=robot, redundancy=True, seed=0, dt=5e-3, duration=10.0)
    result = run_kinematic(config)
    motion = result.joint_motion
    assert motion is not None and motion.index == 0
    assert motion.joint == tq.robots.load(robot, tool=True).joint_names[0]
    assert motion.start is not None and motion.ended_by == "hierarchy"
    for name, err in result.final_errors().items():
        assert np.max(np.abs(err)) < KINEMATIC_TOL, (name, err)


# --------------------------------------------------------------------------- bad choices
@pytest.mark.parametrize("name", ["talos", "tiago", "ur5"])
def test_a_scenario_on_an_arm_without_the_tool_is_named(name: str) -> None:
    """The scenario configs refuse a robot that cannot carry the tool, listing those that can."""
    for config in (KinematicConfig, SensingConfig):
        with pytest.raises(tq.ToolNotSupported, match="expected one of lwr4, iiwa14, panda"):
            config(robot=name)
    with pytest.raises(tq.InvalidType, match="robot"):
        KinematicConfig(robot=7)  # type: ignore[arg-type]


def test_the_robot_given_must_be_the_configs_and_hold_the_tool() -> None:
    """run_kinematic refuses another arm than the config's, or the right one without its tool."""
    with pytest.raises(tq.InvalidInput, match="expected the config's arm, 'lwr4'"):
        run_kinematic(KinematicConfig(duration=0.01), tq.robots.load("iiwa14", tool=True))
    with pytest.raises(tq.InvalidInput, match=r"tool=True"):
        run_kinematic(KinematicConfig(robot="iiwa14", duration=0.01), tq.robots.load("iiwa14"))
    with pytest.raises(tq.ToolNotSupported):
        tq.robots.build.assembly_arm(tq.robots.load("tiago"))


def test_cli_runs_the_chosen_arm(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``taskqp run shelf --robot panda`` runs the Panda and judges it against its own limits."""
    argv = ["run", "shelf", "--robot", "panda", "--kinematic", "--together", "--duration", "2"]
    assert main([*argv, "--quiet", "--no-plots", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "taskqp run shelf: panda, hqp, known planes" in out
    assert "panda_joint" in out  # the verdict's limits are the Panda's
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["robot"] == "panda" and summary["verdict"]["passed"]


def test_cli_refuses_an_arm_it_does_not_know(capsys: pytest.CaptureFixture[str]) -> None:
    """``--robot`` names a robot of the run's: the arms of TOOL_ARMS for the arm's runs.

    A name no run knows is refused by the parser; a whole-body robot given to the arm's run,
    or an arm to a whole-body run, exits 2 with the names the run takes.
    """
    with pytest.raises(SystemExit) as info:
        main(["run", "shelf", "--robot", "ur5"])
    assert info.value.code == 2
    assert "lwr4" in capsys.readouterr().err
    assert main(["run", "shelf", "--robot", "talos", "--quiet"]) == 2
    assert "expected one of lwr4, iiwa14, panda" in capsys.readouterr().err
    assert main(["run", "humanoid", "--robot", "panda", "--quiet"]) == 2
    assert "expected one of 'talos', 'g1' for the humanoid run" in capsys.readouterr().err
