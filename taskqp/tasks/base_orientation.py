"""The orientation of a floating base (a humanoid's pelvis, a quadruped's trunk) toward a target."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._validation import RobotBinding, check_name, check_type
from ..exceptions import InvalidInput
from ..task import Task
from .frame_orientation import FrameOrientation

if TYPE_CHECKING:
    from ..robot import Robot

FLOATING_ROOTS = ("JointModelFreeFlyer", "JointModelPlanar")
"""The root joints of a floating base: a free flyer, or a planar joint (a mobile base)."""

_SERIES = 1e-3  # [rad] below this tilt, θ/sin θ and its derivative from their series
_TINY = 1e-9  # sin θ at the half-turn, where the tilt axis is undefined (see _tilt)

_HORIZONTAL = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
"""``S [e_z]×``: the x, y rows of ``e_z × w``, ``(−w_y, w_x)``."""


def has_floating_base(robot: Robot) -> bool:
    """Whether the robot's first joint is a free flyer or a planar joint on the world."""
    model = robot.model
    return model.njoints > 1 and model.joints[1].shortname() in FLOATING_ROOTS


def base_frame(robot: Robot) -> str:
    """The first BODY frame of the root joint: the base link (``base_link``, ``pelvis``).

    Raises:
        InvalidInput: The robot has no floating base, or its root joint carries no body.
    """
    _check_floating_base(robot)
    model = robot.model
    for frame in model.frames:
        if frame.parentJoint == 1 and frame.type == pin.FrameType.BODY:
            return str(frame.name)
    raise InvalidInput(
        f"robot {robot.name!r}: expected a BODY frame on the root joint {model.names[1]!r} "
        f"(the base link), found none; pass frame= to name the base's frame"
    )


def _check_floating_base(robot: Robot) -> None:
    """Raise unless the robot's first joint is a free flyer or a planar joint."""
    if has_floating_base(robot):
        return
    model = robot.model
    root = (
        f"its first joint {model.names[1]!r} is a {model.joints[1].shortname()}"
        if model.njoints > 1
        else "it has no joint"
    )
    raise InvalidInput(
        f"robot {robot.name!r}: expected a floating base (a free-flyer or planar root joint: "
        f"tq.robots.load(..., floating_base=True)), got a fixed base ({root})"
    )


def _tilt(w: NDArray[np.float64]) -> tuple[NDArray[np.float64], float, float]:
    """``g = (−w_y, w_x)``, ``f = θ / sin θ`` and ``f′ = df/d(cos θ)`` for a unit ``w``.

    ``θ`` is the angle between ``e_z`` and ``w``, ``sin θ = |g|``, ``cos θ = w_z``. Below
    ``_SERIES`` [rad], ``f = 1 + θ²/6`` and ``f′ = −(1/3 + 2θ²/15)`` (their series, to
    ``O(θ⁴)``). At the half-turn (``w = −e_z``) the axis is undefined: ``g`` takes world x at
    ``sin θ = _TINY``, so the error is ``(π, 0)`` and the rows are large but finite.
    """
    g = np.array([-w[1], w[0]])
    s, c = math.hypot(g[0], g[1]), float(w[2])
    theta = math.atan2(s, c)
    if theta < _SERIES:
        t2 = theta * theta
        return g, 1.0 + t2 / 6.0, -(1.0 / 3.0 + 2.0 * t2 / 15.0)
    if s < _TINY:  # θ = π: any horizontal axis is a shortest tilt; take world x
        s, g = _TINY, np.array([_TINY, 0.0])
    return g, theta / s, -(s - theta * c) / s**3


