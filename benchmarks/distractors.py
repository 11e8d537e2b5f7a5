"""Distractors in the sensor's view: boxes, a plate and the floor beside the corner.

For each case and seed, runs the ``shelf`` scenario and prints the worst final true error
(the part's points against the structure's faces read from the MuJoCo model, not from the
controller's planes), the sub-tasks whose plane is lost at the end, and the largest
|measured − true| distance over the steps where the plane was matched. A run is safe when
it converges, or ends with the planes it cannot trust reported lost.

Usage: ``python benchmarks/distractors.py [--seeds N] [--duration S] [--resolution WxH]
[--jobs J]``.
"""

from __future__ import annotations

import argparse
from multiprocessing import Pool

import numpy as np

from taskqp.sims import SensingConfig, run_sensing
from taskqp.sims.corner import MATES
from taskqp.sims.structure import ApproachInCollision
from taskqp.sims.world import Occluder, true_distances

SHELF_TOP = 0.30  # the believed shelf's height [m]
PLACES = {"middle": (0.45, 0.10), "by wall 1": (0.57, 0.05), "by wall 2": (0.45, 0.22)}


def cases() -> dict[str, dict]:
    """Case name → the settings it changes."""
    out: dict[str, dict] = {"none": {}}
    for side in (0.08, 0.14, 0.20):
        for place, (x, y) in PLACES.items():
            box = Occluder((x, y, SHELF_TOP + side / 2), (side, side, side))
            out[f"{side * 100:.0f} cm box, {place}"] = {"occluders": (box,)}
    for place, (x, y) in PLACES.items():
        plate = Occluder((x, y, SHELF_TOP + 0.04), (0.15, 0.15, 0.01))
        out[f"15 cm plate, {place}"] = {"occluders": (plate,)}
    out["floor (30 cm / 30°)"] = {"calib_trans": 0.30, "calib_rot": 30.0}
    return out


def run(
    job: tuple[str, dict, int, float, tuple[int, int]],
) -> tuple[str, int, float | None, str, float]:
    """``(case, seed, worst final error [mm], lost at the end, worst |measured − true| [mm])``.

    The error is None for a run that refused to start (its approach pose in collision).
    """
    name, settings, seed, duration, resolution = job
    config = SensingConfig(seed=seed, duration=duration, resolution=resolution, **settings)
    try:
        result = run_sensing(config)
    except ApproachInCollision:
        return name, seed, None, "refused to start: approach in collision", 0.0
    truth = true_distances(result.q, result.corner, config.occluders)
    final = max(float(np.max(np.abs(d[-1] - MATES[n][2]))) for n, d in truth.items())
    lost = ",".join(n for n, flags in result.lost.items() if flags[-1]) or "-"
    gap = 0.0
    for n, measured in result.measured.items():
        held = ~result.lost[n]
        if held.any():
            gap = max(gap, float(np.max(np.abs(measured[held] - truth[n][held]))))
    return name, seed, final * 1e3, lost, gap * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--resolution", default="80x60", help="depth image WxH [px]")
    parser.add_argument("--jobs", type=int, default=2, help="runs at once")
    args = parser.parse_args()
    width, height = (int(v) for v in args.resolution.lower().split("x"))
    jobs = [
        (name, settings, seed, args.duration, (width, height))
        for name, settings in cases().items()
        for seed in range(args.seeds)
    ]
    with Pool(args.jobs) as pool:
        rows = pool.map(run, jobs)
    print("| case | seed | worst final error [mm] | lost at the end | max measured − true [mm] |")
    print("|---|---|---|---|---|")
    for name, seed, final, lost, gap in rows:
        error = "-" if final is None else f"{final:.1f}"
        print(f"| {name} | {seed} | {error} | {lost} | {gap:.1f} |")


if __name__ == "__main__":
    main()
