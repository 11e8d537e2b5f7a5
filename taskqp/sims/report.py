"""Results of a run on disk: a JSON summary and PNG plots in the spirit of the paper's Fig. 4.

A figure that does not apply to a run (the convergence time of a sub-task that never
started or never converged, the shelf's motion after wall 1 starts when wall 1 never
started) is ``null`` in ``summary.json`` and a dash or a sentence in the table, never NaN:
``summary.json`` is strict JSON.
"""

from __future__ import annotations

import dataclasses
import json
import math
import platform
import tempfile
import zipfile
import zlib
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import InvalidInput
from .kinematic import KinematicConfig
from .record import KinematicResult
from .scenario import SUBTASKS
from .sensing import SensingConfig, SensingResult
from .verdict import Verdict
from .world import Occluder

VERSIONED = {  # the key in summary.json: the distributions that may carry it, in order
    "taskqp": ("taskqp",),
    "numpy": ("numpy",),
    "pinocchio": ("pin", "pinocchio"),
    "daqp": ("daqp",),
    "mujoco": ("mujoco",),
    "qpsolvers": ("qpsolvers",),
    "matplotlib": ("matplotlib",),
}
ERROR_FLOOR = 1e-4
"""The error plots' floor [mm]: an error below it (an exact zero included) is drawn on it."""


def started(result: KinematicResult, name: str) -> bool:
    """Whether sub-task ``name`` was active at some step of the run."""
    return result.activation[name] <= float(result.times[-1])


def convergence_time(result: KinematicResult, name: str) -> float | None:
    """Time after its activation when a sub-task came within 0.5 mm to stay [s].

    None if it never started, or if it is not within 0.5 mm at the end.
    """
    if not started(result, name):
        return None
    t = result.convergence_time(name)
    return None if math.isnan(t) else t


def shelf_motion(result: KinematicResult) -> float | None:
    """:meth:`KinematicResult.decoupling` [m].

    None if wall 1 never started, or started with the shelf (``--together``): the shelf's
    own approach is then part of the motion after wall 1 starts, and the figure would say
    nothing of priority.
    """
    if not started(result, "wall1") or result.activation["wall1"] <= result.activation["shelf"]:
        return None
    return result.decoupling()


def summary(
    result: KinematicResult,
    verdict: Verdict | None = None,
    config: KinematicConfig | SensingConfig | None = None,
) -> dict[str, Any]:
    """The figures of a run, as plain data (strict JSON: no NaN, ``None`` where none applies).

    The installed versions are under ``"versions"`` (:func:`versions`).

    Args:
        result: What the run recorded.
        verdict: The run's verdict, written under ``"verdict"`` if given.
        config: The run's settings, written under ``"config"`` if given
            (:func:`config_data`; :func:`read_config` reads them back).
    """
    errors = result.largest_final_errors()
    trans, rot = result.corner.error
    motion = shelf_motion(result)
    figures = {
        "robot": result.robot,
        "scheme": result.scheme,
        "solver": result.solver,
        "calibration_error": {"translation_m": trans, "rotation_deg": rot},
        "subtasks": {
            name: {
                "target_m": result.targets[name],
                "activation_s": result.activation[name],
                "started": started(result, name),
                "final_distances_m": result.distances[name][-1].tolist(),
                "max_abs_error_mm": errors[name] * 1e3,
                "convergence_time_s": convergence_time(result, name),
            }
            for name in SUBTASKS
        },
        "shelf_motion_after_wall1_activation_mm": None if motion is None else motion * 1e3,
        "activation_mode": result.activation_mode,
        "joint_motion": _joint_motion(result),
        "levels_not_met_at_some_step": result.infeasible,
        "step_time_us": {
            "median": float(np.median(result.step_times) * 1e6),
            "p95": float(np.percentile(result.step_times, 95) * 1e6),
        },
        "duration_s": float(result.times[-1]),
        "steps": int(result.times.size),
    } | _sensing_summary(result)
    if verdict is not None:
        figures["verdict"] = verdict.as_dict()
    if config is not None:
        figures["config"] = config_data(config)
    figures["versions"] = versions()
    return json_ready(figures)


def versions() -> dict[str, str | None]:
    """The versions of Python, taskqp and the libraries a run's figures depend on.

    A library that is not installed is None.
    """
    found: dict[str, str | None] = {"python": platform.python_version()}
    for key, distributions in VERSIONED.items():
        found[key] = None
        for name in distributions:
            try:
                found[key] = metadata.version(name)
                break
            except metadata.PackageNotFoundError:
                continue
    return found


