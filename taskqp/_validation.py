"""Checks applied where values enter taskqp; each raises a named error saying what was expected.

One helper per kind of check: a real number in a range (:func:`check_number`), an integer in a
range (:func:`check_integer`), a non-empty name (:func:`check_name`), an instance of a class
(:func:`check_type`), real arrays of a shape (:func:`real_array`, :func:`as_vector`,
:func:`as_points`), rotations and rigid transforms (:func:`as_rotation`, :func:`as_se3`),
times in order (:func:`as_times`), and the robot a task was built for (:class:`RobotBinding`).
The messages read ``"<name>: expected <what>, got <value>"``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .exceptions import (
    InvalidParameter,
    InvalidShape,
    InvalidType,
    NonFiniteValue,
    WrongRobot,
)

if TYPE_CHECKING:
    from .robot import Robot
    from .task import Task

_INF = math.inf
_NOT_NUMBERS = (bool, np.bool_, str, bytes, complex, np.complexfloating)


def _bounds_text(kind: str, low: float, high: float, low_open: bool, high_open: bool) -> str:
    """``"a finite number > 0"``, ``"an integer in [1, 320]"``: the range in words."""
    if low == -_INF and high == _INF:
        return kind
    if high == _INF:
        return f"{kind} {'>' if low_open else '>='} {low:g}"
    if low == -_INF:
        return f"{kind} {'<' if high_open else '<='} {high:g}"
    return f"{kind} in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"


def check_number(
    name: str,
    value: object,
    low: float = -_INF,
    high: float = _INF,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> float:
    """Return ``value`` as a float, checked to be a finite real number within its bounds.

    Args:
        name: The parameter's name, for the message.
        value: The value received.
        low: Lower bound (none by default).
        high: Upper bound (none by default).
        low_open: ``low`` itself is refused.
        high_open: ``high`` itself is refused.
        unit: Unit shown in the message (e.g. ``"s"``).

    Raises:
        InvalidParameter: Not a real number (text, a bool, a complex number), NaN or inf,
            or out of bounds.
    """
    if type(value) is float:  # the common case, e.g. dt at every step
        number = value
    else:
        try:
            if isinstance(value, _NOT_NUMBERS) or np.ndim(value) != 0:  # type: ignore[arg-type]
                raise TypeError
            number = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):  # (np.ndim of a ragged nesting: ValueError)
            number = math.nan
    if not (
        math.isfinite(number)
        and (low < number if low_open else low <= number)
        and (number < high if high_open else number <= high)
    ):
        expected = _bounds_text("a finite number", low, high, low_open, high_open)
        raise InvalidParameter(name, value, expected + (f" [{unit}]" if unit else ""))
    return number


def check_positive(name: str, value: object, allow_zero: bool = False, unit: str = "") -> float:
    """Return ``value`` as a float if finite and > 0 (or >= 0 when ``allow_zero``).

    Raises:
        InvalidParameter: Not a finite real number, negative, or zero when not allowed.
    """
    return check_number(name, value, 0.0, low_open=not allow_zero, unit=unit)


def check_integer(name: str, value: object, low: float = -_INF, high: float = _INF) -> int:
    """Return ``value`` as an int, checked to be an integer (not a bool, not a float) in range.

    Raises:
        InvalidParameter: Not an integer, or outside ``[low, high]``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        ok = False
    else:
        ok = bool(low <= value <= high)
    if not ok:
        raise InvalidParameter(name, value, _bounds_text("an integer", low, high, False, False))
    return int(value)  # type: ignore[call-overload]


def check_name(name: str, value: object) -> str:
    """Return ``value`` if it is a non-empty string (a frame, joint, site or geometry name).

    Raises:
        InvalidType: Not a string, or empty.
    """
    if not isinstance(value, str) or not value:
        raise InvalidType(name, "a non-empty name (str)", value)
    return value


def check_type(name: str, value: object, cls: type | tuple[type, ...], expected: str) -> None:
    """Check that ``value`` is an instance of ``cls`` (``expected`` says it in words).

    Raises:
        InvalidType: It is not.
    """
    if not isinstance(value, cls):
        raise InvalidType(name, expected, value)


