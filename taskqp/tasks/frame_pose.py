"""Full pose of a frame: position and orientation toward a target placement."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import is_rotation
from ..exceptions import InvalidInput
from ..task import Rows, Task

if TYPE_CHECKING:
    from ..robot import Robot


def _as_se3(name: str, value: pin.SE3 | NDArray[np.float64]) -> pin.SE3:
    """A copy of an SE3 (or a 4×4 homogeneous matrix), checked finite and rigid."""
    if isinstance(value, pin.SE3):
        T = pin.SE3(value)
    else:
        M = np.asarray(value, dtype=float)
        if M.shape != (4, 4):
            raise InvalidInput(f"{name}: expected a pin.SE3 or a 4×4 matrix, got shape {M.shape}")
        T = pin.SE3(M)
    R = T.rotation
    if not (np.isfinite(T.translation).all() and np.isfinite(R).all()):
        raise InvalidInput(f"{name}: expected finite values, got NaN or inf")
    if not is_rotation(R):
        raise InvalidInput(f"{name}: expected a rotation matrix (orthonormal, det = +1)")
    return T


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
    """

    def __init__(
        self,
        frame: str,
        target: pin.SE3,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(gain, weight, name)
        self.frame = str(frame)
        self._target = _as_se3("target", target)

    @property
    def target(self) -> pin.SE3:
        """Target placement (a copy)."""
        return pin.SE3(self._target)

    def set_target(self, target: pin.SE3) -> None:
        """Replace the target placement (copied)."""
        self._target = _as_se3("target", target)

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``log6(T*⁻¹ T)`` [m, rad], shape ``(6,)``."""
        return np.array(pin.log6(self._target.actInv(robot.frame_placement(self.frame))).vector)

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``Jlog6 · J_F``, shape ``(6, nv)``."""
        T = self._target.actInv(robot.frame_placement(self.frame))
        return pin.Jlog6(T) @ robot.frame_jacobian(self.frame, pin.ReferenceFrame.LOCAL)

    def linearize(self, robot: Robot) -> Rows:
        """Rows ``J q̇ = −λ e``, from one frame look-up."""
        fid = robot.frame_id(self.frame)
        T = self._target.actInv(robot.data.oMf[fid])
        target = self.desired_rate(pin.log6(T).vector)
        J = pin.getFrameJacobian(robot.model, robot.data, fid, pin.ReferenceFrame.LOCAL)
        return Rows(np.dot(pin.Jlog6(T), J), target, target, self.row_weights(6))
