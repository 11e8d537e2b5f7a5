"""The self-motion the three sub-tasks leave the LWR4+, and why the 4th sub-task is A1 negative.

1. The part is placed (kinematic loop, seed 0, 10 cm / 10°, the paper stack without a 4th
   sub-task). Along the one direction the six distances leave free (the elbow swinging about
   the shoulder–wrist axis), the arm is walked both ways, the part kept at its target. Every
   0.25 rad of the walk it prints the joints, the smallest distance of links 1–4 (the only
   links whose distances change) to each structure surface, and the self clearance; then,
   per joint, where along the walk its free-direction entry changes sign (an extremum: the
   end of its self-motion range) and the distances there.
2. The redundancy run (kinematic, seed 0) with the 4th sub-task's level damped as shipped
   (μ = 0.1) and nearly undamped (μ = 1e-6): A1's first speed, the end, and the largest
   joint speed over the last second.

Usage: ``python benchmarks/self_motion.py``.
"""

from __future__ import annotations

import numpy as np

from taskqp import robots, solve
from taskqp.sims import KinematicConfig, run_kinematic
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import approach, paper_stack
from taskqp.sims.redundancy import self_motion
from taskqp.sims.sensing import pair_categories, with_structure

ELBOW = [f"link{k}_capsule0" for k in (1, 2, 3, 4)]
SURFACES = ("shelf", "wall1", "wall2")


def main() -> None:
    robot = robots.load("lwr4")
    config = KinematicConfig(seed=0)
    corner = make_corner(config.calib_trans, config.calib_rot, config.seed)
    approach(robot, corner, config.approach_standoff)
    stack, subtasks, _ = paper_stack(robot, corner, config)
    for _ in range(6000):  # 6 s at 1 kHz: the part placed
        robot.update(robot.integrate(solve(robot, stack).qdot, 1e-3))
    truth = with_structure(robot, corner.true)
    self_pairs = set(pair_categories(truth)["self"])

    def distances(q: np.ndarray) -> tuple[dict[str, float], float]:
        truth.update(q)
        out = dict.fromkeys(SURFACES, np.inf)
        own = np.inf
        for d in truth.distances(max_distance=1.0):
            if d.pair in self_pairs:
                own = min(own, d.distance)
            for surface in SURFACES:
                if f"structure_{surface}" in d.names and set(d.names) & set(ELBOW):
                    out[surface] = min(out[surface], d.distance)
        return out, own

    start = robot.q
    step = 0.005
    print("psi: arc length along the free direction [rad]; distances of links 1–4 [mm]")
    print("| psi | q [rad] | shelf | wall 1 | wall 2 | self |")
    print("|---|---|---|---|---|---|")
    extrema: list[tuple[float, str, dict[str, float], float]] = []
    for sign in (1.0, -1.0):
        previous = None
        for k, (q, n) in enumerate(self_motion(robot, subtasks, start, sign, step, 800)):
            if previous is not None:  # a sign change, not rounding about zero (A4's entry)
                flips = (np.sign(n) != np.sign(previous)) & (np.abs(n - previous) > 1e-6)
                for j in np.flatnonzero(flips):
                    near, own = distances(q)
                    extrema.append((sign * k * step, f"A{j + 1}", near, own))
            previous = n
            if k % 50 == 0:
                near, own = distances(q)
                print(
                    f"| {sign * k * step:+.2f} | {np.array2string(q, precision=2)} "
                    f"| {near['shelf'] * 1e3:.0f} | {near['wall1'] * 1e3:.0f} "
                    f"| {near['wall2'] * 1e3:.0f} | {own * 1e3:.1f} |"
                )
    print("\nwhere a joint's entry of the free direction changes sign (its range ends)")
    print("| psi | joint | shelf | wall 1 | wall 2 | self |")
    print("|---|---|---|---|---|---|")
    for psi, joint, near, own in sorted(extrema):
        print(
            f"| {psi:+.2f} | {joint} | {near['shelf'] * 1e3:.0f} | {near['wall1'] * 1e3:.0f} "
            f"| {near['wall2'] * 1e3:.0f} | {own * 1e3:.1f} |"
        )
    print("\nthe redundancy run, kinematic, seed 0, 9 s")
    print("| damping μ | A1's first speed | ended by | largest |q̇| over the last second |")
    print("|---|---|---|---|")
    for mu in (0.1, 1e-6):
        r = run_kinematic(KinematicConfig(redundancy=True, joint_damping=mu, duration=9.0))
        jm = r.joint_motion
        assert jm is not None and jm.start is not None
        first = int(np.searchsorted(r.times, jm.start - 1e-12))
        last = r.times > r.times[-1] - 1.0
        print(
            f"| {mu:g} | {r.qdot[first, jm.index]:+.3f} rad/s | {jm.ended_by} "
            f"| {np.abs(r.qdot[last]).max():.3g} rad/s |"
        )


if __name__ == "__main__":
    main()
