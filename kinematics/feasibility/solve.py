"""The public entry point of the feasible arm angles, with a ``method=`` dispatcher.

Three implementations of the same exact sets (after Shimizu et al., IEEE T-RO 24(5), 2008,
and Faria et al., MMT 121, 2018; tests check that they agree):

* ``"scalar"``: one pose in plain floats, limit crossings as events shared between the
  branches (:mod:`kinematics.feasibility.scalar`);
* ``"events"``: the same event sweep vectorised over a batch (:mod:`kinematics.feasibility.events`);
* ``"parity"``: the general method, crossing parities from one reference evaluation
  (:mod:`kinematics.feasibility.parity`).

The event methods decide the *clean* poses (almost all); a pose with a singular arm angle,
coupled joints, a limit touched tangentially, near-coincident critical angles or one on the
+-pi seam goes to the parity method whatever ``method`` says. ``method="auto"`` (the
default) uses ``"scalar"`` for one (4, 4) pose and ``"events"`` for a batch. The method that
decided each pose is reported in :attr:`FeasibleArmAngles.method`.

Conventions: psi in radians about :attr:`FeasibleArmAngles.reference`: ``"z"`` psi_z (a
pose on the z0 axis is an algorithm singularity), ``"x"`` psi_x, ``"auto"`` psi_z except
within 1 mrad of the z0 axis, where psi_x (as IK's ``"auto"``). Intervals are closed,
sorted, disjoint and lie in [-pi, pi]; an interval through +-pi is two pieces ``[a, pi]`` and
``[-pi, b]`` in :meth:`FeasibleArmAngles.intervals`, one unwrapped interval (``hi > pi``) in
:meth:`FeasibleArmAngles.interval_containing`. A margin shrinks every joint's range to
``[lower + margin, upper - margin]``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidArgumentError, Status, raise_for_status
from ..geometry import parse_reference, self_motion_geometry
from ..validation import ROTATION_TOLERANCE, as_pose, is_real_number, per_joint, validate_pose_list
from . import scalar
from .events import event_arcs
from .parity import parity_arcs
from .result import FeasibleArmAngles

if TYPE_CHECKING:
    from ..arm import SRSArm

__all__ = ["METHODS", "feasible_arm_angles"]

#: Accepted values of ``method``.
METHODS = ("auto", "scalar", "events", "parity")

_REF = {True: np.array("x"), False: np.array("z")}
_STATUS_OK = np.array(Status.OK)
_SCALAR = np.array("scalar")
for _a in (*_REF.values(), _STATUS_OK, _SCALAR):
    _a.setflags(write=False)


def _margin(margin) -> np.ndarray:
    """The margin as a (7,) array of non-negative radians, or a typed error."""
    m = per_joint(margin, "margin")
    if np.any(m < 0):
        raise InvalidArgumentError(f"margin must be non-negative, got {m.tolist()}", argument="margin")
    return m


def _single_pose(arm, pose, reference, margin):
    """The plain-float method for one real (4, 4) pose, or None (not clean, or the batch path raises)."""
    if not isinstance(pose, np.ndarray) or pose.shape != (4, 4) or pose.dtype.kind not in "fiu":
        return None
    if is_real_number(margin) and margin >= 0:
        m = [float(margin)] * 7
    else:
        m = _margin(margin).tolist()
    T = pose.tolist()
    if validate_pose_list(T, ROTATION_TOLERANCE) is not None:
        return None
    if arm.base is not None or arm.tool is not None:
        T = arm.flange_pose(pose).tolist()
    points, feasible, status, use_x = scalar.solve_single(arm, T, reference, m)
    if points is None:
        return None  # not OK (the batch path raises) or not clean (the batch path decides)
    count = [len(p) for p in points]
    K = max(count)
    P = np.full((8, K), np.nan)
    F = np.zeros((8, K), dtype=bool)
    for i in range(8):
        P[i, : count[i]] = points[i]
        F[i, : count[i]] = feasible[i]
    return FeasibleArmAngles(P, np.zeros((8, K), dtype=bool), F, np.array(count), _REF[use_x], _STATUS_OK, _SCALAR)


def _pad(a, K, fill):
    return np.concatenate([a, np.full(a.shape[:-1] + (K - a.shape[-1],), fill, a.dtype)], -1)


def feasible_arm_angles(
    arm: SRSArm, pose: ArrayLike, reference: str = "auto", margin: ArrayLike = 0.0, method: str = "auto"
) -> FeasibleArmAngles:
    """Joint-limit-feasible arm angles of world <- TCP pose(s) (..., 4, 4), for all 8 branches.

    Parameters
    ----------
    reference : "auto", "z" or "x"
        The reference of the arm angles (see the module docstring).
    margin : float or (7,) array
        Radians, >= 0; the joint ranges are shrunk by it.
    method : "auto", "scalar", "events" or "parity"
        The implementation (see the module docstring); all give the same sets.

    Returns :class:`FeasibleArmAngles` (batched). A single pose that cannot be solved raises
    the typed error of IK; in a batch such poses have no feasible arm angle and a status.
    """
    reference = parse_reference(reference)
    if not isinstance(method, str) or method not in METHODS:
        raise InvalidArgumentError(f"method must be one of {', '.join(METHODS)}; got {method!r}", argument="method")
    if method in ("auto", "scalar"):
        fast = _single_pose(arm, pose, reference, margin)
        if fast is not None:
            return fast
    T = as_pose(pose, "pose")
    m = _margin(margin)
    shape = T.shape[:-2]
    flange = arm.flange_pose(T).reshape(-1, 4, 4)
    geo = self_motion_geometry(arm, flange, reference)
    if T.ndim == 2:
        raise_for_status(geo.status.reshape(()))
    if len(flange) == 0:  # an empty batch: one (empty) arc slot per branch
        P, ok, S = np.zeros((0, 8, 1)), np.zeros((0, 8, 1), bool), np.zeros((0, 8, 1), bool)
        count, used = np.zeros((0, 8), dtype=np.int64), np.zeros(0, dtype="<U6")
    elif method == "parity":
        res = parity_arcs(arm, geo, m)
        P, ok, S, count, used = res.points, res.feasible, res.singular_point, res.count, res.method
    else:
        P, ok, count, unclean = event_arcs(arm, geo, m)
        ok &= (geo.status == Status.OK)[:, None, None]
        S = np.zeros(P.shape, dtype=bool)
        used = np.full(len(flange), "events")
        if np.any(unclean):  # the parity method decides these poses
            idx = np.flatnonzero(unclean)
            sub = parity_arcs(arm, self_motion_geometry(arm, flange[idx], reference), m)
            K = max(P.shape[-1], sub.points.shape[-1])
            P, ok, S = _pad(P, K, np.nan), _pad(ok, K, False), _pad(S, K, False)
            P[idx], ok[idx], S[idx] = _pad(sub.points, K, np.nan), _pad(sub.feasible, K, False), _pad(sub.singular_point, K, False)
            count[idx] = sub.count
            used[idx] = "parity"
    K = P.shape[-1]
    return FeasibleArmAngles(
        P.reshape(shape + (8, K)), S.reshape(shape + (8, K)), ok.reshape(shape + (8, K)), count.reshape(shape + (8,)),
        np.where(geo.use_x, "x", "z").reshape(shape), geo.status.reshape(shape), used.reshape(shape),
    )
