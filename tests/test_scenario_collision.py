"""The sensing scenario collides neither with itself nor with the true structure."""

from __future__ import annotations

import numpy as np
import pytest

import taskqp as tq
from taskqp.sims.corner import Structure, make_corner
from taskqp.sims.scenario import approach
from taskqp.sims.sensing import SensingConfig, run_sensing
from taskqp.sims.structure import (
    SELF_SAFETY_DISTANCE,
    ApproachInCollision,
    check_approach,
    pair_categories,
    true_clearance,
    with_structure,
)


@pytest.fixture(scope="module")
def runs() -> dict[int, tq.sims.sensing.SensingResult]:
    """Seed 1 (the link-5 capsule case) and a small seeded sweep, paper's 10 cm / 10°."""
    return {seed: run_sensing(SensingConfig(seed=seed)) for seed in (0, 1, 2)}


def test_pair_categories_split_every_pair_once() -> None:
    """Each pair of the robot with the structure is in one category; the part's 3 are its own."""
    robot = with_structure(tq.robots.load("lwr4"), make_corner(0.1, 10.0, 0).true, Structure())
    categories = pair_categories(robot)
    every = sorted(k for pairs in categories.values() for k in pairs)
    assert every == list(range(len(robot.collision.pair_names)))
    names = robot.collision.pair_names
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


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_run_still_converges(runs: dict, seed: int) -> None:
    """Every true final distance within 1 mm of its target."""
    errors = runs[seed].final_errors()
    assert max(float(np.max(np.abs(e))) for e in errors.values()) < 1e-3


def test_seed_1_target_leaves_no_posture_3_mm_clear_of_the_robot_itself() -> None:
    """Why the self pairs keep 1 mm (SELF_SAFETY_DISTANCE), not the structure's 3 mm.

    The part is brought to seed 1's true target with the limits alone (no self-collision
    rows), and the arm is then walked along its whole self-motion (the one direction the
    six distances leave, the elbow turning about the shoulder–wrist axis, A4 fixed): the
    sensor box or the gripper is never 3 mm clear of the link-5 capsule (1.3 mm at best).
    Held 3 mm off, the part stopped 7.5 mm short of wall 2; held 1 mm off, it converges
    (test_the_run_still_converges).
    """
    from taskqp.sims.kinematic import KinematicConfig, paper_stack
    from taskqp.sims.redundancy import self_motion

    robot = tq.robots.load("lwr4")
    corner = make_corner(0.10, 10.0, 1)
    approach(robot, corner, KinematicConfig().approach_standoff)
    stack, subtasks, _ = paper_stack(robot, corner, KinematicConfig(seed=1))
    limits = tq.Stack([[tq.tasks.JointLimits(robot), tq.tasks.VelocityLimits(robot)]]
                      + [list(level) for level in stack.levels[1:]])  # fmt: skip
    for _ in range(1500):
        robot.update(robot.integrate(tq.solve(robot, limits).qdot, 4e-3))
    for task in subtasks.values():
        assert np.max(np.abs(task.distance(robot) - task.target)) < 1e-6
    truth = with_structure(robot, corner.true, corner.structure)
    self_pairs = set(pair_categories(truth)["self"])

    def self_clearance(q: np.ndarray) -> float:
        truth.update(q)
        return min(
            d.distance for d in truth.collision.distances(max_distance=0.1) if d.pair in self_pairs
        )

    start = robot.q
    best = -np.inf
    for sign in (1.0, -1.0):  # 6.5 rad of self-motion each way: the whole loop
        for k, (q, _n) in enumerate(self_motion(robot, subtasks, start, sign, 0.005, 1300)):
            if k % 10 == 0 and k < 1300:
                best = max(best, self_clearance(q))
        for task in subtasks.values():  # the walk kept the part at its target (10 µm)
            assert np.max(np.abs(task.distance(robot) - task.target)) < 1e-5
    assert SELF_SAFETY_DISTANCE < best < 0.003
