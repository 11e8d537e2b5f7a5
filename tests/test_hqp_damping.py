"""The HQP's variable damping: q̇ bounded near singularities, well-conditioned stacks unchanged."""

from __future__ import annotations

import numpy as np
import pytest
from _helpers import HQP_SOLVERS, equality

import taskqp as tq

NV = 7
UNDAMPED = tq.schemes.SchemeConfig(singular_damping=0.0)


def _reach_up(robot: tq.Robot, bend: float) -> tq.Stack:
    """The flange asked 5 cm up with the arm straight up but for A4 at ``bend`` [rad]."""
    q = np.zeros(NV)
    q[3] = bend
    robot.update(q)
    target = robot.frame_placement("flange").translation + np.array([0.0, 0.0, 0.05])
    return tq.Stack([[tq.tasks.FramePosition("flange", target, gain=1.0)]])


@pytest.mark.parametrize("solver", HQP_SOLVERS)
@pytest.mark.parametrize("bend", [0.0, 1e-6, 1e-3])
def test_the_velocity_stays_bounded_at_a_singularity(
    lwr4: tq.Robot, solver: str, bend: float
) -> None:
    """The flange moved along a straight arm, no velocity limit: ‖q̇‖ stays bounded.

    Under the damping's bound, the target over ε (0.05 m/s / 1e-3), where undamped it
    grows as 1/bend.
    """
    stack = _reach_up(lwr4, bend)
    damped = tq.solve(lwr4, stack, solver=solver)
    assert np.all(np.isfinite(damped.qdot))
    assert np.linalg.norm(damped.qdot) <= 0.05 / 1e-3
    if bend == 1e-6:
        plain = tq.solve(lwr4, stack, solver=solver, config=UNDAMPED)
        assert np.linalg.norm(plain.qdot) > 100 * np.linalg.norm(damped.qdot)


@pytest.mark.parametrize("solver", HQP_SOLVERS)
@pytest.mark.parametrize("seed", range(10))
def test_a_well_conditioned_stack_is_unchanged(lwr4: tq.Robot, solver: str, seed: int) -> None:
    """Levels whose singular values are all above ε: the damped q̇ is the undamped one (1e-9)."""
    rng = np.random.default_rng(seed)
    levels, P = [], np.eye(NV)
    for k, m in enumerate((2, 2, 2)):
        A = rng.normal(size=(m, NV))
        assert np.linalg.svd(A @ P, compute_uv=False).min() > 0.05  # well above ε = 1e-3
        P = P - np.linalg.pinv(A @ P) @ (A @ P)
        levels.append([equality(A, rng.normal(size=m), f"L{k}")])
    box = rng.uniform(0.5, 1.0, NV)
    levels.insert(0, [tq.tasks.VelocityLimits(lwr4, limits=box * lwr4.velocity_limits)])
    stack = tq.Stack(levels)
    damped = tq.solve(lwr4, stack, solver=solver)
    plain = tq.solve(lwr4, stack, solver=solver, config=UNDAMPED)
    np.testing.assert_allclose(damped.qdot, plain.qdot, atol=1e-9)


def test_the_damping_settings_are_checked() -> None:
    """A threshold of 0 or a negative damping is refused, with its name."""
    with pytest.raises(tq.InvalidInput, match="singular_threshold"):
        tq.schemes.SchemeConfig(singular_threshold=0.0)
    with pytest.raises(tq.InvalidInput, match="singular_damping"):
        tq.schemes.SchemeConfig(singular_damping=-1.0)
