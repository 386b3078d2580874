"""The planner's output before timing: one branch and one joint vector per path sample."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.interpolate import CubicSpline


__all__ = ["JointPath", "branch_joints", "continue_through_singular"]

#: A shoulder (wrist) counts as singular where |sin theta2| (|sin theta6|) is below this.
_SINGULAR_SINE = 1e-9


def continue_through_singular(arm, q):
    """Make a joint sequence (N, 7) continuous through exactly singular samples.

    At theta2 = 0 or pi (theta6 = 0 or pi) only theta1 + kappa theta3 (theta5 + kappa theta7)
    is fixed by the pose, and IK returns the even split. Along a path that split need not
    join the neighbouring samples; here the pair is moved along its null direction to the
    values nearest the previous sample (the next one for the first sample). FK is unchanged.
    """
    q = np.array(q, dtype=float, copy=True)
    if len(q) < 2:
        return q
    theta = arm.to_chain(q)
    sign = arm.joint_sign
    for a, b, mid in ((0, 2, 1), (4, 6, 5)):
        sing = np.abs(np.sin(theta[:, mid])) < _SINGULAR_SINE
        if not sing.any():
            continue
        # kappa: theta_a + kappa theta_b is fixed (shoulder: -cos theta2; wrist: +cos theta6)
        kappa = np.sign(np.cos(theta[:, mid])) * (-1.0 if mid == 1 else 1.0)
        for k in np.flatnonzero(sing):
            ref = q[k - 1] if k > 0 else q[k + 1]
            ra = np.pi - np.mod(np.pi - (ref[a] - q[k, a]), 2 * np.pi)
            rb = np.pi - np.mod(np.pi - (ref[b] - q[k, b]), 2 * np.pi)
            # d q_a = s_a t, d q_b = -kappa s_b t  (d theta_a = t, d theta_b = -kappa t)
            t = 0.5 * (sign[a] * ra - kappa[k] * sign[b] * rb)
            q[k, a] = q[k, a] + sign[a] * t
            q[k, b] = q[k, b] - kappa[k] * sign[b] * t
            q[k, [a, b]] = np.pi - np.mod(np.pi - q[k, [a, b]], 2 * np.pi)
    return q


def branch_joints(arm, poses, psi, use_x, branch):
    """Joint values (N, 7) of one branch along a path: IK of poses (N, 4, 4) at arm angles
    psi (N,), about x0 where ``use_x`` (N,) else z0, made continuous through exactly singular
    samples (:func:`continue_through_singular`). ``branch``: a (shoulder, elbow, wrist) sign
    triple."""
    q = np.empty((len(psi), 7))
    for flag, ref in ((False, "z"), (True, "x")):
        m = use_x == flag
        if np.all(m):
            q = arm.ik_branch(poses, psi, branch, ref)
        elif np.any(m):
            q[m] = arm.ik_branch(poses[m], psi[m], branch, ref)
    return continue_through_singular(arm, q)


@dataclass(frozen=True)
class JointPath:
    """A verified joint-space path following a :class:`~planner.path.CartesianPath`.

    Attributes
    ----------
    s : (N,) path parameter (waypoint index + fraction).
    poses : (N, 4, 4) world <- TCP sample poses.
    q : (N, 7) robot joint values, radians, all inside the joint limits.
    psi : (N,) arm angle of each sample, radians, about ``reference[k]``.
    reference : (N,) "z" or "x" per sample.
    branch : (3,) (shoulder, elbow, wrist) signs of the chain, one for the whole path.
    arc_length : (N,) cumulative TCP translation, metres.
    chi : (N,) the arm angle made continuous across reference switches (psi plus a constant per
        run of equal references), radians; what the QP optimised.
    feasible_branches : (8,) bool, which branches could follow the path (rows of BRANCHES).
    cartesian : the :class:`~planner.path.CartesianPath` followed.
    """

    s: np.ndarray
    poses: np.ndarray
    q: np.ndarray
    psi: np.ndarray
    reference: np.ndarray
    branch: np.ndarray
    arc_length: np.ndarray
    chi: np.ndarray
    feasible_branches: np.ndarray
    cartesian: object = None

    @property
    def n_samples(self) -> int:
        return len(self.s)

    @property
    def chi_offset(self) -> np.ndarray:
        """(N,) c with chi = psi + c (constant along each run of equal references)."""
        return self.chi - self.psi

    @cached_property
    def _chi_spline(self):
        return CubicSpline(self.s, self.chi)

    def configuration_at(self, arm, s) -> np.ndarray:
        """Joint values (..., 7) at path parameters s (...): IK of the Cartesian path's pose at s
        with the arm angle interpolated smoothly (a cubic spline of chi over s) on this path's
        branch, so the TCP is exactly on the path between samples too."""

        s = np.clip(np.asarray(s, dtype=float), self.s[0], self.s[-1])
        spline = self._chi_spline
        k = np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.n_samples - 1)
        psi = spline(s) - self.chi_offset[k]
        use_x = self.reference[k] == "x"
        poses = self.cartesian.pose_at(s)
        if s.ndim == 1:
            return branch_joints(arm, poses, psi, use_x, self.branch)
        flat = branch_joints(arm, poses.reshape(-1, 4, 4), psi.ravel(), use_x.ravel(), self.branch)
        return flat.reshape(s.shape + (7,))
