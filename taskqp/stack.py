"""Stack: tasks in strict priority levels, index 0 the highest; tasks can be switched on and off."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from . import _compiled
from ._validation import all_finite, check_type
from .exceptions import InvalidInput, InvalidShape, InvalidType, NonFiniteValue
from .robot import Robot
from .task import Rows, Task


class LevelRows:
    """The rows of one priority level: one :class:`Rows` per task in play.

    Attributes:
        index: Priority level (0 = highest).
        tasks: The level's tasks in play: enabled, of positive weight.
        parts: Their rows, one block per task.
        size: Number of rows.
    """

    __slots__ = ("_nv", "_rows", "index", "parts", "size", "tasks")

    def __init__(self, index: int, tasks: list[Task], parts: list[Rows], nv: int):
        self.index = index
        self.tasks = tasks
        self.parts = parts
        self._nv = nv
        self._rows: Rows | None = None
        size = 0
        for p in parts:
            size += len(p.A)
        self.size = size

    @property
    def rows(self) -> Rows:
        """The level's rows stacked in one block (computed once, on first use)."""
        if self._rows is None:
            self._rows = _stacked(self.parts, self._nv, [self])
        return self._rows

    @property
    def slices(self) -> list[slice]:
        """The rows of each task in :attr:`rows`."""
        out = []
        start = 0
        for p in self.parts:
            out.append(slice(start, start + p.size))
            start += p.size
        return out


def _stack(parts: Sequence[Rows], nv: int) -> Rows:
    if len(parts) == 1:
        part = parts[0]
        shape = part.A.shape
        m = shape[0]
        if not (
            shape == (m, nv) and part.lower.shape == part.upper.shape == part.weight.shape == (m,)
        ):
            raise InvalidInput(
                f"rows: expected A ({m}, {nv}) and one lower bound, upper bound and weight "
                f"per row, got A {shape}, lower {part.lower.shape}, upper "
                f"{part.upper.shape}, weight {part.weight.shape}"
            )
        return part
    if not parts:
        return Rows(np.zeros((0, nv)), np.zeros(0), np.zeros(0), np.zeros(0))
    # the bounds and weights in one concatenation and three views of it: one numpy call
    # instead of three, on arrays of a few dozen entries
    A = np.concatenate([p.A for p in parts])  # every A is (m, nv): no reshaping needed
    vectors = np.concatenate(
        [p.lower for p in parts] + [p.upper for p in parts] + [p.weight for p in parts]
    )
    m = A.shape[0]
    if vectors.shape != (3 * m,) or A.shape[1] != nv:  # not one bound and weight per row
        raise InvalidInput(
            f"rows: expected A ({m}, {nv}) and one lower bound, upper bound and weight per "
            f"row ({3 * m} entries for {m} rows), got A {A.shape} and {vectors.shape} entries"
        )
    return Rows(
        A,
        vectors[:m],
        vectors[m : 2 * m],
        vectors[2 * m :],
    )


class Stack:
    """Tasks in strict priority levels.

    Args:
        levels: A sequence of levels, each a task or a sequence of tasks; index 0 has the
            highest priority.

    Tasks can be disabled and enabled between control steps (the paper activates its
    sub-tasks at 0, 2 and 4 s); a level whose tasks are all disabled is kept, empty, so
    level indices stay stable in reports.

    Raises:
        InvalidType: ``levels`` is not a sequence of levels, or a level holds something
            other than tasks.
        InvalidInput: A task appears twice in the stack.
    """

    def __init__(self, levels: Sequence[Task | Sequence[Task]]):
        if isinstance(levels, (str, bytes, Task)) or not isinstance(levels, Sequence):
            raise InvalidType("levels", "a sequence of levels (tasks or lists of tasks)", levels)
        self.levels: list[list[Task]] = []
        seen: dict[int, int] = {}  # id of each task -> its level
        for k, level in enumerate(levels):
            if isinstance(level, Task):
                tasks = [level]
            elif isinstance(level, Sequence) and not isinstance(level, (str, bytes)):
                tasks = list(level)
            else:
                raise InvalidType(f"level {k}", "a Task or a sequence of Task objects", level)
            for t in tasks:
                check_type(f"level {k}", t, Task, "Task objects")
                if id(t) in seen:
                    raise InvalidInput(
                        f"level {k}: task {t.name!r} is already in level {seen[id(t)]}; "
                        "expected each task once (make a second task for a second level)"
                    )
                seen[id(t)] = k
            self.levels.append(tasks)
        self._disabled: set[int] = set()
        _compiled.ready(*_compiled.STEP_KERNELS)  # compiled (or loaded) now, not in a step

    def __len__(self) -> int:
        return len(self.levels)

    def __iter__(self) -> Iterator[list[Task]]:
        return iter(self.levels)

    @property
    def tasks(self) -> list[Task]:
        """All tasks, highest priority first."""
        return [t for level in self.levels for t in level]

    def _check(self, task: Task) -> None:
        check_type("task", task, Task, "a Task of the stack")
        if not any(task is t for t in self.tasks):
            raise InvalidInput(f"task {task.name!r} is not in the stack")

    def enable(self, task: Task) -> None:
        """Switch a task on.

        Raises:
            InvalidType: ``task`` is not a Task.
            InvalidInput: The task is not in the stack.
        """
        self._check(task)
        self._disabled.discard(id(task))

    def disable(self, task: Task) -> None:
        """Switch a task off: it contributes no rows until enabled again.

        Raises:
            InvalidType: ``task`` is not a Task.
            InvalidInput: The task is not in the stack.
        """
        self._check(task)
        self._disabled.add(id(task))

    def is_enabled(self, task: Task) -> bool:
        """Whether a task is switched on (it contributes rows if its weight is positive too).

        Raises:
            InvalidType: ``task`` is not a Task.
            InvalidInput: The task is not in the stack.
        """
        self._check(task)
        return id(task) not in self._disabled

    def level_of(self, task: Task) -> int:
        """Priority level of a task.

        Raises:
            InvalidType: ``task`` is not a Task.
            InvalidInput: The task is not in the stack.
        """
        check_type("task", task, Task, "a Task of the stack")
        for k, level in enumerate(self.levels):
            if any(task is t for t in level):
                return k
        raise InvalidInput(f"task {task.name!r} is not in the stack")

    def build(self, robot: Robot) -> list[LevelRows]:
        """Linearize every enabled task at the robot's state, level by level.

        A task of weight 0 is left out, as a disabled one is: its rows are in no level, and
        no report counts them.

        Raises:
            InvalidType: ``robot`` is not a :class:`~taskqp.Robot`.
            WrongRobot: A task built for another robot is in the stack.
        """
        if not isinstance(robot, Robot):
            raise InvalidType("robot", "a taskqp.Robot", robot)
        nv = robot.nv
        disabled = self._disabled
        out = []
        for k, level in enumerate(self.levels):
            tasks = [t for t in level if id(t) not in disabled and t.weight > 0.0]
            out.append(LevelRows(k, tasks, [t.linearize(robot) for t in tasks], nv))
        return out


