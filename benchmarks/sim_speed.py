"""Real-time factor of the sensor-in-the-loop experiment, and where the time goes.

Runs the ``shelf`` scenario (Kinect noise, 10 cm / 10° calibration error, 6 s at 1 kHz
control and 30 Hz sensing) at depth images of 80×60 and 160×120, under both perception
pipelines, and prints the simulated time over the wall time of the whole loop, with the
time of ray casting, plane extraction, control and logging (recording the trajectory,
integrating). In the parallel pipeline the ray casting and the extraction run in a worker
process beside the loop (their times are the worker's); the loop only waits for it.

Each case runs ``--runs`` times, interleaved (one round of every case, then the next): the
row shown is the run of median real-time factor, followed by the range over the runs (a
shared machine's speed drifts by 10–20 % from one minute to the next).

Usage: ``python benchmarks/sim_speed.py [--duration S] [--runs N]``.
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
    for (width, height, pipeline), runs in results.items():
        factors = [r.real_time_factor for r in runs]
        result = runs[int(np.argsort(factors)[(len(runs) - 1) // 2])]  # the (lower) median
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
        )
        print("| " + " | ".join(f"{c:>13}" for c in cells) + " |")
        errors = {k: float(np.max(np.abs(v)) * 1e3) for k, v in result.final_errors().items()}
        print(
            f"    real-time x {min(factors):.2f}–{max(factors):.2f} over {len(runs)} runs; "
            f"final |error| [mm]: {', '.join(f'{k} {v:.3f}' for k, v in errors.items())}"
        )


if __name__ == "__main__":
    main()
