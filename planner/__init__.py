"""armangle.planner: joint-limit-aware Cartesian path following for S-R-S arms.

Public API: :func:`plan` -> :class:`Plan` (the one call); the stages :class:`CartesianPath`
(:mod:`planner.path`), :func:`follow_path` -> :class:`JointPath` (:mod:`planner.follow`,
options :class:`FollowOptions`, :class:`QPWeights`), :func:`time_parameterize` ->
:class:`Trajectory` (:mod:`planner.timing`, options :class:`TimingConfig`);
:func:`read_trajectory`; files in :mod:`planner.io`, previews and plots in
:mod:`planner.viz`; every error in :mod:`planner.errors`.
"""

from .errors import InfeasiblePathError, OutputFileError, PathError, PathFileError, TimingError, TrajectoryFileError
from .follow import FollowOptions, JointPath, QPWeights, follow_path
from .path import CartesianPath
from .plan import Plan, plan
from .timing import TimingConfig, Trajectory, read_trajectory, time_parameterize

__all__ = [
    "plan", "Plan", "CartesianPath", "follow_path", "FollowOptions", "JointPath", "QPWeights", "time_parameterize",
    "TimingConfig", "Trajectory", "read_trajectory", "InfeasiblePathError", "PathError", "TimingError",
    "PathFileError", "TrajectoryFileError", "OutputFileError",
]
