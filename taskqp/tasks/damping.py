"""Damping: the rows ``q̇ = 0`` at a weight, a level's own damped least squares."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._validation import RobotBinding, check_positive
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


class Damping(Task):
    r"""Ask every joint to stay still, at weight ``μ²``: the rows ``q̇ = 0``.

    Set in the level of another task, it turns that level's least-squares problem into a
    damped one (Levenberg–Marquardt; Nakamura & Hanafusa 1986, Wampler 1986):

    .. math::

        \min_{\dot q}\ \|J\dot q - \dot e^*\|^2 + \mu^2 \|\dot q\|^2

    over what the levels above leave. Where the level's projected Jacobian loses rank
    (its singular value ``σ → 0``), the step along that direction is
    ``σ/(σ² + μ²)`` times the asked rate instead of ``1/σ`` times: it fades to zero
    instead of growing without bound. The paper's fourth sub-task (a joint speed) is damped
    so, and stops smoothly where its joint reaches the end of its self-motion range
    (``taskqp run redundancy``). The scheme's own damping
    (:attr:`~taskqp.SchemeConfig.singular_damping`) acts below ``σ = 10⁻³`` in every level;
    this one is set in one level, at any ``σ``, and it always costs: the level is reported
    ``infeasible`` while any joint moves. Two consequences of its full-rank rows: the
    level's answer is unique, so no level below it moves anything; and ``μ²‖q̇‖²`` weighs
    the whole ``q̇`` there, the levels above's share included. A weight set to 0 leaves it
    out, as for any task.

    Args:
        robot: The robot (sets the dimension ``nv``).
        damping: ``μ`` [—, task units per rad/s]; the rows' weight is ``μ²``.
        name: Name in reports.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
        InvalidParameter: ``damping`` is not a finite number ``> 0``.
        WrongRobot: (from :meth:`linearize`) evaluated on another robot than its own.
    """

    def __init__(self, robot: Robot, damping: float, name: str | None = None):
        self._binding = RobotBinding(robot)  # checks that it is a Robot
        super().__init__(1.0, 1.0, name)
        self._nv = robot.nv
        self._identity = np.eye(robot.nv)
        self._identity.setflags(write=False)
        self.damping = damping

    @property
    def damping(self) -> float:
        """``μ = √weight``.

        Set: checked (a finite number > 0), the weight becomes ``μ²``.
        """
        return float(np.sqrt(self.weight))

    @damping.setter
    def damping(self, value: float) -> None:
        self.weight = check_positive("damping", value) ** 2

    @property
    def identity_jacobian(self) -> bool:
        """``J = I``, so the rows may go to a back-end as a cost on the diagonal."""
        return True

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """Zero: the rows ask for a rate, not a position, shape ``(nv,)``."""
        self._binding.check(robot, self)
        return np.zeros(self._nv)

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """The identity ``(nv, nv)``, read-only."""
        self._binding.check(robot, self)
        return self._identity
