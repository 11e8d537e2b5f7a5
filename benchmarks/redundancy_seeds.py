"""The paper's second experiment (Fig. 5) with the sensor in the loop, over many seeds.

For seeds 0…N−1 (each draws the directions of a 10 cm / 10° calibration error and the
sensor's noise), runs the ``redundancy`` scenario (Kinect noise) under each scheme and prints
per run:

- ``start``: when the 4th sub-task (A1 at −0.3 rad/s, damped) started [s], once the three
  sub-tasks held the part as measured; ``ended``: what stopped it
  (:func:`taskqp.sims.redundancy.what_ended`: the hierarchy, a limit, or still moving);
- ``error``: the largest ``|d − d*|`` of the true distances at the end [mm];
- ``lost``: whether a plane is lost at the end;
- ``shelf``: the largest change of the true shelf distances after the 4th sub-task started
  [mm];
- ``links``: the smallest true distance of the links, gripper and sensor to the structure
  over the run, then at the 4th sub-task's start and at the end [mm]; ``elbow``: the same for
  links 1–4 alone (the tool, the sensor and the wrist are held in place with the part: the
  self-motion swings the upper arm and the elbow only); ``self``: the smallest self
  clearance over the run [mm];
- ``speed``: the largest ``|q̇ᵢ| / v_max,i`` over the run; ``limit margin``: the smallest
  distance of a joint to its position limit over the run [deg].

Then per scheme how many runs meet every criterion of the paper's experiment (error ≤ 1 mm,
no plane lost at the end, shelf moved < 0.5 mm, ended by the hierarchy or a limit, no
contact, speeds and positions within the limits). Runs go two at a time in worker processes.

Usage: ``python benchmarks/redundancy_seeds.py [--seeds N] [--duration S]
[--scheme hqp|projector|both] [--activation-mode held|enabled]``.
"""

from __future__ import annotations

import argparse
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from taskqp import robots
from taskqp.sims import SensingConfig, SensingResult, run_sensing
from taskqp.sims.structure import with_structure

LWR4 = robots.load("lwr4")
VMAX = LWR4.velocity_limits


@dataclass(frozen=True)
class Run:
    """What one run's trajectory shows."""

    scheme: str
    seed: int
    start: float | None
    ended: str
    ended_ok: bool
    error: float
    lost: bool
    shelf: float | None
    links: tuple[float, float | None, float]
    elbow: tuple[float, float | None, float]
    contact: bool
    self_clearance: float
    speed: float
    margin: float

    @property
    def good(self) -> bool:
        """Whether the run meets every criterion of the paper's experiment."""
        return (
            self.error <= 1.0
            and not self.lost
            and self.shelf is not None
            and self.shelf < 0.5
            and self.ended_ok
            and not self.contact
            and self.speed <= 1.0 + 1e-9
            and self.margin >= 0.0
        )


def one(job: tuple[str, int, float, str]) -> Run:
    scheme, seed, duration, mode = job
    r = run_sensing(
        SensingConfig(
            scenario="redundancy",
            scheme=scheme,
            seed=seed,
            duration=duration,
            activation_mode=mode,
        )
    )
    jm = r.joint_motion
    assert jm is not None
    links = r.clearance["links_structure"]
    start = None if jm.start is None else int(np.searchsorted(r.times, jm.start - 1e-12))
    return Run(
        scheme=scheme,
        seed=seed,
        start=jm.start,
        ended=jm.ended_by + (f" ({', '.join(jm.limits)})" if jm.limits else ""),
        ended_ok=jm.ended_by in ("hierarchy", "limit"),
        error=max(r.largest_final_errors().values()) * 1e3,
        lost=any(bool(v[-1]) for v in r.lost.values()),
        shelf=None if jm.start is None else r.moved_after("shelf", jm.start) * 1e3,
        links=(
            float(links.min()) * 1e3,
            None if start is None else float(links[start]) * 1e3,
            float(links[-1]) * 1e3,
        ),
        elbow=elbow_clearance(r, start),
        contact=min(float(v.min()) for v in r.clearance.values()) < 0.0,
        self_clearance=float(r.clearance["self"].min()) * 1e3,
        speed=float(np.max(np.abs(r.qdot) / VMAX)),
        margin=float(np.degrees(np.min(np.minimum(r.q - LWR4.lower, LWR4.upper - r.q)))),
    )


def elbow_clearance(r: SensingResult, start: int | None) -> tuple[float, float | None, float]:
    """The smallest true distance of links 1–4 to the structure [mm].

    Over the run (every 10th step), at the 4th sub-task's start and at the end. The tool,
    the sensor, the part and the wrist are held in place by the positioning: the
    self-motion swings the upper arm and the elbow (links 1–4) about the shoulder–wrist
    axis, and only their distances change.
    """
    truth = with_structure(robots.load("lwr4"), r.corner.true, r.corner.structure)
    elbow = {f"link{k}_capsule0" for k in range(1, 5)}

    def at(i: int) -> float:
        truth.update(r.q[i])
        return min(
            d.distance
            for d in truth.collision.distances(max_distance=1.0)
            if set(d.names) & elbow and any(n.startswith("structure_") for n in d.names)
        )

    steps = list(range(0, len(r.q), 10)) + [len(r.q) - 1]
    return (
        min(at(i) for i in steps) * 1e3,
        None if start is None else at(start) * 1e3,
        at(len(r.q) - 1) * 1e3,
    )


def fmt(x: float | None, spec: str = ".2f") -> str:
    return "-" if x is None else format(x, spec)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--scheme", default="both", choices=["hqp", "projector", "both"])
    parser.add_argument("--activation-mode", default="held", choices=["held", "enabled"])
    args = parser.parse_args()
    schemes = ["hqp", "projector"] if args.scheme == "both" else [args.scheme]
    jobs = [(s, k, args.duration, args.activation_mode) for s in schemes for k in range(args.seeds)]
    with ProcessPoolExecutor(max_workers=min(2, os.cpu_count() or 1)) as pool:
        rows = list(pool.map(one, jobs))
    print(
        f"redundancy scenario, Kinect noise, 10 cm / 10°, {args.duration:g} s, "
        f"activation {args.activation_mode}"
    )
    print(
        "| scheme | seed | start s | ended | error mm | lost | shelf mm "
        "| links min / start / end mm | elbow min / start / end mm | self mm | speed "
        "| limit margin ° |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        lo, at, end = r.links
        a_lo, a_at, a_end = r.elbow
        print(
            f"| {r.scheme} | {r.seed} | {fmt(r.start)} | {r.ended} | {r.error:.3f} "
            f"| {'yes' if r.lost else 'no'} | {fmt(r.shelf, '.3f')} "
            f"| {lo:.1f} / {fmt(at, '.1f')} / {end:.1f} "
            f"| {a_lo:.1f} / {fmt(a_at, '.1f')} / {a_end:.1f} | {r.self_clearance:.1f} "
            f"| {r.speed:.2f} | {r.margin:.1f} |"
        )
    for scheme in schemes:
        mine = [r for r in rows if r.scheme == scheme]
        shelf = max((r.shelf for r in mine if r.shelf is not None), default=None)
        ends: dict[str, int] = {}
        for r in mine:
            ends[r.ended] = ends.get(r.ended, 0) + 1
        print(
            f"{scheme}: {sum(r.good for r in mine)}/{len(mine)} meet every criterion; worst "
            f"final error {max(r.error for r in mine):.3f} mm, shelf moved after the 4th "
            f"start {fmt(shelf, '.3f')} mm at most; ended by: {ends}"
        )


if __name__ == "__main__":
    main()
