"""Full pose of a frame: position and orientation toward a target placement."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import as_se3, check_name
from ..task import Task

if TYPE_CHECKING:
    from ..robot import FrameState, Robot


class FramePose(Task):
    r"""Drive a frame to a target placement ``T*`` (world).

    .. math::

        e = \log_6(T^{*-1} T_{WF}(q)),\qquad J = J_{\log_6}(T^{*-1}T_{WF})\,{}^F\!J_F(q)

    ``e = (e_v, e_ω)`` [m, rad] in the frame; ``J_log6`` is Pinocchio's ``Jlog6``.

    Args:
        frame: Frame name.
        target: Target placement ``T*`` (copied).
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``frame`` is not a non-empty string, or ``target`` neither a
            ``pin.SE3`` nor a matrix.
        InvalidShape: ``target`` is a matrix that is not 4×4.
        NonFiniteValue: ``target`` holds NaN or inf.
        InvalidParameter: ``target`` is not a rigid transform.
        InvalidFrame: (when evaluated) the robot has no such frame.
    """

    def __init__(
        self,
        frame: str,
        target: pin.SE3 | NDArray[np.float64],
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(gain, weight, name)
        self.frame = check_name("frame", frame)
        self.target = target

    @property
    def target(self) -> pin.SE3:
        """Target placement (a copy).

        Set: a ``pin.SE3`` or a 4×4 matrix, checked and copied.
        """
        return pin.SE3(self._target)

    @target.setter
    def target(self, value: pin.SE3 | NDArray[np.float64]) -> None:
        self._target = as_se3("target", value)
        # T*⁻¹ T_WF, made once per robot update for error and jacobian alike: the robot's
        # FrameState it was made from, and the transform
        self._relative_to: tuple[FrameState, pin.SE3] | None = None

    def set_target(self, target: pin.SE3 | NDArray[np.float64]) -> None:
        """Replace the target placement (copied)."""
        self.target = target

    def _relative(self, robot: Robot) -> tuple[pin.SE3, NDArray[np.float64]]:
        """``(T*⁻¹ T_WF, ᶠJ_F)``: the frame seen from the target, and its LOCAL Jacobian.

        Computed once per robot update (the robot hands out a new :class:`FrameState` after
        each) and target.
        """
        state = robot.frame_state(self.frame)
        memo = self._relative_to
        if memo is None or memo[0] is not state:
            memo = self._relative_to = (state, self._target.actInv(pin.SE3(state.transform)))
        return memo[1], state.jacobian

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``log6(T*⁻¹ T)`` [m, rad], shape ``(6,)``."""
        return np.array(pin.log6(self._relative(robot)[0]).vector)

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``Jlog6 · J_F``, shape ``(6, nv)``."""
        T, J = self._relative(robot)
        return pin.Jlog6(T) @ J
