"""The replay page: self-contained, one frame per configuration, every mesh, and in a browser.

The browser test opens the page in headless Chromium (WebGL in software, SwiftShader). It
is required where ``CI=true`` and skipped elsewhere when Chromium is missing (Debian:
``apt-get install -y chromium``; ``make test`` installs it where root or sudo can).

``python tests/test_replay.py PAGE PNG [SECONDS]`` takes the screenshot of a replay that the
docs show, the way the browser test takes its own.
"""

from __future__ import annotations

import base64
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import matplotlib.image
import numpy as np
import pinocchio as pin
import pytest
import umsgpack

import taskqp as tq
from taskqp import replay
from taskqp.sims.assembly import AssemblyConfig, AssemblyResult
from taskqp.sims.corner import make_corner
from taskqp.sims.record import StepLog
from taskqp.sims.sensing import SensingConfig, run_sensing

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ON_CI = os.environ.get("CI") == "true"
FRAMES = 12


def _scene(robot: tq.Robot) -> replay.Replay:
    """A replay of ``FRAMES`` configurations with one object of each kind."""
    times = np.arange(FRAMES) / 30.0
    q = np.tile(robot.home, (FRAMES, 1))
    q[:, 0] += np.linspace(0.0, 0.6, FRAMES)
    corner = make_corner()
    shelf = corner.planes("true")["shelf"]
    face = corner.believed * pin.SE3(np.eye(3), np.array([-0.15, -0.15, 0.0]))
    grid = np.stack(np.meshgrid(np.linspace(-0.3, 0.0, 20), np.linspace(-0.3, 0.0, 20)), -1)
    local = np.c_[grid.reshape(-1, 2), np.zeros(400)]  # on the true shelf's top
    cloud = (local @ corner.true.rotation.T + corner.true.translation).astype(np.float32)
    objects: list[replay.SceneObject] = [
        *replay.structure(corner),
        replay.Polyline("path", np.c_[np.linspace(0.3, 0.5, 5), np.zeros((5, 2))], 0x000000),
        replay.PlaneTrack(
            "shelf_measured", times[:3], (shelf, None, shelf), face, (0.3, 0.3), 0xD62728
        ),
        replay.CloudTrack("clouds", times[::4], (cloud,) * 3),
    ]
    return replay.Replay(robot, times, q, objects)


@pytest.fixture(scope="module")
def page(lwr4: tq.Robot) -> str:
    return _scene(lwr4).html()


def _commands(page: str) -> list[dict[str, Any]]:
    """The page's meshcat commands, decoded as the viewer decodes them."""
    match = re.search(r"var commands = (\[.*?\]);", page)
    assert match is not None
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(match.group(1))]