def config_data(config: KinematicConfig | SensingConfig) -> dict[str, Any]:
    """A run's settings as plain data: every field of the config, tuples as lists.

    ``"kind"`` names the loop: ``"kinematic"`` (:class:`KinematicConfig`) or ``"sensing"``
    (:class:`SensingConfig`).
    """
    kind = "sensing" if isinstance(config, SensingConfig) else "kinematic"
    data: dict[str, Any] = json_ready({"kind": kind} | dataclasses.asdict(config))
    return data


def read_config(data: dict[str, Any]) -> KinematicConfig | SensingConfig:
    """The config that :func:`config_data` wrote (``summary.json``'s ``"config"``).

    Raises:
        InvalidInput: ``data`` names no known loop, or holds a field the config lacks.
    """
    fields = dict(data)
    kind = fields.pop("kind", None)
    classes: dict[Any, type[KinematicConfig] | type[SensingConfig]] = {
        "kinematic": KinematicConfig,
        "sensing": SensingConfig,
    }
    if kind not in classes:
        raise InvalidInput(f"config: expected kind 'kinematic' or 'sensing', got {kind!r}")
    cls = classes[kind]
    known = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(fields) - set(known))
    if unknown:
        raise InvalidInput(
            f"config: {cls.__name__} has no field {', '.join(unknown)} (its fields: "
            f"{', '.join(known)})"
        )
    for name in ("activation", "resolution"):
        if isinstance(fields.get(name), list):
            fields[name] = tuple(fields[name])
    if "occluders" in fields:
        fields["occluders"] = tuple(Occluder(**box) for box in fields["occluders"])
    return cls(**fields)


def _joint_motion(result: KinematicResult) -> dict[str, Any] | None:
    """The 4th sub-task's figures (None: no 4th sub-task)."""
    jm = result.joint_motion
    if jm is None:
        return None
    links = result.clearance.get("links_structure")
    moved = None if jm.start is None else result.moved_after("shelf", jm.start) * 1e3
    return jm.as_dict() | {
        "shelf_motion_after_start_mm": moved,
        # the links, the gripper and the sensor, over the whole run
        "smallest_link_structure_distance_mm": (
            None if links is None or not links.size else float(links.min()) * 1e3
        ),
    }


