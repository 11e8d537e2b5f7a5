"""The compiled kernels: each its numpy function, compiled when a stack needs it, not in a step."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from _helpers import SEEDS, RowsTask, random_q

import taskqp as tq
from taskqp import _compiled, _kernels
from taskqp.schemes.base import relative_gaps
from taskqp.sims import KinematicConfig, run_kinematic
from taskqp.tasks import gaze, point_to_plane

FACE = np.array([[0.02, 0.01, 0.1], [-0.03, 0.02, 0.12], [0.01, -0.04, 0.09]])


@pytest.mark.parametrize("seed", SEEDS[:5])
def test_the_compiled_task_rows_are_their_numpy_functions(lwr4: tq.Robot, seed: int) -> None:
    """Each task kernel gives its numpy function's rows (1–3 plane points, the gaze), to 1e-14."""
    rng = np.random.default_rng(seed)
    lwr4.update(random_q(lwr4, seed))
    T, J = lwr4.frame_state("sensor")
    normal = rng.normal(size=3)
    plane = np.append(normal / np.linalg.norm(normal), rng.uniform(-0.5, 0.5))
    for k in (1, 2, 3):
        points = rng.normal(scale=0.1, size=(k, 3))
        compiled = _kernels.point_plane_rows(plane, T, points, J)
        numpy_rows = point_to_plane.point_plane_rows(plane, T, points, J)
        for got, expected in zip(compiled, numpy_rows, strict=True):
            np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-15)
    target, axis = rng.normal(size=3), rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    e, A, r = _kernels.gaze_rows(target, T, axis, J)
    e0, A0, r0 = gaze.gaze_rows(target, T, axis, J)
    np.testing.assert_allclose(e, e0, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(A, A0, rtol=1e-12, atol=1e-14)
    assert r == pytest.approx(r0, rel=1e-14)
    at_origin = np.array(T[:3, 3])
    for rows in (_kernels.gaze_rows(at_origin, T, axis, J), gaze.gaze_rows(at_origin, T, axis, J)):
        assert rows[2] < 1e-9 and not rows[0].any() and not rows[1].any()


def test_the_tasks_run_the_same_on_their_numpy_rows(
    lwr4: tq.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With each seam set to the numpy function, the tasks' rows are the same."""
    lwr4.update(random_q(lwr4, 7))
    plane = tq.Plane(0.2, -0.1, 1.0, -0.3)
    tasks = [
        tq.tasks.PlaneToPlane("sensor", FACE, plane, target=0.01),
        tq.tasks.Gaze("sensor", [0.6, 0.3, 0.2]),
    ]
    compiled = [task.linearize(lwr4) for task in tasks]
    monkeypatch.setattr(point_to_plane, "ROWS", point_to_plane.point_plane_rows)
    monkeypatch.setattr(gaze, "ROWS", gaze.gaze_rows)
    lwr4.update(lwr4.q)  # a new state: the tasks compute their rows anew, through the seam
    for task, rows in zip(tasks, compiled, strict=True):
        plain_rows = task.linearize(lwr4)
        assert plain_rows.A is not rows.A
        np.testing.assert_allclose(plain_rows.A, rows.A, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(plain_rows.lower, rows.lower, rtol=1e-12, atol=1e-15)


def test_the_seam_is_what_the_tasks_call(lwr4: tq.Robot, monkeypatch: pytest.MonkeyPatch) -> None:
    """Rows set through ``ROWS`` reach the task's error and Jacobian at the next update."""
    task = tq.tasks.PlaneToPlane("sensor", FACE, tq.Plane(0.2, -0.1, 1.0, -0.3), target=0.01)
    marked = (np.full(3, 7.0), np.full((3, 7), 9.0))
    monkeypatch.setattr(point_to_plane, "ROWS", lambda *args: marked)
    lwr4.update(lwr4.home)
    np.testing.assert_array_equal(task.jacobian(lwr4), marked[1])
    np.testing.assert_array_equal(task.error(lwr4), marked[0] - 0.01)


KERNELS = ("point_plane_rows", "gaze_rows", "daqp_rows", "worst_violations", "projector_solve")


def _run(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    """``code`` in a fresh interpreter, with ``env`` added to the environment."""
    return subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, **env},
        capture_output=True,
        text=True,
        check=False,
    )


def test_import_compiles_nothing_and_a_stack_readies_the_kernels_it_uses() -> None:
    """``import taskqp`` imports no numba; a task and a stack ready only the kernels they use.

    A point-to-plane task readies its rows' kernel, and a stack the kernels of the default
    scheme's step (DAQP's rows, the feasibility check); the gaze and projector kernels stay
    uncompiled, and the first control step compiles nothing; ``tq.schemes.prepare`` readies
    the projector's kernel, and the projector's first solve then compiles nothing either. A
    task constructed with its seam set to the numpy function readies nothing.
    """
    code = f"""
import json, sys
import taskqp as tq
from taskqp.tasks import point_to_plane
assert "numba" not in sys.modules and "taskqp._kernels" not in sys.modules
seam = point_to_plane.ROWS
point_to_plane.ROWS = point_to_plane.point_plane_rows
plane = tq.Plane(0, 0, 1, -0.2)
tq.tasks.PointToPlane("sensor", [0.0, 0.0, 0.1], plane)
assert "numba" not in sys.modules
point_to_plane.ROWS = seam
robot = tq.robots.load("lwr4")
stack = tq.Stack([[tq.tasks.PointToPlane("sensor", [0.0, 0.0, 0.1], plane)]])
from taskqp import _kernels
def signatures():
    return {{name: len(getattr(_kernels, name).signatures) for name in {KERNELS!r}}}
built = signatures()
assert not tq.solve(robot, stack).infeasible_levels
stepped = signatures()
tq.schemes.prepare("projector")
prepared = signatures()
tq.solve(robot, stack, scheme="projector")
print(json.dumps([built, stepped, prepared, signatures()]))
"""
    out = _run(code)
    assert out.returncode == 0, out.stderr
    built, stepped, prepared, projector = json.loads(out.stdout)
    assert built == {
        "point_plane_rows": 1,
        "gaze_rows": 0,
        "daqp_rows": 1,
        "worst_violations": 1,
        "projector_solve": 0,
    }
    assert stepped == built
    assert prepared == {**built, "projector_solve": 1}
    assert projector == prepared


def test_the_handles_ready_their_kernels_once() -> None:
    """A handle readies its kernel once and calls it; :func:`ready` leaves other functions be."""
    handle = _compiled.Kernel("worst_violations")
    assert not handle.is_ready and repr(handle) == "Kernel('worst_violations', ready=False)"
    _compiled.ready(handle, point_to_plane.point_plane_rows)
    assert handle.is_ready and handle.ready() is _kernels.worst_violations
    A, lower, upper = np.eye(2), np.zeros(2), np.ones(2)
    sizes = np.array([1, 1], np.intp)
    np.testing.assert_array_equal(
        handle(A, lower, upper, np.full(2, 2.0), sizes),
        _kernels.worst_violations(A, lower, upper, np.full(2, 2.0), sizes),
    )
    called = _compiled.Kernel("gaze_rows")
    T, J = np.eye(4), np.zeros((6, 7))
    T.setflags(write=False)
    J.setflags(write=False)
    e, _A, r = called(np.array([0.0, 0.0, 2.0]), T, np.array([0.0, 0.0, 1.0]), J)
    assert called.is_ready and r == 2.0 and not e.any()  # a call readies it first


def test_no_control_step_compiles() -> None:
    """The stacks' tasks and the stacks ready their kernels; their loops add no compiled variant.

    The projector's kernel is readied by the first projector solve.
    """
    lwr4 = tq.robots.load("lwr4")
    plane = tq.Plane(0.2, -0.1, 1.0, -0.3)
    stack = tq.Stack(
        [
            [tq.tasks.Gaze("sensor", [0.6, 0.3, 0.2])],
            [tq.tasks.PlaneToPlane("sensor", FACE, plane, target=0.01)],
        ]
    )
    _compiled.projector_solve.ready()
    kernels = [getattr(_kernels, name) for name in KERNELS]
    before = [len(k.signatures) for k in kernels]
    assert before == [1] * len(kernels)
    run_kinematic(KinematicConfig(duration=0.05))
    run_kinematic(KinematicConfig(duration=0.05, scheme="projector"))
    for scheme in ("hqp", "projector"):
        assert not tq.solve(lwr4, stack, scheme=scheme).infeasible_levels
    # weighted: one compromise between the levels, which the check of its step finds unmet
    assert tq.solve(lwr4, stack, scheme="weighted").infeasible_levels == [0, 1]
    assert [len(k.signatures) for k in kernels] == before


def _special_rows(seed: int) -> tuple[np.ndarray, ...]:
    """Random rows with every case the kernels sort: ±inf, NaN and equal bounds, zero rows."""
    rng = np.random.default_rng(seed)
    m, nv = 12, 4
    A = rng.normal(size=(m, nv))
    A[rng.random(m) < 0.2] = 0.0  # zero norm
    lower = rng.normal(size=m)
    upper = lower + rng.uniform(0.0, 1.0, m)
    pick = rng.integers(0, 6, m)
    lower[pick == 0] = -np.inf
    upper[pick == 1] = np.inf
    lower[pick == 2], upper[pick == 2] = -np.inf, np.inf  # no bound
    lower[pick == 3] = np.nan
    upper[pick == 4] = lower[pick == 4]  # equality
    weight = np.where(rng.random(m) < 0.2, 0.0, 1.0)
    sizes = np.array([3, 0, 5, 4], np.intp)
    return A, lower, upper, weight, sizes


@pytest.mark.parametrize("seed", SEEDS)
def test_daqp_rows_are_numpys_selection_and_bounds(seed: int) -> None:
    """Kept rows, ±1e30 clamps, equality senses and break points, as numpy computes them."""
    A, lower, upper, weight, sizes = _special_rows(seed)
    kept, bu, bl, sense, breaks = _kernels.daqp_rows(A, lower, upper, weight, sizes)
    keep = (np.isfinite(lower) | np.isfinite(upper)) & (weight > 0) & (np.sum(A**2, 1) > 1e-24)
    np.testing.assert_array_equal(kept, A[keep])
    with np.errstate(invalid="ignore"):
        np.testing.assert_array_equal(bu, np.minimum(upper[keep], 1e30))
        np.testing.assert_array_equal(bl, np.maximum(lower[keep], -1e30))  # NaN stays NaN
        np.testing.assert_array_equal(sense, np.where(bl == bu, 5, 0))
    ends = np.cumsum([keep[s - n : s].sum() for n, s in zip(sizes, np.cumsum(sizes), strict=True)])
    np.testing.assert_array_equal(breaks, np.unique(ends[ends > 0]))
    assert breaks.dtype == np.intc and sense.dtype == np.intc


@pytest.mark.parametrize("seed", SEEDS)
def test_worst_violations_are_numpys(seed: int) -> None:
    """Per level, the largest relative gap out of the bounds (``relative_gaps``, numpy).

    NaN if a row gives NaN; −inf if the level is empty.
    """
    A, lower, upper, _weight, sizes = _special_rows(seed)
    qdot = np.random.default_rng(seed).normal(size=A.shape[1])
    worst = _kernels.worst_violations(A, lower, upper, qdot, sizes)
    with np.errstate(invalid="ignore"):
        gaps = relative_gaps(A, lower, upper, qdot)
    starts = np.cumsum(sizes) - sizes
    expected = [
        np.max(gaps[s : s + n]) if n else -np.inf for s, n in zip(starts, sizes, strict=True)
    ]
    np.testing.assert_allclose(worst, expected, rtol=1e-12, atol=1e-15)  # NaN where NaN


def test_the_kernels_compile_where_no_cache_can_be_written() -> None:
    """A read-only install without a writable cache directory still imports and computes.

    numba finds no place for its cache there; ``NUMBA_CACHE_LOCATOR_CLASSES`` set to a
    locator that never applies (IPython's, outside IPython) stands for that case.
    """
    code = (
        "import numpy as np, taskqp as tq\n"
        "from taskqp import _kernels\n"
        "assert type(_kernels.daqp_rows._cache).__name__ == 'NullCache'\n"
        "robot = tq.robots.load('lwr4')\n"
        "task = tq.tasks.PointToPlane('sensor', [0.0, 0.0, 0.1], tq.Plane(0, 0, 1, -0.2))\n"
        "print(repr(float(tq.solve(robot, tq.Stack([[task]])).qdot[0])))\n"
    )
    out = _run(code, NUMBA_CACHE_LOCATOR_CLASSES="IPythonCacheLocator")
    assert out.returncode == 0, out.stderr
    robot = tq.robots.load("lwr4")
    task = tq.tasks.PointToPlane("sensor", [0.0, 0.0, 0.1], tq.Plane(0, 0, 1, -0.2))
    assert float(out.stdout) == float(tq.solve(robot, tq.Stack([[task]])).qdot[0])


def _signatures() -> list[int]:
    """How many variants each kernel that the tasks and the HQP call is compiled for."""
    names = ("point_plane_rows", "gaze_rows", "daqp_rows", "worst_violations")
    _compiled.ready(*(getattr(_compiled, name) for name in names))
    return [len(getattr(_kernels, name).signatures) for name in names]


def test_other_array_kinds_are_converted_not_compiled_for(lwr4: tq.Robot) -> None:
    """Fortran-ordered points, a target given as ints, float32 or strided custom rows.

    Each is converted where it enters, so the one compiled variant serves it, with the
    same rows.
    """
    before = _signatures()
    lwr4.update(random_q(lwr4, 6))
    plane = tq.Plane(0.2, -0.1, 1.0, -0.3)
    task = tq.tasks.PlaneToPlane("sensor", np.asfortranarray(FACE), plane, target=0.01)
    assert task.points.flags.c_contiguous
    reference = tq.tasks.PlaneToPlane("sensor", FACE, plane, target=0.01)
    np.testing.assert_array_equal(task.linearize(lwr4).A, reference.linearize(lwr4).A)
    gaze = tq.tasks.Gaze("sensor", [0.6, 0.3, 0.2])
    gaze.target = [1, 0, 0]  # ints, by attribute
    gaze.axis = (0, 0, 2)
    assert gaze.target.dtype == np.float64 and gaze.axis.tolist() == [0.0, 0.0, 1.0]
    gaze.linearize(lwr4)
    A = np.random.default_rng(0).normal(size=(3, 7)).astype(np.float32)

    class Odd(tq.tasks.InequalityTask):
        """Rows A q̇ = 0 as float32, Fortran-ordered, with strided bounds."""

        def error(self, robot: tq.Robot) -> np.ndarray:
            return np.zeros(3)

        def jacobian(self, robot: tq.Robot) -> np.ndarray:
            return A.astype(float)

        def linearize(self, robot: tq.Robot) -> tq.tasks.Rows:
            bounds = np.zeros(6, np.float32)[::2]
            return tq.tasks.Rows(np.asfortranarray(A), bounds, bounds, np.ones(3, np.float32))

    odd = Odd(1.0, 1.0)
    same = RowsTask(A.astype(float), np.zeros(3), np.zeros(3))
    for solver in ("daqp_native", "daqp"):
        for levels in ([[odd]], [[odd], [same]]):
            assert tq.solve(lwr4, tq.Stack(levels), solver=solver).infeasible_levels == []
        np.testing.assert_allclose(
            tq.solve(lwr4, tq.Stack([[odd]]), solver=solver).qdot,
            tq.solve(lwr4, tq.Stack([[same]]), solver=solver).qdot,
            atol=1e-12,
        )
    assert _signatures() == before


def test_prepare_names_the_schemes_it_knows() -> None:
    with pytest.raises(tq.UnknownScheme, match="expected one of hqp, projector, weighted"):
        tq.schemes.prepare("pseudoinverse")