class _Sources(HTMLParser):
    """Every tag of a page, with the ``src`` and ``href`` it names."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.sources: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        self.sources += [v or "" for k, v in attrs if k in ("src", "href")]


def test_the_page_is_self_contained(page: str) -> None:
    """No script or stylesheet comes from elsewhere: the scripts are inline, no link at all."""
    parser = _Sources()
    parser.feed(page)
    assert parser.sources == [] and "link" not in parser.tags
    assert parser.tags.count("script") == 2  # meshcat's bundle, then the replay's own
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page)
    assert "MeshCat.Viewer" in page


def test_the_animation_has_one_frame_per_configuration(lwr4: tq.Robot, page: str) -> None:
    """Each robot geometry's tracks hold one key per given configuration, at its time.

    The other objects' tracks end at the same last time (meshcat's player leaves a clip
    that ended early paused after a scrub back).
    """
    (animation,) = [c for c in _commands(page) if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    robot = [p for p in clips if p.startswith(f"/meshcat/{replay.ROBOT_NODE}/visuals/")]
    assert len(robot) == replay.visual_model(lwr4).ngeoms
    fps = clips[robot[0]]["fps"]
    for path in robot:
        for track in clips[path]["tracks"]:
            times = [key["time"] / fps for key in track["keys"]]
            assert times == pytest.approx(np.arange(FRAMES) / 30.0)
    ends = [t["keys"][-1]["time"] / fps for clip in clips.values() for t in clip["tracks"]]
    assert ends == pytest.approx([(FRAMES - 1) / 30.0] * len(ends))
    clouds = [p for p in clips if p.startswith("/meshcat/scene/clouds/")]
    assert len(clouds) == 3


def test_a_urdf_of_a_package_of_its_own_loads_and_shows_its_meshes(tmp_path: Path) -> None:
    """A URDF in a package's tree: the loader and the replay find its meshes alike.

    Talos's URDF, its ``package://`` paths renamed to a package ``mybot`` whose meshes are
    a link to Talos's: neither ``load`` nor ``visual_model`` is given ``package_dirs``.
    """
    from taskqp.robots.build import example_robot_data_dir

    talos = example_robot_data_dir() / "example-robot-data/robots/talos_data"
    package = tmp_path / "workspace" / "mybot"
    (package / "robots").mkdir(parents=True)
    (package / "meshes").symlink_to(talos / "meshes")
    text = (talos / "robots/talos_reduced.urdf").read_text()
    urdf = package / "robots/mybot.urdf"
    urdf.write_text(
        text.replace("package://example-robot-data/robots/talos_data/", "package://mybot/")
    )
    robot = tq.robots.load(urdf, floating_base=True)
    shown = replay.visual_model(robot)
    assert shown.ngeoms > 40
    meshes = [g.meshPath for g in shown.geometryObjects if g.meshPath.lower().endswith(".stl")]
    assert len(meshes) > 40 and all(Path(m).is_file() for m in meshes)
    assert all(m.startswith(str(package)) for m in meshes)  # found in mybot's tree


def test_the_robot_s_meshes_are_its_visual_model(lwr4: tq.Robot, panda: tq.Robot) -> None:
    """One object per geometry of the visual model, whatever the robot.

    The arm's capsules and boxes, the part among them; a URDF robot's meshes; and a held
    part's box where the model has none.
    """
    from taskqp.sims.assembly import with_part

    arm = replay.visual_model(lwr4)
    assert arm.ngeoms == lwr4.collision.model.ngeoms  # the part's box is one of them
    urdf = replay.visual_model(panda)
    assert {g.meshPath.rsplit(".", 1)[-1] for g in urdf.geometryObjects} == {"dae"}
    holding = with_part(panda, "panda_hand", pin.SE3.Identity())
    held = replay.visual_model(holding)
    assert held.ngeoms == urdf.ngeoms + 1 and held.geometryObjects[-1].name == "part_box"
    for robot, model in ((lwr4, arm), (holding, held)):
        times, q = np.array([0.0, 0.1]), np.tile(robot.home, (2, 1))
        loaded = [
            c["path"]
            for c in _commands(replay.replay_html(robot, times, q))
            if c["type"] == "set_object"
        ]
        shown = [p for p in loaded if p.startswith(f"/meshcat/{replay.ROBOT_NODE}/visuals/")]
        assert sorted(shown) == sorted(
            f"/meshcat/{replay.ROBOT_NODE}/visuals/{g.name}" for g in model.geometryObjects
        )


def test_sample_takes_the_display_rate_s_instants() -> None:
    """A 6 s run at 1 kHz gives 181 frames at 30 fps, its first and last step among them."""
    times = np.arange(6001) * 1e-3
    picked = replay.sample(times, 30.0)
    assert picked.size == 181 and picked[0] == 0 and picked[-1] == 6000
    assert np.allclose(times[picked], np.arange(181) / 30.0, atol=1e-3)
    assert replay.sample(np.array([0.0, 0.01]), 30.0).tolist() == [0, 1]  # the end is kept


def test_bad_input_is_named(lwr4: tq.Robot) -> None:
    """Each bad input is a named error, its exact message.

    The wrong shape of q, times that go back, two objects of one name, a rate of 0, a
    negative count of points.
    """
    times = np.array([0.0, 0.1])
    with pytest.raises(tq.InvalidShape, match=r"^q: expected shape \(2, 7\), got \(2, 6\)$"):
        replay.replay_html(lwr4, times, np.zeros((2, 6)))
    with pytest.raises(tq.InvalidInput, match=r"^times: expected increasing times \[s\], got "):
        replay.replay_html(lwr4, times[::-1], np.zeros((2, 7)))
    with pytest.raises(tq.InvalidShape, match=r"^times: expected one time or more \[s\] \("):
        replay.sample([], 30.0)
    box = replay.Box("b", (0.1, 0.1, 0.1), pin.SE3.Identity(), 0)
    with pytest.raises(
        tq.InvalidInput, match=r"^objects: expected unique names, got \['b', 'b'\]$"
    ):
        replay.replay_html(lwr4, times, np.zeros((2, 7)), [box, box])
    with pytest.raises(tq.InvalidParameter, match=r"^fps: expected a finite number > 0"):
        replay.ReplayConfig(fps=0.0)
    with pytest.raises(
        tq.InvalidParameter, match=r"^cloud_points: expected an integer >= 0, got -1$"
    ):
        SensingConfig(cloud_points=-1)


def test_a_sensor_run_s_replay_has_its_planes_and_clouds(lwr4: tq.Robot) -> None:
    """The sensor loop keeps what the replay shows: the planes held and each frame's points.

    With ``cloud_points``, every depth frame that reached the controller gives a cloud of at
    most that many points, in the world frame (on the structure, near its planes); the
    replay has the robot at 30 fps, the structure true and believed, the part's path, one
    plane track per sub-task and the clouds.
    """
    result = run_sensing(SensingConfig(duration=0.2, noise="none", cloud_points=300))
    assert len(result.clouds) == result.frames == 7
    for _, points in result.clouds:
        assert points.dtype == np.float32 and 0 < len(points) <= 300
        distances = np.min([abs(p.signed_distance(points)) for p in _true(result)], axis=0)
        assert np.median(distances) < 0.01  # mostly on the true structure
    assert set(result.planes) == {"shelf", "wall1", "wall2"}
    assert [t for t, _ in result.planes["shelf"]][:2] == [0.0, 0.0]  # the believed, then frame 0
    view = replay.arm_replay(result, lwr4)
    kinds = [type(o).__name__ for o in view.objects]
    assert kinds == ["Box"] * 6 + ["Polyline"] + ["PlaneTrack"] * 3 + ["CloudTrack"]
    assert len(view.times) == len(replay.sample(result.times, 30.0)) == 7
    assert view.config.camera is not None


def _true(result: Any) -> list[tq.Plane]:
    return list(result.corner.planes("true").values())


def test_a_whole_body_run_s_replay_has_the_robot_and_its_part() -> None:
    """A whole-body result replays with its robot, made again, and the part in its hand."""
    from taskqp.sims.mobile import TIAGO

    robot = TIAGO.load()
    log = StepLog(4, 0.1, robot, {})
    log.q[:] = robot.home
    result = AssemblyResult("mobile", robot.name, AssemblyConfig(duration=0.3), log, None)
    view = replay.assembly_replay(result)
    assert view.robot.nq == robot.nq and len(view.times) == 4
    geometry = replay.visual_model(view.robot)
    assert geometry.geometryObjects[-1].name == "part_box"


def _chromium(*args: str) -> str:
    """Run headless Chromium on its own profile, with WebGL in software; its standard output."""
    assert CHROMIUM is not None
    with tempfile.TemporaryDirectory() as profile:
        done = subprocess.run(
            [
                CHROMIUM,
                "--headless",
                "--no-sandbox",  # as root, in a container
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--hide-scrollbars",
                "--mute-audio",
                "--disable-dev-shm-usage",  # a container's /dev/shm is small
                f"--user-data-dir={profile}",
                "--virtual-time-budget=2000",
                *args,
            ],
            capture_output=True,
            text=True,
            timeout=180,
            check=False,
        )
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def page_status(path: Path, seconds: float | None = None) -> dict[str, Any]:
    """What the page says it loaded (``<pre id="replay-status">``), opened at ``seconds``."""
    address = path.resolve().as_uri() + ("" if seconds is None else f"#t={seconds:g}")
    dom = _chromium("--dump-dom", address)
    match = re.search(r'<pre id="replay-status">(.*?)</pre>', dom, re.S)
    assert match is not None and match.group(1), dom[-2000:]
    return dict(json.loads(html.unescape(match.group(1))))


def screenshot(path: Path, png: Path, seconds: float, size: tuple[int, int] = (960, 600)) -> Path:
    """A PNG of the page at ``seconds`` [s], ``size`` pixels."""
    address = path.resolve().as_uri() + f"#t={seconds:g}"
    _chromium(f"--screenshot={png}", f"--window-size={size[0]},{size[1]}", address)
    return png


@pytest.mark.skipif(
    CHROMIUM is None and not ON_CI,
    reason="chromium is not installed (Debian: apt-get install -y chromium; `make test` "
    "installs it with root or sudo); required where CI=true",
)
def test_the_page_renders_in_headless_chromium(lwr4: tq.Robot, page: str, tmp_path: Path) -> None:
    """Opened from disk, the page loads every mesh, the animation's frames, and draws them.

    The page reports what it loaded; the screenshot has the robot's orange in it, over the
    background's gradient and the structure's colours.
    """
    if CHROMIUM is None:
        pytest.fail("CI=true: chromium is required (apt-get install -y chromium)")
    path = tmp_path / "replay.html"
    path.write_text(page, encoding="utf-8")
    status = page_status(path, seconds=0.2)
    assert status["errors"] == [] and status["webgl"] is True
    assert status["meshes"] == replay.visual_model(lwr4).ngeoms
    assert status["frames"] == status["frames_min"] == FRAMES
    assert status["points_shown"] == 400  # the cloud of 0.13 s, shown until the next one's
    image = matplotlib.image.imread(screenshot(path, tmp_path / "page.png", 0.2))
    rgb = np.round(image[..., :3] * 255).astype(np.uint8).reshape(-1, 3)
    assert len(np.unique(rgb, axis=0)) > 50
    red, green, blue = (rgb[:, k].astype(int) for k in range(3))
    orange = (red > 180) & (green > 60) & (green < 170) & (blue < 80)
    assert orange.mean() > 0.005, orange.mean()


if __name__ == "__main__":  # the docs' screenshot: PAGE PNG [SECONDS]
    at = float(sys.argv[3]) if len(sys.argv) > 3 else 0.0
    print(screenshot(Path(sys.argv[1]), Path(sys.argv[2]), at))
