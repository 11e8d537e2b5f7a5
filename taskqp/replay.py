"""A replay of a run in one self-contained HTML file, on meshcat's viewer.

The page shows the robot (its visual geometry, through Pinocchio's
:class:`~pinocchio.visualize.MeshcatVisualizer`), the held part, the structure as it truly
is and as the controller believed it, the planes the sensor measured and its point clouds
at sensor rate where the run has a sensor, and the part's path. The robot moves at a
display rate (:attr:`ReplayConfig.fps`); meshcat's own controls (the "Animations" folder of
its menu, top right) play, pause and scrub it. The file holds meshcat's viewer script and
every mesh: it opens offline, from disk, in any browser with WebGL.

**How the page is made.** meshcat's static export, ``Visualizer.static_html()``, asks
meshcat's zmq server for the page: a server process bound to two local ports, a
handshake, and a shutdown to make on every way out of the run. What the server returns is
its bundled viewer script inlined beside the scene's command objects, each serialised with
msgpack. This module makes the same page without the server, from the same parts: the
commands are meshcat's own objects (:mod:`meshcat.commands`, :mod:`meshcat.animation`, the
robot's through Pinocchio's visualizer), recorded by a window object (:class:`_Recorder`)
that keeps each command's msgpack bytes where meshcat's would send them to the server, and
the script is the one meshcat ships (``meshcat/viewer/dist/main.min.js``). Nothing is
started, so nothing can be left running, take a port or wait on a socket, in a test or
on a machine without a network. The page adds a few lines of its own: it applies the
commands in order (the server's page fetches them one by one, asynchronously), shows one
instant when the address ends in ``#t=<seconds>``, and writes what it loaded into
``<pre id="replay-status">`` (the tests read it).

**Size.** Beside meshcat's script (0.85 MB), the robot's placements take about 110 bytes
per geometry and frame; each point of a cloud 15 bytes (float32 position, 8-bit colour), at
most :attr:`ReplayConfig.max_points` per frame and :attr:`ReplayConfig.cloud_budget` in
all; the meshes of a URDF robot are embedded as they are on disk. All of it is
base64-encoded (4/3) in the page.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import coal
import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
import umsgpack
from meshcat.animation import Animation
from meshcat.commands import SetAnimation
from numpy.typing import ArrayLike, NDArray
from pinocchio.visualize import MeshcatVisualizer

from ._validation import check_integer, check_positive
from .exceptions import (
    InvalidInput,
    InvalidModelFile,
    InvalidShape,
    NonFiniteValue,
    TaskQPError,
)
from .geometry import Plane
from .robot import Robot

if TYPE_CHECKING:
    from .sims.assembly import AssemblyResult
    from .sims.corner import Corner
    from .sims.record import KinematicResult

ROBOT_NODE = "robot"
"""The robot's node in the viewer: its geometries are ``/meshcat/robot/visuals/<name>``."""

COLORS = {
    "structure": 0xC8A165,
    "believed": 0x4A90D9,
    "path": 0x222222,
    "shelf": 0xD62728,
    "wall1": 0x2CA02C,
    "wall2": 0x9467BD,
    "points": 0x8C8C8C,
}
"""The scene's colours (``0xRRGGBB``) of the true structure, the believed one, the part's path,
each sub-task's measured plane and its points, and the points on none of them."""


@dataclass(frozen=True)
class ReplayConfig:
    """How a run is replayed.

    Attributes:
        fps: Display rate [Hz]: the robot's configurations are sampled at this rate.
        max_points: The most points shown of one depth frame (evenly spread).
        cloud_budget: The most points of all the depth frames together: past it, each
            frame shows ``cloud_budget // frames`` of its points.
        point_size: Diameter of a cloud's points [m].
        camera: The camera's direction from the scene's centre, in the world frame
            (None: from −y, above; a run's replay looks at the corner's free side,
            :data:`FACING`).
        title: The page's title, also shown in its legend.
    """

    fps: float = 30.0
    max_points: int = 2000
    cloud_budget: int = 400_000
    point_size: float = 0.01
    camera: tuple[float, float, float] | None = None
    title: str = "taskqp replay"

    def __post_init__(self) -> None:
        check_positive("fps", self.fps, unit="Hz")
        check_integer("max_points", self.max_points, 1)
        check_integer("cloud_budget", self.cloud_budget, 1)
        check_positive("point_size", self.point_size, unit="m")