def json_ready(value: Any) -> Any:
    """``value`` with every non-finite float (a NaN distance of a broken run) as None."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value


def _sensing_summary(result: KinematicResult) -> dict[str, Any]:
    if not isinstance(result, SensingResult):
        return {"source": "known planes (kinematic loop)"}
    measured_errors = {
        name: float(np.max(np.abs(d[-1] - result.targets[name])) * 1e3)
        for name, d in result.measured.items()
    }
    return {
        "source": "depth sensor in the loop (MuJoCo)",
        "depth_frames": result.frames,
        "frames_with_plane_lost": {n: int(v.sum()) for n, v in result.lost.items()},
        "final_measured_max_abs_error_mm": measured_errors,
        "wall_time_s": result.wall_time,
        "wall_time_split_s": result.time_split,
        "startup_time_s": result.startup_time,
        "real_time_factor": result.real_time_factor,
    }


def table(result: KinematicResult) -> str:
    """A short text table of the final distances.

    The convergence column reads ``-`` for a sub-task that never started and ``never`` for
    one not within 0.5 mm at the end.
    """
    errors = result.largest_final_errors()
    lines = [
        f"{'sub-task':<8} {'target':>8} {'final distances [mm]':<30} "
        f"{'max |err|':>10} {'conv.':>7}",
        f"{'':<8} {'[mm]':>8} {'':<30} {'[mm]':>10} {'[s]':>7}",
    ]
    for name in SUBTASKS:
        finals = ", ".join(f"{d * 1e3:.3f}" for d in result.distances[name][-1])
        conv = convergence_time(result, name)
        if not started(result, name):
            conv_text = "-"
        else:
            conv_text = "never" if conv is None else f"{conv:.2f}"
        lines.append(
            f"{name:<8} {result.targets[name] * 1e3:8.1f} {finals:<30} "
            f"{errors[name] * 1e3:10.4f} {conv_text:>7}"
        )
    if isinstance(result, SensingResult):
        lost = sum(int(v.sum()) for v in result.lost.values())
        split = ", ".join(f"{k} {v:.2f} s" for k, v in result.time_split.items())
        lines.append(
            f"{result.frames} depth frames, {lost} sub-task steps with a plane lost; "
            f"{result.real_time_factor:.2f}x real time ({split}; start-up "
            f"{result.startup_time:.2f} s before the loop)"
        )
    trans, rot = result.corner.error
    motion = shelf_motion(result)
    if motion is None and started(result, "wall1"):
        shelf = "wall 1 started with the shelf: no shelf motion after it to measure"
    elif motion is None:
        shelf = f"wall 1 not started (at {result.activation['wall1']:g} s)"
    else:
        shelf = f"shelf moved {motion * 1e3:.4f} mm after wall 1 started"
    lines.append(
        f"calibration error {trans * 100:.1f} cm / {rot:.1f} deg; {shelf}; "
        f"step {np.median(result.step_times) * 1e6:.0f} us median ({result.scheme}, "
        f"{result.solver})"
    )
    jm = result.joint_motion
    if jm is not None:
        if jm.start is None:
            lines.append(f"4th sub-task ({jm.joint}): not started, the part was never held")
        else:
            ended = {
                "hierarchy": "the hierarchy ended it (the positioning leaves the joint no motion)",
                "limit": f"a limit ended it ({', '.join(jm.limits)})",
                "still moving": "still moving at the end",
            }[jm.ended_by]
            moved = result.moved_after("shelf", jm.start) * 1e3
            links = result.clearance.get("links_structure")
            after = int(np.searchsorted(result.times, jm.start - 1e-12))
            closest = (
                ""
                if links is None or not links[after:].size
                else f"; the links and the tool {float(links[after:].min()) * 1e3:.1f} mm "
                "from the structure at closest since"
            )
            lines.append(
                f"4th sub-task ({jm.joint} at {jm.speed:g} rad/s) from {jm.start:.2f} s: "
                f"{ended}; shelf moved {moved:.4f} mm after it started{closest}"
            )
    return "\n".join(lines)


def check_writable(out: Path) -> None:
    """Create ``out`` if needed and check that files can be written in it.

    Raises:
        InvalidInput: ``out`` cannot be created or written (the reason in the message).
    """
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise InvalidInput(f"out: cannot write results to {str(out)!r}: {reason}") from None


def write(
    result: KinematicResult,
    out: Path,
    plots: bool = True,
    verdict: Verdict | None = None,
    config: KinematicConfig | SensingConfig | None = None,
) -> list[Path]:
    """Write ``summary.json``, ``trajectory.npz`` and (optionally) PNG plots into ``out``.

    ``taskqp plot`` redraws the plots from the first two (:func:`read_run`).

    Args:
        result: What the run recorded.
        out: The folder (created if needed).
        plots: Also write the PNG plots.
        verdict: The run's verdict, written in ``summary.json`` if given.
        config: The run's settings, written in ``summary.json`` if given.
    """
    out.mkdir(parents=True, exist_ok=True)
    data = plot_data(result)
    written = []
    path = out / "summary.json"
    path.write_text(json.dumps(summary(result, verdict, config), indent=2, allow_nan=False) + "\n")
    written.append(path)
    written.append(save_trajectory(out / "trajectory.npz", data, result.q, result.qdot))
    if plots:
        written += draw(data, out)
    return written


def save_trajectory(
    path: Path,
    data: PlotData,
    q: NDArray[np.float64],
    qdot: NDArray[np.float64],
    columns: tuple[NDArray[np.intp], NDArray[np.intp]] | None = None,
) -> Path:
    """``trajectory.npz``: the run's configurations and what its plots draw; its path.

    ``q`` ``(N, nq)`` and ``qdot`` ``(N, nv)`` whole; ``columns``, where the plotted joints
    are not all of them (a floating base), are the named joints' columns in ``q`` and in
    ``qdot``, which :func:`read_run` takes them from.
    """
    arrays: dict[str, np.ndarray] = {
        "times": data.times,
        "q": q,
        "qdot": qdot,
        "part_path": data.part_path,
        "joint_names": np.array(data.joint_names, dtype=str),
        **{f"distance_{k}": v for k, v in data.distances.items()},
        **{f"measured_{k}": v for k, v in data.measured.items()},
        **{f"lost_{k}": v for k, v in data.lost.items()},
    }
    if columns is not None:
        arrays["joint_q_columns"], arrays["joint_v_columns"] = columns
    np.savez_compressed(path, allow_pickle=False, **arrays)
    return path


@dataclass(frozen=True)
class PlotData:
    """What the plots draw, as plain arrays: from a live run or from its files.

    Attributes:
        times: ``(N,)`` times [s].
        q: ``(N, k)`` the named joints' coordinates [rad] (on an arm, the configurations).
        qdot: ``(N, k)`` their commanded velocities [rad/s].
        part_path: ``(N, 3)`` position of the part [m].
        distances: Per sub-task, ``(N, k)`` true distances [m].
        measured: Per sub-task, ``(N, k)`` measured distances [m] (empty: known planes).
        lost: Per sub-task, ``(N,)`` whether its plane was lost (empty: known planes).
        targets: Per sub-task, its target distance [m].
        activation: Per sub-task, its activation time [s].
        scheme: The scheme's name.
        joint_names: The joints of ``q``'s columns, in order.
        joint_motion: The 4th sub-task's figures as in ``summary.json`` (``joint``,
            ``speed_rad_s``, ``start_s``, ``ended_by``; None: no 4th sub-task).
    """

    times: NDArray[np.float64]
    q: NDArray[np.float64]
    qdot: NDArray[np.float64]
    part_path: NDArray[np.float64]
    distances: dict[str, NDArray[np.float64]]
    measured: dict[str, NDArray[np.float64]]
    lost: dict[str, NDArray[np.bool_]]
    targets: dict[str, float]
    activation: dict[str, float]
    scheme: str
    joint_names: tuple[str, ...]
    joint_motion: dict[str, Any] | None = None

    @property
    def source(self) -> str:
        """``"sensor"`` (measured distances recorded) or ``"known planes"``."""
        return "sensor" if self.measured else "known planes"


def plot_data(result: KinematicResult) -> PlotData:
    """The plots' data of a live run; the joints are named from the arm's model."""
    from .. import robots

    names = tuple(robots.load(result.robot, tool=True).joint_names)
    if len(names) != result.q.shape[1]:  # a model whose joints are not q's columns
        names = tuple(f"q{j + 1}" for j in range(result.q.shape[1]))
    measured: dict[str, NDArray[np.float64]] = {}
    lost: dict[str, NDArray[np.bool_]] = {}
    if isinstance(result, SensingResult):
        measured, lost = dict(result.measured), dict(result.lost)
    return PlotData(
        times=result.times,
        q=result.q,
        qdot=result.qdot,
        part_path=result.part_path,
        distances=dict(result.distances),
        measured=measured,
        lost=lost,
        targets=dict(result.targets),
        activation=dict(result.activation),
        scheme=result.scheme,
        joint_names=names,
        joint_motion=None if result.joint_motion is None else result.joint_motion.as_dict(),
    )


RUN_FILES = ("summary.json", "trajectory.npz")


def read_run(folder: Path) -> PlotData:
    """The plots' data of a finished run, from the files :func:`write` left in ``folder``.

    Raises:
        InvalidInput: A file is missing (named), or the files are not a run's.
    """
    missing = [name for name in RUN_FILES if not (folder / name).is_file()]
    if missing:
        raise InvalidInput(
            f"plot: {str(folder)!r} is not a run's folder: {' and '.join(missing)} not found "
            "(written by taskqp run or taskqp demo with --out)"
        )
    try:
        info = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError) as exc:
        raise InvalidInput(f"plot: cannot read {str(folder / 'summary.json')!r}: {exc}") from None
    try:
        with np.load(folder / "trajectory.npz", allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile, zlib.error) as exc:  # not an npz, cut
        path = str(folder / "trajectory.npz")
        raise InvalidInput(f"plot: cannot read {path!r}: {exc}") from None
    needed = ["times", "q", "qdot", "part_path", *(f"distance_{k}" for k in SUBTASKS)]
    lacking = [k for k in needed if k not in arrays]
    if not isinstance(info.get("subtasks"), dict) or lacking:
        raise InvalidInput(
            f"plot: {str(folder)!r} holds no run's files (trajectory.npz lacks "
            f"{', '.join(lacking) or 'nothing'}; summary.json "
            f"{'has' if isinstance(info.get('subtasks'), dict) else 'lacks'} 'subtasks'): "
            "taskqp plot redraws the runs of taskqp demo and taskqp run"
        )
    q, qdot = arrays["q"], arrays["qdot"]
    if "joint_q_columns" in arrays:  # a floating base: its named joints' columns
        q, qdot = q[:, arrays["joint_q_columns"]], qdot[:, arrays["joint_v_columns"]]
    if "joint_names" in arrays:
        names = tuple(str(n) for n in arrays["joint_names"])
    else:  # written before the names were
        from .. import robots

        names = tuple(robots.load(info["robot"], tool=True).joint_names)
    tasks = info["subtasks"]
    return PlotData(
        times=arrays["times"],
        q=q,
        qdot=qdot,
        part_path=arrays["part_path"],
        distances={k: arrays[f"distance_{k}"] for k in SUBTASKS},
        measured={k: arrays[f"measured_{k}"] for k in SUBTASKS if f"measured_{k}" in arrays},
        lost={k: arrays[f"lost_{k}"] for k in SUBTASKS if f"lost_{k}" in arrays},
        targets={k: float(tasks[k]["target_m"]) for k in SUBTASKS},
        activation={k: float(tasks[k]["activation_s"]) for k in SUBTASKS},
        scheme=str(info["scheme"]),
        joint_names=names,
        joint_motion=info.get("joint_motion"),
    )


def draw(data: PlotData, out: Path) -> list[Path]:
    """Write the run's PNG plots into ``out``; their paths.

    ``distances.png``, ``part_path.png``, ``joints.png``, and ``fig5.png`` where the run
    had a 4th sub-task.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = [_distances(data, out / "distances.png", plt)]
    files.append(_part_path(data, out / "part_path.png", plt))
    files.append(_joints(data, out / "joints.png", plt))
    if data.joint_motion is not None:
        files.append(_fig5(data, out / "fig5.png", plt))
    return files