SQUARABLE = 1e150
"""The largest entry of a task's rows a QP can take: its square, ``1e300``, is still a float
(the schemes square the rows; ``1e155`` squared overflows)."""


def faulty_rows(levels: Sequence[LevelRows], nv: int) -> InvalidInput | None:
    """The first task whose rows no scheme can solve, as the error that names it; or None.

    A task's rows are ``A`` of shape ``(m, nv)`` with finite entries, and one lower bound,
    upper bound and weight per row, no bound NaN, the lower at most the upper (an equality
    row's target finite), no entry beyond :data:`SQUARABLE`, weights ``≥ 0``, and ``columns``
    (if given) one velocity index per row. The schemes do not check this
    at every step: :func:`taskqp.solve` asks here when a scheme fails on the rows it was
    given (an exception, a level no back-end solved, a non-finite ``q̇``), and the HQP's
    cascade when a level's closed-form step is beyond :data:`SQUARABLE` or NaN, before
    any back-end (ProxQP can spend 30 s on a target of 1e200 m before it gives up), so
    that a task that gives NaN or a wrong shape (a user's, say) is named rather than the
    back-end's symptom reported. Rows that a scheme solves around (DAQP's hierarchical
    mode leaves out a row without a finite bound) are reported unmet, not refused.
    """
    for level in levels:
        names = [task.name for task in level.tasks]
        for i, rows in enumerate(level.parts):
            where = f"level {level.index}, task {names[i] if i < len(names) else i!r}"
            A = np.asarray(rows.A)
            m = A.shape[0] if A.ndim == 2 else -1
            if m < 0 or A.shape[1] != nv:
                return InvalidShape(f"{where}: rows A", ("m", nv), A.shape, "one column per q̇")
            lower, upper, weight = (np.asarray(v) for v in (rows.lower, rows.upper, rows.weight))
            for name, vector in (("lower", lower), ("upper", upper), ("weight", weight)):
                if vector.shape != (m,):
                    return InvalidShape(f"{where}: rows {name}", (m,), vector.shape)
            if not np.all(weight >= 0.0):  # NaN too
                return InvalidInput(f"{where}: expected weights >= 0, got {weight.tolist()}")
            if rows.columns is not None:
                columns = np.asarray(rows.columns)
                if columns.shape != (m,) or not np.all((columns >= 0) & (columns < nv)):
                    return InvalidInput(
                        f"{where}: expected rows.columns, one velocity index in [0, {nv}) per "
                        f"row ({m}), got {columns.tolist()}"
                    )
            if not all_finite(A):
                return NonFiniteValue(f"{where}: rows A (its Jacobian)")
            if np.isnan(lower).any() or np.isnan(upper).any():
                return NonFiniteValue(f"{where}: rows bounds (NaN: from its error?)")
            if not all_finite(lower[lower == upper]):
                return NonFiniteValue(f"{where}: an equality row's target rate (from its error)")
            finite = [np.abs(A), *(np.abs(b[np.isfinite(b)]) for b in (lower, upper))]
            largest = max(float(entries.max(initial=0.0)) for entries in finite)
            if largest > SQUARABLE:
                return InvalidInput(
                    f"{where}: expected rows a QP can square (entries at most "
                    f"{SQUARABLE:g}), got {largest:g}"
                )
            crossed = np.flatnonzero(lower > upper)
            if crossed.size:
                i = int(crossed[0])
                return InvalidInput(
                    f"{where}: expected each row's lower bound at most its upper, got row {i} "
                    f"in [{lower[i]:g}, {upper[i]:g}]"
                )
    return None


def stack_rows(levels: Sequence[LevelRows], nv: int | None = None) -> Rows:
    """All rows of several levels in one block."""
    if len(levels) == 1:
        return levels[0].rows
    width = nv if nv is not None else (levels[0]._nv if levels else 0)
    return _stacked([p for lv in levels for p in lv.parts], width, levels)


def _stacked(parts: Sequence[Rows], nv: int, levels: Sequence[LevelRows]) -> Rows:
    """:func:`_stack`, its error on rows of the wrong shape naming their level and task."""
    try:
        return _stack(parts, nv)
    except InvalidInput:
        fault = faulty_rows(levels, nv)
        if fault is None:
            raise
        raise fault from None
