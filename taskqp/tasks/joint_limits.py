"""Joint position limits as an inequality task, in velocity-damper form."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._validation import RobotBinding
from ..exceptions import InvalidInput
from ..task import Rows
from .damper import DamperTask, damper_bound

if TYPE_CHECKING:
    from ..robot import Robot


class JointLimits(DamperTask):
    r"""Keep every joint within its limits.

    With ``d⁻ = q − q_min`` and ``d⁺ = q_max − q`` (per joint), the rows

    .. math::

        −ξ\,\frac{d^- − d_s}{d_i − d_s} \;≤\; \dot q \;≤\; ξ\,\frac{d^+ − d_s}{d_i − d_s}

    are applied on the side whose distance is below ``d_i`` (the other side is free).
    Inside ``d_s`` the bound turns positive and brings the joint back at most at ``ξ``, so a
    start slightly outside the limits is tolerated.

    For each joint, ``d_s`` and ``d_i`` are taken as at most ``R/4`` and ``R/2`` of its range
    ``R = q_max − q_min``: the two sides' bounds cross where ``2 d_s > R`` (both sides inside
    ``d_s`` at once), and with these the joint always has room between them. At the
    default settings no joint of the shipped robots is that short (their shortest range is
    0.35 m, TIAGo's torso), so their rows are the formula's with the settings as given.

    The rows are those of :attr:`Robot.limited_joints <taskqp.Robot.limited_joints>`,
    the joints with one coordinate and finite limits (revolute and prismatic): ``q`` at the
    joint's ``idx_q``, ``q̇`` at its ``idx_v``. A free flyer, a planar base and an unbounded
    revolute joint ((cos, sin) in ``q``) have no limits.

    Args:
        robot: The robot.
        gain: ``ξ`` [rad/s] (velocity at ``d_i``).
        influence: ``d_i`` [rad], distance at which the damper starts acting.
        safety_distance: ``d_s`` [rad], distance kept from the limit.
        weight: Weight of the slack within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
        InvalidParameter: A damper setting is not a finite number in its range.
        InvalidInput: A joint's upper limit is not above its lower (no range: lock it).
        WrongRobot: (from :meth:`linearize`) evaluated on another robot than its own.
    """

    def __init__(
        self,
        robot: Robot,
        gain: float = 0.5,
        influence: float = 0.15,
        safety_distance: float = 0.01,
        weight: float = 1.0,
        name: str | None = None,
    ):
        binding = RobotBinding(robot)  # checks that it is a Robot
        super().__init__(gain, influence, safety_distance, weight, name)
        self._binding = binding
        bounded = robot.limited_joints
        self._index = np.array([joint.index_q for joint in bounded], dtype=np.intp)  # in q
        columns = np.array([joint.index_v for joint in bounded], dtype=np.intp)  # in q̇
        lower, upper = robot.lower, robot.upper
        self._lo = lower[self._index]
        self._hi = upper[self._index]
        self._range = self._hi - self._lo  # R per joint: d_s ≤ R/4 and d_i ≤ R/2 there
        closed = [joint.name for joint, r in zip(bounded, self._range, strict=True) if r <= 0.0]
        if closed:
            raise InvalidInput(
                f"robot: expected joints whose upper limit is above the lower, got "
                f"{', '.join(closed)} (lock such a joint: tq.robots.load(..., locked_joints=))"
            )
        self._shortest = float(self._range.min(initial=np.inf))
        self._A = np.zeros((self._index.size, robot.nv))
        self._A[np.arange(self._index.size), columns] = 1.0
        self._columns = columns  # row i is the unit row of q̇[columns[i]]
        for array in (self._A, self._columns):
            array.setflags(write=False)  # shared between steps
        # every joint bounded, one coordinate each: q is read whole
        self._whole = self._index.size == robot.nv == robot.nq
        # the rows far from every limit, shared between steps
        self._free = (np.full(self._lo.size, -np.inf), np.full(self._lo.size, np.inf))
        for array in self._free:
            array.setflags(write=False)

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``I q̇ ∈ [lower, upper]`` over the bounded joints.

        ``lower = b(q − q_min)`` and ``upper = −b(q_max − q)``, with ``b`` the damper bound
        (:func:`~taskqp.tasks.damper.damper_bound`): ``ḋ ≥ b(d)`` on both sides.

        Raises:
            WrongRobot: ``robot`` is another model than the task was built for.
        """
        self._binding.check(robot, self)
        q = robot.q if self._whole else robot.q[self._index]
        below, above = q - self._lo, self._hi - q
        weights = self.row_weights(q.size)
        if min(below.min(initial=np.inf), above.min(initial=np.inf)) >= self._influence:
            lower, upper = self._free  # no joint within d_i of a limit: every side free
            return Rows(self._A, lower, upper, weights, self._columns)
        influence: float | NDArray[np.float64] = self._influence
        safety: float | NDArray[np.float64] = self._safety_distance
        if max(2.0 * self._influence, 4.0 * self._safety_distance) > self._shortest:
            influence = np.minimum(influence, 0.5 * self._range)  # each short joint its own
            safety = np.minimum(safety, 0.25 * self._range)
        lower = damper_bound(below, self._gain, influence, safety)
        upper = -damper_bound(above, self._gain, influence, safety)
        return Rows(self._A, lower, upper, weights, self._columns)
