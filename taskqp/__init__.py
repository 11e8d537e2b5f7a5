"""taskqp: sensor-based, strictly prioritized robot task control."""

from importlib import metadata as _metadata

from . import geometry, robots, schemes, sensors, sims, tasks
from .collision import CollisionScene, Distance
from .exceptions import (
    InequalityNotSupported,
    InvalidFrame,
    InvalidGain,
    InvalidInput,
    InvalidJoint,
    InvalidModelFile,
    InvalidParameter,
    InvalidPlane,
    InvalidShape,
    InvalidSolverOption,
    InvalidType,
    NonFiniteValue,
    SolverFailed,
    TaskQPError,
    ToolNotSupported,
    UnknownRobot,
    UnknownScheme,
    UnknownSolver,
    WrongRobot,
)
from .geometry import Plane
from .robot import Robot
from .schemes import LevelReport, LevelStatus, SolveResult, available_solvers, solve
from .stack import Stack

try:  # the version of record is pyproject.toml's, read back from the installed metadata
    __version__ = _metadata.version("taskqp")
except _metadata.PackageNotFoundError:  # a source tree on sys.path, never installed
    __version__ = "0+unknown"

__all__ = [
    "CollisionScene",
    "Distance",
    "InequalityNotSupported",
    "InvalidFrame",
    "InvalidGain",
    "InvalidInput",
    "InvalidJoint",
    "InvalidModelFile",
    "InvalidParameter",
    "InvalidPlane",
    "InvalidShape",
    "InvalidSolverOption",
    "InvalidType",
    "LevelReport",
    "LevelStatus",
    "NonFiniteValue",
    "Plane",
    "Robot",
    "SolveResult",
    "SolverFailed",
    "Stack",
    "TaskQPError",
    "ToolNotSupported",
    "UnknownRobot",
    "UnknownScheme",
    "UnknownSolver",
    "WrongRobot",
    "__version__",
    "available_solvers",
    "geometry",
    "robots",
    "schemes",
    "sensors",
    "sims",
    "solve",
    "tasks",
]
