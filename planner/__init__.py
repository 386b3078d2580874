"""armangle.planner: joint-limit-aware Cartesian path following for S-R-S arms.

Public API: :class:`CartesianPath`, :func:`follow_path` -> :class:`JointPath`,
:class:`InfeasiblePathError`, :class:`PathError`, :class:`QPWeights`.
"""

from .arm_angle_qp import QPWeights
from .errors import InfeasiblePathError, PathError
from .follow import follow_path
from .joint_path import JointPath
from .path import CartesianPath

__all__ = ["CartesianPath", "follow_path", "JointPath", "InfeasiblePathError", "PathError", "QPWeights"]
