"""The public inverse kinematics: all 8 solutions, or one branch, for poses and arm angles.

Rows of an 8-solution result are the branches in the paper's table order
(:data:`kinematics.BRANCHES`). A single pose (shape (4, 4) with a scalar psi) goes through
the plain-float fast path :mod:`kinematics.ik.scalar`; batches through the component-wise
kernel :mod:`kinematics.ik.batch`. Angles are wrapped to (-pi, pi] in the chain, then mapped
to robot joint values, each in its joint's window (:mod:`kinematics.joint_windows`). Units: metres, radians; poses are world <- TCP.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..branches import BRANCHES, branch_index
from ..errors import Status, raise_for_status
from ..geometry import parse_reference, self_motion_geometry
from ..validation import ROTATION_TOLERANCE, is_real_number, poses_and_angles, validate_pose_list
from . import scalar
from .batch import robot_branch, robot_solutions
from .result import IKResult

if TYPE_CHECKING:
    from ..arm import SRSArm

__all__ = ["inverse_kinematics", "inverse_kinematics_branch"]


def inverse_kinematics(arm: SRSArm, pose: ArrayLike, psi: ArrayLike, reference: str = "auto") -> IKResult:
    """All 8 IK solutions for world <- TCP pose(s) (..., 4, 4) and arm angle(s) psi (...).

    ``reference``: ``"z"`` (psi = psi_z), ``"x"`` (psi = psi_x) or ``"auto"`` (psi = psi_z,
    except within 1 mrad of the z reference's algorithm singularity, where psi = psi_x with
    phi = 0 as in the paper's Fig. 11; see ``AUTO_SWITCH_THRESHOLD``). Pose and psi
    broadcast. For a single pose (shape (4, 4), scalar psi) that cannot be solved this raises
    :class:`UnreachablePoseError` or :class:`SingularReferenceError`; for a batch, such poses
    are marked ``valid = False`` with a status per pose.
    """
    reference = parse_reference(reference)
    fast = _single_pose(arm, pose, psi, reference)
    if fast is not None:
        return fast
    T, psi, shape = poses_and_angles(pose, psi)
    geo = self_motion_geometry(arm, arm.flange_pose(T), reference)
    if shape == ():
        raise_for_status(geo.status)
    q, within = robot_solutions(arm, geo, psi)
    ok = geo.status == Status.OK
    valid = np.broadcast_to(ok[..., None], shape + (8,)).copy()
    if not ok.all():
        q[~ok] = np.nan
        within &= valid
    return IKResult(
        q=q, valid=valid, within_limits=within, branches=BRANCHES, status=geo.status,
        reference=np.where(geo.use_x, "x", "z"), psi=np.array(psi),
    )


def inverse_kinematics_branch(arm: SRSArm, pose: ArrayLike, psi: ArrayLike, branch: ArrayLike, reference: str = "auto") -> np.ndarray:
    """The IK solution of one branch: robot joint values (..., 7), radians, in the joints' windows
    ((-pi, pi] where the limits lie within [-pi, pi]; :mod:`kinematics.joint_windows`).

    For world <- TCP pose(s) (..., 4, 4) and arm angle(s) psi (...) (broadcast); ``branch`` a
    (shoulder, elbow, wrist) sign triple or a row index of :data:`BRANCHES`. Bit-identical to
    ``inverse_kinematics(arm, pose, psi, reference).solution(branch)``: a single pose through
    the same plain-float fast path (about 12x faster than a batch of one), a batch on the one
    branch only (about half the work of all 8). Unsolvable poses give NaN rows for a batch and
    raise the typed error for a single pose.
    """
    row = branch_index(branch)
    reference = parse_reference(reference)
    fast = _single_pose(arm, pose, psi, reference)
    if fast is not None:
        return fast.q[row].copy()
    signs = BRANCHES[row].tolist()
    T, psi, shape = poses_and_angles(pose, psi)
    geo = self_motion_geometry(arm, arm.flange_pose(T), reference)
    if shape == ():
        raise_for_status(geo.status)
    q = robot_branch(arm, geo, psi, signs)
    ok = geo.status == Status.OK
    if not ok.all():
        q[~ok] = np.nan
    return q


_ALL_VALID = np.ones(8, dtype=bool)
_STATUS_OK = np.array(Status.OK)
_REF_X, _REF_Z = np.array("x"), np.array("z")
for _a in (_ALL_VALID, _STATUS_OK, _REF_X, _REF_Z):
    _a.setflags(write=False)


def _single_pose(arm, pose, psi, reference):
    """The plain-float fast path for one real (4, 4) pose and a scalar psi; None to use the batch path."""
    if (
        not isinstance(pose, np.ndarray) or pose.shape != (4, 4) or pose.dtype.kind not in "fiu"
        or not is_real_number(psi)
    ):
        return None  # (a psi that is not a finite number: the batch path raises the typed error)
    psi_f = float(psi)
    T = pose.tolist()
    if validate_pose_list(T, ROTATION_TOLERANCE) is not None:
        return None  # the batch path raises the typed error
    if arm.base is not None or arm.tool is not None:
        T = arm.flange_pose(pose).tolist()
    flat, within, status, use_x = scalar.solve_single(arm, T, psi_f, reference)
    if status != Status.OK:
        raise_for_status(np.array(status))
    # positional: the fields in order (q, valid, within_limits, branches, status, reference, psi)
    return IKResult(np.array(flat).reshape(8, 7), _ALL_VALID, np.array(within), BRANCHES, _STATUS_OK,
                    _REF_X if use_x else _REF_Z, np.array(psi_f))
