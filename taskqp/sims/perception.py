"""The sensor loop's perception: a depth frame, its planes, taken to the world.

Two pipelines run the same :class:`Perception`:

- ``"sequential"``: in the control loop, which waits for it; the planes of a frame reach
  the controller at the instant of capture (no latency, one process);
- ``"parallel"``: in a worker process, on the second core, while the controller runs; the
  planes of a frame reach the controller one sensor period after capture, as from a
  sensor driver that delivers each frame when the next one starts. The results are the
  same whatever the machine's timing: the controller always waits for exactly the
  previous frame.
"""

from __future__ import annotations

import multiprocessing
import signal
import time
import traceback
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from .._validation import check_integer
from ..exceptions import InvalidInput, TaskQPError
from ..geometry import ExtractionConfig, Plane, PlaneFit, extract_planes
from ..sensors import DepthSensor

PIPELINES = ("sequential", "parallel")


class Scene(Protocol):
    """A MuJoCo world whose robot a perception poses at each frame.

    :class:`~taskqp.sims.world.World` (the arm's body tree) and
    :class:`~taskqp.sims.posed_world.PosedWorld` (any robot, posed from Pinocchio).
    """

    def set_q(self, q: Any, time: float | None = None) -> None:
        """Pose the robot at ``q`` (and set the time) and update the kinematics."""


@dataclass
class Percept:
    """What one depth frame gave.

    Attributes:
        fits: The planes found, in the world frame (largest first).
        sensing: Wall time of the capture (ray casting) [s].
        extraction: Wall time of the plane extraction [s].
        time: Simulation time of the capture [s].
        points: ``(k, 3)`` points of the frame in the world frame [m], at most
            :attr:`Perception.keep_points` of them, evenly spread (None: none kept).
    """

    fits: list[PlaneFit]
    sensing: float
    extraction: float
    time: float = 0.0
    points: NDArray[np.float32] | None = None


class Perception:
    """Capture a frame at a configuration and extract its planes in the world.

    Args:
        world: The MuJoCo world (its robot is set to each frame's configuration).
        sensor: The depth sensor of that world.
        threshold: RANSAC inlier distance [m].
        min_inliers: Fewest points for a plane.
        rng: Random generator of the extraction.
        max_planes: How many planes to look for (the floor and box edges show too).
        search_points: The search's share of a frame (None: every point); see
            :func:`taskqp.geometry.extract_planes`.
        predict: Start each frame's search from the planes of the previous frame, taken
            to the sensor's new pose (the structure is static in the world): RANSAC then
            only looks for the planes they miss. False: every frame searched from scratch.
        keep_points: Each percept carries at most this many of its frame's points, in the
            world frame (:attr:`Percept.points`; 0: none), for a replay of the run.
    """

    def __init__(
        self,
        world: Scene,
        sensor: DepthSensor,
        threshold: float,
        min_inliers: int,
        rng: np.random.Generator,
        max_planes: int = 6,
        search_points: int | None = None,
        predict: bool = False,
        keep_points: int = 0,
    ):
        self.world = world
        self.sensor = sensor
        self.threshold = threshold
        self.min_inliers = min_inliers
        self.rng = rng
        self.max_planes = max_planes
        self.search_points = search_points
        self.predict = bool(predict)
        self.keep_points = check_integer("keep_points", keep_points, 0)
        self._previous: list[Plane] = []  # the last frame's planes, in the world

    def __call__(self, q: NDArray[np.float64], t: float) -> Percept:
        """The planes seen at configuration ``q`` and time ``t`` [s]."""
        t0 = time.perf_counter()
        self.world.set_q(q, float(t))
        frame = self.sensor.capture()
        t1 = time.perf_counter()
        T_ws = pin.SE3(frame.pose)
        fits = []
        if frame.points.shape[0] >= self.min_inliers:
            T_sw = T_ws.inverse()
            fits = extract_planes(
                frame.points,
                ExtractionConfig(
                    max_planes=self.max_planes,
                    threshold=self.threshold,
                    min_inliers=self.min_inliers,
                    search_points=self.search_points,
                ),
                rng=self.rng,
                hints=[p.transformed(T_sw) for p in self._previous] if self.predict else (),
            )
        world_fits = [f.transformed(T_ws) for f in fits]
        self._previous = [f.plane for f in world_fits]
        kept = None
        if self.keep_points:  # p_w = R p_s + t, at evenly spread indices
            count = frame.points.shape[0]
            some = frame.points[np.linspace(0, count - 1, min(count, self.keep_points), dtype=int)]
            kept = (some @ T_ws.rotation.T + T_ws.translation).astype(np.float32)
        return Percept(world_fits, t1 - t0, time.perf_counter() - t1, float(t), kept)

    def rehearse(self, q: NDArray[np.float64], t: float = 0.0, frames: int = 2) -> None:
        """Run ``frames`` frames at ``q`` and forget them, as a driver started before the loop.

        The first frames of a process pay for its first calls (lazy set-ups, and in a
        forked worker the copy of every memory page it writes: its first frame at
        160 × 120 took 41 ms instead of 10); a rehearsal pays for them before the control
        loop starts, which then does not stall at its first frame. The random streams and
        the previous planes are restored, also if a frame raises: the frames that follow
        are those of a cold start. The world is left at ``q`` and ``t`` (each frame sets
        its own).
        """
        generators = [self.rng.bit_generator, self.sensor.rng.bit_generator]
        states = [g.state for g in generators]
        previous = self._previous
        try:
            for _ in range(frames):  # the second from the first one's planes, as hints
                self(q, t)
        finally:
            for generator, state in zip(generators, states, strict=True):
                generator.state = state
            self._previous = previous


