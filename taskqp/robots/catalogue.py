"""The robots of the ``example-robot-data`` package that ``robots.load`` knows by name.

Each entry is the package's URDF (and SRDF, where it ships one), how its root link joins
the world, and the SRDF posture taken as home. The files are read offline from the
environment's ``cmeel.prefix/share`` (``package://`` resolves there).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..robot import Robot
from .build import example_robot_data_dir, from_urdf


@dataclass(frozen=True)
class Entry:
    """A robot of ``example-robot-data``.

    Attributes:
        urdf: Its URDF, under ``example-robot-data/robots``.
        srdf: Its SRDF there (None: it ships none).
        floating_base: Its default ``floating_base`` (:func:`~taskqp.robots.from_urdf`).
        reference: The SRDF posture taken as home (None: the neutral configuration).
        what: One line on the robot.
    """

    urdf: str
    srdf: str | None
    floating_base: bool | str
    reference: str | None
    what: str


CATALOGUE: dict[str, Entry] = {
    "talos": Entry(
        "talos_data/robots/talos_reduced.urdf",
        "talos_data/srdf/talos.srdf",
        True,
        "half_sitting",
        "PAL Robotics Talos humanoid, reduced model (nv = 38 with its free flyer)",
    ),
    "g1": Entry(
        "g1_description/urdf/g1_29dof_rev_1_0.urdf",
        None,
        True,
        None,
        "Unitree G1 humanoid, 29 joints (nv = 35 with its free flyer)",
    ),
    "go2": Entry(
        "go2_description/urdf/go2.urdf",
        "go2_description/srdf/go2.srdf",
        True,
        "standing",
        "Unitree Go2 quadruped (nv = 18 with its free flyer)",
    ),
    "tiago": Entry(
        "tiago_description/robots/tiago.urdf",
        None,
        "planar",
        None,
        "PAL Robotics TIAGo mobile manipulator, its base a planar joint (x, y, yaw)",
    ),
}


def load_entry(
    name: str,
    *,
    floating_base: bool | str | None = None,
    locked_joints: dict[str, float] | None = None,
    reference: str | None = None,
) -> Robot:
    """The catalogue's robot ``name``; ``floating_base`` and ``reference`` override its own.

    Raises:
        TaskQPError: The example-robot-data files are not installed.
        InvalidInput: ``floating_base`` or ``reference`` is not one the robot takes.
    """
    entry = CATALOGUE[name]
    share = example_robot_data_dir()
    robots = share / "example-robot-data" / "robots"
    srdf: Path | None = robots / entry.srdf if entry.srdf is not None else None
    return from_urdf(
        robots / entry.urdf,
        floating_base=entry.floating_base if floating_base is None else floating_base,
        package_dirs=[share],
        locked_joints=locked_joints,
        srdf=srdf,
        reference=reference if reference is not None else entry.reference,
        name=name,
    )
