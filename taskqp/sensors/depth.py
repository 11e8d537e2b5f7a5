"""A depth sensor simulated by ray casting in MuJoCo (``mj_multiRay``, no GL needed).

Pinhole intrinsics, z forward along the optical axis, x to the right and y down in the
image. Each capture casts one ray per pixel from the sensor site, clips the range, and
applies a noise model:

- ``"none"``: exact depths;
- ``"kinect"``: axial σ(z) = 1.2 mm + 1.9 mm·(z − 0.4 m)² (Nguyen, Izadi & Lovell 2012,
  z in metres) along the ray's depth, and a lateral jitter of 0.8 px in the image plane.

Dropouts (no return) and outliers (a random depth in range) can be added at given rates on
top of either.

MuJoCo's ray loop visits every body of a model for every ray, even bodies whose geoms the
rays cannot see. When every geom the rays can hit is a primitive fixed in the world (the
structure and the occluders of the experiment; the robot is in a group the sensor does not
see), the rays are cast in a copy of the model that holds only those geoms, compiled from
the same values: the same image, in less time (the bodies the rays cannot see are gone).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from .._validation import check_integer, check_name, check_number, check_positive, check_type
from ..exceptions import InvalidInput, InvalidParameter

NOISE_MODELS = ("none", "kinect")
MAX_RESOLUTION = (320, 240)
"""Largest depth image ``(width, height)`` [px] the sensor casts rays for."""

# geom types a copy can be compiled from their size alone (no mesh, height field or SDF)
_PRIMITIVES = {
    int(t)
    for t in (
        mujoco.mjtGeom.mjGEOM_PLANE,
        mujoco.mjtGeom.mjGEOM_SPHERE,
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        mujoco.mjtGeom.mjGEOM_CYLINDER,
        mujoco.mjtGeom.mjGEOM_BOX,
    )
}


def check_resolution(name: str, value: object) -> tuple[int, int]:
    """A depth image size ``(width, height)`` [px]: two integers, up to ``MAX_RESOLUTION``.

    Raises:
        InvalidParameter: Not two integers within ``1…320 × 1…240``.
    """
    width, height = MAX_RESOLUTION
    expected = f"(width, height), two integers from 1×1 up to {width}×{height}"
    if isinstance(value, (str, bytes)) or not isinstance(value, (tuple, list)) or len(value) != 2:
        raise InvalidParameter(name, value, expected)
    w, h = value
    ok = all(
        isinstance(n, (int, np.integer)) and not isinstance(n, (bool, np.bool_)) for n in (w, h)
    )
    if not (ok and 1 <= w <= width and 1 <= h <= height):
        raise InvalidParameter(name, tuple(value), expected)
    return int(w), int(h)


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics [px].

    Attributes:
        width: Image width [px].
        height: Image height [px].
        fx: Focal length along x [px].
        fy: Focal length along y [px].
        cx: Principal point x [px].
        cy: Principal point y [px].

    Raises:
        InvalidParameter: ``(width, height)`` is not two integers up to 320×240, a focal
            length is not a finite number > 0, or a principal point not finite.
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        check_resolution("resolution", (self.width, self.height))
        check_positive("fx", self.fx, unit="px")
        check_positive("fy", self.fy, unit="px")
        check_number("cx", self.cx, unit="px")
        check_number("cy", self.cy, unit="px")

    @classmethod
    def from_fov(cls, width: int = 80, height: int = 60, fov_deg: float = 58.0) -> Intrinsics:
        """Square pixels and a horizontal field of view ``fov_deg`` (Kinect: 58°).

        Raises:
            InvalidParameter: ``(width, height)`` is not two integers up to 320×240, or
                ``fov_deg`` not a finite number in (0, 180).
        """
        check_resolution("resolution", (width, height))
        fov = check_number(
            "fov_deg", fov_deg, 0.0, 180.0, low_open=True, high_open=True, unit="deg"
        )
        f = 0.5 * width / np.tan(np.radians(fov) / 2)
        return cls(width, height, f, f, (width - 1) / 2, (height - 1) / 2)

    def rays(self) -> NDArray[np.float64]:
        """Unit ray directions ``(height·width, 3)`` in the sensor frame, row-major pixels."""
        u, v = np.meshgrid(np.arange(self.width), np.arange(self.height))
        d = np.column_stack(
            [
                ((u - self.cx) / self.fx).ravel(),
                ((v - self.cy) / self.fy).ravel(),
                np.ones(u.size),
            ]
        )
        return d / np.linalg.norm(d, axis=1, keepdims=True)


@dataclass(frozen=True)
class Noise:
    """Noise model of the sensor.

    Attributes:
        kind: ``"none"`` or ``"kinect"``.
        dropout: Fraction of rays with no return, in [0, 1).
        outliers: Fraction of returns replaced by a random depth in range, in [0, 1).
        lateral_px: Lateral jitter of the Kinect model [px], ``≥ 0``.

    Raises:
        InvalidInput: ``kind`` is not a noise model.
        InvalidParameter: A rate is not a finite number in [0, 1), or ``lateral_px`` not
            a finite number ≥ 0.
    """

    kind: str = "none"
    dropout: float = 0.0
    outliers: float = 0.0
    lateral_px: float = 0.8

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str) or self.kind not in NOISE_MODELS:
            raise InvalidInput(
                f"noise: expected one of {', '.join(NOISE_MODELS)}, got {self.kind!r}"
            )
        for name in ("dropout", "outliers"):
            check_number(name, getattr(self, name), 0.0, 1.0, high_open=True)
        check_positive("lateral_px", self.lateral_px, allow_zero=True, unit="px")

    @staticmethod
    def axial_sigma(z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Kinect axial standard deviation [m] at depth ``z`` [m] (Nguyen et al. 2012)."""
        return 0.0012 + 0.0019 * (z - 0.4) ** 2


