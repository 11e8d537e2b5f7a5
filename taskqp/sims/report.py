"""Results of a run on disk: a JSON summary and PNG plots in the spirit of the paper's Fig. 4.

A figure that does not apply to a run (the convergence time of a sub-task that never
started or never converged, the shelf's motion after wall 1 starts when wall 1 never
started) is ``null`` in ``summary.json`` and a dash or a sentence in the table, never NaN:
``summary.json`` is strict JSON.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import InvalidInput
from .kinematic import SUBTASKS, KinematicResult
from .sensing import SensingResult
from .verdict import Verdict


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


def summary(result: KinematicResult, verdict: Verdict | None = None) -> dict[str, Any]:
    """The figures of a run, as plain data (strict JSON: no NaN, ``None`` where none applies).

    Args:
        result: What the run recorded.
        verdict: The run's verdict, written under ``"verdict"`` if given.
    """
    errors = result.final_errors()
    trans, rot = result.corner.error
    motion = shelf_motion(result)
    figures = {
        "scheme": result.scheme,
        "solver": result.solver,
        "calibration_error": {"translation_m": trans, "rotation_deg": rot},
        "subtasks": {
            name: {
                "target_m": result.targets[name],
                "activation_s": result.activation[name],
                "started": started(result, name),
                "final_distances_m": result.distances[name][-1].tolist(),
                "max_abs_error_mm": float(np.max(np.abs(errors[name])) * 1e3),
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
    return _json_ready(figures)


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


def _json_ready(value: Any) -> Any:
    """``value`` with every non-finite float (a NaN distance of a broken run) as None."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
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
    errors = result.final_errors()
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
            f"{np.max(np.abs(errors[name])) * 1e3:10.4f} {conv_text:>7}"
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
    result: KinematicResult, out: Path, plots: bool = True, verdict: Verdict | None = None
) -> list[Path]:
    """Write ``summary.json``, ``trajectory.npz`` and (optionally) PNG plots into ``out``.

    Args:
        result: What the run recorded.
        out: The folder (created if needed).
        plots: Also write the PNG plots.
        verdict: The run's verdict, written in ``summary.json`` if given.
    """
    out.mkdir(parents=True, exist_ok=True)
    written = []
    path = out / "summary.json"
    path.write_text(json.dumps(summary(result, verdict), indent=2, allow_nan=False) + "\n")
    written.append(path)
    path = out / "trajectory.npz"
    arrays: dict[str, np.ndarray] = {
        "times": result.times,
        "q": result.q,
        "qdot": result.qdot,
        "part_path": result.part_path,
        **{f"distance_{k}": v for k, v in result.distances.items()},
    }
    if isinstance(result, SensingResult):
        arrays |= {f"measured_{k}": v for k, v in result.measured.items()}
        arrays |= {f"lost_{k}": v for k, v in result.lost.items()}
    np.savez_compressed(path, allow_pickle=False, **arrays)
    written.append(path)
    if plots:
        written += _plots(result, out)
    return written


def _plots(result: KinematicResult, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    t = result.times
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for ax, name in zip(axes, SUBTASKS, strict=True):
        d = result.distances[name] * 1e3
        for j in range(d.shape[1]):
            ax.plot(t, d[:, j], label=f"point {j + 1} (true)")
        if isinstance(result, SensingResult):
            m = result.measured[name] * 1e3
            for j in range(m.shape[1]):
                ax.plot(
                    t, m[:, j], ls="--", lw=0.8, color=f"C{j}", label=f"point {j + 1} (measured)"
                )
            if result.lost[name].any():
                ax.fill_between(
                    t,
                    0,
                    1,
                    where=result.lost[name],
                    transform=ax.get_xaxis_transform(),
                    color="red",
                    alpha=0.1,
                    label="plane lost",
                )
        ax.axhline(result.targets[name] * 1e3, color="k", ls="--", lw=0.8, label="target")
        for other in SUBTASKS:
            ax.axvline(result.activation[other], color="grey", ls=":", lw=0.8)
        ax.set_ylabel(f"{name} [mm]")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    source = "sensor" if isinstance(result, SensingResult) else "known planes"
    axes[0].set_title(
        f"Part-to-plane distances ({result.scheme}, {source}); dotted: sub-task activations"
    )
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    files.append(out / "distances.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    fig = plt.figure(figsize=(6, 5))
    ax3 = fig.add_subplot(projection="3d")
    p = result.part_path
    ax3.plot(p[:, 0], p[:, 1], p[:, 2])
    ax3.scatter(*p[0], color="g", label="start")
    ax3.scatter(*p[-1], color="r", label="end")
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("Cartesian path of the part")
    ax3.legend()
    fig.tight_layout()
    files.append(out / "part_path.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4))
    for j in range(result.q.shape[1]):
        ax.plot(t, np.degrees(result.q[:, j]), label=f"A{j + 1}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint angle [deg]")
    ax.set_title("Joint trajectories")
    ax.legend(ncol=7, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    files.append(out / "joints.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    if result.joint_motion is not None:
        files.append(_fig5(result, out, plt))
    return files


def _fig5(result: KinematicResult, out: Path, plt: Any) -> Path:
    """The paper's Fig. 5 form: the 4th sub-task's joint speed, every joint's, the distances."""
    jm = result.joint_motion
    assert jm is not None
    t = result.times
    j = jm.index
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax = axes[0]
    ax.plot(t, result.qdot[:, j], label=f"{jm.joint} speed")
    if jm.start is not None:
        asked = np.where(t >= jm.start, jm.speed, 0.0)
        ax.plot(t, asked, ls="--", color="k", lw=0.8, label="asked")
    ax.set_ylabel("4th sub-task [rad/s]")
    ax.set_title(f"4th sub-task ({result.scheme}): ended by {jm.ended_by}")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    ax = axes[1]
    for k in range(result.qdot.shape[1]):
        ax.plot(t, result.qdot[:, k], lw=0.8, label=f"A{k + 1}")
    ax.set_ylabel("joint velocities [rad/s]")
    ax.legend(ncol=7, fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    ax = axes[2]
    for name in SUBTASKS:
        err = np.max(np.abs(result.distances[name] - result.targets[name]), axis=1) * 1e3
        ax.semilogy(t, np.maximum(err, 1e-4), label=f"{name} max |d − d*|")
    ax.set_ylabel("distance error [mm]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    for ax in axes:
        if jm.start is not None:
            ax.axvline(jm.start, color="grey", ls=":", lw=0.8)
    fig.tight_layout()
    path = out / "fig5.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
