"""Exceptions of taskqp: one root, subclasses that carry the data of the problem."""

from __future__ import annotations

from collections.abc import Sequence


class TaskQPError(Exception):
    """Root of every error raised by taskqp."""


class InvalidInput(TaskQPError, ValueError):
    """A value given by the caller has the wrong shape, is not finite, or is out of range."""


class InvalidShape(InvalidInput):
    """An array does not have the expected shape.

    Attributes:
        name: Name of the argument.
        expected: Expected shape.
        actual: Shape received.
        what: What the array stands for, if the shape alone does not say it.
    """

    def __init__(
        self,
        name: str,
        expected: tuple[int | str, ...],
        actual: tuple[int, ...],
        what: str = "",
    ):
        self.name = name
        self.expected = expected
        self.actual = actual
        if what:  # e.g. "a 4×4 homogeneous matrix"
            super().__init__(f"{name}: expected {what} (shape {expected}), got shape {actual}")
        else:
            super().__init__(f"{name}: expected shape {expected}, got {actual}")


class NonFiniteValue(InvalidInput):
    """An array holds NaN or infinite values.

    Attributes:
        name: Name of the argument.
    """

    def __init__(self, name: str):
        self.name = name
        super().__init__(f"{name}: expected finite values, got NaN or inf")


def _short(value: object) -> str:
    """``repr(value)``, shortened to fit an error message."""
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class InvalidParameter(InvalidInput):
    """A scalar parameter is not a number, not finite, not an integer, or out of its range.

    Attributes:
        name: Name of the parameter.
        value: Value received.
        expected: What it had to be (e.g. ``"a finite number > 0 [s]"``).
    """

    def __init__(self, name: str, value: object, expected: str = "a finite number > 0"):
        self.name = name
        self.value = value
        self.expected = expected
        super().__init__(f"{name}: expected {expected}, got {_short(value)}")


InvalidGain = InvalidParameter
"""The former name of :class:`InvalidParameter` (raised for gains, weights and every other
scalar parameter), kept so that code catching it keeps working."""


class InvalidType(InvalidInput):
    """A value is not of the expected kind (text or complex numbers where reals are expected).

    Also a list where a :class:`~taskqp.Stack` is expected, an int where a name is.

    Attributes:
        name: Name of the argument.
        expected: What it had to be.
        value: Value received.
    """

    def __init__(self, name: str, expected: str, value: object):
        self.name = name
        self.expected = expected
        self.value = value
        super().__init__(f"{name}: expected {expected}, got {type(value).__name__} {_short(value)}")


class WrongRobot(InvalidInput):
    """A task built for one robot is evaluated on another.

    Attributes:
        task: The task's name.
        expected: Name of the robot the task was built for.
        actual: Name of the robot it was given.
        difference: What differs between the two (``"name"``, ``"joints"``, ...).
    """

    def __init__(self, task: str, expected: str, actual: str, difference: str):
        self.task = task
        self.expected = expected
        self.actual = actual
        self.difference = difference
        super().__init__(
            f"task {task!r}: built for robot {expected!r}, got robot {actual!r} (they differ "
            f"in {difference}); build the task with the robot it runs on"
        )


class InvalidModelFile(InvalidInput):
    """A robot description file (URDF, SRDF) cannot be read.

    It is missing, malformed or empty, or names a mesh that cannot be found.

    Attributes:
        path: The file.
        reason: What the parser reported.
    """

    def __init__(self, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"robot file {path!r}: expected a readable robot description, {reason}")


class InvalidPlane(InvalidInput):
    """A plane has a zero or non-finite normal.

    Attributes:
        coefficients: The (a, b, c, d) received.
    """

    def __init__(self, coefficients: Sequence[object]):
        self.coefficients = tuple(coefficients)
        a, b, c, d = (repr(v) if not isinstance(v, (int, float)) else v for v in coefficients)
        super().__init__(
            f"plane (a, b, c, d) = ({a}, {b}, {c}, {d}): "
            "expected a finite, non-zero normal (a, b, c)"
        )


class InvalidFrame(TaskQPError, KeyError):
    """A frame name is not in the robot model.

    Attributes:
        frame: The name asked for.
        valid: Every frame name of the model.
    """

    def __init__(self, frame: str, valid: Sequence[str]):
        self.frame = frame
        self.valid = list(valid)
        super().__init__(f"unknown frame {frame!r}; valid frames: {', '.join(self.valid)}")

    def __str__(self) -> str:  # KeyError quotes its message otherwise
        return str(self.args[0])


