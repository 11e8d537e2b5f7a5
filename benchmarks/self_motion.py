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
3. For seeds 0…N−1, the part placed as in 1: the elbow's (links 1–4) smallest distance to
   the structure there, and at every joint's range end along the walk, each way, up to where
   the walk would first pass a position limit (2 mm margin) or come within the collision
   level's safety distances (3 mm of the structure, 1 mm of itself). A joint speed that
   the hierarchy stops ends at one of these; the table says whether any of them leaves the
   elbow farther from the structure than the start.

Usage: ``python benchmarks/self_motion.py [--seeds N]`` (N = 6 by default; 0 skips part 3).
"""

from __future__ import annotations

import argparse

import numpy as np

from taskqp import Robot, robots, solve
from taskqp.sims import KinematicConfig, run_kinematic
from taskqp.sims.corner import Corner, make_corner
from taskqp.sims.kinematic import paper_stack
from taskqp.sims.redundancy import self_motion
from taskqp.sims.scenario import approach
from taskqp.sims.structure import (
    SELF_SAFETY_DISTANCE,
    STRUCTURE_SAFETY_DISTANCE,
    pair_categories,
    with_structure,
)
from taskqp.tasks import PlaneToPlane

ELBOW = [f"link{k}_capsule0" for k in (1, 2, 3, 4)]
SURFACES = ("shelf", "wall1", "wall2")


def placed(seed: int) -> tuple[Robot, dict[str, PlaneToPlane], Corner]:
    """The LWR4+ with the part placed (seed's 10 cm / 10°), its sub-tasks and true corner."""
    robot = robots.load("lwr4")
    config = KinematicConfig(seed=seed)
    corner = make_corner(config.calib_trans, config.calib_rot, config.seed)
    approach(robot, corner, config.approach_standoff)
    stack, subtasks, _ = paper_stack(robot, corner, config)
    for _ in range(6000):  # 6 s at 1 kHz: the part placed
        robot.update(robot.integrate(solve(robot, stack).qdot, 1e-3))
    return robot, subtasks, corner


def range_ends(seed: int, step: float = 0.01, steps: int = 500) -> None:
    """Part 3 for one seed: one table row."""
    robot, subtasks, corner = placed(seed)
    truth = with_structure(robots.load("lwr4"), corner.true, corner.structure)
    self_pairs = set(pair_categories(truth)["self"])

    def clearance(q: np.ndarray) -> tuple[float, float, float]:
        """The elbow's and the whole robot's distance to the structure, and to itself."""
        truth.update(q)
        elbow = structure = own = np.inf
        for d in truth.collision.distances(max_distance=1.0):
            if d.pair in self_pairs:
                own = min(own, d.distance)
            elif any(name.startswith("structure_") for name in d.names):
                structure = min(structure, d.distance)
                if set(d.names) & set(ELBOW):
                    elbow = min(elbow, d.distance)
        return elbow, structure, own

    start = robot.q
    start_elbow, start_structure, _own = clearance(start)
    ends = []
    for sign in (1.0, -1.0):
        previous = None
        open_joints = set(range(robot.nv))
        for k, (q, n) in enumerate(self_motion(robot, subtasks, start, sign, step, steps)):
            near_limit = np.any(q < robot.lower + 0.002) or np.any(q > robot.upper - 0.002)
            _elbow, structure, own = clearance(q)
            if near_limit or structure < STRUCTURE_SAFETY_DISTANCE or own < SELF_SAFETY_DISTANCE:
                break
            if previous is not None:
                flips = (np.sign(n) != np.sign(previous)) & (np.abs(n - previous) > 1e-6)
                for j in sorted(set(np.flatnonzero(flips)) & open_joints):
                    open_joints.discard(j)
                    ends.append((clearance(q)[0], f"A{j + 1}", sign * k * step))
            previous = n
    best = max(ends, default=None)
    listed = ", ".join(f"{joint} at ψ {psi:+.2f}: {e * 1e3:.0f}" for e, joint, psi in sorted(ends))
    verdict = "yes" if best is not None and best[0] > start_elbow else "no"
    print(
        f"| {seed} | {start_elbow * 1e3:.0f} | {start_structure * 1e3:.0f} "
        f"| {listed or 'none'} | {verdict} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=6)
    args = parser.parse_args()
    robot, subtasks, corner = placed(0)
    truth = with_structure(robot, corner.true, corner.structure)
    self_pairs = set(pair_categories(truth)["self"])

    def distances(q: np.ndarray) -> tuple[dict[str, float], float]:
        truth.update(q)
        out = dict.fromkeys(SURFACES, np.inf)
        own = np.inf
        for d in truth.collision.distances(max_distance=1.0):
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
    if args.seeds:
        print(
            "\nthe elbow's (links 1–4) distance to the structure [mm] where the part is placed,"
            "\nand at each joint's range end reachable along the self-motion (ψ [rad])"
        )
        print(
            "| seed | elbow at the start | whole robot at the start "
            "| range ends: elbow there | any farther than the start |"
        )
        print("|---|---|---|---|---|")
        for seed in range(args.seeds):
            range_ends(seed)


if __name__ == "__main__":
    main()
