"""The perception pipelines: the parallel worker is deterministic, converges, fails loudly."""

from __future__ import annotations

import numpy as np
import pytest

import taskqp as tq
from taskqp.sims import SensingConfig, run_sensing
from taskqp.sims.perception import ParallelPerception, Percept

FAST = {"dt": 5e-3, "resolution": (40, 30), "duration": 6.0, "noise": "none"}


def test_parallel_pipeline_converges_and_is_deterministic() -> None:
    """Planes one frame late still converge within 0.5 mm, and the run is reproducible.

    The shelf holds still after wall 1 starts, and two runs give the same trajectory
    whatever the timing of the worker.
    """
    first = run_sensing(SensingConfig(pipeline="parallel", seed=2, **FAST))
    second = run_sensing(SensingConfig(pipeline="parallel", seed=2, **FAST))
    for name, err in first.final_errors().items():
        assert np.max(np.abs(err)) < 5e-4, (name, err)
    assert first.decoupling() < 1e-4
    np.testing.assert_array_equal(first.q, second.q)
    assert "waiting" in first.time_split and first.wall_time > 0.0


def test_parallel_planes_arrive_one_frame_late() -> None:
    """The parallel loop's trajectory is not the sequential one: the planes come 1/30 s later."""
    sequential = run_sensing(SensingConfig(seed=1, **{**FAST, "duration": 0.2}))
    parallel = run_sensing(SensingConfig(pipeline="parallel", seed=1, **{**FAST, "duration": 0.2}))
    assert sequential.frames == parallel.frames
    assert not np.allclose(sequential.q[-1], parallel.q[-1], atol=1e-9)


class _Failing:
    """A perception that fails, as a broken sensor would."""

    def __call__(self, q: np.ndarray, t: float) -> Percept:
        raise RuntimeError("the sensor is unplugged")


def test_a_failing_worker_raises_with_its_traceback() -> None:
    """An error in the worker comes back as a TaskQPError naming the cause."""
    with ParallelPerception(_Failing()) as worker:  # type: ignore[arg-type]
        worker.submit(np.zeros(7), 0.0)
        with pytest.raises(tq.TaskQPError, match="the sensor is unplugged"):
            worker.collect()
        with pytest.raises(tq.InvalidInput, match="no frame was submitted"):
            worker.collect()


def test_unknown_pipeline_is_named() -> None:
    """A pipeline other than sequential or parallel raises InvalidInput listing both."""
    with pytest.raises(tq.InvalidInput, match="sequential, parallel"):
        SensingConfig(pipeline="threads")


def test_search_points_below_three_are_named() -> None:
    """The extraction's search needs at least a triplet: fewer points are refused."""
    with pytest.raises(tq.InvalidInput, match="search_points: expected None or an integer ≥ 3"):
        SensingConfig(search_points=2)


def test_replayed_beliefs_equal_the_distances_at_each_step() -> None:
    """After the loop, each step's believed distance uses the plane held at that step."""
    from taskqp.sims.sensing import _beliefs

    robot = tq.robots.load("lwr4")
    rng = np.random.default_rng(0)
    points = [[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.02, 0.0]]
    planes = [tq.Plane(*rng.normal(size=3), rng.normal()) for _ in range(3)]
    task = tq.tasks.PlaneToPlane("part", points, planes[0], 0.01)
    q = np.array([robot.random_configuration(rng, margin=0.3) for _ in range(12)])
    held = {"shelf": [(0, planes[0]), (4, planes[1]), (9, planes[2])]}
    out = {"shelf": np.zeros((12, 3))}
    record = _beliefs({"shelf": task}, held, out)
    for i in range(12):  # as StepLog.replay drives it
        robot.update(q[i])
        record(i, robot)
    for i in range(12):
        task.set_plane(planes[0 if i < 4 else 1 if i < 9 else 2])
        robot.update(q[i])
        np.testing.assert_allclose(out["shelf"][i], task.distance(robot), atol=1e-15)


class _Large:
    """A perception whose frames are larger than a pipe's buffer."""

    def __call__(self, q: np.ndarray, t: float) -> Percept:
        return Percept([], 0.0, 0.0) if t < 0 else np.zeros(1_000_000)  # type: ignore[return-value]


def test_closing_with_a_large_frame_pending_is_prompt() -> None:
    """A frame left uncollected does not block the worker: close returns at once."""
    import time

    worker = ParallelPerception(_Large())  # type: ignore[arg-type]
    worker.submit(np.zeros(7), 0.0)
    worker.submit(np.zeros(7), 1.0)
    assert worker.collect().shape == (1_000_000,)  # type: ignore[attr-defined]
    start = time.perf_counter()
    worker.close()
    assert time.perf_counter() - start < 2.0
    assert not worker._process.is_alive() and worker._process.exitcode == 0


def test_no_plane_counts_as_lost_before_the_first_frame_arrives() -> None:
    """In parallel the first planes arrive one period late; no frame missed them before."""
    result = run_sensing(SensingConfig(duration=0.2, dt=0.005, pipeline="parallel"))
    for name, lost in result.lost.items():
        assert not lost.any(), name
