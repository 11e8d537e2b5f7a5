"""HQP, the projector and the weighted scheme on one stack: priority kept, and what it costs.

The LWR4+ moves its part 10 cm (level 1: its position), turns it 30° (level 2: its
orientation) and would keep its home posture (level 3, which the levels above leave no
room for), under its joint and velocity limits (level 0). Each scheme runs the same closed
loop at 1 kHz. The table gives, per scheme, the median step time and, per level, the
largest residual of the run (``‖A q̇ − b‖``, how far the velocity missed what the level
asked): a level of strict priority the schemes can meet has a residual of zero under HQP and
the projector; the weighted scheme trades it against the levels below. With ``--plot``,
each level's residual over time is drawn to a PNG.

    python examples/compare_schemes.py [--steps N] [--plot FILE]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

import taskqp as tq

SCHEMES = ("hqp", "projector", "weighted")
LEVELS = ("limits", "position", "orientation", "posture")


def run(scheme: str, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Each step's time [s] and each level's residual, ``(steps,)`` and ``(steps, 4)``."""
    arm = tq.robots.load("lwr4")
    arm.update(arm.home)
    start = arm.frame_placement("part")
    turned = start.rotation @ pin.utils.rotate("x", np.radians(30.0))
    stack = tq.Stack(
        [
            [tq.tasks.JointLimits(arm), tq.tasks.VelocityLimits(arm)],
            [tq.tasks.FramePosition("part", start.translation + [0.1, 0.0, 0.0], gain=2.0)],
            [tq.tasks.FrameOrientation("part", turned, gain=2.0)],
            [tq.tasks.Posture(arm, arm.home, gain=2.0)],
        ]
    )
    times, residuals = np.zeros(steps), np.zeros((steps, len(LEVELS)))
    for i in range(steps):
        t0 = time.perf_counter()
        result = tq.solve(arm, stack, scheme=scheme)
        times[i] = time.perf_counter() - t0
        residuals[i] = result.residuals
        arm.update(arm.integrate(result.qdot, 1e-3))
    return times, residuals


def main(steps: int, plot: str | None) -> int:
    runs = {scheme: run(scheme, steps) for scheme in SCHEMES}
    print(f"{'scheme':<10} {'step µs':>8}  " + "  ".join(f"{n:>11}" for n in LEVELS))
    for scheme, (times, residuals) in runs.items():
        worst = residuals.max(axis=0)
        print(
            f"{scheme:<10} {np.median(times) * 1e6:8.0f}  " + "  ".join(f"{r:11.2e}" for r in worst)
        )
    if plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, len(LEVELS), figsize=(14, 3.2), sharex=True)
        t = np.arange(steps) * 1e-3
        for k, (ax, level) in enumerate(zip(axes, LEVELS, strict=True)):
            for scheme, (_times, residuals) in runs.items():
                ax.semilogy(t, np.maximum(residuals[:, k], 1e-16), label=scheme)
            ax.set_title(f"level {k}: {level}")
            ax.set_xlabel("t [s]")
        axes[0].set_ylabel("residual ‖A q̇ − b‖")
        axes[-1].legend(loc="lower right")
        fig.tight_layout()
        fig.savefig(plot, dpi=90)
        print(f"wrote {plot}")
    return 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="control steps at 1 kHz")
    parser.add_argument("--plot", default=None, help="PNG of the residuals over time")
    args = parser.parse_args()
    raise SystemExit(main(args.steps, args.plot))
