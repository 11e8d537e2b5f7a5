"""Robot models: by name (``load("lwr4")``, ``load("talos")``…) or from a URDF path.

The arms of :data:`TOOL_ARMS` carry the paper's tool (:mod:`taskqp.robots.tool`) with
``load(name, tool=True)``; the LWR4+ carries it by default.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from .._validation import check_type
from ..exceptions import InvalidInput, ToolNotSupported, UnknownRobot
from ..robot import Robot
from . import iiwa14, lwr4, panda
from .build import FLOATING_BASES, from_description, from_urdf
from .catalogue import CATALOGUE, load_entry
from .description import ArmDescription, PartGeometry, to_mjcf, to_urdf
from .tool import with_tool

_LOADERS: dict[str, Callable[[], Robot]] = {
    "lwr4": lambda: from_description(lwr4.description()),
    "iiwa14": lambda: from_description(iiwa14.description()),
    "panda": panda.load,
}

KNOWN = (*_LOADERS, *CATALOGUE)

_TOOL_DESCRIPTIONS: dict[str, Callable[[bool], ArmDescription]] = {
    "lwr4": lwr4.description,
    "iiwa14": iiwa14.description,
    "panda": panda.description,
}

TOOL_ARMS = tuple(_TOOL_DESCRIPTIONS)
"""The arms that carry the paper's tool with ``load(name, tool=True)``: its scenarios' arms."""


def load(
    name_or_path: str | Path,
    *,
    tool: bool | None = None,
    floating_base: bool | str | None = None,
    package_dirs: Sequence[str | Path] = (),
    locked_joints: dict[str, float] | None = None,
    srdf: str | Path | None = None,
    reference: str | None = None,
) -> Robot:
    """Load a robot by name or from a URDF path.

    Names: ``"lwr4"``, ``"iiwa14"`` and ``"panda"`` (the arms of the paper's scenarios),
    and the ``example-robot-data`` robots of :data:`~taskqp.robots.catalogue.CATALOGUE`:
    ``"talos"`` (free flyer, home ``"half_sitting"``), ``"g1"`` (free flyer), ``"go2"``
    (free flyer, home ``"standing"``) and ``"tiago"`` (planar base), read offline.

    Args:
        name_or_path: A name above, or a ``.urdf`` file.
        tool: ``True``: the arm with the paper's tool on its flange (the gripper, the held
            part, :attr:`Robot.part`, and the depth sensor frame), for the arms of
            :data:`TOOL_ARMS`: ``"lwr4"``, ``"iiwa14"``, and ``"panda"`` from Franka's
            published kinematics (the tool in place of its hand). ``False``: without it
            (the bare LWR4+, its flange only). None: the model as named (the LWR4+ with the
            tool, the iiwa 14 with a bare flange, the Panda's URDF with its hand).
        floating_base: ``False`` (fixed to the world), ``True`` or ``"free"`` (a free
            flyer), ``"planar"``; None: fixed for a URDF path, the catalogue's choice for a
            name.
        package_dirs: For a URDF path: folders that resolve its ``package://`` meshes (its
            own folder and each folder above it by default).
        locked_joints: Joints to lock, with their value (a URDF path or a catalogue robot).
        srdf: For a URDF path: an SRDF whose ``disable_collisions`` pairs are removed and
            whose postures are read into :attr:`Robot.references`.
        reference: The SRDF posture to take as home (a catalogue robot's default, or one of
            ``srdf``'s).

    Raises:
        InvalidType: ``name_or_path`` is neither a string nor a path, or ``tool`` not a
            bool or None.
        ToolNotSupported: ``tool=True`` for a robot not in :data:`TOOL_ARMS` (the error
            lists them).
        UnknownRobot: The name is not known and is not a ``.urdf`` path; the error lists
            the known names.
        InvalidInput: An option that the robot does not take (any for ``"lwr4"``,
            ``"iiwa14"`` and ``"panda"``; ``package_dirs`` and ``srdf`` for a catalogue
            robot), or a ``floating_base`` or ``reference`` it does not know.
        InvalidModelFile: The URDF file cannot be read (none at that path, malformed,
            empty, a missing mesh).
    """
    check_type("name_or_path", name_or_path, (str, Path), "a robot name or a URDF path")
    if tool is not None:
        check_type("tool", tool, bool, "True, False or None")
    if locked_joints is not None:
        check_type("locked_joints", locked_joints, Mapping, "a dict of joint name to value")
    key = str(name_or_path)
    given = {
        "floating_base": floating_base is not None,
        "package_dirs": bool(package_dirs),
        "locked_joints": locked_joints is not None,
        "srdf": srdf is not None,
        "reference": reference is not None,
    }
    if tool and key not in TOOL_ARMS:
        raise ToolNotSupported(key, TOOL_ARMS)
    if key in _LOADERS:
        _refuse(key, [option for option, set_ in given.items() if set_])
        if tool:
            return from_description(_TOOL_DESCRIPTIONS[key](True))
        if tool is False and key == "lwr4":  # the one arm that carries it unless told
            return from_description(lwr4.description(tool=False))
        return _LOADERS[key]()
    if key in CATALOGUE:
        _refuse(key, [option for option in ("package_dirs", "srdf") if given[option]])
        return load_entry(
            key, floating_base=floating_base, locked_joints=locked_joints, reference=reference
        )
    path = Path(key)
    if path.suffix.lower() == ".urdf":  # a file: from_urdf names one it cannot read
        return from_urdf(
            path,
            floating_base=False if floating_base is None else floating_base,
            package_dirs=package_dirs,
            locked_joints=locked_joints,
            srdf=srdf,
            reference=reference,
        )
    raise UnknownRobot(key, KNOWN)


def _refuse(name: str, options: list[str]) -> None:
    """Raise InvalidInput if the robot ``name`` is given ``options`` it does not take."""
    if options:
        raise InvalidInput(
            f"{', '.join(options)}: expected none for {name!r} (its model is built in; the "
            f"options apply to a URDF path, and floating_base, locked_joints and reference "
            f"to {', '.join(CATALOGUE)}), got {', '.join(options)}"
        )


__all__ = [
    "CATALOGUE",
    "FLOATING_BASES",
    "KNOWN",
    "TOOL_ARMS",
    "ArmDescription",
    "PartGeometry",
    "from_description",
    "from_urdf",
    "load",
    "to_mjcf",
    "to_urdf",
    "with_tool",
]