def real_array(
    name: str, value: object, shape: tuple[int | str, ...], what: str = ""
) -> NDArray[np.float64]:
    """A C-ordered float copy of ``value``, refusing text, complex numbers and ragged nestings.

    Args:
        name: The argument's name, for the message.
        value: The value received.
        shape: The expected shape, for the message only (the caller checks it).
        what: What the array stands for, for the message (real numbers by default).

    Raises:
        InvalidType: ``value`` does not hold real numbers in a regular array.
    """
    expected = what or f"real numbers of shape {shape}"
    if isinstance(value, (str, bytes)):
        raise InvalidType(name, expected, value)
    try:
        array = np.asarray(value)
    except ValueError:  # a ragged nesting
        raise InvalidType(name, expected, value) from None
    if array.dtype.kind not in "biuf":  # bool, integer, unsigned, float
        raise InvalidType(name, expected, value)
    return np.array(array, dtype=float, order="C")


def all_finite(array: NDArray[np.float64]) -> bool:
    """Whether every entry is finite; cheap for the small vectors of a control step.

    A sum of finite floats is finite unless it overflows, and any NaN or inf makes it
    NaN or inf: a finite sum proves the array finite, and only a non-finite one pays for
    the entry-wise test.
    """
    if array.size <= 64 and math.isfinite(sum(array.ravel().tolist())):
        return True
    return bool(np.isfinite(array).all())


def as_vector(name: str, value: ArrayLike, size: int | None = None) -> NDArray[np.float64]:
    """Return a finite float copy of a 1-D array of real numbers, checking its length.

    Raises:
        InvalidType: Not real numbers (text, complex).
        InvalidShape: Not 1-D, or not ``size`` entries.
        NonFiniteValue: An entry is NaN or inf.
    """
    if type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == 1:
        if (size is None or value.shape[0] == size) and all_finite(value):
            return value.copy()  # the common case in a loop: q, q̇ as the schemes give them
    expected = (size if size is not None else "n",)
    array = real_array(name, value, expected)
    if array.ndim != 1 or (size is not None and array.shape[0] != size):
        raise InvalidShape(name, expected, array.shape)
    if not all_finite(array):
        raise NonFiniteValue(name)
    return array


