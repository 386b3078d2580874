"""Following a Cartesian path in joint space: :func:`follow_path` -> :class:`JointPath`.

Modules: ``follow`` (the stages), ``options`` (:class:`FollowOptions`), ``references``
(the z/x reference with hysteresis), ``corridor`` (the arm-angle corridor of each branch),
``qp`` (the arm-angle QP, :class:`QPWeights`), ``verify`` (QP rounds, IK and checks),
``joint_path`` (:class:`JointPath`, the IK of one branch along a path).
"""

from .follow import follow_path
from .joint_path import JointPath, branch_joints
from .options import FollowOptions
from .qp import QPWeights

__all__ = ["follow_path", "FollowOptions", "JointPath", "QPWeights", "branch_joints"]
