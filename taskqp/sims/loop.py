"""The closed loop every scenario runs: what happens before a step, the solve, the record.

At each time of the run's :class:`~taskqp.sims.record.StepLog`, the run's events happen
in their order (a depth frame's planes reach the sub-tasks, the sub-tasks due are
released, the 4th sub-task starts), then the stack is solved, the step is recorded with
its wall time, and ``q`` is integrated from the commanded ``q̇`` over the log's period.
The arm's runs, with or without the sensor, and the whole-body runs share it; what a run
measures is computed from the recorded trajectory afterwards, outside the timed loop.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from ..robot import Robot
from ..schemes import prepare, solve
from ..stack import Stack
from .feedback import PlaneFeedback
from .perception import Percept
from .record import StepLog

Event = Callable[[int, float, Robot], None]
"""What happens before a control step's solve, called as ``event(step, t, robot)``."""

PROGRESS_PERIOD = 0.1
"""How often the loop reports its progress, in simulated time [s]."""


def control_loop(
    robot: Robot,
    stack: Stack,
    log: StepLog,
    scheme: str,
    solver: str | None = None,
    events: Sequence[Event] = (),
    progress: Callable[[float, float], None] | None = None,
) -> None:
    """Run ``stack`` on ``robot`` at every time of ``log``, the ``events`` before each step.

    Args:
        robot: The robot, at the loop's first configuration; left at its last.
        stack: The stack solved at each step.
        log: Where each step's configuration, command, wall time and unmet levels go; its
            times and period are the loop's.
        scheme: The scheme (:func:`taskqp.solve`); its kernels are readied before the first
            step, so that no step compiles one.
        solver: The QP back-end (the scheme's default if None).
        events: Called in order before each step's solve.
        progress: Called as ``progress(t, duration)`` every :data:`PROGRESS_PERIOD` of
            simulated time (at the first step at or past each multiple of it), ``duration``
            the log's (:attr:`StepLog.duration`).
    """
    prepare(scheme)
    reports = 0
    for i, t in enumerate(log.times.tolist()):
        for event in events:
            event(i, t, robot)
        start = time.perf_counter()
        result = solve(robot, stack, scheme=scheme, solver=solver)
        log.record(i, robot, result, time.perf_counter() - start)
        robot.update(robot.integrate(result.qdot, log.dt))
        if progress is not None and t >= reports * PROGRESS_PERIOD - 1e-12:
            progress(t, log.duration)
            reports += 1


class Frames:
    """The depth frames of a loop, an event: one every sensor period, its planes fed back.

    Args:
        take: Called as ``take(q, t)`` when a frame is due: the frame's planes, or None
            where none reaches the controller at this step (a worker's first frame, which
            arrives with the next).
        feedback: Where the planes go (:meth:`PlaneFeedback.apply`).
        rate: Frames per second [Hz].

    Attributes:
        frames: The frames taken so far.
    """

    def __init__(
        self,
        take: Callable[..., Percept | None],
        feedback: PlaneFeedback,
        rate: float,
    ):
        self.take = take
        self.feedback = feedback
        self.period = 1.0 / rate
        self.next_frame = 0.0
        self.frames = 0

    def __call__(self, step: int, t: float, robot: Robot) -> None:
        """At control step ``step``, time ``t`` [s]: take a frame if one is due."""
        if t < self.next_frame - 1e-12:
            return
        percept = self.take(robot.q, t)
        if percept is not None:
            self.feedback.apply(percept, step)
        self.frames += 1
        self.next_frame += self.period