def as_points(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Return a finite (k, 3) float copy, C-ordered; a single point (3,) becomes (1, 3).

    Raises:
        InvalidType: Not real numbers (text, complex).
        InvalidShape: Not ``(k, 3)`` with ``k ≥ 1``, nor ``(3,)``.
        NonFiniteValue: A coordinate is NaN or inf.
    """
    array = real_array(name, value, ("k", 3))
    if array.ndim == 1:
        array = array.reshape(1, -1)
    if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] == 0:
        raise InvalidShape(name, ("k", 3), array.shape)
    if not all_finite(array):
        raise NonFiniteValue(name)
    return array


def as_times(name: str, value: object, size: int) -> tuple[float, ...]:
    """``size`` finite times >= 0 [s] in non-decreasing order, as a tuple of floats.

    Raises:
        InvalidType: Not a sequence of numbers.
        InvalidShape: Not ``size`` of them.
        InvalidParameter: A time is NaN, inf, negative, or earlier than the one before.
    """
    times = real_array(name, value, (size,))
    if times.shape != (size,):
        raise InvalidShape(name, (size,), times.shape)
    out = tuple(
        check_positive(f"{name}[{k}]", t, allow_zero=True, unit="s")
        for k, t in enumerate(times.tolist())
    )
    for k in range(1, size):
        if out[k] < out[k - 1]:
            raise InvalidParameter(
                f"{name}[{k}]", out[k], f"a time >= {name}[{k - 1}] ({out[k - 1]:g} s)"
            )
    return out


def is_rotation(R: NDArray[np.float64], tol: float = 1e-6) -> bool:
    """Whether ``R`` is orthonormal with determinant +1 (cheap enough for every control step)."""
    (a, b, c), (d, e, f), (g, h, i) = R.tolist()
    # columns of unit length and orthogonal, then det = +1
    if (
        abs(a * a + d * d + g * g - 1.0) > tol
        or abs(b * b + e * e + h * h - 1.0) > tol
        or abs(c * c + f * f + i * i - 1.0) > tol
        or abs(a * b + d * e + g * h) > tol
        or abs(a * c + d * f + g * i) > tol
        or abs(b * c + e * f + h * i) > tol
    ):
        return False
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) > 0.0


def as_rotation(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """A ``(3, 3)`` float copy of a rotation matrix, checked finite and orthonormal, det +1.

    Raises:
        InvalidType: Not real numbers.
        InvalidShape: Not ``(3, 3)``.
        NonFiniteValue: An entry is NaN or inf.
        InvalidParameter: Not a rotation (scaled, sheared, or a reflection).
    """
    what = "a 3×3 rotation matrix"
    R = real_array(name, value, (3, 3), what)
    if R.shape != (3, 3):
        raise InvalidShape(name, (3, 3), R.shape, what)
    if not all_finite(R):
        raise NonFiniteValue(name)
    if not is_rotation(R):
        raise InvalidParameter(name, R.tolist(), "a rotation matrix (orthonormal, det = +1)")
    return R


def as_se3(name: str, value: object) -> pin.SE3:
    """A copy of a rigid transform given as a ``pin.SE3`` or a 4×4 homogeneous matrix.

    The matrix's last row must be ``(0, 0, 0, 1)`` and its rotation block a rotation.

    Raises:
        InvalidType: Neither a ``pin.SE3`` nor real numbers.
        InvalidShape: A matrix that is not 4×4.
        NonFiniteValue: An entry is NaN or inf.
        InvalidParameter: Not a rigid transform (a scaled or sheared rotation, a reflection,
            a last row other than ``(0, 0, 0, 1)``).
    """
    what = "a pin.SE3 or a 4×4 homogeneous matrix"
    if isinstance(value, pin.SE3):
        M = np.array(value.homogeneous)
    else:
        M = real_array(name, value, (4, 4), what)
        if M.ndim != 2:
            raise InvalidType(name, what, value)
        if M.shape != (4, 4):
            raise InvalidShape(name, (4, 4), M.shape, what)
    if not all_finite(M):
        raise NonFiniteValue(name)
    if M[3].tolist() != [0.0, 0.0, 0.0, 1.0] or not is_rotation(M[:3, :3]):
        raise InvalidParameter(
            name,
            M.tolist(),
            "a rigid transform (a rotation: orthonormal, det = +1; last row 0 0 0 1)",
        )
    return pin.SE3(M[:3, :3].copy(), M[:3, 3].copy())


def robot_signature(robot: Robot) -> dict[str, object]:
    """What makes two robots the same for a task: name, dimensions, joints and limits."""
    return {
        "name": robot.name,
        "nq": robot.nq,
        "nv": robot.nv,
        "joints": tuple(robot.joint_names),
        "position limits": (tuple(robot.lower.tolist()), tuple(robot.upper.tolist())),
        "velocity limits": tuple(robot.velocity_limits.tolist()),
    }


class RobotBinding:
    """The robot a task was built for, and a check that a task is evaluated on it.

    The check is an identity test; only another robot object pays for the comparison of
    its :func:`robot_signature` (and the names of the collision pairs the task uses, if
    any), and is then accepted when the two agree (a second load of the same model).

    Args:
        robot: The robot the task was built for.
        pairs: Collision pair indices the task reads (their names must agree too).

    Raises:
        InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
    """

    __slots__ = ("_pair_names", "_pairs", "_robot", "_signature")

    def __init__(self, robot: Robot, pairs: Sequence[int] = ()):
        from .robot import Robot

        check_type("robot", robot, Robot, "a taskqp.Robot")
        self._robot = robot
        self._signature = robot_signature(robot)
        self._pairs = list(pairs)
        self._pair_names = self._names(robot)

    def _names(self, robot: Robot) -> list[tuple[str, str]] | None:
        names = robot.collision.pair_names
        if self._pairs and max(self._pairs) >= len(names):
            return None
        return [names[k] for k in self._pairs]

    def check(self, robot: object, task: Task) -> None:
        """Raise unless ``robot`` is the robot ``task`` was built for (or the same model).

        Raises:
            InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
            WrongRobot: Another model (name, joints, limits or collision pairs differ).
        """
        if robot is self._robot:
            return
        from .robot import Robot

        check_type("robot", robot, Robot, "a taskqp.Robot")
        robot = cast(Robot, robot)
        signature = robot_signature(robot)
        for key, value in self._signature.items():
            if signature[key] != value:
                expected = str(self._signature["name"])
                raise WrongRobot(task.name, expected, robot.name, key)
        if self._names(robot) != self._pair_names:
            expected = str(self._signature["name"])
            raise WrongRobot(task.name, expected, robot.name, "collision pairs")
        self._robot = robot  # the same model: the next calls take the identity test