def _save(fig: Any, path: Path, plt: Any) -> Path:
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _outside(ax: Any, **kwargs: Any) -> None:
    """The axes' legend to their right, off the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, **kwargs)


def _activations(data: PlotData, axes: Any, label: bool) -> None:
    """A dotted line at each activation within the run; its sub-tasks named atop if ``label``.

    Sub-tasks activated together share one line and one label; one activated after the
    run's end has none.
    """
    at: dict[float, list[str]] = {}
    for name in SUBTASKS:
        if data.activation[name] <= float(data.times[-1]):
            at.setdefault(data.activation[name], []).append(name)
    for ax in axes:
        for t, names in at.items():
            ax.axvline(t, color="grey", ls=":", lw=0.8)
            if label:
                ax.text(
                    t,
                    1.01,
                    ", ".join(names),
                    transform=ax.get_xaxis_transform(),
                    ha="left" if t <= data.times[0] else "center",
                    va="bottom",
                    fontsize=8,
                    color="dimgrey",
                )


def _distances(data: PlotData, path: Path, plt: Any) -> Path:
    """Per sub-task, its distances (left) and their errors ``|d − d*|`` on a log scale (right)."""
    t = data.times
    fig, axes = plt.subplots(3, 2, figsize=(13, 9), sharex=True, layout="constrained")
    for row, name in zip(axes, SUBTASKS, strict=True):
        left, right = row
        target = data.targets[name]
        d = data.distances[name]
        m = data.measured.get(name)
        for j in range(d.shape[1]):
            left.plot(t, d[:, j] * 1e3, color=f"C{j}", lw=1.5, label=f"point {j + 1} (true)")
            err = np.maximum(np.abs(d[:, j] - target) * 1e3, ERROR_FLOOR)
            right.semilogy(t, err, color=f"C{j}", lw=1.5)
        if m is not None:  # on top of the true lines, dashed and see-through
            for j in range(m.shape[1]):
                style = {"color": f"C{j}", "ls": "--", "lw": 1.0, "alpha": 0.7}
                left.plot(t, m[:, j] * 1e3, label=f"point {j + 1} (measured)", **style)
                err = np.maximum(np.abs(m[:, j] - target) * 1e3, ERROR_FLOOR)
                right.semilogy(t, err, **style)
        lost = data.lost.get(name)
        if lost is not None and lost.any():
            for ax in row:
                ax.fill_between(
                    t,
                    0,
                    1,
                    where=lost,
                    transform=ax.get_xaxis_transform(),
                    color="red",
                    alpha=0.1,
                    label="plane lost" if ax is left else None,
                )
        left.axhline(target * 1e3, color="k", ls="--", lw=0.8, label="target")
        left.set_ylabel(f"{name} distance [mm]")
        right.set_ylabel(f"{name} |d − d*| [mm]")
        for ax in row:
            ax.grid(alpha=0.3)
        right.grid(alpha=0.3, which="minor", lw=0.4)
        _outside(right, handles=left.get_legend_handles_labels()[0])
    _activations(data, axes[:, 0], label=False)
    _activations(data, axes[:, 1], label=False)
    _activations(data, axes[0], label=True)
    measured = ", measured dashed" if data.measured else ""
    fig.suptitle(
        f"Part-to-plane distances ({data.scheme}, {data.source}): true solid{measured}; "
        f"dotted: sub-task activations"
    )
    axes[0, 0].set_title("distance", fontsize=10, pad=14)
    axes[0, 1].set_title(
        f"error to the target, log scale (floor {ERROR_FLOOR:g} mm)", fontsize=10, pad=14
    )
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    return _save(fig, path, plt)


def _part_path(data: PlotData, path: Path, plt: Any) -> Path:
    fig = plt.figure(figsize=(6, 5))
    ax3 = fig.add_subplot(projection="3d")
    p = data.part_path
    ax3.plot(p[:, 0], p[:, 1], p[:, 2])
    ax3.scatter(*p[0], color="g", label="start")
    ax3.scatter(*p[-1], color="r", label="end")
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("Cartesian path of the part")
    ax3.legend()
    fig.tight_layout()
    return _save(fig, path, plt)


def _joints(data: PlotData, path: Path, plt: Any) -> Path:
    """Each joint's angle over time.

    A robot of many joints (a humanoid's 32) gets a taller figure and its legend in columns
    of 16 names; past 10 joints the colours repeat with another line style.
    """
    n = len(data.joint_names)
    columns = max(1, math.ceil(n / 16))
    height = max(4.0, 0.25 * math.ceil(n / columns) + 1.0)
    fig, ax = plt.subplots(figsize=(9 + 2.2 * (columns - 1), height), layout="constrained")
    for j, name in enumerate(data.joint_names):
        ax.plot(
            data.times,
            np.degrees(data.q[:, j]),
            label=name,
            color=f"C{j % 10}",
            ls=("-", "--", ":", "-.")[j // 10 % 4],
        )
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint angle [deg]")
    ax.set_title("Joint trajectories")
    _outside(ax, ncol=columns)
    ax.grid(alpha=0.3)
    return _save(fig, path, plt)


def _fig5(data: PlotData, path: Path, plt: Any) -> Path:
    """The paper's Fig. 5 form: the 4th sub-task's joint speed, every joint's, the distances."""
    jm = data.joint_motion
    assert jm is not None  # draw() calls it only then
    t = data.times
    j = data.joint_names.index(jm["joint"])
    start = jm["start_s"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True, layout="constrained")
    ax = axes[0]
    ax.plot(t, data.qdot[:, j], label=f"{jm['joint']} speed")
    if start is not None:
        asked = np.where(t >= start, jm["speed_rad_s"], 0.0)
        ax.plot(t, asked, ls="--", color="k", lw=0.8, label="asked")
    ax.set_ylabel("4th sub-task [rad/s]")
    ax.set_title(f"4th sub-task ({data.scheme}): ended by {jm['ended_by']}", pad=14)
    ax = axes[1]
    for k, name in enumerate(data.joint_names):
        ax.plot(t, data.qdot[:, k], lw=0.8, label=name)
    ax.set_ylabel("joint velocities [rad/s]")
    ax = axes[2]
    for name in SUBTASKS:
        err = np.max(np.abs(data.distances[name] - data.targets[name]), axis=1) * 1e3
        ax.semilogy(t, np.maximum(err, ERROR_FLOOR), label=f"{name} max |d − d*|")
    ax.set_ylabel("distance error [mm]")
    ax.set_xlabel("time [s]")
    for ax in axes:
        _outside(ax)
        ax.grid(alpha=0.3)
        if start is not None:
            ax.axvline(start, color="grey", ls=":", lw=0.8)
    if start is not None:
        axes[0].text(
            start,
            1.01,
            "4th sub-task",
            transform=axes[0].get_xaxis_transform(),
            ha="center",
            va="bottom",
            fontsize=8,
            color="dimgrey",
        )
    return _save(fig, path, plt)
