"""armangle.planner: joint-limit-aware Cartesian path following for S-R-S arms.

Public API: :func:`plan` -> :class:`Plan` (the one call); the steps :class:`CartesianPath`,
:func:`follow_path` -> :class:`JointPath`, :func:`time_parameterize` -> :class:`Trajectory`;
:func:`read_trajectory`; errors :class:`PathError`, :class:`InfeasiblePathError`,
:class:`TimingError`; :class:`QPWeights`.
"""

from .arm_angle_qp import QPWeights
from .errors import InfeasiblePathError, PathError
from .follow import follow_path
from .joint_path import JointPath
from .path import CartesianPath
from .plan import Plan, plan
from .timing import TimingError, time_parameterize
from .trajectory import Trajectory, read_trajectory

__all__ = [
    "plan", "Plan", "CartesianPath", "follow_path", "JointPath", "time_parameterize", "Trajectory",
    "read_trajectory", "InfeasiblePathError", "PathError", "TimingError", "QPWeights",
]
