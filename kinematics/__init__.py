"""armangle.kinematics: exact analytical IK of 7-DOF S-R-S arms with the dual arm angle.

The arm (:class:`SRSArm`, presets), the chain and its FK (:mod:`~kinematics.chain`), the
pose geometry of the self-motion (:mod:`~kinematics.geometry`), the arm angle
(:mod:`~kinematics.arm_angle`), the 8-solution IK (:mod:`~kinematics.ik`), the exact
feasible arm angles (:mod:`~kinematics.feasibility`) and the self-motion derivatives
(:mod:`~kinematics.self_motion`); robot descriptions as plain dicts
(:mod:`~kinematics.description`); shared pieces: angles, branches, rotations, validation,
errors.
"""

from .angles import wrap_angle
from .arm import SRSArm
from .branches import BRANCHES, branch_index, branch_name, short_branch_names
from .description import arm_description, arm_differences, arm_from_description
from .errors import (
    ArmangleError,
    InvalidArgumentError,
    InvalidModelError,
    NonFiniteError,
    NotARotationError,
    NotSRSError,
    ShapeError,
    SingularReferenceError,
    Status,
    UnreachablePoseError,
)
from .feasibility import ArmAngleIntervals, FeasibleArmAngles
from .geometry import AUTO_SWITCH_THRESHOLD
from .ik import IKResult
from .kuka import KukaRedundancy, kuka_redundancy
from .presets import PRESETS, iiwa7, iiwa14, paper_arm, preset
from .rotations import nearest_pose, rotation_about
from .urdf import from_urdf

__all__ = [
    "SRSArm",
    "arm_description",
    "arm_from_description",
    "arm_differences",
    "IKResult",
    "FeasibleArmAngles",
    "ArmAngleIntervals",
    "BRANCHES",
    "branch_index",
    "branch_name",
    "short_branch_names",
    "Status",
    "AUTO_SWITCH_THRESHOLD",
    "paper_arm",
    "iiwa7",
    "iiwa14",
    "PRESETS",
    "preset",
    "nearest_pose",
    "rotation_about",
    "wrap_angle",
    "ArmangleError",
    "InvalidArgumentError",
    "ShapeError",
    "NonFiniteError",
    "NotARotationError",
    "InvalidModelError",
    "NotSRSError",
    "from_urdf",
    "KukaRedundancy",
    "kuka_redundancy",
    "UnreachablePoseError",
    "SingularReferenceError",
]
