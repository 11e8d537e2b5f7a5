"""Task types: each turns the robot state into rows ``A q̇ ∈ [lower, upper]``."""

from ..task import InequalityTask, Rows, Task, all_columns
from .angular_momentum import AngularMomentum
from .base_orientation import BaseOrientation
from .center_of_mass import CenterOfMass
from .collision_avoidance import CollisionAvoidance
from .contact import Contact
from .damping import Damping
from .frame_orientation import FrameOrientation
from .frame_pose import FramePose
from .frame_position import FramePosition
from .gaze import Gaze
from .joint_limits import JointLimits
from .joint_velocity import JointVelocity
from .plane_to_plane import PlaneToPlane
from .point_to_plane import PointToPlane
from .posture import Posture
from .relative_frame_pose import RelativeFramePose
from .support_polygon import SupportPolygon
from .velocity_limits import VelocityLimits

__all__ = [
    "AngularMomentum",
    "BaseOrientation",
    "CenterOfMass",
    "CollisionAvoidance",
    "Contact",
    "Damping",
    "FrameOrientation",
    "FramePose",
    "FramePosition",
    "Gaze",
    "InequalityTask",
    "JointLimits",
    "JointVelocity",
    "PlaneToPlane",
    "PointToPlane",
    "Posture",
    "RelativeFramePose",
    "Rows",
    "SupportPolygon",
    "Task",
    "VelocityLimits",
    "all_columns",
]
