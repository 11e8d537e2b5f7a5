"""What a closed loop of the paper's scenario records.

:class:`StepLog` during the loop, :class:`KinematicResult` after it; :class:`FinalErrors`,
the sub-tasks' final errors of every run's result.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..robot import Robot
from ..schemes import SolveResult
from ..tasks import PlaneToPlane
from .corner import MATES, Corner
from .redundancy import JointMotion
from .scenario import SUBTASKS

if TYPE_CHECKING:
    from .verdict import Check, Tolerances


class _Recorded(Protocol):
    @property
    def distances(self) -> Mapping[str, NDArray[np.float64]]: ...

    @property
    def targets(self) -> Mapping[str, float]: ...


class FinalErrors:
    """The sub-tasks' final errors of a run's result, an arm's or a whole-body robot's."""

    def final_errors(self: _Recorded) -> dict[str, NDArray[np.float64]]:
        """Per sub-task, its final true distances minus its target [m], one per point."""
        return {name: d[-1] - self.targets[name] for name, d in self.distances.items()}

    def largest_final_errors(self: _Recorded) -> dict[str, float]:
        """Per sub-task, the largest ``|δ − d*|`` of its points at the end [m] (NaN if any is)."""
        errors = FinalErrors.final_errors(self)
        return {name: float(np.max(np.abs(error))) for name, error in errors.items()}


@dataclass
class KinematicResult(FinalErrors):
    """What the run recorded.

    Attributes:
        times: ``(N,)`` times [s] from the activation of the first sub-task.
        q: ``(N, nv)`` configurations [rad].
        qdot: ``(N, nv)`` commanded joint velocities [rad/s].
        distances: Per sub-task, ``(N, k)`` true point-to-plane distances [m].
        targets: Per sub-task, its target distance [m].
        activation: Per sub-task, its activation time [s].
        part_path: ``(N, 3)`` position of the part [m].
        step_times: ``(N,)`` wall time of each control step [s].
        corner: The believed and true corner.
        scheme: Scheme used.
        solver: Back-end used.
        approach_steps: The steps the approach took to bring the part within
            :data:`~taskqp.sims.scenario.APPROACH_TOL` of its pose (None: it never did).
        infeasible: Levels reported infeasible at some step.
        hard_violation: ``(N,)`` level 0's largest relative violation at each step
            (:attr:`taskqp.SolveResult.violations`; ``≤ 0``: every row met; inf: its
            back-end failed on it or skipped it).
        clearance: Per pair category (``"self"``, ``"links_structure"``,
            ``"part_structure"``), the ``(N,)`` smallest true clearance at each step [m],
            against the true structure (:func:`taskqp.sims.structure.true_clearance`).
        activation_mode: ``"held"`` or ``"enabled"`` (:class:`ScenarioConfig`).
        joint_motion: What the 4th sub-task did (None: no 4th sub-task).
        robot: The arm's name (:attr:`ScenarioConfig.robot`).
        lost: Per sub-task, ``(N,)`` whether its plane was lost at that step (the latest
            frame had no match for it; never before the first frame). Empty on known
            planes (the kinematic loop), which are never lost.
    """

    times: NDArray[np.float64]
    q: NDArray[np.float64]
    qdot: NDArray[np.float64]
    distances: dict[str, NDArray[np.float64]]
    targets: dict[str, float]
    activation: dict[str, float]
    part_path: NDArray[np.float64]
    step_times: NDArray[np.float64]
    corner: Corner
    scheme: str
    solver: str
    approach_steps: int | None
    infeasible: list[int] = field(default_factory=list)
    hard_violation: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    clearance: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    activation_mode: str = "held"
    joint_motion: JointMotion | None = None
    robot: str = "lwr4"
    lost: dict[str, NDArray[np.bool_]] = field(default_factory=dict)

    def own_checks(self, tolerances: Tolerances) -> tuple[Check, ...]:
        """The arm scenarios' own checks of their verdict: none (:mod:`taskqp.sims.verdict`)."""
        return ()

    def moved_after(self, name: str, start: float) -> float:
        """Largest change of a sub-task's distances from time ``start`` [s] to the end [m]."""
        first = int(np.searchsorted(self.times, start - 1e-12))
        d = self.distances[name][first:]
        return float(np.max(np.abs(d - d[0]))) if d.size else 0.0

    def decoupling(self) -> float:
        """Largest change of the shelf distances after the later sub-tasks start [m].

        Measured from the activation of wall 1 to the end: under strict priority the lower
        sub-tasks cannot move the higher one (paper Fig. 4c).
        """
        return self.moved_after("shelf", self.activation["wall1"])

    def convergence_time(self, name: str, tol: float = 5e-4) -> float:
        """Time after activation when a sub-task's error last leaves ``tol`` [s] (nan: never in)."""
        err = np.max(np.abs(self.distances[name] - self.targets[name]), axis=1)
        outside = np.flatnonzero(err > tol)
        if outside.size == 0:
            return 0.0
        if outside[-1] == err.size - 1:
            return float("nan")
        return float(self.times[outside[-1] + 1] - self.activation[name])


