"""The perception pipelines: the parallel worker is deterministic, converges, fails loudly."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import taskqp as tq
from taskqp.geometry import PlaneTracker
from taskqp.sensors import DepthSensor, Intrinsics, Noise
from taskqp.sims import SensingConfig, run_sensing
from taskqp.sims.corner import make_corner
from taskqp.sims.perception import ParallelPerception, Percept, Perception
from taskqp.sims.scenario import approach
from taskqp.sims.world import World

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
    # at this 5 ms control period the shelf's drift after wall 1 starts is the integration's
    # (0.24 mm sequentially at seed 0, wall 2 held while wall 1 moves the part; 0.05 mm at
    # 1 kHz, tests/test_scenarios.py): the planes one frame late add none beyond it
    assert first.decoupling() < 3e-4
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
    from taskqp.sims.feedback import replay_beliefs

    robot = tq.robots.load("lwr4")
    rng = np.random.default_rng(0)
    points = [[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.02, 0.0]]
    planes = [tq.Plane(*rng.normal(size=3), rng.normal()) for _ in range(3)]
    task = tq.tasks.PlaneToPlane("part", points, planes[0], 0.01)
    q = np.array([robot.random_configuration(rng, margin=0.3) for _ in range(12)])
    held = {"shelf": [(0, planes[0]), (4, planes[1]), (9, planes[2])]}
    out = {"shelf": np.zeros((12, 3))}
    record = replay_beliefs({"shelf": task}, held, out)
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


class _Threads:
    """A perception that reports the worker's thread pools (BLAS, OpenMP)."""

    def __call__(self, q: np.ndarray, t: float) -> Percept:
        import threadpoolctl

        return threadpoolctl.threadpool_info()  # type: ignore[return-value]


def test_the_worker_computes_on_one_thread() -> None:
    """The worker's BLAS and OpenMP pools hold one thread: it leaves the loop its core."""
    with ParallelPerception(_Threads()) as worker:  # type: ignore[arg-type]
        worker.submit(np.zeros(7), 0.0)
        pools: list[dict] = worker.collect()  # type: ignore[assignment]
    assert any(pool["user_api"] == "blas" for pool in pools)  # numpy's BLAS is there
    assert all(pool["num_threads"] == 1 for pool in pools), pools


def test_closing_with_a_large_frame_pending_is_prompt() -> None:
    """A frame left uncollected does not block the worker: close returns at once."""
    import time

    worker = ParallelPerception(_Large())  # type: ignore[arg-type]
    worker.submit(np.zeros(7), 0.0)
    worker.submit(np.zeros(7), 1.0)
    assert worker.collect().shape == (1_000_000,)
    start = time.perf_counter()
    worker.close()
    assert time.perf_counter() - start < 2.0
    assert not worker._process.is_alive() and worker._process.exitcode == 0


def test_no_plane_counts_as_lost_before_the_first_frame_arrives() -> None:
    """In parallel the first planes arrive one period late; no frame missed them before."""
    result = run_sensing(SensingConfig(duration=0.2, dt=0.005, pipeline="parallel"))
    for name, lost in result.lost.items():
        assert not lost.any(), name


def _perception(predict: bool, noise: str = "kinect") -> tuple[tq.Robot, Perception, dict]:
    """The demo's perception at its approach pose (80×60), and the corner's true planes."""
    robot = tq.robots.load("lwr4")
    corner = make_corner(0.1, 10.0, 0)
    approach(robot, corner, standoff=0.13)
    world = World(robot.description, corner)
    sensor = DepthSensor(
        world.model, world.data, intrinsics=Intrinsics.from_fov(80, 60, 87), noise=Noise(noise)
    )
    rng = np.random.default_rng(1)
    perception = Perception(world, sensor, 0.006, 40, rng, predict=predict)
    return robot, perception, corner.planes("true")


