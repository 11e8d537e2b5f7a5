"""How each HQP back-end fares on random mixed stacks: failures, priority, agreement.

Random stacks of unit-norm rows (equalities, one- and two-sided inequalities) in 7
variables, under a ``|q̇| ≤ 2`` box at level 0, as the priority tests draw them. For each
back-end this prints:

- how many stacks had a level reported ``solver_failed``;
- the largest rise of a higher level's residual when 1–2 lower levels are added (strict
  priority says 0);
- the largest residual gap to DAQP's hierarchical mode (an independent algorithm).

Usage: ``python benchmarks/solver_agreement.py [--stacks N]``.
"""

from __future__ import annotations

import argparse

import numpy as np

import taskqp as tq
from taskqp.task import InequalityTask, Rows

NV = 7


class Fixed(InequalityTask):
    """Fixed rows ``lower ≤ A q̇ ≤ upper``."""

    def __init__(self, A: np.ndarray, lower: np.ndarray, upper: np.ndarray):
        super().__init__(name="rows")
        self.rows = Rows(A, lower, upper, np.ones(A.shape[0]))

    def linearize(self, robot: tq.Robot) -> Rows:
        """The fixed rows."""
        return self.rows


def random_levels(rng: np.random.Generator, count: int) -> list[Fixed]:
    out = []
    for _ in range(count):
        m = int(rng.integers(1, 5))
        A = rng.normal(size=(m, NV))
        A /= np.linalg.norm(A, axis=1, keepdims=True)
        centre = rng.normal(size=m)
        kind = rng.integers(0, 3, size=m)  # equality, lower bound, box
        half = rng.uniform(0.05, 1.0, size=m)
        lower = np.where(kind == 0, centre, centre - half)
        upper = np.where(kind == 0, centre, np.where(kind == 1, np.inf, centre + half))
        out.append(Fixed(A, lower, upper))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stacks", type=int, default=400)
    args = parser.parse_args()
    robot = tq.robots.load("lwr4")  # only its size matters here
    box = Fixed(np.eye(NV), -2.0 * np.ones(NV), 2.0 * np.ones(NV))
    solvers = tq.available_solvers("hqp")
    failed = dict.fromkeys(solvers, 0)
    rise = dict.fromkeys(solvers, 0.0)
    gap = dict.fromkeys(solvers, 0.0)
    for seed in range(args.stacks):
        rng = np.random.default_rng(seed)
        levels = [box, *random_levels(rng, int(rng.integers(2, 5)))]
        extra = random_levels(rng, int(rng.integers(1, 3)))
        base_stack = tq.Stack([[t] for t in levels])
        reference = tq.solve(robot, base_stack, solver=tq.schemes.NATIVE).residuals
        for solver in solvers:
            base = tq.solve(robot, base_stack, solver=solver)
            more = tq.solve(robot, tq.Stack([[t] for t in levels + extra]), solver=solver)
            if any(lv.status == "solver_failed" for lv in base.levels):
                failed[solver] += 1
                continue
            rise[solver] = max(
                rise[solver], float(np.max(more.residuals[: len(levels)] - base.residuals))
            )
            gap[solver] = max(gap[solver], float(np.max(np.abs(base.residuals - reference))))
    print(f"{args.stacks} random stacks, {NV} variables, a |q̇| ≤ 2 box on top")
    head = ("back-end", "failed", "max residual rise", "max gap to native")
    print(f"| {head[0]:<12} | {head[1]:>7} | {head[2]:>17} | {head[3]:>17} |")
    print(f"|{'-' * 14}|{'-' * 9}|{'-' * 19}|{'-' * 19}|")
    for solver in solvers:
        print(
            f"| {solver:<12} | {failed[solver]:>7} | {rise[solver]:>17.1e} | {gap[solver]:>17.1e} |"
        )


if __name__ == "__main__":
    main()