@dataclass(frozen=True)
class Box:
    """A static box of the scene.

    Attributes:
        name: Its node's name (unique in the scene).
        size: Its edges along its x, y and z axes [m].
        placement: Its centre and axes in the world.
        color: ``0xRRGGBB``.
        opacity: 1 opaque, down to 0 invisible.
    """

    name: str
    size: tuple[float, float, float]
    placement: pin.SE3
    color: int
    opacity: float = 1.0


@dataclass(frozen=True)
class Polyline:
    """A static line through points, the part's path say.

    Attributes:
        name: Its node's name.
        points: ``(n, 3)`` in the world frame [m].
        color: ``0xRRGGBB``.
    """

    name: str
    points: NDArray[np.float64]
    color: int


@dataclass(frozen=True)
class PlaneTrack:
    """A plane that changes over time (a measured one), drawn as a rectangular patch.

    The patch is ``face`` (a rectangle of the believed structure) turned by the smallest
    rotation that takes its normal to each plane's, its centre projected on the plane.

    Attributes:
        name: Its node's name.
        times: ``(k,)`` non-decreasing [s]: each plane holds from its time on (of two at
            one time, the later).
        planes: ``k`` planes in the world frame; None where the plane is lost (hidden).
        face: The patch's centre and axes at rest, its z axis along the normal.
        size: The patch's width and height along the face's x and y [m].
        color: ``0xRRGGBB``.
    """

    name: str
    times: NDArray[np.float64]
    planes: tuple[Plane | None, ...]
    face: pin.SE3
    size: tuple[float, float]
    color: int


@dataclass(frozen=True)
class CloudTrack:
    """Depth frames over time: each shown from its time until the next one's.

    Attributes:
        name: Its node's name.
        times: ``(k,)`` capture times, increasing [s].
        clouds: ``k`` arrays of ``(n_i, 3)`` points in the world frame [m].
        colors: ``k`` arrays of ``(n_i, 3)`` 8-bit colours, one per point (None: all
            :data:`COLORS` ``"points"``).
    """

    name: str
    times: NDArray[np.float64]
    clouds: tuple[NDArray[np.float32], ...]
    colors: tuple[NDArray[np.uint8], ...] | None = None


SceneObject = Box | Polyline | PlaneTrack | CloudTrack
"""What a replay shows beside the robot."""


def sample(times: ArrayLike, fps: float) -> NDArray[np.intp]:
    """Indices of ``times`` at a display rate: the last time at or before each ``k / fps``.

    From the first time to the last, both included (no index twice).

    Raises:
        InvalidShape: ``times`` is not a non-empty 1-D array.
        InvalidInput: ``times`` is not finite and increasing.
        InvalidParameter: ``fps`` is not a finite number > 0.
    """
    t = _times(times)
    check_positive("fps", fps, unit="Hz")
    instants = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1) / fps
    picked = np.searchsorted(t, instants + 1e-9, side="right") - 1
    return np.unique(np.append(picked, t.size - 1))


def _times(times: ArrayLike) -> NDArray[np.float64]:
    """``times`` as an array, checked: ``(N,)``, ``N >= 1``, finite, increasing [s]."""
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise InvalidShape("times", ("N",), t.shape, "one time or more [s]")
    if not np.all(np.isfinite(t)):
        raise NonFiniteValue("times")
    if np.any(np.diff(t) <= 0.0):
        raise InvalidInput(f"times: expected increasing times [s], got {_short(t)}")
    return t


def _short(values: NDArray[np.float64]) -> str:
    """The first values of an array, for a message."""
    shown = ", ".join(f"{v:g}" for v in values[:6])
    return f"[{shown}{', …' if values.size > 6 else ''}]"