class ParallelPerception:
    """A :class:`Perception` in a worker process: submit a frame, collect it later.

    The worker is a fork of this process, so it starts with the world, the sensor and the
    random generators as they are (this process must not use them afterwards). Use as a
    context manager, or call :meth:`close`.

    Args:
        perception: What the worker runs for each frame.
        rehearse: If given, a configuration at which the worker first runs
            :meth:`Perception.rehearse`; the constructor returns once it is done.
        timeout: The longest wait for the rehearsal [s].

    Attributes:
        waiting: Wall time spent waiting for frames in :meth:`exchange` so far [s].

    Raises:
        InvalidInput: The platform cannot fork (the parallel pipeline needs Linux or
            another POSIX system with ``fork``).
        TaskQPError: The rehearsal failed (its traceback in the message), the worker
            died, or it was not ready within ``timeout``; the worker is stopped.
    """

    def __init__(
        self,
        perception: Perception,
        rehearse: NDArray[np.float64] | None = None,
        timeout: float = 60.0,
    ):
        if "fork" not in multiprocessing.get_all_start_methods():
            raise InvalidInput(
                "pipeline: 'parallel' needs the fork start method; use 'sequential' here"
            )
        context = multiprocessing.get_context("fork")
        self._conn, child = context.Pipe()
        self._process = context.Process(
            target=_serve, args=(perception, child, self._conn, rehearse), daemon=True
        )
        self._process.start()
        child.close()
        self._pending = 0
        self.waiting = 0.0
        if rehearse is not None:  # ready once rehearsed (or failed: the traceback)
            try:
                ready = self._receive(timeout, "was not ready")
                if ready != "ready":
                    raise TaskQPError(f"perception worker failed:\n{ready}")
            except BaseException:  # no object for the caller to close: stop it here
                self.close()
                raise

    def submit(self, q: NDArray[np.float64], t: float) -> None:
        """Ask for the frame at configuration ``q`` and time ``t``.

        Raises:
            TaskQPError: The worker has ended (its exit code in the message).
        """
        # raw bytes (q, then t), not a pickle: a send each sensor period, on the loop's time
        request = np.empty(np.size(q) + 1)
        request[:-1] = q
        request[-1] = t
        try:
            self._conn.send_bytes(request.tobytes())
        except OSError:  # the worker is gone: say how it ended, as collect would
            raise self._ended() from None
        self._pending += 1

    def collect(self, timeout: float = 60.0) -> Percept:
        """The oldest submitted frame's result (waits for it, at most ``timeout`` [s]).

        Raises:
            TaskQPError: The worker failed (its traceback in the message), died, or gave
                no answer within ``timeout``.
        """
        if self._pending == 0:
            raise InvalidInput("collect: no frame was submitted")
        message = self._receive(timeout)
        self._pending -= 1
        if isinstance(message, str):
            raise TaskQPError(f"perception worker failed:\n{message}")
        return message

    def exchange(self, q: NDArray[np.float64], t: float) -> Percept | None:
        """Ask for the frame at ``q`` and ``t``; the one asked for before, if any.

        The frame is asked for first, so that the worker takes it while the previous one
        is applied here: each frame reaches the controller one request late. The wait for
        it is added to :attr:`waiting` [s].
        """
        previous = self._pending > 0
        self.submit(q, t)
        if not previous:
            return None
        start = time.perf_counter()
        percept = self.collect()
        self.waiting += time.perf_counter() - start
        return percept

    def _receive(self, timeout: float, late: str = "gave no frame") -> Any:
        if not self._conn.poll(timeout):
            alive = "alive" if self._process.is_alive() else "dead"
            raise TaskQPError(f"perception worker {late} within {timeout} s ({alive})")
        try:
            return self._conn.recv()
        except EOFError:
            raise self._ended() from None

    def _ended(self) -> TaskQPError:
        """The error for a worker that has ended, with its exit code."""
        self._process.join(timeout=1.0)  # its end reaches the pipe before its exit code
        return TaskQPError(f"perception worker ended (exit code {self._process.exitcode})")

    def close(self) -> None:
        """Stop the worker (the frames still pending are dropped)."""
        if self._process.is_alive():
            try:
                self._conn.send_bytes(b"")  # the end
                # drain what it still sends, or a large frame would block it in send
                deadline = time.perf_counter() + 5.0
                while self._process.is_alive() and time.perf_counter() < deadline:
                    if self._conn.poll(0.05):
                        self._conn.recv()
            except (BrokenPipeError, EOFError, OSError):
                pass
            self._process.join(timeout=1.0)
            if self._process.is_alive():
                self._process.terminate()
                self._process.join()
        self._conn.close()

    def __enter__(self) -> ParallelPerception:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _serve(
    perception: Perception,
    conn: Connection,
    parent_end: Connection,
    rehearse: NDArray[np.float64] | None = None,
) -> None:
    """The worker's loop: one result (or a traceback) per request, until an empty one.

    The fork holds the parent's end of the pipe too; closing it here lets ``recv`` see the
    end of the file when the parent dies, however it dies, so the worker never outlives it.
    The worker's BLAS and OpenMP run on one thread: a large product (a 160 × 120 frame's
    plane fits) would otherwise take the loop's core too, and slow the control by 20 %.
    It ignores Ctrl-C, which the terminal sends the whole process group: the loop stops it
    (and says so) once it is interrupted itself.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent_end.close()
    with threadpool_limits(limits=1):
        if rehearse is not None:
            try:
                perception.rehearse(rehearse)
            except Exception:
                conn.send(traceback.format_exc())
                return
            conn.send("ready")
        _answer(perception, conn)


def _answer(perception: Perception, conn: Connection) -> None:
    """One result (or a traceback) per request, until an empty request or the pipe's end."""
    while True:
        try:
            request = conn.recv_bytes()
        except EOFError:
            return
        if not request:
            return
        values = np.frombuffer(request)  # q, then t
        try:
            conn.send(perception(values[:-1].copy(), float(values[-1])))
        except Exception:
            conn.send(traceback.format_exc())
