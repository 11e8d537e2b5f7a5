"""A Monte-Carlo sweep of the shelf scenario: how often does it converge under calibration errors?

Draws ``--trials`` calibration errors (up to 10 cm and 10°, directions at random) from one
seed, runs each trial (known planes with ``--kinematic``, the depth sensor and its Kinect
noise otherwise) on a process pool, and writes ``trials.csv``, ``summary.json`` and the
plots into ``--out``. Re-running the same command resumes the sweep. Prints the success
rate and the worst trial with the command that replays it alone.

    python examples/sweep_shelf.py [--trials N] [--kinematic] [--duration S] [--out DIR]
"""

from __future__ import annotations

import argparse

from taskqp.sweep import SUBTASK_NAMES, Interval, SweepConfig, run_sweep


def main(trials: int, kinematic: bool, duration: float | None, out: str) -> int:
    config = SweepConfig(
        "shelf",
        trials=trials,
        calib_trans=Interval(0.0, 0.10),
        calib_rot=Interval(0.0, 10.0),
        kinematic=kinematic,
        noise="kinect",
        duration=duration,
    )
    result = run_sweep(config, out)
    rows = [row for row in result.rows if row["status"] == "ok"]
    passed = sum(row["verdict"] == "passed" for row in rows)
    print(
        f"{passed} of {len(result.rows)} trials passed their verdict ({len(result.errors)} errors)"
    )
    worst = max(rows, key=lambda row: max(float(row[f"err_{n}_m"]) for n in SUBTASK_NAMES))
    print(f"worst trial: {worst['command']}")
    print(f"wrote {', '.join(str(f) for f in result.files)}")
    return 1 if result.errors else 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="number of trials")
    parser.add_argument("--kinematic", action="store_true", help="known planes, no sensor")
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds")
    parser.add_argument("--out", default="results/sweep_shelf", help="results folder")
    args = parser.parse_args()
    raise SystemExit(main(args.trials, args.kinematic, args.duration, args.out))