def visual_model(robot: Robot, package_dirs: Sequence[str | Path] = ()) -> pin.GeometryModel:
    """The geometry a replay shows of ``robot``, with its held part: a new model.

    A robot read from a URDF file (its :attr:`~taskqp.Robot.source`) shows the file's
    ``<visual>`` elements, meshes and colours; the arms built from a parameter table
    (``"lwr4"``, ``"iiwa14"``) have no other geometry than their capsules and boxes, which
    they show, coloured. A robot holding a part (:attr:`~taskqp.Robot.part`) without a
    geometry for it gets the part's box.

    Args:
        robot: The robot.
        package_dirs: Folders that resolve the URDF's ``package://`` meshes (by default those
            the loader uses, :func:`~taskqp.robots.build.default_package_dirs`, and
            example-robot-data's ``share/``).

    Raises:
        InvalidModelFile: The URDF names a mesh that cannot be found.
    """
    source = Path(robot.source) if robot.source else None
    if source is not None and source.suffix.lower() == ".urdf" and source.is_file():
        from .robots.build import default_package_dirs, example_robot_data_dir

        dirs = [str(p) for p in package_dirs] or default_package_dirs(source)
        if not package_dirs:
            try:
                dirs.append(str(example_robot_data_dir()))
            except TaskQPError:  # no example-robot-data here: the URDF's folder only
                pass
        try:
            model = pin.buildGeomFromUrdf(
                robot.model, str(source), pin.GeometryType.VISUAL, package_dirs=dirs
            )
        except ValueError as exc:
            raise InvalidModelFile(str(source), f"got: {exc}") from exc
    else:
        model = robot.collision.model.copy()
        for obj in model.geometryObjects:
            obj.meshColor = _rgba(_arm_color(obj.name, robot))
    part = robot.part
    if part is not None and not any(
        model.geometryObjects[k].parentFrame == robot.model.getFrameId(part.frame)
        for k in range(model.ngeoms)
    ):
        fid = robot.model.getFrameId(part.frame)
        frame = robot.model.frames[fid]
        box = pin.GeometryObject(
            f"{part.frame}_box",
            frame.parentJoint,
            fid,
            frame.placement,
            coal.Box(*(2.0 * np.asarray(part.half))),
        )
        box.meshColor = _rgba(_PART_COLOR)
        model.addGeometryObject(box)
    return model


_PART_COLOR = 0x1F5FBF
_KUKA_ORANGE = 0xF07F13
_TOOL_GREY = 0x555555


def _arm_color(name: str, robot: Robot) -> int:
    """The colour of a geometry of an arm built from a parameter table."""
    part = robot.part
    if part is not None and name.startswith(f"{part.frame}_"):
        return _PART_COLOR
    if name.startswith(("gripper", "sensor")):
        return _TOOL_GREY
    return _KUKA_ORANGE


def _rgba(color: int) -> NDArray[np.float64]:
    return np.array([(color >> 16) & 255, (color >> 8) & 255, color & 255, 255]) / 255.0


class _Recorder:
    """A meshcat window that keeps each command's msgpack bytes, in order, and sends none.

    It stands where :class:`meshcat.visualizer.ViewerWindow` (the zmq client) would, as
    the ``window`` of a :class:`meshcat.Visualizer`: that class and Pinocchio's
    visualizer call only its :meth:`send`.
    """

    def __init__(self) -> None:
        self.commands: list[bytes] = []
        self.objects: list[str] = []  # the paths given an object, in order

    def send(self, command: Any) -> None:
        data = command.lower()
        if data["type"] == "set_object":
            self.objects.append(data["path"])
        self.commands.append(umsgpack.packb(data))


class _PointCloudGeometry(mg.Geometry):
    """A point cloud's geometry with one 8-bit colour per point, as three.js reads it.

    meshcat's :class:`~meshcat.geometry.PointsGeometry` takes float32 colours (12 bytes a
    point); three.js also reads 8-bit ones marked ``normalized`` (3 bytes). The arrays are
    msgpack extension types, which the viewer decodes as typed arrays: ``0x17`` a
    ``Float32Array``, ``0x12`` a ``Uint8Array``.
    """

    def __init__(self, points: NDArray[np.float32], colors: NDArray[np.uint8]) -> None:
        super().__init__()
        self.points = np.ascontiguousarray(points, dtype=np.float32)
        self.colors = np.ascontiguousarray(colors, dtype=np.uint8)

    def lower(self, object_data: dict[str, Any]) -> dict[str, Any]:
        def attribute(values: NDArray[Any], kind: str, code: int, normalized: bool) -> dict:
            return {
                "itemSize": 3,
                "type": kind,
                "array": umsgpack.Ext(code, values.tobytes()),  # x0 y0 z0 x1 …
                "normalized": normalized,
            }

        return {
            "uuid": self.uuid,
            "type": "BufferGeometry",
            "data": {
                "attributes": {
                    "position": attribute(self.points, "Float32Array", 0x17, False),
                    "color": attribute(self.colors, "Uint8Array", 0x12, True),
                }
            },
        }