class StepLog:
    """What a closed loop records at every control step, shared by the scenario loops."""

    def __init__(
        self, steps: int, dt: float, robot: Robot, subtasks: dict[str, PlaneToPlane]
    ) -> None:
        self.dt = dt
        self.times = np.arange(steps, dtype=float) * dt
        self.q = np.zeros((steps, robot.nq))  # nq ≠ nv on a floating base
        self.qdot = np.zeros((steps, robot.nv))
        self.part_path = np.zeros((steps, 3))
        self.step_times = np.zeros(steps)
        self.hard_violation = np.zeros(steps)  # level 0's, ≤ 0 where every row is met
        self.distances = {n: np.zeros((steps, t.points.shape[0])) for n, t in subtasks.items()}
        self.infeasible: set[int] = set()
        self.solver = ""

    @property
    def duration(self) -> float:
        """The run's duration [s]: its last step's time, its first at 0."""
        return float(self.times[-1])

    @classmethod
    def over(
        cls, duration: float, dt: float, robot: Robot, subtasks: dict[str, PlaneToPlane]
    ) -> StepLog:
        """The log of a run of ``duration`` [s] at period ``dt`` [s], its first step at 0."""
        return cls(round(duration / dt) + 1, dt, robot, subtasks)

    def record(self, i: int, robot: Robot, result: SolveResult, elapsed: float) -> None:
        """Log step ``i``: state, command, timing, the levels not met, level 0's violation."""
        self.step_times[i] = elapsed
        self.solver = result.solver
        self.infeasible.update(result.infeasible_levels)
        # level 0's worst row (-inf: no row); inf where no back-end solved it
        unsolved = 0 in result.unsolved_levels
        self.hard_violation[i] = np.inf if unsolved else result.violations.get(0, -np.inf)
        self.q[i] = robot.q
        self.qdot[i] = result.qdot

    def replay(
        self,
        robot: Robot,
        part_frame: str,
        planes: dict[str, PlaneToPlane],
        each: Callable[[int, Robot], None] | None = None,
    ) -> None:
        """After the loop: the part's path and ``planes``' distances at every logged ``q``.

        Ground truth is no part of the controller: it is computed from the trajectory,
        outside the timed loop. ``each(i, robot)``, if given, runs at every step too, with
        the robot at ``q[i]``. The robot is left where it was.
        """
        final = robot.q
        for i, q in enumerate(self.q):
            robot.update(q)
            self.part_path[i] = robot.frame_placement(part_frame).translation
            for name, task in planes.items():
                self.distances[name][i] = task.distance(robot)
            if each is not None:
                each(i, robot)
        robot.update(final)

    def result_fields(
        self,
        corner: Corner,
        scheme: str,
        activation: dict[str, float],
        approach_steps: int | None,
    ) -> dict[str, Any]:
        """The fields of :class:`KinematicResult` this log fills, with the approach's."""
        return {
            "times": self.times,
            "q": self.q,
            "qdot": self.qdot,
            "distances": self.distances,
            "targets": {name: MATES[name][2] for name in SUBTASKS},
            "activation": activation,
            "part_path": self.part_path,
            "step_times": self.step_times,
            "corner": corner,
            "scheme": scheme,
            "solver": self.solver,
            "approach_steps": approach_steps,
            "infeasible": sorted(self.infeasible),
            "hard_violation": self.hard_violation,
        }
