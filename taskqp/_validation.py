"""Checks applied where values enter taskqp; each raises a named error saying what was expected."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import InvalidGain, InvalidShape, NonFiniteValue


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
    """Return a finite float copy of a 1-D array, checking its length."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == 1:
        if (size is None or value.shape[0] == size) and all_finite(value):
            return value.copy()  # the common case in a loop: q, q̇ as the schemes give them
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidShape(name, (size if size is not None else "n",), ()) from exc
    expected = (size if size is not None else "n",)
    if array.ndim != 1 or (size is not None and array.shape[0] != size):
        raise InvalidShape(name, expected, array.shape)
    if not all_finite(array):
        raise NonFiniteValue(name)
    return array


def as_points(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Return a finite (k, 3) float copy, C-ordered; a single point (3,) becomes (1, 3)."""
    array = np.array(value, dtype=float, order="C")
    if array.ndim == 1:
        array = array.reshape(1, -1)
    if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] == 0:
        raise InvalidShape(name, ("k", 3), array.shape)
    if not all_finite(array):
        raise NonFiniteValue(name)
    return array


def check_positive(name: str, value: float, allow_zero: bool = False) -> float:
    """Return ``value`` as a float if finite and > 0 (or >= 0 when ``allow_zero``)."""
    try:
        number = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidGain(name, value) from exc
    if not math.isfinite(number) or number < 0.0 or (number == 0.0 and not allow_zero):
        raise InvalidGain(name, number, ">= 0" if allow_zero else "> 0")
    return number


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
