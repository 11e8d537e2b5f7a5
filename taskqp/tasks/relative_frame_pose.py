"""The pose of one frame with respect to another: two hands on one object, say."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import as_se3, check_name
from ..exceptions import InvalidInput
from ..task import Task

if TYPE_CHECKING:
    from ..robot import Robot


class RelativeFramePose(Task):
    r"""Drive frame ``B``'s placement in frame ``A``, ``T_AB = T_WA⁻¹ T_WB``, to a target.

    .. math::

        e = \log_6(T_{AB}^{*-1} T_{AB}(q)),\qquad
        J = J_{\log_6}(T_{AB}^{*-1} T_{AB})\,\bigl({}^B\!J_B − \mathrm{Ad}(T_{AB}^{-1})\,
        {}^A\!J_A\bigr)

    ``ᴮJ_B`` and ``ᴬJ_A`` are the frames' LOCAL Jacobians: the bracket is the twist of ``B``
    relative to ``A``, in ``B``. A motion that carries both frames alike (the whole robot
    moved by its free flyer) changes nothing: the error is the object held between them,
    wherever it is carried.

    Args:
        frame: Frame ``B`` (the one placed).
        reference: Frame ``A`` (the one it is placed in).
        target: ``T_AB*`` (copied).
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``frame`` or ``reference`` is not a non-empty string, or ``target``
            neither a ``pin.SE3`` nor a matrix.
        InvalidShape: ``target`` is a matrix that is not 4×4.
        NonFiniteValue: ``target`` holds NaN or inf.
        InvalidParameter: ``target`` is not a rigid transform.
        InvalidInput: ``reference`` is ``frame``.
        InvalidFrame: (when evaluated) the robot has no such frame.
    """

    def __init__(
        self,
        frame: str,
        reference: str,
        target: pin.SE3,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        super().__init__(gain, weight, name)
        self.frame = check_name("frame", frame)
        self.reference = check_name("reference", reference)
        if self.reference == self.frame:  # T_AA is the identity, whatever the robot does
            raise InvalidInput(
                f"reference: expected a frame other than the one placed, got {reference!r} twice"
            )
        self.target = target

    @property
    def target(self) -> pin.SE3:
        """``T_AB*``.

        Set: checked and copied.
        """
        return self._target

    @target.setter
    def target(self, value: pin.SE3) -> None:
        self._target = as_se3("target", value)

    def set_target(self, target: pin.SE3) -> None:
        """Replace the target ``T_AB*`` (copied)."""
        self.target = target

    def placement(self, robot: Robot) -> pin.SE3:
        """``T_AB = T_WA⁻¹ T_WB`` at the current state."""
        return robot.frame_placement(self.reference).actInv(robot.frame_placement(self.frame))

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``log6(T_AB*⁻¹ T_AB)`` [m, rad], shape ``(6,)``."""
        return np.array(pin.log6(self._target.actInv(self.placement(robot))).vector)

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``Jlog6 · (ᴮJ_B − Ad(T_AB⁻¹) ᴬJ_A)``, shape ``(6, nv)``."""
        T_ab = self.placement(robot)
        relative = robot.frame_jacobian(self.frame) - T_ab.inverse().action @ robot.frame_jacobian(
            self.reference
        )
        return pin.Jlog6(self._target.actInv(T_ab)) @ relative
