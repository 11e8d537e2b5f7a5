"""True clearance per pair category, and final errors, of the shelf scenario over seeds.

Run from the repository root::

    PYTHONPATH=. python benchmarks/clearance.py --seeds 20

Per seed (the paper's 10 cm / 10° calibration error, Kinect noise, 80×60 images): the
smallest true clearance over the run of the robot with itself, of the links, gripper and
sensor with the true structure, and of the held part with it (capped at the recorded
range, 100 mm), and the largest final distance error of each sub-task.
"""

from __future__ import annotations

import argparse

import numpy as np

from taskqp.sims.sensing import SensingConfig, run_sensing


def main() -> None:
    """Print one line per seed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="seeds 0 … N−1")
    parser.add_argument("--duration", type=float, default=6.0, help="simulated time [s]")
    args = parser.parse_args()
    print("seed  self [mm]  links-structure [mm]  part-structure [mm]  final error [mm]")
    for seed in range(args.seeds):
        result = run_sensing(SensingConfig(seed=seed, duration=args.duration))
        smallest = {k: float(np.min(v)) * 1e3 for k, v in result.clearance.items()}
        errors = {k: e * 1e3 for k, e in result.largest_final_errors().items()}
        print(
            f"{seed:4d}  {smallest['self']:9.2f}  {smallest['links_structure']:20.2f}  "
            f"{smallest['part_structure']:19.2f}  "
            + " ".join(f"{k} {v:.2f}" for k, v in errors.items()),
            flush=True,
        )


if __name__ == "__main__":
    main()
