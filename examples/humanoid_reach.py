"""Talos reaches forward with its right hand, feet held, balanced, looking at the target.

Level 0: both soles held (6-D contacts), the joint and velocity limits, and the centre of
mass kept 1 cm inside the feet's support polygon; level 1: the right gripper to a point
25 cm ahead of it, 10 cm down; level 2: the head camera looks at that point; level 3: the
half-sitting posture. Prints the hand's final error, how far each sole drifted and the
centre of mass's smallest margin inside the polygon; exits 1 if a sole drifted 0.1 mm or the
centre of mass left the polygon.

    python examples/humanoid_reach.py [--steps N]
"""

from __future__ import annotations

import argparse

import numpy as np

import taskqp as tq

FEET = ("left_sole_link", "right_sole_link")
SOLE = [[-0.10, -0.06, 0.0], [0.10, -0.06, 0.0], [0.10, 0.06, 0.0], [-0.10, 0.06, 0.0]]
HAND = "gripper_right_base_link"
CAMERA = "rgbd_optical_frame"


def main(steps: int) -> int:
    talos = tq.robots.load("talos")
    talos.update(talos.home)  # half sitting, from the SRDF
    soles = {f: talos.frame_placement(f).translation.copy() for f in FEET}
    polygon = tq.tasks.SupportPolygon.of_contacts(talos, FEET, SOLE, safety_distance=0.01)
    target = talos.frame_placement(HAND).translation + np.array([0.25, 0.0, -0.10])
    reach = tq.tasks.FramePosition(HAND, target, gain=2.0)
    stack = tq.Stack(
        [
            [tq.tasks.Contact.here(talos, f) for f in FEET]
            + [tq.tasks.JointLimits(talos), tq.tasks.VelocityLimits(talos), polygon],
            [reach],
            [tq.tasks.Gaze(CAMERA, target, gain=2.0)],
            [tq.tasks.Posture(talos, talos.home)],
        ]
    )
    margin = np.inf
    for _ in range(steps):
        talos.update(talos.integrate(tq.solve(talos, stack).qdot, 1e-3))
        margin = min(margin, float(polygon.distances(talos).min()))
    drift = {f: np.linalg.norm(talos.frame_placement(f).translation - p) for f, p in soles.items()}
    print(f"hand error {np.linalg.norm(reach.error(talos)) * 1e3:.2f} mm")
    print("sole drift " + ", ".join(f"{f} {d * 1e3:.4f} mm" for f, d in drift.items()))
    print(f"centre of mass at least {margin * 1e3:.1f} mm inside the feet's polygon")
    return 0 if max(drift.values()) < 1e-4 and margin > 0.0 else 1


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="control steps at 1 kHz")
    raise SystemExit(main(parser.parse_args().steps))
