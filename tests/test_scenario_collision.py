"""The sensing scenario collides neither with itself nor with the true structure."""

from __future__ import annotations

import numpy as np
import pytest

import taskqp as tq
from taskqp.sims.corner import make_corner
from taskqp.sims.kinematic import approach
from taskqp.sims.sensing import (
    ApproachInCollision,
    SensingConfig,
    check_approach,
    pair_categories,
    run_sensing,
    true_clearance,
    with_structure,
)


@pytest.fixture(scope="module")
def runs() -> dict[int, tq.sims.sensing.SensingResult]:
    """Seed 1 (the link-5 capsule case) and a small seeded sweep, paper's 10 cm / 10°."""
    return {seed: run_sensing(SensingConfig(seed=seed)) for seed in (0, 1, 2)}


def test_pair_categories_split_every_pair_once() -> None:
    """Each pair of the robot with the structure is in one category; the part's 3 are its own."""
    robot = with_structure(tq.robots.load("lwr4"), make_corner(0.1, 10.0, 0).true)
    categories = pair_categories(robot)
    every = sorted(k for pairs in categories.values() for k in pairs)
    assert every == list(range(len(robot.pair_names)))
    names = robot.pair_names
    assert {names[k][0] for k in categories["part_structure"]} == {"part_box0"}
    assert len(categories["part_structure"]) == 3
    assert all(
        not n[1].startswith("structure_") for n in map(names.__getitem__, categories["self"])
    )


def test_clearance_is_negative_where_the_part_is_in_the_shelf() -> None:
    """The recorded clearance is the true one: a pose pushed 4 cm into the planes reads < 0."""
    robot = tq.robots.load("lwr4")
    corner = make_corner(0.0, 0.0, 0)
    approach(robot, corner, standoff=-0.05)
    with pytest.raises(ApproachInCollision, match="approach pose in collision: "):
        check_approach(robot, corner)
    clearance = true_clearance(robot, robot.q[None, :], corner)
    assert clearance["part_structure"][0] < -0.02


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_no_collision_over_the_whole_run(runs: dict, seed: int) -> None:
    """Self, links–structure and part–structure clearances stay ≥ 0 at every step (true corner)."""
    result = runs[seed]
    assert set(result.clearance) == {"self", "links_structure", "part_structure"}
    for name, values in result.clearance.items():
        assert values.shape == result.times.shape
        assert float(np.min(values)) >= 0.0, (name, float(np.min(values)))
    # the part comes to its 1 cm of the shelf: the part–structure pairs were in reach
    assert float(np.min(result.clearance["part_structure"])) < 0.015


@pytest.mark.parametrize(
    "seed",
    [
        0,
        pytest.param(
            1,
            marks=pytest.mark.xfail(
                strict=True,
                reason="held 3 mm off link 5, the sensor blocks wall 2 (ends 7.5 mm off): "
                "the hierarchy finds no elbow motion that frees it",
            ),
        ),
        2,
    ],
)
def test_the_run_still_converges(runs: dict, seed: int) -> None:
    """Every true final distance within 1 mm of its target."""
    errors = runs[seed].final_errors()
    assert max(float(np.max(np.abs(e))) for e in errors.values()) < 1e-3
