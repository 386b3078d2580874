"""armangle.kinematics: exact analytical IK of 7-DOF S-R-S arms with the dual arm angle."""

from .errors import (
    ArmangleError,
    InvalidModelError,
    NonFiniteError,
    NotARotationError,
    ShapeError,
    SingularReferenceError,
    UnreachablePoseError,
)
from .inverse import BRANCHES, IKResult, branch_index
from .model import SRSArm
from .presets import iiwa7, iiwa14, paper_arm
from .reference_attitude import AUTO_SWITCH_THRESHOLD, Status
from .rotations import nearest_pose, wrap_angle

__all__ = [
    "SRSArm",
    "IKResult",
    "BRANCHES",
    "branch_index",
    "Status",
    "AUTO_SWITCH_THRESHOLD",
    "paper_arm",
    "iiwa7",
    "iiwa14",
    "nearest_pose",
    "wrap_angle",
    "ArmangleError",
    "ShapeError",
    "NonFiniteError",
    "NotARotationError",
    "InvalidModelError",
    "UnreachablePoseError",
    "SingularReferenceError",
]

from .feasibility import ArmAngleIntervals, FeasibleArmAngles  # noqa: E402

__all__ += ["ArmAngleIntervals", "FeasibleArmAngles"]
