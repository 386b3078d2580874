"""Following a Cartesian path in joint space: :func:`follow_path` -> :class:`JointPath`.

A reading order, by what each module owns:

- ``follow``: :func:`follow_path` and the order of its attempts (from q0 above all);
  ``attempt``: one attempt, stages 1-6;
- ``options``: :class:`FollowOptions`;
- stage 1, ``samples`` (the geometry and feasible arm angles of every sample), with
  ``references`` (the z/x reference with hysteresis, the continuous chi);
- stage 2, ``start`` (q0 and its branches), with ``reconfigure`` (a doubly singular q0's
  first turn, the TCP held) and ``windows`` (joints with more than a turn of range);
- stage 3, ``corridor`` (the arm-angle corridor of each branch) and ``refusal`` (where and
  why none continues); ``elbow`` (elbow words as a preferred arm angle);
- stage 5, ``qp`` (the arm-angle QP, :class:`QPWeights`) and ``verify`` (QP rounds, IK and
  the checks); ``joint_path`` (:class:`JointPath`, the IK of one branch along a path);
- the fallbacks from q0: ``greedy`` (the greedy numerical follower's arm angles as the QP's
  seed, with ``crossings``, the singular points where a branch may change), ``joint_grid``
  (a corridor on a grid of exact IK that bounds every joint's step), ``bridge`` (its steps
  halved where the joints turn fast but continuously) and ``grid_crossing`` (the grid across
  the path's singular points, onto the branch they lead to).
"""

from .follow import follow_path
from .joint_path import JointPath, branch_joints
from .options import FollowOptions
from .qp import QPWeights

__all__ = ["follow_path", "FollowOptions", "JointPath", "QPWeights", "branch_joints"]
