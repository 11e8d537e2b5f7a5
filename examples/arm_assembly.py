"""The paper's experiment in a script: the LWR4+ places its part against a shelf and two walls.

The depth sensor on the end effector measures the planes (MuJoCo renders it, with a
Kinect's noise) while the structure's calibration is off by 10 cm and 10°; the three
plane-to-plane sub-tasks, released at 0, 2 and 4 s, bring the part to 1, 2 and 7 cm in
strict priority under the joint and velocity limits. Prints the final distances and the
run's verdict, and writes the 3-D replay with ``--html FILE``; exits 1 if the run failed.

    python examples/arm_assembly.py [--duration S] [--scheme hqp|projector] [--html FILE]
"""

from __future__ import annotations

import argparse

import taskqp as tq
from taskqp import replay
from taskqp.sims import report, verdict


def main(duration: float, scheme: str, html: str | None) -> int:
    config = tq.sims.SensingConfig(
        scenario="shelf",
        scheme=scheme,
        duration=duration,
        calib_trans=0.10,
        calib_rot=10.0,
        cloud_points=replay.ReplayConfig().max_points if html else 0,
    )
    result = tq.sims.run_sensing(config)
    print(report.table(result))
    outcome = verdict.evaluate(result, tq.robots.load("lwr4"), verdict.check_calibration(config))
    print(outcome.text())
    if html:
        path = replay.arm_replay(result, tq.robots.load("lwr4")).write(html)
        print(f"wrote {path}")
    return 0 if outcome.passed else 1


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0, help="simulated time [s]")
    parser.add_argument("--scheme", default="hqp", choices=["hqp", "projector"])
    parser.add_argument("--html", default=None, help="write the replay to this file")
    args = parser.parse_args()
    raise SystemExit(main(args.duration, args.scheme, args.html))
