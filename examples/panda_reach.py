"""Panda: reach past a box, never closer to it than 1 cm, the joint limits held.

Level 0 holds the joint and velocity limits and keeps the arm 1 cm clear of a box set
beside the hand's straight path; level 1 asks for the target; level 2 the home posture. The
same stack without the collision rows is run for comparison: its arm cuts into the box.
Prints each run's final error and smallest clearance; exits 1 if the guarded run came
within 9 mm of the box.

    python examples/panda_reach.py [--steps N]
"""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin

import taskqp as tq

HAND = "panda_hand"
SAFETY = 0.01  # [m]


def run(steps: int, guarded: bool) -> tuple[float, float]:
    """The final error and the smallest clearance to the box [m], with or without the rows."""
    panda = tq.robots.load("panda")
    panda.update(panda.home)
    start = panda.frame_placement(HAND).translation
    panda.collision.add_box(
        "box", [0.10, 0.10, 0.40], pin.SE3(np.eye(3), start + np.array([0.10, 0.17, -0.08]))
    )
    reach = tq.tasks.FramePosition(HAND, start + np.array([0.0, 0.35, -0.15]), gain=3.0)
    reach.max_rate = 0.3  # [m/s] at most, whatever the error
    level0: list[tq.tasks.Task] = [tq.tasks.JointLimits(panda), tq.tasks.VelocityLimits(panda)]
    if guarded:
        level0.append(
            tq.tasks.CollisionAvoidance(panda, pairs="environment", safety_distance=SAFETY)
        )
    stack = tq.Stack([level0, [reach], [tq.tasks.Posture(panda, panda.home, weight=1e-2)]])
    clearance = np.inf
    for _ in range(steps):
        panda.update(panda.integrate(tq.solve(panda, stack).qdot, 1e-3))
        near = panda.collision.distances(max_distance=0.2)
        clearance = min([clearance] + [d.distance for d in near if "box" in d.names])
    return float(np.linalg.norm(reach.error(panda))), clearance


def main(steps: int) -> int:
    for guarded in (True, False):
        error, clearance = run(steps, guarded)
        rows = "with" if guarded else "without"
        print(
            f"{rows} the collision rows: final error {error * 1e3:.2f} mm, "
            f"smallest clearance to the box {clearance * 1e3:.1f} mm"
        )
        if guarded and not clearance > SAFETY - 1e-3:
            return 1
    return 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="control steps at 1 kHz")
    raise SystemExit(main(parser.parse_args().steps))
