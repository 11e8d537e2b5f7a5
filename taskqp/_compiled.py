"""The compiled kernels as the package calls them, each made ready by what needs it.

Each kernel of :mod:`taskqp._kernels` is reached through its :class:`Kernel` here, which
imports numba and compiles the kernel (or loads it from numba's disk cache) the first time
it is made ready, for the arrays its callers pass. This module imports no numba, so
``import taskqp`` compiles and loads nothing. What makes each kernel ready:

- a point-to-plane, plane-to-plane or gaze task, when it is constructed: the kernel its
  module's ``ROWS`` seam holds (:func:`ready` leaves a numpy function set there alone);
- a :class:`~taskqp.Stack`, when it is constructed: :data:`STEP_KERNELS`, those of a step
  of ``tq.solve``'s default scheme;
- the projector's kernel, which only ``scheme="projector"`` calls, by
  :func:`taskqp.schemes.prepare` (the scenarios call it before their loops), or else at the
  first projector solve of the process (a handle called before it is ready is made ready
  by that call).

:func:`plain` and :data:`UNBOUNDED` are the array form and the bound the kernels take.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

# a bound this large is none, for DAQP (and the other back-ends): ±inf are clamped to it
UNBOUNDED = 1e30


def plain(array: NDArray[np.float64]) -> NDArray[np.float64]:
    """``array`` as the kernels are compiled for: C-ordered, float64 and writable.

    A copy otherwise (a task's shared, read-only rows; a custom task's strided or float32
    ones), so that one compiled variant serves every call and no step compiles another.
    """
    flags = array.flags
    if array.dtype == np.float64 and flags.c_contiguous and flags.writeable:
        return array
    return np.array(array, dtype=np.float64, order="C")


class Kernel:
    """The kernel ``name`` of :mod:`taskqp._kernels`, compiled when first made ready.

    Calling it calls the kernel (making it ready first if it is not).
    """

    __slots__ = ("_dispatcher", "name")

    def __init__(self, name: str):
        self.name = name
        self._dispatcher: Any = None

    @property
    def is_ready(self) -> bool:
        """Whether the kernel is compiled (or loaded) in this process."""
        return self._dispatcher is not None

    def ready(self) -> Any:
        """The kernel, compiled (or loaded from numba's disk cache) for its callers' arrays.

        The first call imports numba and runs the kernel once on arrays of the kinds its
        callers pass (:func:`taskqp._kernels.example_arguments`); later calls return it.
        """
        if self._dispatcher is None:
            from . import _kernels  # imports numba

            dispatcher = getattr(_kernels, self.name)
            dispatcher(*_kernels.example_arguments(self.name))
            self._dispatcher = dispatcher
        return self._dispatcher

    def __call__(self, *args: Any) -> Any:
        dispatcher = self._dispatcher
        if dispatcher is None:
            dispatcher = self.ready()
        return dispatcher(*args)

    def __repr__(self) -> str:
        return f"Kernel({self.name!r}, ready={self.is_ready})"


def ready(*functions: object) -> None:
    """Make ready each of ``functions`` that is a :class:`Kernel`.

    Anything else (a numpy function set through a seam in a kernel's place) is left as it
    is.
    """
    for function in functions:
        if isinstance(function, Kernel):
            function.ready()


point_plane_rows = Kernel("point_plane_rows")
gaze_rows = Kernel("gaze_rows")
daqp_rows = Kernel("daqp_rows")
worst_violations = Kernel("worst_violations")
projector_solve = Kernel("projector_solve")  # its parts compile with it, inside it

STEP_KERNELS = (worst_violations, daqp_rows)
"""What a step of ``tq.solve``'s default scheme calls on any stack, made ready with the stack.

Every scheme's feasibility check (``SolveResult.infeasible_levels``) and DAQP's rows
(``"hqp"`` with ``"daqp_native"``).
"""
