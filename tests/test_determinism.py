"""The sensor loop is reproducible with noise: one seed, one trajectory."""

from __future__ import annotations

import numpy as np

from taskqp.sims import SensingConfig, run_sensing


def test_the_same_seed_gives_the_same_noisy_run() -> None:
    """Kinect noise, dropout and RANSAC draw from the seed: one seed, one run, to the bit.

    Another seed gives another run.
    """
    config = dict(duration=0.4, resolution=(40, 30), noise="kinect", dropout=0.05)
    first = run_sensing(SensingConfig(seed=2, **config))
    again = run_sensing(SensingConfig(seed=2, **config))
    other = run_sensing(SensingConfig(seed=3, **config))
    assert np.array_equal(first.q, again.q)
    for name in first.measured:
        assert np.array_equal(first.measured[name], again.measured[name])
    assert not np.array_equal(first.q, other.q)