class InvalidJoint(TaskQPError, KeyError):
    """A joint name or index is not in the robot model.

    Attributes:
        joint: The name or index asked for.
        valid: Every actuated joint name of the model.
    """

    def __init__(self, joint: str | int, valid: Sequence[str]):
        self.joint = joint
        self.valid = list(valid)
        super().__init__(f"unknown joint {joint!r}; valid joints: {', '.join(self.valid)}")

    def __str__(self) -> str:
        return str(self.args[0])


class UnknownRobot(TaskQPError, KeyError):
    """A robot name is neither a known model nor an existing URDF path.

    Attributes:
        name: The name asked for.
        known: The names of the models that ship with taskqp.
    """

    def __init__(self, name: str, known: Sequence[str]):
        self.name = name
        self.known = list(known)
        super().__init__(
            f"unknown robot {name!r}: expected one of {', '.join(self.known)} or a URDF path"
        )

    def __str__(self) -> str:
        return str(self.args[0])


class ToolNotSupported(InvalidInput):
    """A robot that cannot carry the paper's tool (gripper, held part, depth sensor) was given.

    The paper's scenarios need it, and ``tq.robots.load(name, tool=True)`` mounts it on the
    flange of the arms that can carry it.

    Attributes:
        robot: The robot's name (or the URDF path) given.
        supported: The names of the arms that can carry the tool.
    """

    def __init__(self, robot: str, supported: Sequence[str]):
        self.robot = robot
        self.supported = list(supported)
        super().__init__(
            f"robot {robot!r} cannot carry the paper's tool (gripper, part and depth sensor "
            f"on its flange): expected one of {', '.join(self.supported)}"
        )


class UnknownScheme(TaskQPError, ValueError):
    """A scheme name is not one of taskqp's schemes.

    Attributes:
        name: The name asked for.
        known: The scheme names.
    """

    def __init__(self, name: str, known: Sequence[str]):
        self.name = name
        self.known = list(known)
        super().__init__(f"unknown scheme {name!r}: expected one of {', '.join(self.known)}")


class UnknownSolver(TaskQPError, ValueError):
    """A QP back-end is not installed or not known.

    Attributes:
        name: The name asked for.
        available: The back-ends the scheme can use here.
    """

    def __init__(self, name: str, available: Sequence[str]):
        self.name = name
        self.available = list(available)
        super().__init__(
            f"QP solver {name!r} is not available: expected one of {', '.join(self.available)}"
        )


class InequalityNotSupported(TaskQPError):
    """A scheme that handles only equality tasks was given an inequality task.

    Attributes:
        scheme: The scheme name.
        task: The task's name.
        level: The priority level the task sits in.
    """

    def __init__(self, scheme: str, task: str, level: int):
        self.scheme = scheme
        self.task = task
        self.level = level
        super().__init__(
            f"scheme {scheme!r} handles equality tasks only, but level {level} holds the "
            f"inequality task {task!r}; use scheme='hqp' (or 'weighted') for inequalities"
        )


class SolverFailed(TaskQPError):
    """A QP back-end returned no usable solution.

    Attributes:
        solver: Name of the back-end.
        level: The priority level being solved (None for a single QP).
        status: The raw status the back-end reported.
    """

    def __init__(self, solver: str, level: int | None, status: object):
        self.solver = solver
        self.level = level
        self.status = status
        where = f" at level {level}" if level is not None else ""
        super().__init__(f"QP solver {solver!r} failed{where}: status {status!r}")


class InvalidSolverOption(InvalidInput):
    """A solver option the chosen QP back-end does not accept.

    Attributes:
        solver: Name of the back-end.
        unknown: The option names it does not accept.
        accepted: The option names it accepts.
    """

    def __init__(self, solver: str, unknown: Sequence[str], accepted: Sequence[str]):
        self.solver = solver
        self.unknown = list(unknown)
        self.accepted = list(accepted)
        super().__init__(
            f"solver_options: {solver!r} does not accept {', '.join(map(repr, unknown))}; "
            f"expected some of: {', '.join(accepted)}"
        )