def replay_html(
    robot: Robot,
    times: ArrayLike,
    q: ArrayLike,
    objects: Sequence[SceneObject] = (),
    config: ReplayConfig | None = None,
    visuals: pin.GeometryModel | None = None,
) -> str:
    """The replay page: ``robot`` at each configuration ``q[k]`` at time ``times[k]``.

    Each given configuration is one frame of the animation (sample a run first:
    :func:`sample`); the robot is interpolated between them as it plays.

    Args:
        robot: The robot (its model; its state is not used nor changed).
        times: ``(N,)`` increasing [s].
        q: ``(N, nq)`` configurations.
        objects: The scene beside the robot.
        config: Display settings.
        visuals: The robot's geometry (:func:`visual_model` if None).

    Raises:
        InvalidShape: ``times`` or ``q`` of the wrong shape.
        InvalidInput: ``times`` not finite and increasing, or two objects of one name.
        TaskQPError: A geometry of the robot could not be shown (its name is given).
    """
    cfg = config or ReplayConfig()
    t = _times(times)
    configurations = np.asarray(q, dtype=float)
    if configurations.shape != (t.size, robot.nq):
        raise InvalidShape("q", (t.size, robot.nq), configurations.shape)
    names = [o.name for o in objects]
    if len(set(names)) != len(names):
        raise InvalidInput(f"objects: expected unique names, got {names}")
    geometry = visual_model(robot) if visuals is None else visuals

    recorder = _Recorder()
    vis = meshcat.Visualizer(window=recorder)
    viz = MeshcatVisualizer(robot.model, None, geometry)
    viz.initViewer(viewer=vis)
    viz.loadViewerModel(rootNodeName=ROBOT_NODE)
    nodes = [viz.getViewerNodeName(g, pin.GeometryType.VISUAL) for g in geometry.geometryObjects]
    missing = [n for n in nodes if f"/meshcat/{n}" not in recorder.objects]
    if missing:
        raise TaskQPError(f"replay: the viewer could not load the geometry {', '.join(missing)}")
    viz.display(configurations[0])  # the first frame, as the page shows before it plays

    animation = Animation(default_framerate=cfg.fps)
    data, placements = robot.model.createData(), geometry.createData()
    framed = []  # where the robot starts and ends, for the camera
    for k, (tk, qk) in enumerate(zip(t.tolist(), configurations, strict=True)):
        pin.forwardKinematics(robot.model, data, qk)
        pin.updateGeometryPlacements(robot.model, data, geometry, placements)
        frame = animation.at_frame(vis, tk * cfg.fps)  # meshcat's keys count frames
        for g, node in enumerate(nodes):
            frame[node].set_transform(placements.oMg[g].homogeneous)
        if k in (0, t.size - 1):
            framed += [np.array(m.translation) for m in placements.oMg]
    end = float(t[-1])
    for obj in objects:
        _add(vis, animation, obj, cfg, end)
    vis.window.send(SetAnimation(animation, play=True, repetitions=1))
    camera = _camera(_scene_points(framed, objects), cfg)
    status = {"frames": int(t.size), "meshes": len(nodes), "duration": end}
    return _page(recorder.commands, cfg, status, camera)