@dataclass
class DepthFrame:
    """One capture.

    Attributes:
        points: ``(k, 3)`` points with a return, in the sensor frame [m].
        depth: ``(height, width)`` depth image [m], NaN where there is no return.
        pose: ``T_ws`` at capture, as a 4×4 matrix.
        time: Simulation time of the capture [s].
        geoms: ``(height, width)`` the MuJoCo geom each pixel's ray hit (-1: none), before
            the range, the noise and the filtered groups: where a pixel has no depth, why.
    """

    points: NDArray[np.float64]
    depth: NDArray[np.float64]
    pose: NDArray[np.float64]
    time: float
    geoms: NDArray[np.int32]


class DepthSensor:
    """Ray-cast depth sensor on a site of a MuJoCo model.

    Args:
        model: The MuJoCo model.
        data: Its data (kinematics must be up to date: call ``mj_kinematics`` first).
        site: Name of the site (z along the optical axis).
        intrinsics: Pinhole intrinsics (80×60, 58° by default).
        near: Closest depth returned [m].
        far: Farthest depth returned [m].
        noise: The noise model.
        geomgroup: Geom groups the rays see (MuJoCo's 6 flags); by default groups 0 and 2
            (structure and occluders), not 1 (the robot).
        seed: Seed of the noise.
        filtered_groups: Geom groups whose returns are dropped, as a self filter drops the
            points on the robot's own body: the rays see them (they hide what lies behind)
            and the frame has no point there. Each must be a group the rays see.
        static_scene: Cast the rays in a copy of the geoms they can hit when those are all
            primitives fixed in the world (see the module's notes); False casts them in
            ``model`` always. The images are the same: the copy is made again when the
            model's geoms or ``geomgroup`` have changed since (checked at each capture).

    ``intrinsics``, ``near``, ``far``, ``noise`` and ``geomgroup`` may be set again
    between captures, each checked when set.

    Attributes:
        scene: The static copy ``(model, data)`` the rays are cast in, or None (in
            ``model``).

    Raises:
        InvalidType: ``model`` or ``data`` is not MuJoCo's, ``site`` not a name,
            ``intrinsics`` not :class:`Intrinsics` or ``noise`` not :class:`Noise`.
        InvalidInput: No such site, ``geomgroup`` not six flags 0 or 1, or a filtered group
            not one the rays see.
        InvalidParameter: ``near`` or ``far`` not a finite number > 0, ``far ≤ near``, or
            ``seed`` not an integer ≥ 0.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        site: str = "sensor",
        intrinsics: Intrinsics | None = None,
        near: float = 0.07,
        far: float = 3.0,
        noise: Noise | None = None,
        geomgroup: tuple[int, ...] = (1, 0, 1, 0, 0, 0),
        seed: int = 0,
        filtered_groups: tuple[int, ...] = (),
        static_scene: bool = True,
    ):
        check_type("model", model, mujoco.MjModel, "a mujoco.MjModel")
        check_type("data", data, mujoco.MjData, "a mujoco.MjData")
        self.model = model
        self.data = data
        self.site_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, check_name("site", site))
        if self.site_id < 0:
            names = [model.site(i).name for i in range(model.nsite)]
            raise InvalidInput(f"site {site!r} not in the model; sites: {', '.join(names)}")
        self.scene: tuple[mujoco.MjModel, mujoco.MjData] | None = None
        self._scene_key = b""
        self.static_scene = bool(static_scene)
        self._far = math.inf  # until set: near is checked against it, then far against near
        self.near = near
        self.far = far
        self.noise = noise or Noise()
        self.rng = np.random.default_rng(check_integer("seed", seed, 0))
        self._geomgroup = self._checked_groups(geomgroup)
        self.filtered_groups = self._checked_filter(filtered_groups)
        self.intrinsics = intrinsics or Intrinsics.from_fov()  # the rays, then the scene

    @property
    def intrinsics(self) -> Intrinsics:
        """Pinhole intrinsics.

        Set: the rays are made again.
        """
        return self._intrinsics

    @intrinsics.setter
    def intrinsics(self, value: Intrinsics) -> None:
        check_type("intrinsics", value, Intrinsics, "a taskqp.sensors.Intrinsics")
        self._intrinsics = value
        self._rays = value.rays()
        self._unit_depth = self._rays / self._rays[:, 2:3]  # each ray scaled to z = 1
        self._count = self._rays.shape[0]
        self._geomid = np.zeros(self._count, dtype=np.int32)
        self._dist = np.zeros(self._count)
        self._scene_key = b""  # the static copy's buffers follow the ray count
        self._refresh_scene()

    @property
    def near(self) -> float:
        """Closest depth returned [m], ``0 < near < far``."""
        return self._near

    @near.setter
    def near(self, value: float) -> None:
        near = check_positive("near", value, unit="m")
        if near >= self._far:
            raise InvalidParameter("near", near, f"a depth < far ({self._far} m)")
        self._near = near

    @property
    def far(self) -> float:
        """Farthest depth returned [m], ``> near``."""
        return self._far

    @far.setter
    def far(self, value: float) -> None:
        far = check_positive("far", value, unit="m")
        if far <= self._near:
            raise InvalidParameter("far", far, f"a range > near ({self._near} m)")
        self._far = far

    @property
    def noise(self) -> Noise:
        """The noise model."""
        return self._noise

    @noise.setter
    def noise(self, value: Noise) -> None:
        check_type("noise", value, Noise, "a taskqp.sensors.Noise")
        self._noise = value

    @property
    def geomgroup(self) -> NDArray[np.uint8]:
        """The geom groups the rays see, six flags 0 or 1 (edits in place take effect).

        Set: checked and copied; edited in place: checked at the next capture.
        """
        return self._geomgroup

    @geomgroup.setter
    def geomgroup(self, value: tuple[int, ...]) -> None:
        self._geomgroup = self._checked_groups(value)

    def _checked_filter(self, value: object) -> tuple[int, ...]:
        """``value`` as groups the rays see, whose returns are dropped."""
        groups = tuple(value) if isinstance(value, (tuple, list)) else None
        seen = [g for g in range(mujoco.mjNGROUP) if self._geomgroup[g]]
        if groups is None or not all(
            isinstance(g, int) and not isinstance(g, bool) and g in seen for g in groups
        ):
            raise InvalidInput(
                f"filtered_groups: expected a tuple of the geom groups the rays see "
                f"({', '.join(map(str, seen))}), got {value!r}"
            )
        return groups

    @staticmethod
    def _checked_groups(value: object) -> NDArray[np.uint8]:
        try:
            groups = np.asarray(value) if not isinstance(value, (str, bytes)) else np.zeros(0)
        except ValueError:  # a ragged nesting
            groups = np.zeros(0)
        if groups.shape != (mujoco.mjNGROUP,) or not np.isin(groups, (0, 1)).all():
            raise InvalidInput(
                f"geomgroup: expected {mujoco.mjNGROUP} flags 0 or 1 (MuJoCo's geom groups), "
                f"got {value!r}"
            )
        return groups.astype(np.uint8)

    def _model_key(self) -> bytes:
        """What decides which geoms the rays hit and where: groups, visibility, placement."""
        m = self.model
        arrays = [self._geomgroup, m.geom_group, m.geom_matid, m.geom_rgba, m.mat_rgba]
        arrays += [m.geom_bodyid, m.geom_type, m.geom_pos, m.geom_quat, m.geom_size]
        return b"".join(np.ascontiguousarray(a).tobytes() for a in arrays)

    def _refresh_scene(self) -> None:
        """Make the static copy again if the model or the groups changed since it was made."""
        if not self.static_scene:
            self.scene, self._scene_key = None, b""
            return
        key = self._model_key()
        if key != self._scene_key:
            self._checked_groups(self._geomgroup)  # edited in place since it was set
            self.scene = self._static_scene()
            self._scene_key = key

    def _visible(self) -> list[int]:
        """The geoms of ``model`` that the rays can hit (MuJoCo's own exclusion rules)."""
        m = self.model
        out = []
        for g in range(m.ngeom):
            group = min(max(int(m.geom_group[g]), 0), mujoco.mjNGROUP - 1)
            material = int(m.geom_matid[g])
            alpha = m.mat_rgba[material, 3] if material >= 0 else m.geom_rgba[g, 3]
            if self._geomgroup[group] and alpha != 0:
                out.append(g)
        return out

    def _static_scene(self) -> tuple[mujoco.MjModel, mujoco.MjData] | None:
        """A model of the visible geoms alone, if they are all primitives on the world body."""
        m = self.model
        visible = self._visible()
        if not all(m.geom_bodyid[g] == 0 and int(m.geom_type[g]) in _PRIMITIVES for g in visible):
            return None
        spec = mujoco.MjSpec()
        for g in visible:  # the compiled values, copied: the copy compiles to the same geoms
            spec.worldbody.add_geom(
                type=mujoco.mjtGeom(int(m.geom_type[g])),
                size=m.geom_size[g].copy(),
                pos=m.geom_pos[g].copy(),
                quat=m.geom_quat[g].copy(),
                group=int(m.geom_group[g]),
                rgba=[*m.geom_rgba[g, :3], 1.0],  # visible (a material's alpha is not copied)
            )
        scene = spec.compile()
        data = mujoco.MjData(scene)
        mujoco.mj_kinematics(scene, data)
        # the copy's geom ids back to the model's (the last entry: no hit, -1)
        self._model_ids = np.array([*visible, -1], dtype=np.int32)
        self._scene_geomid = np.zeros(self._count, dtype=np.int32)
        return scene, data

    def pose(self) -> NDArray[np.float64]:
        """``T_ws`` of the sensor site, 4×4."""
        T = np.eye(4)
        T[:3, :3] = self.data.site_xmat[self.site_id].reshape(3, 3)
        T[:3, 3] = self.data.site_xpos[self.site_id]
        return T

    def capture(self) -> DepthFrame:
        """Cast every ray at the current kinematics and return the points with a return."""
        T = self.pose()
        world_rays = np.dot(self._rays, T[:3, :3].T)  # C-ordered: its ravel is a view
        self._refresh_scene()  # a model or group edited since: the copy follows
        model, data = self.scene or (self.model, self.data)
        mujoco.mj_multiRay(
            model,
            data,
            np.ascontiguousarray(T[:3, 3]),
            world_rays.ravel(),
            self._geomgroup,
            1,
            -1,
            self._geomid if self.scene is None else self._scene_geomid,
            self._dist,
            None,
            self._count,
            self.far / max(float(self._rays[:, 2].min()), 1e-6),
        )
        if self.scene is not None:  # the hits as the model's geom ids
            self._model_ids.take(self._scene_geomid, out=self._geomid)
        z = self._dist * self._rays[:, 2]  # depth along the optical axis, a new array
        z[self._geomid < 0] = np.nan
        if self.filtered_groups:  # a return on a filtered geom is no point
            hit = self._geomid >= 0
            group = self.model.geom_group[self._geomid[hit]]
            z[np.flatnonzero(hit)[np.isin(group, self.filtered_groups)]] = np.nan
        self._apply_noise(z)
        with np.errstate(invalid="ignore"):  # NaN compares False: no return stays invalid
            valid = (z >= self.near) & (z <= self.far)
        z[~valid] = np.nan
        depth = z.reshape(self.intrinsics.height, self.intrinsics.width)
        points = self._points(z[valid], valid)
        geoms = self._geomid.reshape(self.intrinsics.height, self.intrinsics.width).copy()
        return DepthFrame(points, depth, T, float(self.data.time), geoms)

    def render_depth(self, camera: str | None = None) -> NDArray[np.float64]:
        """A depth image from MuJoCo's offscreen renderer, exact, to compare with capture().

        Optional: it needs an OpenGL context (e.g. ``MUJOCO_GL=egl``); it sees the same geom
        groups as the rays.

        Args:
            camera: Name of a camera on the sensor (the site's name by default), looking
                along −z with y up as MuJoCo's cameras do.

        Returns:
            ``(height, width)`` depths [m] along the optical axis, NaN beyond ``far``.

        Raises:
            InvalidType: ``camera`` is neither None nor a name.
            InvalidInput: No such camera, or no OpenGL context can be made here.
        """
        name = (
            self.model.site(self.site_id).name if camera is None else check_name("camera", camera)
        )
        cam = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        if cam < 0:
            raise InvalidInput(f"camera {name!r} not in the model")
        K = self.intrinsics
        self.model.cam_fovy[cam] = np.degrees(2 * np.arctan(K.height / 2 / K.fy))
        try:
            renderer = mujoco.Renderer(self.model, K.height, K.width)
        except Exception as exc:  # the GL back-end's own error types vary
            raise InvalidInput(
                f"no OpenGL context for offscreen rendering ({exc}); set MUJOCO_GL=egl or "
                "osmesa, or use capture(), which needs none"
            ) from exc
        try:
            renderer.enable_depth_rendering()
            option = mujoco.MjvOption()
            option.geomgroup[:] = self.geomgroup
            mujoco.mj_camlight(self.model, self.data)  # camera poses (mj_kinematics skips them)
            renderer.update_scene(self.data, camera=cam, scene_option=option)
            depth = np.array(renderer.render(), dtype=float)
        finally:
            renderer.close()
        depth[(depth < self.near) | (depth > self.far)] = np.nan
        return depth

    def _apply_noise(self, z: NDArray[np.float64]) -> None:
        """Axial noise, dropout and outliers on the depths ``z``, in place (NaN: no return)."""
        noise = self.noise
        if noise.kind == "kinect":
            valid = np.flatnonzero(np.isfinite(z))
            hits = z.take(valid)
            hits += self.rng.standard_normal(valid.size) * Noise.axial_sigma(hits)
            z[valid] = hits
        if noise.dropout > 0:
            z[self.rng.random(z.size) < noise.dropout] = np.nan
        if noise.outliers > 0:
            wild = np.isfinite(z) & (self.rng.random(z.size) < noise.outliers)
            z[wild] = self.rng.uniform(self.near, self.far, int(wild.sum()))

    def _points(self, z: NDArray[np.float64], valid: NDArray[np.bool_]) -> NDArray[np.float64]:
        """Back-project depths: the pixel's ray scaled to depth z, plus lateral jitter."""
        points = self._unit_depth.compress(valid, axis=0)  # rays at unit depth
        # column by column: numpy's loops over an (n, 3) array broadcast along its rows run
        # 3 (or 2) elements at a time, several times slower than one column of n
        columns = [points[:, k] for k in range(3)]
        for column in columns:
            column *= z
        if self.noise.kind == "kinect" and self.noise.lateral_px > 0:
            scale = (self.noise.lateral_px / self.intrinsics.fx) * z
            jitter = self.rng.standard_normal((z.size, 2))
            for k in range(2):
                shift = jitter[:, k]
                shift *= scale
                columns[k] += shift
        return points
