"""A run's files: versions and settings in ``summary.json``; ``taskqp plot`` redraws them."""

from __future__ import annotations

import json
import shutil
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from taskqp.cli import EXIT_ERROR, EXIT_PASSED, main
from taskqp.sims import report
from taskqp.sims.kinematic import KinematicConfig
from taskqp.sims.sensing import SensingConfig
from taskqp.sims.world import Occluder

PNGS = ("distances.png", "part_path.png", "joints.png", "fig5.png")


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder of a 1 s kinematic redundancy run (its 4th sub-task never starts)."""
    folder = tmp_path_factory.mktemp("run")
    argv = ["run", "redundancy", "--kinematic", "--duration", "1", "--quiet", "--robot", "panda"]
    main([*argv, "--out", str(folder)])  # too short to converge: its verdict fails
    return folder


def test_summary_names_the_versions_and_the_settings(run_folder: Path) -> None:
    """``summary.json`` holds the installed versions and the run's config, which reads back."""
    summary = json.loads((run_folder / "summary.json").read_text())
    versions = summary["versions"]
    assert set(versions) >= {"taskqp", "numpy", "pinocchio", "daqp", "mujoco", "qpsolvers"}
    assert versions["taskqp"] == metadata.version("taskqp")
    assert versions["numpy"] == np.__version__
    assert versions["python"].count(".") == 2
    config = report.read_config(summary["config"])
    expected = KinematicConfig(robot="panda", duration=1.0, redundancy=True)
    assert config == expected


def test_a_sensing_config_reads_back_through_json() -> None:
    """Every field of a sensing config, tuples and occluders included, survives JSON."""
    config = SensingConfig(
        robot="iiwa14",
        scenario="redundancy",
        resolution=(40, 30),
        activation=(0.0, 0.0, 0.0),
        occluders=(Occluder((0.1, 0.2, 0.3), (0.05, 0.05, 0.05)),),
        search_points=None,
    )
    data = json.loads(json.dumps(report.config_data(config), allow_nan=False))
    assert data["kind"] == "sensing" and data["resolution"] == [40, 30]
    assert report.read_config(data) == config


def test_read_config_names_a_field_the_config_lacks() -> None:
    """A field no config has is refused, naming it."""
    data = report.config_data(KinematicConfig()) | {"warp": 9}
    with pytest.raises(report.InvalidInput, match="KinematicConfig has no field warp"):
        report.read_config(data)


def test_trajectory_names_the_joints(run_folder: Path) -> None:
    """``trajectory.npz`` names the arm's joints from its model (the Panda's own names)."""
    with np.load(run_folder / "trajectory.npz", allow_pickle=False) as npz:
        names = npz["joint_names"].tolist()
    assert names == [f"panda_joint{k}" for k in range(1, 8)]


def test_plot_redraws_the_run_s_pngs(
    run_folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``taskqp plot DIR --out OUT`` writes the same PNGs, byte for byte, as the run did."""
    assert main(["plot", str(run_folder), "--out", str(tmp_path)]) == EXIT_PASSED
    assert f"wrote {tmp_path / 'distances.png'}" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(PNGS)
    for name in PNGS:
        drawn = (tmp_path / name).read_bytes()
        assert len(drawn) > 10_000, name
        assert drawn == (run_folder / name).read_bytes(), name


def test_plot_without_out_writes_into_the_run_s_folder(tmp_path: Path, run_folder: Path) -> None:
    """Without --out the plots are redrawn in place."""
    for name in ("summary.json", "trajectory.npz"):
        shutil.copy(run_folder / name, tmp_path / name)
    assert main(["plot", str(tmp_path)]) == EXIT_PASSED
    for name in PNGS:
        assert (tmp_path / name).read_bytes() == (run_folder / name).read_bytes(), name


@pytest.mark.parametrize("present", [(), ("summary.json",), ("trajectory.npz",)])
def test_plot_of_a_folder_without_the_files_exits_2_naming_them(
    present: tuple[str, ...],
    run_folder: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """``taskqp plot`` on a folder that is not a run's exits 2 and names each missing file."""
    for name in present:
        shutil.copy(run_folder / name, tmp_path / name)
    assert main(["plot", str(tmp_path)]) == EXIT_ERROR
    err = capsys.readouterr().err
    assert f"taskqp: error: plot: {str(tmp_path)!r} is not a run's folder: " in err
    for name in ("summary.json", "trajectory.npz"):
        assert (name in err.split("folder: ")[1]) == (name not in present), (name, err)
    assert not list(tmp_path.glob("*.png"))


def test_plot_of_files_that_are_not_a_run_s_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Files of the right names that are not a run's are refused, naming what they lack."""
    (tmp_path / "summary.json").write_text(json.dumps({"robot": "talos"}))
    np.savez(tmp_path / "trajectory.npz", times=np.zeros(3))
    assert main(["plot", str(tmp_path)]) == EXIT_ERROR
    err = capsys.readouterr().err
    assert "holds no run's files (trajectory.npz lacks q, qdot" in err
    assert "summary.json lacks 'subtasks'" in err and "taskqp demo and taskqp run" in err


@pytest.mark.parametrize("damage", ["garbage", "cut", "bytes flipped"])
def test_plot_of_a_corrupt_trajectory_exits_2_naming_it(
    damage: str, run_folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A ``trajectory.npz`` that is not one, cut short or damaged exits 2, naming the file."""
    shutil.copy(run_folder / "summary.json", tmp_path / "summary.json")
    content = bytearray((run_folder / "trajectory.npz").read_bytes())
    if damage == "garbage":
        content = bytearray(b"garbage\n")
    elif damage == "cut":
        content = content[: len(content) // 2]
    else:  # inside the first member's compressed data: zlib's error
        content[200:400] = bytes(255 - b for b in content[200:400])
    (tmp_path / "trajectory.npz").write_bytes(bytes(content))
    assert main(["plot", str(tmp_path)]) == EXIT_ERROR
    err = capsys.readouterr().err
    assert f"taskqp: error: plot: cannot read {str(tmp_path / 'trajectory.npz')!r}: " in err
    assert "Traceback" not in err
