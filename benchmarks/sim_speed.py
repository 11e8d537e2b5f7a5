"""Real-time factor of the sensor-in-the-loop experiment, and where the time goes.

Runs the ``shelf`` scenario (Kinect noise, 10 cm / 10° calibration error, 6 s at 1 kHz
control and 30 Hz sensing) at depth images of 80×60 and 160×120, under both perception
pipelines, and prints the simulated time over the wall time of the whole loop, with the
time of ray casting, plane extraction, control and logging (recording the trajectory,
integrating). In the parallel pipeline the ray casting and the extraction run in a worker
process beside the loop (their times are the worker's); the loop only waits for it.

Usage: ``python benchmarks/sim_speed.py [--duration S]``.
"""

from __future__ import annotations

import argparse

import numpy as np

from taskqp.sims import SensingConfig, run_sensing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0)
    args = parser.parse_args()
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
    print(f"shelf scenario, Kinect noise, {args.duration:g} s simulated, 1 kHz control, 30 Hz")
    print("| " + " | ".join(f"{h:>13}" for h in head) + " |")
    print("|" + "|".join("-" * 15 for _ in head) + "|")
    for width, height in ((80, 60), (160, 120)):
        for pipeline in ("sequential", "parallel"):
            result = run_sensing(
                SensingConfig(
                    resolution=(width, height),
                    duration=args.duration,
                    noise="kinect",
                    pipeline=pipeline,
                )
            )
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
            print(f"    final |error| [mm]: {', '.join(f'{k} {v:.3f}' for k, v in errors.items())}")


if __name__ == "__main__":
    main()
