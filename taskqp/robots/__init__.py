"""Robot models: ``load("lwr4")``, ``load("iiwa14")``, ``load("panda")`` or a URDF path."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .._validation import check_type
from ..exceptions import UnknownRobot
from ..robot import Robot
from . import iiwa14, lwr4, panda
from .build import from_description, from_urdf
from .description import ArmDescription, PartGeometry, to_mjcf, to_urdf

_LOADERS: dict[str, Callable[[], Robot]] = {
    "lwr4": lambda: from_description(lwr4.description()),
    "iiwa14": lambda: from_description(iiwa14.description()),
    "panda": panda.load,
}

KNOWN = tuple(_LOADERS)


def load(name_or_path: str | Path) -> Robot:
    """Load a robot by name (``"lwr4"``, ``"iiwa14"``, ``"panda"``) or from a URDF path.

    Raises:
        InvalidType: ``name_or_path`` is neither a string nor a path.
        UnknownRobot: The name is not known and is not an existing ``.urdf`` file; the
            error lists the known names.
        InvalidModelFile: The URDF file cannot be read (malformed, empty, a missing mesh).
    """
    check_type("name_or_path", name_or_path, (str, Path), "a robot name or a URDF path")
    key = str(name_or_path)
    if key in _LOADERS:
        return _LOADERS[key]()
    path = Path(key)
    if path.suffix.lower() == ".urdf" and path.is_file():
        return from_urdf(path)
    raise UnknownRobot(key, KNOWN)


__all__ = [
    "KNOWN",
    "ArmDescription",
    "PartGeometry",
    "from_description",
    "from_urdf",
    "load",
    "to_mjcf",
    "to_urdf",
]