class BaseOrientation(Task):
    r"""Drive a floating base's orientation ``R = R_{WB}(q)`` to a target ``R*`` (world).

    The base is the body of the root joint (a free flyer, or a planar joint): its first BODY
    frame (``base_link`` on Talos, ``pelvis`` on G1, ``base`` on Go2), or ``frame``.

    **3-D** (default): :class:`FrameOrientation` on the base frame, 3 rows [rad]:

    .. math::

        e = \log_3(R^{*T} R),\qquad J = J_{\log_3}(R^{*T} R)\,{}^B\!J_B^{\,ang}(q)

    **Upright** (``upright=True``): the tilt only, 2 rows [rad], the rotation about the
    base's vertical (its yaw) left free. With ``w = R R^{*T} e_z`` (the direction in which
    the base now carries the up axis the target gives it; ``e_z`` when upright) and ``θ`` the
    angle between ``e_z`` and ``w`` (``cos θ = w_z``), the error is the tilt as a rotation
    vector in world axes, that of the smallest rotation taking ``e_z`` to ``w``:

    .. math::

        e = f(\cos θ)\, S\,(e_z \times w) = \frac{θ}{\sin θ}\,(−w_y,\ w_x),\qquad
        J = −D\,[w]_\times\, R\,{}^B\!J_B^{\,ang}(q),\\
        D = \frac{\partial e}{\partial w} = f\, S[e_z]_\times + f'\,S(e_z \times w)\, e_z^T
        = \begin{pmatrix} 0 & −f & −f' w_y \\ f & 0 & f' w_x \end{pmatrix}

    with ``S`` the x, y rows, ``f = θ/\sin θ`` and ``f′ = df/d\cos θ = −(\sin θ − θ\cos θ)/\sin^3θ``
    (their series near ``θ = 0``), since ``ẇ = ω_W × w = −[w]_× R ω``. ``|e| = θ``, the
    tilt angle: a roll ``α`` about world x gives ``e = (α, 0)``, a pitch ``β`` about world y
    ``e = (0, β)``, and at ``e = 0`` the rows are the world x, y rates of the base's
    rotation. ``e = 0`` exactly when ``R = R_z(ψ) R*`` for some yaw ``ψ``: only the tilt of
    ``R*`` counts. The rows have rank 2 at every tilt below a half-turn; at ``θ = π`` (the
    base upside down with respect to the target) the tilt axis is undefined, and the error
    takes world x. On a planar base, ``R`` only turns about ``e_z``: the 3-D rows reduce to
    its heading, and the upright rows are zero (a tilted ``R*`` is out of its reach).

    Args:
        robot: The robot (its root joint must be a free flyer or a planar joint).
        target: Target rotation ``R*`` ``(3, 3)``, world (copied); if None, the base
            frame's orientation at ``robot.home``.
        upright: The tilt only (2 rows) instead of the full orientation (3 rows).
        frame: The base's frame, if not the root joint's first BODY frame.
        gain: ``λ`` [1/s].
        weight: Weight within the level.
        name: Name in reports.

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`, ``frame`` not a non-empty
            string, ``upright`` not a bool, or ``target`` not real numbers.
        InvalidInput: The robot has no floating base (a fixed-base arm).
        InvalidFrame: ``frame`` is not a frame of the robot (the error lists them).
        InvalidShape: ``target`` is not 3×3.
        NonFiniteValue: ``target`` holds NaN or inf.
        InvalidParameter: ``target`` is not a rotation.
        WrongRobot: (from :meth:`error`, :meth:`jacobian`) evaluated on another robot than
            its own.
    """

    def __init__(
        self,
        robot: Robot,
        target: ArrayLike | None = None,
        upright: bool = False,
        frame: str | None = None,
        gain: float = 1.0,
        weight: float = 1.0,
        name: str | None = None,
    ):
        self._binding = RobotBinding(robot)  # checks that it is a Robot
        super().__init__(gain, weight, name)
        check_type("upright", upright, (bool, np.bool_), "True or False")
        self._upright = bool(upright)
        _check_floating_base(robot)
        frame = base_frame(robot) if frame is None else check_name("frame", frame)
        fid = robot.frame_id(frame)  # InvalidFrame now rather than at the first step
        if target is None:
            data = robot.model.createData()
            pin.framesForwardKinematics(robot.model, data, robot.home)
            target = data.oMf[fid].rotation.copy()
        self._orientation = FrameOrientation(frame, target)  # the 3-D error, checked target

    @property
    def frame(self) -> str:
        """The base's frame."""
        return self._orientation.frame

    @property
    def upright(self) -> bool:
        """Whether the task holds the tilt only (2 rows), the yaw left free."""
        return self._upright

    @property
    def target(self) -> NDArray[np.float64]:
        """The target rotation ``R*`` ``(3, 3)``, world frame.

        Set: checked and copied.
        """
        return self._orientation.target

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._orientation.target = value

    def set_target(self, target: ArrayLike) -> None:
        """Replace the target rotation (copied)."""
        self.target = target

    def _up(
        self, robot: Robot
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``w = R R*ᵀ e_z``, ``R`` and the base's LOCAL angular Jacobian ``(3, nv)``."""
        T, J = robot.frame_state(self.frame)
        R = T[:3, :3]
        return R @ self.target[2], R, J[3:]  # R*ᵀ e_z is the third row of R*

    def error(self, robot: Robot) -> NDArray[np.float64]:
        """``log3(R*ᵀ R)`` ``(3,)``, or the tilt ``(θ/sin θ)(−w_y, w_x)`` ``(2,)`` [rad].

        Raises:
            WrongRobot: ``robot`` is another model than the task was built for.
        """
        self._binding.check(robot, self)
        if not self._upright:
            return self._orientation.error(robot)
        g, f, _ = _tilt(self._up(robot)[0])
        return f * g

    def jacobian(self, robot: Robot) -> NDArray[np.float64]:
        """``Jlog3 · J_B^ang`` ``(3, nv)``, or ``−D [w]× R J_B^ang`` ``(2, nv)``.

        Raises:
            WrongRobot: ``robot`` is another model than the task was built for.
        """
        self._binding.check(robot, self)
        if not self._upright:
            return self._orientation.jacobian(robot)
        w, R, J = self._up(robot)
        g, f, df = _tilt(w)
        D = f * _HORIZONTAL
        D[:, 2] = df * g
        return -(D @ pin.skew(w)) @ (R @ J)