def _add(
    vis: meshcat.Visualizer, animation: Animation, obj: SceneObject, cfg: ReplayConfig, end: float
) -> None:
    """Add an object's commands; a changing one gets keys up to ``end`` [s].

    Every track ends at ``end``: in meshcat's player an action whose clip ends early
    stays paused once finished, and would not move again after a scrub back.
    """
    node = vis[f"scene/{obj.name}"]
    if isinstance(obj, Box):
        node.set_object(mg.Box(list(obj.size)), _material(obj.color, obj.opacity))
        node.set_transform(obj.placement.homogeneous)
    elif isinstance(obj, Polyline):
        points = np.asarray(obj.points, dtype=np.float32).T
        node.set_object(mg.Line(mg.PointsGeometry(points), mg.LineBasicMaterial(color=obj.color)))
    elif isinstance(obj, PlaneTrack):
        node.set_object(mg.Box([*obj.size, 0.002]), _material(obj.color, 0.45))
        n0 = obj.face.rotation[:, 2]
        latest = dict(zip(obj.times.tolist(), obj.planes, strict=True))  # one key a time
        for tk, plane in latest.items():
            frame = animation.at_frame(vis, tk * cfg.fps)[f"scene/{obj.name}"]
            frame.set_property("visible", "boolean", plane is not None)
            if plane is not None:
                turn = pin.Quaternion.FromTwoVectors(n0, plane.normal).toRotationMatrix()
                centre = plane.project(obj.face.translation)[0]
                frame.set_transform(pin.SE3(turn @ obj.face.rotation, centre).homogeneous)
        _hold(animation, vis, f"scene/{obj.name}", end, cfg)
    elif isinstance(obj, CloudTrack):
        budget = max(1, cfg.cloud_budget // max(1, len(obj.clouds)))
        keep = min(cfg.max_points, budget)
        ends = [*obj.times[1:].tolist(), end]
        for k, (tk, points) in enumerate(zip(obj.times.tolist(), obj.clouds, strict=True)):
            shown = np.linspace(0, len(points) - 1, min(len(points), keep), dtype=int)
            colors = (
                np.tile(_rgb(COLORS["points"]), (len(points), 1))
                if obj.colors is None
                else obj.colors[k]
            )
            path = f"scene/{obj.name}/{k:05d}"
            cloud = _PointCloudGeometry(points[shown], colors[shown])
            material = mg.PointsMaterial(size=cfg.point_size)
            vis[path].set_object(mg.Points(cloud, material))
            keys = {0.0: False} | {tk: True} | {ends[k]: k == len(obj.clouds) - 1}
            for at, visible in keys.items():  # one key a time: a later one replaces
                frame = animation.at_frame(vis, at * cfg.fps)[path]
                frame.set_property("visible", "boolean", visible)
            _hold(animation, vis, path, end, cfg)


def _hold(
    animation: Animation, vis: meshcat.Visualizer, path: str, end: float, cfg: ReplayConfig
) -> None:
    """Repeat each track's last key of ``path``'s clip at ``end`` [s] (see :func:`_add`)."""
    clip = animation.at_frame(vis, 0.0)[path].get_clip()
    for track in clip.tracks.values():
        if track.frames[-1] < end * cfg.fps:
            track.set_property(end * cfg.fps, track.values[-1])


def _material(color: int, opacity: float) -> mg.MeshPhongMaterial:
    return mg.MeshPhongMaterial(color=color, opacity=opacity, transparent=opacity < 1.0)


def _rgb(color: int) -> NDArray[np.uint8]:
    return np.array([(color >> 16) & 255, (color >> 8) & 255, color & 255], dtype=np.uint8)


def _scene_points(
    robot: list[NDArray[np.float64]], objects: Sequence[SceneObject]
) -> NDArray[np.float64]:
    """Points that the camera should frame: ``robot``'s, the boxes' and the lines' ends."""
    points = list(robot)
    for obj in objects:
        if isinstance(obj, Box):
            points.append(obj.placement.translation)
        elif isinstance(obj, Polyline):
            points += list(np.asarray(obj.points)[[0, -1]])
    return np.array(points)


def _camera(points: NDArray[np.float64], cfg: ReplayConfig) -> dict[str, list[float]]:
    """The camera's target, the centre of ``points``, and its position, back enough to see them.

    In three.js's frame, where the page sets them (meshcat 0.3.2 has no command for the
    target its camera orbits): ``(x, z, −y)`` of the world's ``(x, y, z)``.
    """
    low, high = points.min(axis=0), points.max(axis=0)
    centre = (low + high) / 2.0
    radius = max(float(np.linalg.norm(high - low)) / 2.0, 0.3)
    direction = np.array(cfg.camera if cfg.camera is not None else (0.15, -1.0, 0.8))
    position = centre + 2.3 * radius * direction / np.linalg.norm(direction)
    return {
        "target": [float(centre[0]), float(centre[2]), float(-centre[1])],
        "position": [float(position[0]), float(position[2]), float(-position[1])],
    }


def _page(
    commands: list[bytes], cfg: ReplayConfig, status: dict[str, Any], camera: dict[str, Any]
) -> str:
    """The HTML page: meshcat's viewer script, the commands, the legend and the player."""
    script = resources.files("meshcat").joinpath("viewer/dist/main.min.js").read_text("utf-8")
    encoded = [base64.b64encode(c).decode("ascii") for c in commands]
    legend = "".join(
        f'<span><i style="background:#{COLORS[key]:06x}"></i>{text}</span>'
        for key, text in (
            ("structure", "structure (true)"),
            ("believed", "structure (believed)"),
            ("shelf", "shelf"),
            ("wall1", "wall 1"),
            ("wall2", "wall 2"),
            ("path", "part's path"),
        )
    )
    return _TEMPLATE.format(
        title=html.escape(cfg.title),
        meshcat=script.replace("</script", "<\\/script"),
        commands=json.dumps(encoded),
        expected=json.dumps(status),
        legend=legend,
        robot=ROBOT_NODE,
        camera=json.dumps(camera),
    )


_TEMPLATE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; font: 13px sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#legend {{ position: absolute; left: 8px; bottom: 8px; background: rgba(255,255,255,0.85);
  padding: 6px 8px; border-radius: 4px; }}
