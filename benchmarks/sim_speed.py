"""Real-time factor of the sensor-in-the-loop experiment, and where the time goes.

Runs the ``shelf`` scenario (Kinect noise, 10 cm / 10° calibration error, 6 s at 1 kHz
control and 30 Hz sensing) at depth images of 80×60 and 160×120, under both perception
pipelines, and prints the simulated time over the wall time of the whole loop (from its
first step to its last), with the time of ray casting, plane extraction, control and
logging (recording the trajectory, integrating). In the parallel pipeline the ray casting
and the extraction run in a worker process beside the loop (their times are the worker's);
the loop only waits for it. The perception is started before the loop (in parallel, the
worker's fork) and rehearses two frames: that start-up has a column of its own, and the
factor counting it too follows each row.

Each case runs ``--runs`` times, interleaved (one round of every case, then the next): the
row shown is the run of median real-time factor, followed by the range over the runs (a
shared machine's speed drifts by 10–30 % from one minute to the next).

``--plot FILE`` also draws the median runs' wall time, split as in the table, one bar per
case (in parallel, the worker's ray casting and extraction beside the loop's bar).

Usage: ``python benchmarks/sim_speed.py [--duration S] [--runs N] [--plot FILE]``.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from taskqp.sims import SensingConfig, SensingResult, run_sensing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--runs", type=int, default=3, help="runs of each case")
    parser.add_argument("--plot", default=None, help="write a bar chart of the split (PNG)")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error(f"--runs: expected at least 1, got {args.runs}")
    head = (
        "image",
        "pipeline",
        "real-time x",
        "ray casting s",
        "extraction s",
        "control s",
        "logging s",
        "waiting s",
        "ms/frame",
        "start-up s",
    )
    cases = [(w, h, p) for w, h in ((80, 60), (160, 120)) for p in ("sequential", "parallel")]
    results: dict[tuple[int, int, str], list[SensingResult]] = {case: [] for case in cases}
    for k in range(args.runs):
        for width, height, pipeline in cases:
            print(
                f"\r  run {k + 1}/{args.runs}: {width}x{height} {pipeline}   ",
                end="",
                file=sys.stderr,
                flush=True,
            )
            config = SensingConfig(
                resolution=(width, height),
                duration=args.duration,
                noise="kinect",
                pipeline=pipeline,
            )
            results[width, height, pipeline].append(run_sensing(config))
    print("\r" + " " * 50 + "\r", end="", file=sys.stderr)
    print(
        f"shelf scenario, Kinect noise, {args.duration:g} s simulated, 1 kHz control, 30 Hz; "
        f"median of {args.runs} runs"
    )
    print("| " + " | ".join(f"{h:>13}" for h in head) + " |")
    print("|" + "|".join("-" * 15 for _ in head) + "|")
    medians = {}
    for (width, height, pipeline), runs in results.items():
        factors = [r.real_time_factor for r in runs]
        result = runs[int(np.argsort(factors)[(len(runs) - 1) // 2])]  # the (lower) median
        medians[width, height, pipeline] = result
        split = result.time_split
        per_frame = (split["sensing"] + split["extraction"]) / result.frames * 1e3
        cells = (
            f"{width}x{height}",
            pipeline,
            f"{result.real_time_factor:.2f}",
            f"{split['sensing']:.2f}",
            f"{split['extraction']:.2f}",
            f"{split['control']:.2f}",
            f"{split['logging']:.2f}",
            f"{split.get('waiting', 0.0):.2f}",
            f"{per_frame:.1f}",
            f"{result.startup_time:.2f}",
        )
        print("| " + " | ".join(f"{c:>13}" for c in cells) + " |")
        errors = {k: v * 1e3 for k, v in result.largest_final_errors().items()}
        whole = result.times[-1] / (result.wall_time + result.startup_time)
        print(
            f"    real-time x {min(factors):.2f}–{max(factors):.2f} over {len(runs)} runs, "
            f"{whole:.2f} with the start-up; "
            f"final |error| [mm]: {', '.join(f'{k} {v:.3f}' for k, v in errors.items())}"
        )
    if args.plot:
        _plot(medians, args.duration, args.plot)
        print(f"wrote {args.plot}")


def _plot(medians: dict[tuple[int, int, str], SensingResult], duration: float, path: str) -> None:
    """Stacked bars of each median run's wall time; the 5× goal as a line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parts = ("sensing", "extraction", "control", "logging", "waiting")
    labels = ("ray casting", "extraction", "control", "logging", "waiting")
    colors = ("tab:orange", "tab:red", "tab:blue", "tab:gray", "tab:olive")
    fig, ax = plt.subplots(figsize=(9.5, 4.2))
    rows, names = [], []
    for (width, height, pipeline), result in medians.items():
        split = result.time_split
        if pipeline == "parallel":  # the worker beside the loop
            rows.append(("worker", [split["sensing"], split["extraction"], 0, 0, 0]))
            names.append(f"{width}x{height} parallel: worker")
            loop = [0.0, 0.0, split["control"], split["logging"], split["waiting"]]
            rows.append(("loop", loop))
            names.append(f"{width}x{height} parallel: loop ({result.real_time_factor:.1f}×)")
        else:
            rows.append(("loop", [split.get(p, 0.0) for p in parts]))
            names.append(f"{width}x{height} sequential ({result.real_time_factor:.1f}×)")
    widest = 0.0
    for y, (_kind, values) in enumerate(rows):
        widest = max(widest, sum(values))
        left = 0.0
        for value, label, color in zip(values, labels, colors, strict=True):
            ax.barh(y, value, left=left, color=color, label=label if y == 0 or value else None)
            left += value
    ax.axvline(duration / 5.0, color="k", ls="--", lw=1, label="5× real time")
    ax.set_yticks(range(len(rows)), names)
    ax.invert_yaxis()
    ax.set_xlim(0.0, 1.05 * max(widest, duration / 5.0))
    ax.set_xlabel(f"wall time [s] for {duration:g} s simulated")
    handles, texts = ax.get_legend_handles_labels()
    unique = dict(zip(texts, handles, strict=True))
    ax.legend(
        unique.values(), unique.keys(), loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8
    )
    ax.set_title("Sensor loop: where the time goes (median runs)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
