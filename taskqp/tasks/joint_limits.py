"""Joint position limits as an inequality task, in velocity-damper form."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._validation import RobotBinding
from ..task import Rows
from .damper import DamperTask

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

    The rows are those of the joints with one coordinate and finite limits (revolute and
    prismatic): ``q`` at the joint's ``idx_q``, ``q̇`` at its ``idx_v``. A free flyer, a
    planar base and an unbounded revolute joint ((cos, sin) in ``q``) have no limits.

    Args:
        robot: The robot.
        gain: ``ξ`` [rad/s] (velocity at ``d_i``).
        influence: ``d_i`` [rad], distance at which the damper starts acting.
        security: ``d_s`` [rad], distance kept from the limit.
        weight: Weight of the slack within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
        InvalidParameter: A damper setting is not a finite number in its range.
        WrongRobot: (from :meth:`linearize`) evaluated on another robot than its own.
    """

    def __init__(
        self,
        robot: Robot,
        gain: float = 0.5,
        influence: float = 0.15,
        security: float = 0.01,
        weight: float = 1.0,
        name: str | None = None,
    ):
        binding = RobotBinding(robot)  # checks that it is a Robot
        super().__init__(gain, influence, security, weight, name)
        self._binding = binding
        lower, upper = robot.lower, robot.upper
        bounded = [
            (joint.idx_q, joint.idx_v)
            for joint in robot.model.joints[1:]
            if joint.nq == 1
            and joint.nv == 1
            and np.isfinite(lower[joint.idx_q])
            and np.isfinite(upper[joint.idx_q])
        ]
        self._index = np.array([iq for iq, _ in bounded], dtype=np.intp)  # in q
        columns = np.array([iv for _, iv in bounded], dtype=np.intp)  # in q̇
        self._lo = lower[self._index]
        self._hi = upper[self._index]
        self._A = np.zeros((self._index.size, robot.nv))
        self._A[np.arange(self._index.size), columns] = 1.0
        self._A.setflags(write=False)  # shared between steps
        # every joint bounded, one coordinate each: A is the identity and q is read whole
        self._box = self._index.size == robot.nv == robot.nq
        self._key: tuple[float, float, float] | None = None

    def _prepare(self, key: tuple[float, float, float]) -> None:
        """The damper bound is affine in q: ``−ξ(d − d_s)/(d_i − d_s) = offset − k q``."""
        xi, d_i, d_s = key  # checked when set
        k = xi / (d_i - d_s)
        self._k = k
        self._lower_offset = k * (d_s + self._lo)  # from d = q − q_min
        self._upper_offset = k * (self._hi - d_s)  # from d = q_max − q, negated
        self._lower_free = self._lo + d_i  # beyond these a side is free
        self._upper_free = self._hi - d_i
        # both sides free at once, the common case far from the limits: shared rows
        self._free = (np.full(self._lo.size, -np.inf), np.full(self._lo.size, np.inf))
        for array in self._free:
            array.setflags(write=False)
        self._key = key

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``I q̇ ∈ [lower, upper]`` over the bounded joints.

        Raises:
            WrongRobot: ``robot`` is another model than the task was built for.
        """
        self._binding.check(robot, self)
        key = (self._gain, self._influence, self._security)  # checked when set
        if key != self._key:  # set at the first step, and again if a setting changed
            self._prepare(key)
        # read, not kept (update replaces robot._q, never writes it in place)
        q = robot._q if self._box else robot._q[self._index]
        lower_free = q >= self._lower_free
        upper_free = q <= self._upper_free
        # no joint within d_i of a limit (tolist: cheaper than .all() on a few entries)
        if all(lower_free.tolist()) and all(upper_free.tolist()):
            lower, upper = self._free
            return Rows(self._A, lower, upper, self.row_weights(q.size), box=self._box)
        kq = self._k * q
        lower = self._lower_offset - kq
        np.minimum(lower, key[0], out=lower)  # inside d_s: back out at most at ξ
        lower[lower_free] = -np.inf
        upper = self._upper_offset - kq
        np.maximum(upper, -key[0], out=upper)
        upper[upper_free] = np.inf
        return Rows(self._A, lower, upper, self.row_weights(q.size), box=self._box)
