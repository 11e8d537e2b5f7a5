"""From depth frames to the controller: the planes the sub-tasks hold, and their record.

Each frame's fitted planes go through a :class:`~taskqp.geometry.PlaneTracker` built for
the structure (:func:`structure_tracker`); :class:`PlaneFeedback` gives each sub-task the
plane tracked for it, holds a sub-task whose plane is lost, and once the three planes are
seen points the gaze at the measured corner and moves the structure's collision boxes
there. It records what the controller believed, so that the believed distances can be
replayed after the loop (:func:`replay_beliefs`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..geometry import PlaneTracker
from ..geometry.plane import Plane
from ..robot import Robot
from ..stack import Stack
from ..tasks import CollisionAvoidance, Gaze, PlaneToPlane
from .corner import Corner, Structure, corner_from_planes
from .perception import Percept
from .scenario import SUBTASKS, Releases
from .structure import move_structure


def structure_tracker(
    corner: Corner,
    calib_trans: float,
    calib_rot: float,
    min_inliers: int,
    smoothing: float,
    max_gap: float = 0.05,
) -> PlaneTracker:
    """A tracker of the corner's three planes, from the believed ones.

    It accepts a plane within the calibration window (``calib_rot + 10`` deg,
    ``calib_trans + 5`` cm) and, frame after frame, only what the structure's planes hold:
    the corner is static and its faces orthogonal, each seen over more than 5 cm and meeting
    the other two along an edge, with margins over the sensor's noise. A surface that breaks
    one of them is no structure plane, whatever its place within the window. ``max_gap`` [m]
    is how far a face's footprint may stop short of the face it meets: 5 cm for a sensor on
    the hand; more where the robot's own body hides the faces' edges from its camera.
    """
    return PlaneTracker(
        corner.planes("believed"),
        max_angle=calib_rot + 10.0,
        max_offset=calib_trans + 0.05,
        min_inliers=min_inliers,
        reference=tuple(corner.believed.translation),
        smoothing=smoothing,
        max_turn=4.0,
        max_jump=0.015,
        min_extent=0.05,
        max_skew=6.0,
        max_gap=max_gap,
        acquire_together=True,
    )


class PlaneFeedback:
    """What each depth frame changes in the controller, and the record of it.

    Args:
        tracker: The structure's plane tracker (:func:`structure_tracker`).
        subtasks: The plane-to-plane sub-tasks, by name (:data:`SUBTASKS`).
        releases: Their releases: a sub-task whose plane is lost holds its distance.
        gaze: The gaze task, pointed at the measured corner once the three planes are seen.
        robot: The robot whose collision scene holds the structure's boxes.
        stack: The stack, in which ``avoidance`` is switched on at that moment.
        avoidance: The collision task against the structure, or None for none.
        structure: The sizes of the structure's boxes, moved to the measured corner.

    Attributes:
        held: Per sub-task, ``(step, plane)``: the plane it holds from that step on; the
            believed plane from step 0, then one entry per frame applied (a lost plane's
            entry repeats the plane held).
        lost_from: Per sub-task, ``(step, lost)``: whether its plane is lost from that step
            on; before the first frame no frame has missed it, and it runs on the believed
            plane.
        clouds: ``(capture time [s], points)`` of each frame that kept its points.
        sensing: Wall time of the frames' capture so far [s].
        extraction: Wall time of their plane extraction so far [s].
    """

    def __init__(
        self,
        tracker: PlaneTracker,
        subtasks: dict[str, PlaneToPlane],
        releases: Releases,
        gaze: Gaze,
        robot: Robot,
        stack: Stack,
        avoidance: CollisionAvoidance | None,
        structure: Structure,
    ):
        self.tracker = tracker
        self.subtasks = subtasks
        self.releases = releases
        self.gaze = gaze
        self.robot = robot
        self.stack = stack
        self.avoidance = avoidance
        self.structure = structure
        self.held: dict[str, list[tuple[int, Plane]]] = {
            name: [(0, task.plane)] for name, task in subtasks.items()
        }
        self.lost_from: dict[str, list[tuple[int, bool]]] = {
            name: [(0, False)] for name in subtasks
        }
        self.clouds: list[tuple[float, NDArray[np.float32]]] = []
        self.sensing = 0.0
        self.extraction = 0.0

    def apply(self, percept: Percept, step: int) -> None:
        """The planes of a frame reach the controller at ``step``."""
        self.sensing += percept.sensing
        self.extraction += percept.extraction
        if percept.points is not None:
            self.clouds.append((percept.time, percept.points))
        tracked = self.tracker.update(percept.fits)
        for name, task in self.subtasks.items():
            lost = tracked[name].lost
            self.releases.hold(name, lost)  # do not chase a plane that is not there
            if not lost:
                task.set_plane(tracked[name].plane)
            self.lost_from[name].append((step, lost))
            self.held[name].append((step, task.plane))
        if not any(p.lost for p in tracked.values()):
            seen = corner_from_planes(*(tracked[n].plane for n in SUBTASKS))
            self.gaze.set_target(seen.translation)
            if self.avoidance is not None:
                move_structure(self.robot, seen, self.structure)
                self.stack.enable(self.avoidance)

    def lost(self, steps: int) -> dict[str, NDArray[np.bool_]]:
        """Per sub-task, ``(steps,)`` whether its plane was lost at each step."""
        out = {}
        for name, changes in self.lost_from.items():
            flags = np.zeros(steps, dtype=bool)
            ends = [start for start, _flag in changes[1:]] + [steps]
            for (start, flag), end in zip(changes, ends, strict=True):
                flags[start:end] = flag
            out[name] = flags
        return out

    def planes(self, times: NDArray[np.float64]) -> dict[str, list[tuple[float, Plane]]]:
        """:attr:`held` with each step's time [s] in place of the step."""
        return {
            name: [(float(times[i]), plane) for i, plane in held]
            for name, held in self.held.items()
        }

    def beliefs(self, out: dict[str, NDArray[np.float64]]) -> Callable[[int, Robot], None]:
        """A replay step that writes to ``out`` the distances the sub-tasks believed.

        :func:`replay_beliefs` of the sub-tasks and the planes they :attr:`held`.
        """
        return replay_beliefs(self.subtasks, self.held, out)


def replay_beliefs(
    subtasks: dict[str, PlaneToPlane],
    held: dict[str, list[tuple[int, Plane]]],
    out: dict[str, NDArray[np.float64]],
) -> Callable[[int, Robot], None]:
    """A replay step that records to ``out`` the distances each sub-task believed at step ``i``.

    Its plane then (the last of ``held`` from a step ≤ ``i``), at the robot's state; the
    steps come in order, as :meth:`~taskqp.sims.record.StepLog.replay` drives them.
    """
    probes = {
        name: PlaneToPlane(task.frame, task.points, held[name][0][1], task.target)
        for name, task in subtasks.items()
    }
    # the step at which each sub-task's next plane takes over
    changes = {name: iter(held[name][1:]) for name in subtasks}
    upcoming = {name: next(changes[name], None) for name in subtasks}

    def record(i: int, robot: Robot) -> None:
        for name, probe in probes.items():
            while (change := upcoming[name]) is not None and change[0] <= i:
                probe.set_plane(change[1])
                upcoming[name] = next(changes[name], None)
            out[name][i] = probe.distance(robot)

    return record
