"""Shared fixtures: the robots (the arms once per session, the whole-body ones per module)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering, if the machine has it

import pytest

import taskqp as tq


@pytest.fixture(scope="session")
def lwr4() -> tq.Robot:
    return tq.robots.load("lwr4")


@pytest.fixture(scope="session")
def panda() -> tq.Robot:
    return tq.robots.load("panda")


@pytest.fixture(scope="session")
def iiwa14() -> tq.Robot:
    return tq.robots.load("iiwa14")


# The whole-body robots, one per test module: their tests move them, hold their feet, add
# obstacles to their collision scenes.
@pytest.fixture(scope="module")
def talos() -> tq.Robot:
    return tq.robots.load("talos")


@pytest.fixture(scope="module")
def go2() -> tq.Robot:
    return tq.robots.load("go2")


@pytest.fixture(params=["lwr4", "panda"])
def arm(request: pytest.FixtureRequest) -> tq.Robot:
    """Each arm of the Jacobian tests, reset to its home configuration."""
    robot: tq.Robot = request.getfixturevalue(request.param)
    robot.update(robot.home)
    return robot
