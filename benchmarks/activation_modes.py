"""What a sub-task does before its activation time, held or out of the stack.

Runs the ``shelf`` scenario (10 cm / 10°) in both activation modes, in the kinematic loop
(true planes) and with the sensor in the loop (Kinect noise), and prints wall 2's true
distance at the start and at its release (4 s), its range over that time, and the shelf's
motion after wall 1 starts:

- ``held`` (the paper's reading, the default): wall 2 is in the stack from the start with
  its distance held (``ė* = 0``), released at 4 s;
- ``enabled``: wall 2 is out of the stack until 4 s, and the levels below it (gaze and
  posture with the sensor) move the part as they like.

Usage: ``python benchmarks/activation_modes.py [--seed N]``.
"""

from __future__ import annotations

import argparse

import numpy as np

from taskqp.sims import KinematicConfig, SensingConfig, run_kinematic, run_sensing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print("| loop | mode | wall 2 at 0 s | at 4 s | range before 4 s | shelf after wall 1 |")
    print("|---|---|---|---|---|---|")
    for loop in ("kinematic", "sensor"):
        for mode in ("held", "enabled"):
            if loop == "kinematic":
                r = run_kinematic(KinematicConfig(seed=args.seed, activation_mode=mode))
            else:
                r = run_sensing(SensingConfig(seed=args.seed, activation_mode=mode))
            before = r.times < r.activation["wall2"]
            wall2 = r.distances["wall2"][before, 0] * 1e3
            print(
                f"| {loop} | {mode} | {wall2[0]:.1f} mm | {wall2[-1]:.1f} mm "
                f"| {np.ptp(wall2):.3f} mm | {r.decoupling() * 1e3:.3f} mm |"
            )


if __name__ == "__main__":
    main()
