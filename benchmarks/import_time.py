"""Time ``import taskqp`` and a stack's first control steps in fresh processes, side by side.

Each figure is the median over ``N`` fresh Python processes (numba's cache filled first, as
after a first run):

- ``import numba`` alone;
- ``import taskqp`` (it imports no numba and compiles nothing);
- ``import taskqp`` then every kernel made ready: the work that importing taskqp did before
  it left each kernel to the tasks and stacks that use it;
- in one process, the paper stack on the LWR4+ (``taskqp.sims.kinematic.paper_stack``:
  joint and velocity limits, collision avoidance, the shelf and the two walls, with the
  speed on A3 of ``benchmarks/step_time.py``): building it (its tasks and stacks, which
  make their kernels ready), then the first, the second and the median of the next 50
  control steps (``robot.update``, ``tq.solve``, ``infeasible_levels``), all at the
  approach pose of the paper's runs (``taskqp.sims.scenario.approach``, computed once in
  a process of its own).

``--path DIR`` (repeatable) times the taskqp checkout at ``DIR`` too (an older version,
say), put first on the children's ``PYTHONPATH``: each round runs every measurement for
each checkout in turn, so that the machine's drift falls on each alike, and the table has
a column per checkout. A measurement a checkout cannot run reads ``n/a``.

Usage: ``python benchmarks/import_time.py [--processes N] [--path DIR ...]``. Prints the
medians [s, ms or µs] over the processes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np

IMPORT = """
import time
start = time.perf_counter()
import {module}
print(time.perf_counter() - start)
"""

EVERY_KERNEL = """
import time
start = time.perf_counter()
import taskqp
from taskqp import _compiled
for name in ("point_plane_rows", "gaze_rows", "daqp_rows", "worst_violations",
             "projector_solve"):
    getattr(_compiled, name).ready()
print(time.perf_counter() - start)
"""

APPROACH = """
import json
import taskqp as tq
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import approach
robot = tq.robots.load("lwr4")
approach(robot, make_corner(0.10, 10.0, 0), standoff=0.13)
print(json.dumps(robot.q.tolist()))
"""

STEPS = """
import json, time
import numpy as np
import taskqp as tq
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import KinematicConfig, paper_stack
robot = tq.robots.load("lwr4")
corner = make_corner(0.10, 10.0, 0)
q = np.array({q})
start = time.perf_counter()
stack, _subtasks, _ = paper_stack(robot, corner, KinematicConfig())
stack = tq.Stack([*stack.levels, [tq.tasks.JointVelocity(robot, "A3", 0.3)]])
build = time.perf_counter() - start
steps = []
for _ in range(52):
    start = time.perf_counter()
    robot.update(q)
    result = tq.solve(robot, stack)
    result.infeasible_levels
    steps.append(time.perf_counter() - start)
print(json.dumps([build, *steps]))
"""

STEP_ROWS = (  # name, the steps' columns, scale, unit
    ("paper stack: build (tasks, stacks)", slice(0, 1), 1e3, "ms"),
    ("paper stack: first step", slice(1, 2), 1e3, "ms"),
    ("paper stack: second step", slice(2, 3), 1e6, "µs"),
    ("paper stack: steps 3–52, median", slice(3, None), 1e6, "µs"),
)


def child(code: str, path: str | None) -> str | None:
    """The stdout of ``code`` run in a fresh interpreter; None if it failed."""
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = os.pathsep.join(filter(None, (path, env.get("PYTHONPATH"))))
    # run from this folder: ``-c`` puts the working directory first on the path, before
    # PYTHONPATH, and a checkout's root would shadow ``--path``
    here = os.path.dirname(os.path.abspath(__file__))
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        cwd=here,
        capture_output=True,
        text=True,
        check=False,
    )
    return out.stdout if out.returncode == 0 else None


def cell(samples: list[float] | None, scale: float, unit: str) -> str:
    """The median of ``samples`` [s] in ``unit``; ``n/a`` where a run failed (None)."""
    if samples is None:
        return "n/a"
    digits = 3 if unit == "s" else 1
    return f"{np.median(samples) * scale:.{digits}f} {unit}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--processes", type=int, default=5, help="fresh processes per figure")
    parser.add_argument("--path", action="append", default=[], help="a taskqp checkout to time too")
    args = parser.parse_args()
    paths: list[str | None] = [None, *args.path]
    codes = {
        "import numba": IMPORT.format(module="numba"),
        "import taskqp": IMPORT.format(module="taskqp"),
        "import taskqp + every kernel ready": EVERY_KERNEL,
    }
    steps_code: dict[str | None, str] = {}
    for path in paths:
        # untimed: every kernel made ready, which fills numba's cache if it is stale (a
        # checkout without taskqp._compiled made them all ready at import), and the
        # paper's approach pose
        child(EVERY_KERNEL, path)
        approached = child(APPROACH, path)
        if approached is None:
            raise SystemExit(f"import_time.py: taskqp at {path} cannot run the approach")
        steps_code[path] = STEPS.format(q=approached.strip())
    # per checkout, the samples of each measurement (None once a run failed), and the steps'
    samples: dict[str | None, dict[str, list[float] | None]] = {
        path: {name: [] for name in codes} for path in paths
    }
    steps: dict[str | None, list[list[float]] | None] = {path: [] for path in paths}
    for _ in range(args.processes):
        for path in paths:
            for name, code in codes.items():
                out = child(code, path)
                kept = samples[path][name]
                if kept is not None:
                    samples[path][name] = None if out is None else [*kept, float(out)]
            out = child(steps_code[path], path)
            runs = steps[path]
            if runs is not None:
                steps[path] = None if out is None else [*runs, json.loads(out)]
    names = ["installed" if path is None else path for path in paths]
    print(f"medians over {args.processes} fresh processes, python {sys.version.split()[0]}")
    print("| measurement".ljust(42) + "".join(f"| {name:>14} " for name in names) + "|")
    print("|" + "-" * 41 + "".join("|" + "-" * 16 for _ in names) + "|")
    for name in codes:
        cells = [cell(samples[path][name], 1.0, "s") for path in paths]
        print(f"| {name:<39} " + "".join(f"| {c:>14} " for c in cells) + "|")
    for name, columns, scale, unit in STEP_ROWS:
        cells = []
        for path in paths:
            runs = steps[path]
            values = None if runs is None else np.array(runs)[:, columns].ravel().tolist()
            cells.append(cell(values, scale, unit))
        print(f"| {name:<39} " + "".join(f"| {c:>14} " for c in cells) + "|")


if __name__ == "__main__":
    main()
