"""Accuracy of the sensor-in-the-loop experiment over many calibration-error directions.

For seeds 0…N−1 (each draws the directions of a 10 cm / 10° calibration error), runs the
``shelf`` scenario and prints the worst final true error, the shelf's motion after wall 1
starts (paper Fig. 4c), and how many sub-tasks ever lost their plane.

Usage: ``python benchmarks/scenario_seeds.py [--seeds N] [--noise none|kinect]
[--scheme hqp|projector] [--dt S] [--resolution WxH] [--pipeline sequential|parallel]
[--search-points N] [--no-predict]`` (``--search-points 0``: search every point;
``--no-predict``: each frame's planes searched from scratch, not from the previous frame's).
"""

from __future__ import annotations

import argparse

import numpy as np

from taskqp.sims import SensingConfig, run_sensing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--noise", default="kinect", choices=["none", "kinect"])
    parser.add_argument("--scheme", default="hqp", choices=["hqp", "projector"])
    parser.add_argument("--dt", type=float, default=1e-3, help="control period [s]")
    parser.add_argument("--resolution", default="80x60", help="depth image WxH [px]")
    parser.add_argument("--pipeline", default="sequential", choices=["sequential", "parallel"])
    parser.add_argument("--search-points", type=int, default=SensingConfig.search_points)
    parser.add_argument("--no-predict", action="store_true", help="search each frame anew")
    args = parser.parse_args()
    width, height = (int(v) for v in args.resolution.lower().split("x"))
    resolution = (width, height)
    worst, shelf_motion, lost = [], [], 0
    for seed in range(args.seeds):
        result = run_sensing(
            SensingConfig(
                noise=args.noise,
                scheme=args.scheme,
                seed=seed,
                dt=args.dt,
                resolution=resolution,
                pipeline=args.pipeline,
                search_points=args.search_points or None,
                predict_planes=not args.no_predict,
            )
        )
        worst.append(max(result.largest_final_errors().values()))
        shelf_motion.append(result.decoupling())
        lost += sum(int(v.any()) for v in result.lost.values())
    w = np.array(worst) * 1e3
    m = np.array(shelf_motion) * 1e3
    print(
        f"{args.seeds} seeds, noise {args.noise}, {args.scheme}, dt {args.dt:g} s, "
        f"{args.resolution}, {args.pipeline}, search points {args.search_points or 'all'}, "
        f"{'no prediction' if args.no_predict else 'predicted planes'}: "
        f"worst final error {w.max():.4f} mm (median {np.median(w):.4f}); "
        f"shelf motion after wall 1 starts {m.max():.4f} mm max (median {np.median(m):.4f}); "
        f"sub-tasks that ever lost their plane: {lost}"
    )


if __name__ == "__main__":
    main()