#legend b {{ display: block; margin-bottom: 4px; }}
#legend span {{ margin-right: 10px; white-space: nowrap; }}
#legend i {{ display: inline-block; width: 10px; height: 10px; margin-right: 4px; }}
#replay-status {{ display: none; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="legend"><b>{title}</b>{legend}<br>Animations, top right: play, pause, and drag
the time to scrub; #t=SECONDS at the end of the address opens at that instant.</div>
<pre id="replay-status"></pre>
<script>
{meshcat}
</script>
<script>
(function () {{
  var report = {{ expected: {expected}, errors: [] }};
  window.addEventListener("error", function (e) {{ report.errors.push(String(e.message)); }});
  var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) bytes[j] = text.charCodeAt(j);
    try {{ viewer.handle_command_bytearray(bytes); }}
    catch (e) {{ report.errors.push("command " + i + ": " + e); }}
  }}
  var camera = {camera};
  viewer.camera.position.fromArray(camera.position);
  viewer.controls.target.fromArray(camera.target);
  viewer.controls.update();
  viewer.gui.open();
  viewer.scene_tree.folder.close();  // the scene's tree, closed: the player shows
  var at = /[#&]t=([0-9.]+)/.exec(window.location.hash);
  if (at) {{
    var time = parseFloat(at[1]);
    viewer.animator.pause();
    viewer.animator.seek(time);
    viewer.animator.display_progress(time);
  }}
  function check() {{
    var robot = viewer.scene_tree.find(["meshcat", "{robot}", "visuals"]).object;
    var meshes = 0, frames = [];
    robot.traverse(function (o) {{
      if (o.isMesh && o.geometry && o.geometry.attributes.position &&
          o.geometry.attributes.position.count > 0) meshes++;
    }});
    viewer.animator.actions.forEach(function (action) {{
      var inside = false;
      for (var o = action.getRoot(); o; o = o.parent) if (o === robot) inside = true;
      if (inside) frames.push(action.getClip().tracks[0].times.length);
    }});
    report.meshes = meshes;
    report.frames = frames.length ? Math.max.apply(null, frames) : 0;
    report.frames_min = frames.length ? Math.min.apply(null, frames) : 0;
    report.actions = viewer.animator.actions.length;
    report.duration = viewer.animator.duration;
    report.webgl = !!viewer.renderer.getContext();
    report.rendered = viewer.renderer.info.render.frame;
    report.points_shown = 0;
    viewer.scene.traverseVisible(function (o) {{
      if (o.isPoints) report.points_shown += o.geometry.attributes.position.count;
    }});
    document.getElementById("replay-status").textContent = JSON.stringify(report);
  }}
  viewer.render();  // once now, so that the page's report is written before it loads
  check();
  requestAnimationFrame(function () {{ requestAnimationFrame(check); }});
}})();
</script>
</body>
</html>
"""


@dataclass
class Replay:
    """A run to replay: the robot, its configurations over time, and the scene.

    Attributes:
        robot: The robot.
        times: ``(N,)`` [s], one per frame.
        q: ``(N, nq)``.
        objects: The scene beside the robot.
        config: Display settings.
    """

    robot: Robot
    times: NDArray[np.float64]
    q: NDArray[np.float64]
    objects: list[SceneObject] = field(default_factory=list)
    config: ReplayConfig = field(default_factory=ReplayConfig)

    def html(self) -> str:
        """The page (:func:`replay_html`)."""
        return replay_html(self.robot, self.times, self.q, self.objects, self.config)

    def write(self, path: str | Path) -> Path:
        """Write the page to ``path`` (its folder created if needed); the path."""
        target = Path(path)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(self.html(), encoding="utf-8")
        return target


def structure(corner: Corner) -> list[Box]:
    """The shelf and the two walls where they truly are, and where the controller believed."""
    boxes = []
    for which, frame, color, opacity in (
        ("true", corner.true, COLORS["structure"], 1.0),
        ("believed", corner.believed, COLORS["believed"], 0.25),
    ):
        for name, (centre, half) in corner.structure.boxes().items():
            placement = frame * pin.SE3(np.eye(3), centre)
            size = (float(2 * half[0]), float(2 * half[1]), float(2 * half[2]))
            boxes.append(Box(f"{which}_{name}", size, placement, color, opacity))
    return boxes


def _faces(corner: Corner) -> dict[str, tuple[pin.SE3, tuple[float, float]]]:
    """Each believed plane's face of the structure: its centre and axes (z the normal), size."""
    from .sims.corner import CORNER_NORMALS

    out = {}
    for name, (centre, half) in corner.structure.boxes().items():
        normal = CORNER_NORMALS[name]
        axis = int(np.argmax(np.abs(normal)))
        x, y = (k for k in range(3) if k != axis)
        rotation = np.zeros((3, 3))
        rotation[x, 0] = 1.0
        rotation[:, 2] = normal
        rotation[:, 1] = np.cross(rotation[:, 2], rotation[:, 0])
        face = corner.believed * pin.SE3(rotation, centre + normal * half[axis])
        out[name] = (face, (float(2 * half[x]), float(2 * half[y])))
    return out


