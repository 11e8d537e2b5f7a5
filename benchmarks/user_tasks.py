"""Time a user's tasks against the built-in ones of the same size, side by side, in one run.

Each user's task below is what a user writes in one short file on the public contract
(docs/tasks.md, "Writing a new task type"): an ``error`` and a ``jacobian`` read from
``robot.frame_placement``, ``robot.frame_jacobian``, ``robot.frame_state`` or the model,
the base class making the rows. Each is paired with the built-in task of its size:
``FramePosition`` (3 rows), ``FramePose`` (6), ``Posture`` (``nv``), ``PlaneToPlane`` on
three points (3 rows, through the compiled seam ``point_to_plane.ROWS``). The pose and the
plane come twice: as first written, and making what error and Jacobian share once per
update ("once a step"), as the built-in tasks do. Before timing, the two give the same rows
(to 1e-12) at every state.

Timed: a control step's share of the task, ``task.linearize(robot)`` right after
``robot.update(q)`` (the update untimed; the frame's shared state is computed by the first
task that reads it, so each call pays it as in a step). At random states of the LWR4+
(nv = 7) and Talos (nv = 38), the two forms taking turns in blocks so that the machine's
drift falls on each alike.

Usage: ``python benchmarks/user_tasks.py [--calls N] [--rounds R]``. Prints the median [µs]
of each form and the ratio user / built-in.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import taskqp as tq

sys.path.insert(0, str(Path(__file__).resolve().parent))  # also when loaded from elsewhere
from task_rows import BLOCK, FACE, Collected, main_over, print_table, random_states


class UserPosition(tq.tasks.Task):
    """A frame's origin toward ``p*`` [m]: ``e = p − p*``, world-aligned linear Jacobian."""

    def __init__(self, frame: str, target: np.ndarray, gain: float = 1.0):
        super().__init__(gain)
        self.frame, self.target = frame, np.asarray(target, dtype=float)

    def error(self, robot: tq.Robot) -> np.ndarray:
        """``p − p*`` [m]."""
        return robot.frame_placement(self.frame).translation - self.target

    def jacobian(self, robot: tq.Robot) -> np.ndarray:
        """The linear rows of the frame's world-aligned Jacobian."""
        return robot.frame_jacobian(self.frame, "local_world_aligned")[:3]


class UserPose(tq.tasks.Task):
    """A frame toward ``T*``: ``e = log6(T*⁻¹ T)``, ``J = Jlog6 · J_local``."""

    def __init__(self, frame: str, target: pin.SE3, gain: float = 1.0):
        super().__init__(gain)
        self.frame, self.target = frame, target

    def error(self, robot: tq.Robot) -> np.ndarray:
        """``log6(T*⁻¹ T)``."""
        return pin.log6(self.target.actInv(robot.frame_placement(self.frame))).vector

    def jacobian(self, robot: tq.Robot) -> np.ndarray:
        """``Jlog6(T*⁻¹ T) · J_local``."""
        relative = self.target.actInv(robot.frame_placement(self.frame))
        return pin.Jlog6(relative) @ robot.frame_state(self.frame).jacobian


class UserPoseOnce(UserPose):
    """:class:`UserPose` making ``T*⁻¹ T`` once per robot update, for error and Jacobian.

    Keyed on the robot's :class:`~taskqp.robot.FrameState`, a new one after each update: the
    public way the built-in ``FramePose`` shares it.
    """

    def __init__(self, frame: str, target: pin.SE3, gain: float = 1.0):
        super().__init__(frame, target, gain)
        self._memo: tuple[object, pin.SE3] | None = None

    def _relative(self, robot: tq.Robot) -> pin.SE3:
        state = robot.frame_state(self.frame)
        if self._memo is None or self._memo[0] is not state:
            self._memo = (state, self.target.actInv(pin.SE3(state.transform)))
        return self._memo[1]

    def error(self, robot: tq.Robot) -> np.ndarray:
        """``log6(T*⁻¹ T)``."""
        return pin.log6(self._relative(robot)).vector

    def jacobian(self, robot: tq.Robot) -> np.ndarray:
        """``Jlog6(T*⁻¹ T) · J_local``."""
        return pin.Jlog6(self._relative(robot)) @ robot.frame_state(self.frame).jacobian


class UserPosture(tq.tasks.Task):
    """The configuration toward ``q*``: ``e = q ⊖ q*``, its Jacobian ``∂(q ⊖ q*)/∂q``."""

    def __init__(self, robot: tq.Robot, target: np.ndarray, gain: float = 1.0):
        super().__init__(gain)
        self.model, self.target = robot.model, np.array(target, dtype=float)

    def error(self, robot: tq.Robot) -> np.ndarray:
        """``q ⊖ q*``."""
        return pin.difference(self.model, self.target, robot.q)

    def jacobian(self, robot: tq.Robot) -> np.ndarray:
        """``∂(q ⊖ q*)/∂q``."""
        return pin.dDifference(self.model, self.target, robot.q, pin.ArgumentPosition.ARG1)


