"""The closed loop every scenario runs: its events, its record, its frames, its progress."""

from __future__ import annotations

import numpy as np
import pytest

import taskqp as tq
from taskqp.sims.loop import PROGRESS_PERIOD, Frames, control_loop
from taskqp.sims.perception import ParallelPerception, Percept
from taskqp.sims.record import StepLog


def _posture_run(robot: tq.Robot, steps: int, dt: float) -> tuple[tq.Stack, StepLog]:
    target = robot.home + 0.2
    stack = tq.Stack([[tq.tasks.VelocityLimits(robot)], [tq.tasks.Posture(robot, target)]])
    return stack, StepLog(steps, dt, robot, {})


@pytest.mark.parametrize("scheme", ["hqp", "projector", "weighted"])
def test_each_step_runs_its_events_in_order_then_records_and_integrates(
    lwr4: tq.Robot, scheme: str
) -> None:
    """The events see step ``i``'s time and ``q``; the log holds the solve's ``q̇``, integrated."""
    lwr4.update(lwr4.home)
    stack, log = _posture_run(lwr4, 30, 0.01)
    seen: list[tuple[str, int, float, np.ndarray]] = []
    events = [
        lambda i, t, robot: seen.append(("first", i, t, robot.q)),
        lambda i, t, robot: seen.append(("second", i, t, robot.q)),
    ]
    control_loop(lwr4, stack, log, scheme, events=events)
    assert [name for name, *_ in seen] == ["first", "second"] * 30
    assert [i for _, i, _, _ in seen[::2]] == list(range(30))
    np.testing.assert_array_equal([t for _, _, t, _ in seen[::2]], log.times)
    for (_, i, _, q), (_, j, _, q2) in zip(seen[::2], seen[1::2], strict=True):
        assert i == j
        np.testing.assert_array_equal(q, log.q[i])
        np.testing.assert_array_equal(q2, log.q[i])
    for i in range(29):  # each step integrates its command over the log's period
        np.testing.assert_allclose(log.q[i + 1], log.q[i] + 0.01 * log.qdot[i], atol=1e-15)
    np.testing.assert_allclose(lwr4.q, log.q[-1] + 0.01 * log.qdot[-1], atol=1e-15)
    assert np.all(log.step_times > 0.0)
    assert 0 not in log.infeasible
    # the posture closes in on its target
    assert np.linalg.norm(log.q[-1] - (lwr4.home + 0.2)) < np.linalg.norm(
        log.q[0] - lwr4.home - 0.2
    )


def test_an_event_changes_the_step_it_precedes(lwr4: tq.Robot) -> None:
    """A task an event switches off at step 10 gives no motion from that step on."""
    lwr4.update(lwr4.home)
    stack, log = _posture_run(lwr4, 20, 0.01)
    posture = stack.levels[1][0]

    def switch_off(i: int, t: float, robot: tq.Robot) -> None:
        if i == 10:
            stack.disable(posture)

    control_loop(lwr4, stack, log, "hqp", events=[switch_off])
    assert np.abs(log.qdot[:10]).max() > 0.01
    np.testing.assert_array_equal(log.qdot[10:], 0.0)


def test_progress_is_reported_every_period_of_simulated_time(lwr4: tq.Robot) -> None:
    """From t = 0, every :data:`PROGRESS_PERIOD`, against the log's last time."""
    lwr4.update(lwr4.home)
    stack, log = _posture_run(lwr4, 501, 1e-3)
    calls: list[tuple[float, float]] = []
    control_loop(lwr4, stack, log, "hqp", progress=lambda t, d: calls.append((t, d)))
    assert len(calls) == round(0.5 / PROGRESS_PERIOD) + 1
    # each at the step of its time: 0, 0.1, 0.2… s (at 1 ms steps, each a step's time)
    reported = np.array([t for t, _ in calls])
    np.testing.assert_allclose(reported, np.arange(len(calls)) * PROGRESS_PERIOD, atol=1e-12)
    assert all(d == pytest.approx(0.5) for _, d in calls)


class _Feedback:
    """Records what reaches it: the percept and the step (a stand-in for the planes' sink)."""

    def __init__(self) -> None:
        self.applied: list[tuple[float, int]] = []

    def apply(self, percept: Percept, step: int) -> None:
        self.applied.append((percept.time, step))


def _percept(t: float) -> Percept:
    return Percept(time=t, fits=[], sensing=0.0, extraction=0.0)


def test_frames_come_every_sensor_period_and_a_late_one_at_the_next(lwr4: tq.Robot) -> None:
    """At 30 Hz over 1 s of 1 ms steps: 31 frames, each at the first step past its time.

    A take that gives its frame one request late (a worker's) applies the frame taken at
    capture ``k`` at capture ``k + 1``, and nothing at the first.
    """
    times = np.arange(1001) * 1e-3
    sink = _Feedback()
    frames = Frames(lambda q, t: _percept(t), sink, 30.0)  # type: ignore[arg-type]
    for i, t in enumerate(times.tolist()):
        frames(i, t, lwr4)
    steps = [step for _, step in sink.applied]
    assert frames.frames == 31 == len(steps)
    expected = [int(np.ceil(k / 30.0 / 1e-3 - 1e-9)) for k in range(31)]
    assert steps == expected
    np.testing.assert_allclose([t for t, _ in sink.applied], times[expected])

    pending: list[float] = []

    def late(q: np.ndarray, t: float) -> Percept | None:
        pending.append(t)
        return _percept(pending[-2]) if len(pending) > 1 else None

    sink = _Feedback()
    frames = Frames(late, sink, 30.0)  # type: ignore[arg-type]
    for i, t in enumerate(times.tolist()):
        frames(i, t, lwr4)
    assert frames.frames == 31 and len(sink.applied) == 30
    assert [step for _, step in sink.applied] == expected[1:]
    np.testing.assert_allclose([t for t, _ in sink.applied], times[expected[:-1]])


class _Stamp:
    """A perception that gives, for the frame at ``(q, t)``, a percept stamped ``t + q[0]``."""

    def __call__(self, q: np.ndarray, t: float) -> Percept:
        return _percept(t + float(q[0]))


def test_a_worker_exchange_gives_the_frame_asked_for_one_request_before() -> None:
    """``exchange``: None at the first request, then each time the previous request's frame.

    The frames arrive in order, each the one asked for at the request before (its ``q``
    and ``t``); the waits for them add up in ``waiting``.
    """
    with ParallelPerception(_Stamp()) as worker:  # type: ignore[arg-type]
        got = [worker.exchange(np.array([10.0 * k]), 0.5 * k) for k in range(4)]
        assert got[0] is None
        stamps = [percept.time for percept in got[1:] if percept is not None]
        assert stamps == [0.0, 10.5, 21.0]  # requests 0, 1, 2: t + q[0]
        assert worker.waiting > 0.0