def _cloud_colors(
    points: NDArray[np.float32], planes: dict[str, Plane], tol: float = 0.01
) -> NDArray[np.uint8]:
    """Each point in the colour of the nearest plane within ``tol`` [m], or grey."""
    colors = np.tile(_rgb(COLORS["points"]), (len(points), 1))
    if not planes or not len(points):
        return colors
    names = list(planes)
    distances = np.abs([planes[n].signed_distance(points) for n in names])  # (planes, k)
    nearest = np.argmin(distances, axis=0)
    near = distances[nearest, np.arange(len(points))] < tol
    for k, name in enumerate(names):
        colors[near & (nearest == k)] = _rgb(COLORS[name])
    return colors


def arm_replay(result: KinematicResult, robot: Robot, config: ReplayConfig | None = None) -> Replay:
    """The replay of an arm run (:mod:`taskqp.sims.kinematic`, :mod:`taskqp.sims.sensing`).

    The structure true and believed, the part's path; with the sensor, the planes each
    sub-task held (hidden while lost) and the point clouds, each point coloured by the
    measured plane it lies on.
    """
    from .sims.sensing import SensingResult

    cfg = config or ReplayConfig()
    picked = sample(result.times, cfg.fps)
    objects: list[SceneObject] = [*structure(result.corner)]
    objects.append(Polyline("part_path", result.part_path[picked], COLORS["path"]))
    if isinstance(result, SensingResult):
        objects += measured_objects(
            result.corner, result.times, result.planes, result.lost, result.clouds
        )
    cfg = _facing(cfg, result.corner)
    return Replay(robot, result.times[picked], result.q[picked], objects, cfg)