class UserPlane(tq.tasks.Task):
    """Points fixed in a frame to a world plane ``n·x + d = 0``, toward a distance ``d*``.

    In the frame the plane is ``(n_F, δ₀) = (n, d)ᵀ T``: ``δ = M n_F + δ₀``, and its rows
    ``n_Fᵀ J_v + M [n_F]× J_ω`` on the frame's LOCAL Jacobian.
    """

    def __init__(self, frame: str, points: np.ndarray, plane: np.ndarray, target: float):
        super().__init__(1.0)
        self.frame, self.points, self.plane, self.target = frame, points, plane, target

    def error(self, robot: tq.Robot) -> np.ndarray:
        """``δ − d*`` of each point [m]."""
        T = robot.frame_state(self.frame).transform
        n = self.plane[:3]
        return self.points @ (n @ T[:3, :3]) + (n @ T[:3, 3] + self.plane[3]) - self.target

    def jacobian(self, robot: tq.Robot) -> np.ndarray:
        """``n_Fᵀ J_v + M [n_F]× J_ω``, one row a point."""
        T, J = robot.frame_state(self.frame)
        n_f = self.plane[:3] @ T[:3, :3]
        return n_f @ J[:3] + self.points @ (pin.skew(n_f) @ J[3:])


class UserPlaneOnce(UserPlane):
    """:class:`UserPlane` computing its distances and rows once per robot update (numpy)."""

    def __init__(self, frame: str, points: np.ndarray, plane: np.ndarray, target: float):
        super().__init__(frame, points, plane, target)
        self._memo: tuple[object, np.ndarray, np.ndarray] | None = None

    def _rows(self, robot: tq.Robot) -> tuple[np.ndarray, np.ndarray]:
        state = robot.frame_state(self.frame)
        if self._memo is None or self._memo[0] is not state:
            T, J = state
            n_f = self.plane[:3] @ T[:3, :3]
            delta = self.points @ n_f + (self.plane[:3] @ T[:3, 3] + self.plane[3])
            self._memo = (state, delta, n_f @ J[:3] + self.points @ (pin.skew(n_f) @ J[3:]))
        return self._memo[1], self._memo[2]

    def error(self, robot: tq.Robot) -> np.ndarray:
        """``δ − d*`` of each point [m]."""
        return self._rows(robot)[0] - self.target

    def jacobian(self, robot: tq.Robot) -> np.ndarray:
        """``n_Fᵀ J_v + M [n_F]× J_ω``, one row a point."""
        return self._rows(robot)[1]


def pairs(robot: tq.Robot, frame: str) -> list[tuple[str, tq.tasks.Task, tq.tasks.Task]]:
    """(name, built-in task, user's task) of each size, on ``frame`` of ``robot``."""
    target = pin.SE3(pin.utils.rotate("z", 0.3), np.array([0.4, -0.2, 0.6]))
    plane = np.array([0.2, -0.3, 0.93, -0.1])
    plane[:3] /= np.linalg.norm(plane[:3])
    return [
        (
            "position, 3 rows",
            tq.tasks.FramePosition(frame, target.translation),
            UserPosition(frame, target.translation),
        ),
        ("pose, 6 rows", tq.tasks.FramePose(frame, target), UserPose(frame, target)),
        ("pose, once a step", tq.tasks.FramePose(frame, target), UserPoseOnce(frame, target)),
        (
            f"posture, {robot.nv} rows",
            tq.tasks.Posture(robot, robot.home),
            UserPosture(robot, robot.home),
        ),
        (
            "plane, 3 points",
            tq.tasks.PlaneToPlane(frame, FACE, tq.Plane(*plane), target=0.01),
            UserPlane(frame, FACE, plane, 0.01),
        ),
        (
            "plane, once a step",
            tq.tasks.PlaneToPlane(frame, FACE, tq.Plane(*plane), target=0.01),
            UserPlaneOnce(frame, FACE, plane, 0.01),
        ),
    ]


def check_same_rows(
    robot: tq.Robot, built_in: tq.tasks.Task, user: tq.tasks.Task, name: str
) -> None:
    """The two give the same rows at the robot's state (to 1e-12), or the script stops."""
    a, b = built_in.linearize(robot), user.linearize(robot)
    for part in ("A", "lower", "upper"):
        if not np.allclose(getattr(a, part), getattr(b, part), rtol=0.0, atol=1e-12):
            raise SystemExit(f"{name}: the user's {part} differs from the built-in task's")


def median_us(robot: tq.Robot, q: np.ndarray, task: tq.tasks.Task, calls: int) -> float:
    """Median of ``calls`` timed ``task.linearize(robot)``, each after an untimed update [µs]."""
    out = np.empty(calls)
    for i in range(calls):
        robot.update(q)
        start = time.perf_counter()
        task.linearize(robot)
        out[i] = time.perf_counter() - start
    return float(np.median(out) * 1e6)


def run(robot: tq.Robot, frame: str, calls: int, rounds: int) -> None:
    """One table: each pair's medians, pooled over the rounds, and their ratio."""
    states = random_states(robot, calls)
    cases = pairs(robot, frame)
    collected: Collected = {}
    for _ in range(rounds):
        for q in states:
            robot.update(q)
            for name, built_in, user in cases:
                check_same_rows(robot, built_in, user, name)
                built_times, user_times = collected.setdefault(name, ([], []))
                built_times.append(median_us(robot, q, built_in, BLOCK))
                user_times.append(median_us(robot, q, user, BLOCK))
    columns = (("task", 18), ("built-in µs", 11), ("user µs", 8), ("user / built-in", 15))
    print_table(robot, frame, calls, rounds, columns, collected, lambda a, b: b / a)


if __name__ == "__main__":
    main_over(run, __doc__.splitlines()[0])
