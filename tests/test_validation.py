"""The input checks: the fast finite test agrees with the entry-wise one."""

from __future__ import annotations

import numpy as np
import pytest

from taskqp._validation import all_finite, as_vector


@pytest.mark.parametrize("size", [1, 7, 64, 65, 500])
@pytest.mark.parametrize("seed", range(5))
def test_all_finite_agrees_with_isfinite(size: int, seed: int) -> None:
    """Planted NaN, ±inf, inf − inf and sums that overflow: the same answer as np.isfinite."""
    rng = np.random.default_rng(seed)
    base = rng.normal(size=size)
    cases = [base, np.full(size, 1e308), np.where(np.arange(size) % 2, 1e308, -1e308)]
    for bad in (np.nan, np.inf, -np.inf):
        planted = base.copy()
        planted[rng.integers(size)] = bad
        cases.append(planted)
    both = base.copy()
    both[0] = np.inf
    both[-1] = -np.inf
    cases.append(both)
    for array in cases:
        assert all_finite(array) == bool(np.isfinite(array).all())


def test_overflowing_sum_is_still_finite() -> None:
    """Huge finite entries pass as_vector: the sum overflows, the entry-wise test decides."""
    np.testing.assert_array_equal(as_vector("q", [1e308, 1e308], 2), [1e308, 1e308])