def test_predicted_planes_are_as_accurate_as_a_search_from_scratch(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Each frame's planes from the previous frame's: no less accurate than a full search.

    Along a motion of the sensor, with Kinect noise (the same draws for both), the corner's
    planes are seen in every frame; their errors at the true corner (normal angle, distance
    of the corner to the plane) are at most 1° and 3.5 mm per frame, and on average no
    larger than the full search's; and the predicting perception runs RANSAC less than
    half as often (only for what the predictions leave).
    """
    import taskqp.geometry.extraction as fitting

    calls = {True: 0, False: 0}
    mode = [True]
    ransac = fitting._ransac

    def counted(*args, **kwargs):  # type: ignore[no-untyped-def]
        calls[mode[0]] += 1
        return ransac(*args, **kwargs)

    monkeypatch.setattr(fitting, "_ransac", counted)
    robot, predicting, truth = _perception(predict=True)
    _, searching, _ = _perception(predict=False)
    corner = make_corner(0.1, 10.0, 0).true.translation
    q0 = robot.q
    errors: dict[bool, list[float]] = {True: [], False: []}
    for k in range(12):
        q = q0 + 0.004 * k
        for predict, perception in ((True, predicting), (False, searching)):
            mode[0] = predict
            tracked = PlaneTracker(truth).update(perception(q, k / 30.0).fits)
            for name, true_plane in truth.items():
                assert not tracked[name].lost, (k, name, predict)
                plane = tracked[name].plane
                cosine = min(1.0, float(plane.normal @ true_plane.normal))
                gap = abs(float(plane.signed_distance(corner)[0]))
                assert np.degrees(np.arccos(cosine)) < 1.0 and gap < 3.5e-3, (k, name)
                errors[predict].append(gap)
    assert np.mean(errors[True]) <= np.mean(errors[False])
    assert 0 < 2 * calls[True] < calls[False], calls


def test_a_wrong_prediction_is_dropped() -> None:
    """A previous plane out of view, or tilted across a real one, adds no plane.

    The frame gives the planes of a search from scratch (to 1e-9), whatever was predicted.
    """
    robot, perception, _ = _perception(predict=True, noise="none")
    truth = perception(robot.q, 0.0).fits
    ghost = tq.Plane(0.0, 0.0, 1.0, 5.0)  # z = −5 m: far below everything
    shelf = truth[0].plane  # the largest: tilted by 3° about an axis in it, through its point
    axis = np.cross(shelf.normal, [1.0, 0.0, 0.0])
    turn = pin.exp3(np.radians(3.0) * axis / np.linalg.norm(axis))
    point = shelf.project(robot.frame_placement("sensor").translation)[0]
    tilted = tq.Plane.from_point_normal(point, turn @ shelf.normal)
    perception._previous = [ghost, tilted, *perception._previous]
    fits = perception(robot.q, 1 / 30).fits
    assert len(fits) == len(truth)
    for a, b in zip(fits, truth, strict=True):
        assert float(a.plane.normal @ b.plane.normal) > 1 - 1e-9
        assert abs(a.plane.offset - b.plane.offset) < 1e-9


def test_a_rehearsal_leaves_the_frames_of_a_cold_start() -> None:
    """Frames after a rehearsal are those of a perception never run: same noise, same planes."""
    robot, rehearsed, _ = _perception(predict=True)
    _, cold, _ = _perception(predict=True)
    rehearsed.rehearse(robot.q + 0.01, 0.5)
    for k in range(3):
        q = robot.q + 0.003 * k
        warm_fits, cold_fits = rehearsed(q, k / 30).fits, cold(q, k / 30).fits
        assert len(warm_fits) == len(cold_fits) >= 3
        for a, b in zip(warm_fits, cold_fits, strict=True):
            assert a.plane == b.plane and a.rms == b.rms
            np.testing.assert_array_equal(a.inliers, b.inliers)


class _ColdSensor:
    """A perception whose rehearsal fails, as a sensor that is not ready would."""

    def rehearse(self, q: np.ndarray) -> None:
        raise RuntimeError("no depth stream")


def test_a_failed_rehearsal_raises_at_start_with_its_traceback() -> None:
    """The worker's rehearsal runs before the loop: its error comes back from the start."""
    with pytest.raises(tq.TaskQPError, match="no depth stream"):
        ParallelPerception(_ColdSensor(), rehearse=np.zeros(7))  # type: ignore[arg-type]


def test_the_parallel_worker_rehearses_before_it_serves() -> None:
    """A rehearsed worker's frames equal a sequential perception's, frame for frame."""
    robot, sequential, _ = _perception(predict=True)
    _, forked, _ = _perception(predict=True)
    with ParallelPerception(forked, rehearse=robot.q) as worker:
        for k in range(3):
            q = robot.q + 0.003 * k
            worker.submit(q, k / 30)
            got, expected = worker.collect().fits, sequential(q, k / 30).fits
            assert [f.plane for f in got] == [f.plane for f in expected]


class _DyingSensor:
    """A perception whose process dies while it rehearses."""

    def rehearse(self, q: np.ndarray) -> None:
        import os

        os._exit(3)


class _SlowSensor:
    """A perception whose rehearsal takes longer than the caller waits."""

    def rehearse(self, q: np.ndarray) -> None:
        import time

        time.sleep(1.5)


@pytest.mark.parametrize(
    ("perception", "message"),
    [(_DyingSensor(), "ended \\(exit code 3\\)"), (_SlowSensor(), "was not ready within 0.2 s")],
)
def test_a_worker_that_dies_or_is_late_in_its_rehearsal_is_stopped(
    perception: object, message: str
) -> None:
    """No worker outlives a constructor that raised: the caller has none to close."""
    import multiprocessing

    before = set(multiprocessing.active_children())
    with pytest.raises(tq.TaskQPError, match=message):
        ParallelPerception(perception, rehearse=np.zeros(7), timeout=0.2)  # type: ignore[arg-type]
    assert set(multiprocessing.active_children()) <= before


def test_a_rehearsal_that_raises_still_restores_the_streams() -> None:
    """A frame failing in the rehearsal leaves the random streams and planes as they were."""
    robot, perception, _ = _perception(predict=True)
    perception(robot.q, 0.0)  # some previous planes to keep
    previous = perception._previous
    states = [perception.rng.bit_generator.state, perception.sensor.rng.bit_generator.state]
    capture = perception.sensor.capture
    calls = [0]

    def failing() -> object:
        calls[0] += 1
        if calls[0] == 2:
            raise RuntimeError("frame lost")
        return capture()

    perception.sensor.capture = failing  # type: ignore[method-assign]
    with pytest.raises(RuntimeError, match="frame lost"):
        perception.rehearse(robot.q)
    assert calls[0] == 2 and perception._previous is previous
    assert perception.rng.bit_generator.state == states[0]
    assert perception.sensor.rng.bit_generator.state == states[1]


@pytest.mark.parametrize("pipeline", ["sequential", "parallel"])
def test_the_loop_rehearses_and_its_trajectory_is_a_cold_start(
    pipeline: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """run_sensing rehearses two frames before its clock, and they change nothing after.

    The sequential loop calls the perception twice more than it has frames; the
    trajectory equals a run without the rehearsal; the start-up is reported apart.
    """
    config = SensingConfig(pipeline=pipeline, seed=4, **{**FAST, "duration": 0.3})
    calls = [0]
    call = Perception.__call__

    def counted(self: Perception, q: np.ndarray, t: float) -> Percept:
        calls[0] += 1
        return call(self, q, t)

    monkeypatch.setattr(Perception, "__call__", counted)
    rehearsed = run_sensing(config)
    if pipeline == "sequential":
        assert calls[0] == rehearsed.frames + 2
    assert rehearsed.startup_time > 0.0 and rehearsed.wall_time > 0.0
    monkeypatch.setattr(Perception, "rehearse", lambda self, q, t=0.0, frames=2: None)
    cold = run_sensing(config)
    np.testing.assert_array_equal(rehearsed.q, cold.q)


class _DiesOnItsFirstFrame:
    """A perception whose process dies at its first frame, as a crashed driver would."""

    def __call__(self, q: np.ndarray, t: float) -> Percept:
        import os

        os._exit(5)


def test_a_worker_that_died_in_the_loop_is_named_by_the_next_request() -> None:
    """The loop asks for a frame before it reads one: a dead worker raises TaskQPError there."""
    import time

    worker = ParallelPerception(_DiesOnItsFirstFrame())  # type: ignore[arg-type]
    try:
        worker.submit(np.zeros(7), 0.0)
        worker._process.join(timeout=10.0)
        time.sleep(0.05)
        with pytest.raises(tq.TaskQPError, match="ended \\(exit code 5\\)"):
            worker.submit(np.zeros(7), 1 / 30)
    finally:
        worker.close()
