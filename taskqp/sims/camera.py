"""A whole-body run's depth camera: its settings, its frames in the loop, what they gave.

The robot's own camera (Talos's head RGB-D) looks at the corner. Its MuJoCo world is the
true structure with the robot posed from Pinocchio (:class:`~taskqp.sims.posed_world.PosedWorld`):
the robot's body hides what lies behind it, and its own returns are dropped. Each frame's
planes reach the controller at capture, through the arm's perception and feedback
(:class:`~taskqp.sims.perception.Perception`, :class:`~taskqp.sims.feedback.PlaneFeedback`):
the sub-tasks hold the measured planes, a lost plane holds its sub-task, the gaze follows the
measured corner.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .._validation import check_integer, check_number, check_positive
from ..geometry.extraction import check_search_points
from ..geometry.plane import Plane
from ..robot import Robot
from ..robots.description import PartGeometry
from ..sensors import DepthSensor, Intrinsics, Noise
from ..sensors.depth import check_resolution
from ..stack import Stack
from ..tasks import CollisionAvoidance, Gaze, PlaneToPlane
from .corner import Corner
from .feedback import PlaneFeedback, replay_beliefs, structure_tracker
from .loop import Frames
from .perception import Perception
from .posed_world import ROBOT_GROUP, SENSOR_GEOMGROUP, PosedWorld
from .scenario import Releases


@dataclass
class SensorSettings:
    """The depth camera of a whole-body run and what its frames go through.

    Attributes:
        noise: ``"none"`` or ``"kinect"`` (:class:`~taskqp.sensors.Noise`).
        dropout: Fraction of missing depth pixels.
        outliers: Fraction of wild depth pixels.
        resolution: Depth image ``(width, height)`` [px], up to 320×240. The noise model's
            lateral jitter is 0.8 px of this image: at 80×60, 1 m away, it tilts each
            plane's fit enough to leave the corner 2 mm off; at 160×120 the run ends within
            1 mm.
        fov: Horizontal field of view [deg] (58°: the head's Xtion-class RGB-D camera).
        rate: Depth frames per second [Hz].
        far: Farthest depth kept [m]. From Talos's head the structure lies within 1.2 m
            and the floor around it beyond 1.5 m: clipped at 1.3 m, the floor, which would
            fill the plane search, stays out of the frames.
        threshold: RANSAC inlier distance [m].
        min_inliers: Fewest points for a plane to count as seen.
        search_points: The plane search's share of a frame (None: every point).
        smoothing: Weight of a new frame in each plane's estimate (1: no smoothing).
        max_gap: How far a face's footprint may stop short of the face it meets [m]
            (:func:`~taskqp.sims.feedback.structure_tracker`): the held part and the arm
            hide the lower edge of a wall from the head, by up to 28.5 cm (TIAGo's wall 2
            at 10 cm / 10°, seed 7, when the approach ends).
        cloud_points: Keep at most this many points of each depth frame, evenly spread,
            in :attr:`SensingRecord.clouds` (for a replay, :mod:`taskqp.replay`; 0: none).

    Raises:
        InvalidParameter: A number is out of its range (the error names it and the range).
        InvalidInput: ``noise`` is not a noise model's name, or ``resolution`` not a size.
    """

    noise: str = "kinect"
    dropout: float = 0.0
    outliers: float = 0.0
    resolution: tuple[int, int] = (160, 120)
    fov: float = 58.0
    rate: float = 30.0
    far: float = 1.3
    threshold: float = 0.006
    min_inliers: int = 40
    search_points: int | None = 4800
    smoothing: float = 0.3
    max_gap: float = 0.30
    cloud_points: int = 0

    def __post_init__(self) -> None:
        Noise(self.noise, self.dropout, self.outliers)  # the noise settings, checked there
        self.resolution = check_resolution("resolution", self.resolution)
        Intrinsics.from_fov(*self.resolution, self.fov)  # and the field of view
        check_positive("rate", self.rate, unit="Hz")
        check_positive("far", self.far, unit="m")
        check_positive("threshold", self.threshold, unit="m")
        check_integer("min_inliers", self.min_inliers, 3)
        check_search_points(self.search_points)
        check_number("smoothing", self.smoothing, 0.0, 1.0, low_open=True)
        check_positive("max_gap", self.max_gap, unit="m")
        check_integer("cloud_points", self.cloud_points, 0)


@dataclass
class Camera:
    """The robot's depth camera: its frame, and the gaze task that keeps the corner in view.

    Attributes:
        frame: The camera's optical frame (z along the optical axis, x right, y down).
        gaze: The gaze task of the run, pointed at the measured corner once it is seen.
    """

    frame: str
    gaze: Gaze


@dataclass
class SensingRecord:
    """What the camera gave a whole-body run.

    Attributes:
        frames: Depth frames captured.
        lost: Per sub-task, ``(N,)`` whether its plane was lost at each step.
        measured: Per sub-task, ``(N, k)`` the distances the controller believed [m].
        planes: Per sub-task, ``(time [s], plane)``: the plane it held from that time on.
        clouds: ``(capture time [s], (k, 3) points [m])`` of each depth frame, where
            :attr:`SensorSettings.cloud_points` is set.
    """

    frames: int
    lost: dict[str, NDArray[np.bool_]]
    measured: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    planes: dict[str, list[tuple[float, Plane]]] = field(default_factory=dict)
    clouds: list[tuple[float, NDArray[np.float32]]] = field(default_factory=list)

    def lost_at_end(self) -> list[str]:
        """The sub-tasks whose plane was lost at the last step."""
        return [name for name, lost in self.lost.items() if lost.size and bool(lost[-1])]


class SensorLoop:
    """The camera in a whole-body loop: a frame every period, its planes fed back at capture.

    Args:
        robot: The robot (posed in the camera's world at each frame).
        corner: Believed and true corner.
        camera: The camera's frame and the run's gaze task.
        part: The part the robot holds (shown in the world, its returns dropped).
        settings: The camera's settings.
        subtasks: The plane-to-plane sub-tasks, on the believed planes at the start.
        releases: Their releases (a lost plane holds its sub-task).
        stack: The run's stack.
        calibration: ``(translation [m], rotation [deg])`` of the calibration error the
            tracker's window allows for.
        seed: Seeds the sensor's noise and the extraction.
        avoidance: The run's collision task against the structure's boxes (None: none).
            Once the three planes are seen, the boxes move to the measured corner and the
            task is switched on (:class:`~taskqp.sims.feedback.PlaneFeedback`).
    """

    def __init__(
        self,
        robot: Robot,
        corner: Corner,
        camera: Camera,
        part: PartGeometry,
        settings: SensorSettings,
        subtasks: dict[str, PlaneToPlane],
        releases: Releases,
        stack: Stack,
        calibration: tuple[float, float],
        seed: int,
        avoidance: CollisionAvoidance | None = None,
    ):
        self.world = PosedWorld(robot, corner, camera.frame, part)
        width, height = settings.resolution
        sensor = DepthSensor(
            self.world.model,
            self.world.data,
            intrinsics=Intrinsics.from_fov(width, height, settings.fov),
            far=settings.far,
            noise=Noise(settings.noise, settings.dropout, settings.outliers),
            geomgroup=SENSOR_GEOMGROUP,
            filtered_groups=(ROBOT_GROUP,),
            seed=seed,
        )
        self.perception = Perception(
            self.world,
            sensor,
            settings.threshold,
            settings.min_inliers,
            np.random.default_rng(seed + 1),
            search_points=settings.search_points,
            predict=True,
            keep_points=settings.cloud_points,
        )
        tracker = structure_tracker(
            corner,
            calibration[0],
            calibration[1],
            settings.min_inliers,
            settings.smoothing,
            settings.max_gap,
        )
        self.feedback = PlaneFeedback(
            tracker, subtasks, releases, camera.gaze, robot, stack, avoidance, corner.structure
        )
        self.subtasks = subtasks
        self.frames = Frames(self.perception, self.feedback, settings.rate)
        """The loop's event: a frame every period, its planes fed back at capture."""

    def record(self, times: NDArray[np.float64]) -> SensingRecord:
        """What the loop's frames gave, over its ``times`` (the believed distances to fill)."""
        steps = times.size
        measured = {n: np.zeros((steps, t.points.shape[0])) for n, t in self.subtasks.items()}
        return SensingRecord(
            self.frames.frames,
            self.feedback.lost(steps),
            measured,
            self.feedback.planes(times),
            self.feedback.clouds,
        )

    def beliefs(self, record: SensingRecord) -> Callable[[int, Robot], None]:
        """The replay step that fills ``record.measured`` (:func:`replay_beliefs`)."""
        return replay_beliefs(self.subtasks, self.feedback.held, record.measured)
