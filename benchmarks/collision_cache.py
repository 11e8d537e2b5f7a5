"""The collision scene's cached broad phase against a fresh one each step, on whole-body robots.

Each robot replays the first second of its whole-body run (``taskqp run humanoid``: Talos;
``taskqp run mobile``: TIAGo) on two twins that hold the true structure
(:func:`taskqp.sims.structure.with_structure`): the robot's self pairs and its pairs with
the shelf and walls. At each 1 kHz step, ``near_pairs`` of every pair within 2 cm (the
scenarios' collision influence) is timed on both, one call after the other: one with the
cached broad phase (:meth:`~taskqp.collision.scene.CollisionScene.distances`), one with it
switched off, as a robot whose joints give no motion bound has it (a fresh broad phase at
every call, what floating and mobile bases had before). Both give the same pairs at every
step (checked).

Usage::

    .venv/bin/python benchmarks/collision_cache.py [--duration S]

Prints, per robot, the median call [µs] of each and their ratio.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from taskqp.robot import Robot
from taskqp.sims import humanoid, mobile
from taskqp.sims.assembly import AssemblyConfig
from taskqp.sims.structure import with_structure

INFLUENCE = 0.02
"""The scenarios' collision influence distance [m]."""


def timed_calls(
    twins: tuple[Robot, Robot], q: np.ndarray
) -> tuple[list[list[float]], list[list[set[int]]]]:
    """Each step's ``near_pairs`` call [s] on each twin along ``q``, alternately, and the pairs.

    The two calls of a step run one after the other, so that a busy host slows both alike.
    """
    times: list[list[float]] = [[], []]
    found: list[list[set[int]]] = [[], []]
    pairs = list(range(len(twins[0].collision.pairs)))
    for qi in q:
        for k, twin in enumerate(twins):
            twin.update(qi)
            start = time.perf_counter()
            near = twin.collision.near_pairs(pairs, INFLUENCE)
            times[k].append(time.perf_counter() - start)
            found[k].append({pair for pair, _d, _r in near})
    return times, found


def main() -> None:
    """Print one line per robot."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated time [s]")
    args = parser.parse_args()
    print("robot   pairs   cached [µs]   fresh each step [µs]   fresh / cached")
    config = AssemblyConfig(duration=args.duration)
    scenarios = ((humanoid.run_humanoid, humanoid.TALOS), (mobile.run_mobile, mobile.TIAGO))
    for run, setup in scenarios:
        result = run(config)
        corner = setup.make_corner(config.calib_trans, config.calib_rot, config.seed)
        cached = with_structure(setup.load(), corner.true, corner.structure)
        fresh = with_structure(setup.load(), corner.true, corner.structure)
        fresh.collision._reach = None  # the fallback of robots whose joints give no bound
        (a, b), (pairs_a, pairs_b) = timed_calls((cached, fresh), result.log.q)
        assert pairs_a == pairs_b, "the cache changed the pairs found"
        ca, cb = float(np.median(a)) * 1e6, float(np.median(b)) * 1e6
        print(
            f"{result.robot:7s} {len(cached.collision.pairs):6d}   {ca:11.1f}   {cb:20.1f}"
            f"   {cb / ca:14.1f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
