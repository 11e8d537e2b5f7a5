"""Franka Emika Panda from the files of the ``example-robot-data`` package (fingers locked)."""

from __future__ import annotations

from ..robot import Robot
from .build import example_robot_data_dir, from_urdf

HOME = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)


def load() -> Robot:
    """The Panda arm with its hand, fingers locked open (0.04 m each), offline."""
    share = example_robot_data_dir()
    folder = share / "example-robot-data" / "robots" / "panda_description"
    return from_urdf(
        folder / "urdf" / "panda.urdf",
        package_dirs=[share],
        locked_joints={"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04},
        srdf=folder / "srdf" / "panda.srdf",
        home=HOME,
        name="panda",
    )