def measured_objects(
    corner: Corner,
    times: NDArray[np.float64],
    planes: Mapping[str, Sequence[tuple[float, Plane]]],
    lost: Mapping[str, NDArray[np.bool_]],
    clouds: Sequence[tuple[float, NDArray[np.float32]]],
) -> list[SceneObject]:
    """What a sensor run measured: the planes each sub-task held, and the point clouds.

    Each sub-task's plane is a patch on its face of the believed structure, from each time
    it took a plane on (hidden at the steps of ``times`` where ``lost`` says it was lost);
    each cloud from its capture time on, each point coloured by the plane held then that it
    lies on (within 1 cm), grey otherwise.
    """
    objects: list[SceneObject] = []
    faces = _faces(corner)
    for name, held in planes.items():
        starts = np.array([t for t, _ in held])
        steps = np.searchsorted(times, starts - 1e-12)
        gone = lost.get(name)
        shown = tuple(
            None if gone is not None and gone.size and gone[min(s, gone.size - 1)] else p
            for s, (_, p) in zip(steps, held, strict=True)
        )
        face, size = faces[name]
        objects.append(PlaneTrack(f"{name}_measured", starts, shown, face, size, COLORS[name]))
    if clouds:
        captured = np.array([t for t, _ in clouds])
        points = tuple(cloud for _, cloud in clouds)
        colors = tuple(_cloud_colors(cloud, _held_at(planes, t)) for t, cloud in clouds)
        objects.append(CloudTrack("clouds", captured, points, colors))
    return objects


def _held_at(planes: Mapping[str, Sequence[tuple[float, Plane]]], t: float) -> dict[str, Plane]:
    """The plane each sub-task held at time ``t`` [s]."""
    out = {}
    for name, held in planes.items():
        for start, plane in held:
            if start > t + 1e-12:
                break
            out[name] = plane
    return out


def assembly_replay(result: AssemblyResult, config: ReplayConfig | None = None) -> Replay:
    """The replay of a whole-body run (``"humanoid"``, ``"mobile"``).

    The structure true and believed, the part's path; where the robot's head camera measured
    the planes (Talos's, TIAGo's; not on known planes), the planes each sub-task
    held (hidden while lost) and, where the run kept them, the camera's point clouds, as in
    :func:`arm_replay`. The robot and the corner are made again as the run made them, from
    its settings.

    Raises:
        InvalidInput: A scenario this module does not know.
    """
    from .sims import whole_body_robot

    setup = whole_body_robot(result.scenario, result.robot)
    c = result.config
    corner = setup.make_corner(c.calib_trans, c.calib_rot, c.seed)
    cfg = _facing(config or ReplayConfig(), corner)
    picked = sample(result.times, cfg.fps)
    path = result.log.part_path[picked]
    objects: list[SceneObject] = [
        *structure(corner),
        Polyline("part_path", path, COLORS["path"]),
    ]
    if result.sensing is not None:
        seen = result.sensing
        objects += measured_objects(corner, result.times, seen.planes, seen.lost, seen.clouds)
    return Replay(setup.load(), result.times[picked], result.log.q[picked], objects, cfg)


FACING = (0.15, -1.0, 0.8)
"""The default camera's direction in the believed corner's frame: from its free side, above."""


def _facing(config: ReplayConfig, corner: Corner) -> ReplayConfig:
    """``config`` with its camera toward the corner's free side, unless it names one."""
    if config.camera is not None:
        return config
    direction = corner.believed.rotation @ np.array(FACING)
    return replace(config, camera=(float(direction[0]), float(direction[1]), float(direction[2])))


__all__ = [
    "COLORS",
    "Box",
    "CloudTrack",
    "PlaneTrack",
    "Polyline",
    "Replay",
    "ReplayConfig",
    "SceneObject",
    "arm_replay",
    "assembly_replay",
    "measured_objects",
    "replay_html",
    "sample",
    "structure",
    "visual_model",
]
