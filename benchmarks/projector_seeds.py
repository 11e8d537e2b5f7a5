"""The projector scheme in the sensor loop, over many seeds: limits, speeds, clearance, accuracy.

For seeds 0…N−1 (each draws the directions of a 10 cm / 10° calibration error and the
sensor's noise), runs a scenario with ``scheme="projector"`` and Kinect noise, and prints
per seed, from the trajectory:

- ``limit margin``: the smallest distance of a joint to its position limit [deg]
  (negative: past it);
- ``speed``: the largest ``|q̇ᵢ| / v_max,i`` over the run (≤ 1: within the limits; the
  criterion is ``|q̇ᵢ| ≤ v_max,i`` to the schemes' ``feasibility_tol`` of the limit, 1e-9);
- ``clearance``: the smallest signed distance of the links, the gripper, the sensor and
  the held part to the *true* structure boxes [mm] (negative: penetration), as the run
  records it after the loop (``result.clearance``, :func:`taskqp.sims.structure.true_clearance`);
- ``final error``: the largest ``|d − d*|`` of the sub-tasks' true distances at the end
  [mm];
- ``lost``: how many sub-tasks ever lost their plane.

Then a summary: the worst of each over the seeds, and how many seeds meet every criterion
(limit margin ≥ 0, speed within the limits, clearance ≥ 0, final error ≤ 1 mm).

Usage: ``python benchmarks/projector_seeds.py [--scenario shelf|redundancy] [--seeds N]
[--first K] [--scheme projector|hqp]`` (seeds K…K+N−1; ``--scheme hqp`` holds the HQP to the
same criteria, for comparison).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import taskqp as tq
from taskqp.schemes import SchemeConfig
from taskqp.sims import SensingConfig, SensingResult, run_sensing

# the tolerance, relative to a row's scale (here the limit), to rounding
TOL = SchemeConfig().feasibility_tol * (1 + 1e-6)


def measure(result: SensingResult, robot: tq.Robot) -> dict[str, float]:
    """The criteria of one run (see the module docstring), in degrees, mm and ratios."""
    margin = np.minimum(result.q - robot.lower, robot.upper - result.q)
    final = max(result.largest_final_errors().values())
    return {
        "limit margin": float(np.degrees(margin.min())),
        "speed": float(np.max(np.abs(result.qdot) / robot.velocity_limits)),
        "over": float(np.max(np.abs(result.qdot) / robot.velocity_limits - 1.0)),
        "clearance": min(
            float(result.clearance[name].min()) * 1e3
            for name in ("links_structure", "part_structure")
        ),
        "final error": final * 1e3,
        "lost": float(sum(int(v.any()) for v in result.lost.values())),
    }


def meets(row: dict[str, float]) -> bool:
    """Every criterion of the issue: within limits, no penetration, within 1 mm at the end."""
    return (
        row["limit margin"] >= 0.0
        and row["over"] <= TOL
        and row["clearance"] >= 0.0
        and row["final error"] <= 1.0
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="shelf", choices=["shelf", "redundancy"])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first", type=int, default=0, help="first seed")
    parser.add_argument("--scheme", default="projector", choices=["projector", "hqp"])
    args = parser.parse_args()
    robot = tq.robots.load("lwr4")
    print(
        f"{args.scenario}, {args.scheme}, Kinect noise, "
        f"seeds {args.first}…{args.first + args.seeds - 1}"
    )
    print(
        "| seed | limit margin [deg] | max |q̇|/v_max | clearance [mm] | final error [mm] "
        "| lost | ok | wall [s] |"
    )
    print("|---:|---:|---:|---:|---:|---:|---|---:|")
    rows = []
    for seed in range(args.first, args.first + args.seeds):
        start = time.perf_counter()
        config = SensingConfig(
            scenario=args.scenario, scheme=args.scheme, noise="kinect", seed=seed
        )
        row = measure(run_sensing(config), robot)
        rows.append(row)
        print(
            f"| {seed} | {row['limit margin']:.2f} | {row['speed']:.3f} | "
            f"{row['clearance']:.2f} | {row['final error']:.3f} | {row['lost']:.0f} | "
            f"{'yes' if meets(row) else 'NO'} | {time.perf_counter() - start:.0f} |",
            flush=True,
        )
    print(
        f"\n{sum(meets(r) for r in rows)} of {len(rows)} seeds meet every criterion; worst: "
        f"limit margin {min(r['limit margin'] for r in rows):.2f} deg, "
        f"|q̇|/v_max {max(r['speed'] for r in rows):.3f}, "
        f"clearance {min(r['clearance'] for r in rows):.2f} mm, "
        f"final error {max(r['final error'] for r in rows):.3f} mm "
        f"(median {np.median([r['final error'] for r in rows]):.3f} mm)"
    )


if __name__ == "__main__":
    main()
