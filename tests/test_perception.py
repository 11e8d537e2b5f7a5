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
