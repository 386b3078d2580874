"""The planner's output before timing: one branch and one joint vector per path sample
(:class:`JointPath`), and the IK of one branch along a path (:func:`branch_joints`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from kinematics import SRSArm
from kinematics.ik import continue_through_singular

from ..path import CartesianPath

__all__ = ["JointPath", "branch_joints", "START_BLEND"]

#: From a singular start, the joints are interpolated linearly over this fraction of the first
#: sample interval (see :meth:`JointPath.configuration_at`).
START_BLEND = 1e-4


def branch_joints(arm: SRSArm, poses: np.ndarray, psi: np.ndarray, use_x: np.ndarray, branch: ArrayLike,
                  first: np.ndarray | None = None) -> np.ndarray:
    """Joint values (N, 7) of one branch along a path: IK of poses (N, 4, 4) at arm angles
    psi (N,), about x0 where ``use_x`` (N,) else z0, made continuous through exactly singular
    samples (:func:`kinematics.ik.continue_through_singular`). ``branch``: a (shoulder,
    elbow, wrist) sign triple or a row index; ``first`` (7,): the joints of sample 0 (a start
    configuration), which the samples after it continue from."""
    q = np.empty((len(psi), 7))
    for flag, ref in ((False, "z"), (True, "x")):
        m = use_x == flag
        if np.all(m):
            q = arm.ik_branch(poses, psi, branch, ref)
        elif np.any(m):
            q[m] = arm.ik_branch(poses[m], psi[m], branch, ref)
    if first is None:
        return continue_through_singular(arm, q)
    q[0] = first  # doubled, so that continuity never moves it
    return continue_through_singular(arm, np.concatenate([q[:1], q]))[1:]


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
    start_slope : d chi / ds at s = 0 (radians per unit of s), or None: from a singular start
        configuration the slope by which the path leaves it (the coupled pair's split fixes
        it), which the arm-angle spline of :meth:`configuration_at` keeps.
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
    cartesian: CartesianPath | None = None
    start_slope: float | None = None

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.s)

    @property
    def chi_offset(self) -> np.ndarray:
        """(N,) c with chi = psi + c (constant along each run of equal references)."""
        return self.chi - self.psi

    @cached_property
    def _chi_spline(self):
        """The cubic spline of chi over s (built once; its slope at s = 0 is ``start_slope`` when given)."""
        if self.start_slope is None or self.n_samples < 3:
            return CubicSpline(self.s, self.chi)
        return CubicSpline(self.s, self.chi, bc_type=((1, self.start_slope), "not-a-knot"))

    def configuration_at(self, arm: SRSArm, s: ArrayLike) -> np.ndarray:
        """Joint values (..., 7) at path parameters s (...): IK of the Cartesian path's pose at s
        with the arm angle interpolated smoothly (a cubic spline of chi over s) on this path's
        branch, so the TCP is exactly on the path between samples too. At a sample's own s the
        planned joints ``q`` are returned (the same split of a singular shoulder or wrist)."""
        s = np.clip(np.asarray(s, dtype=float), self.s[0], self.s[-1])
        spline = self._chi_spline
        k = np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.n_samples - 1)
        psi = spline(s) - self.chi_offset[k]
        use_x = self.reference[k] == "x"
        poses = self.cartesian.pose_at(s).reshape(-1, 4, 4)
        q = arm.ik_branch(poses, psi.ravel(), self.branch, "z")
        x = use_x.ravel()
        if np.any(x):
            q[x] = arm.ik_branch(poses[x], psi.ravel()[x], self.branch, "x")
        if s.ndim == 1:  # a sequence: continuous through exactly singular entries, as the planner's samples
            q = continue_through_singular(arm, q)
        at_sample = (self.s[k] == s).ravel()  # the planned samples themselves (singular splits included)
        q[at_sample] = self.q[k.ravel()[at_sample]]
        if self.start_slope is not None:
            q = self._blend_start(arm, s.ravel(), q)
        return q.reshape(s.shape + (7,))

    def _blend_start(self, arm: SRSArm, s: np.ndarray, q: np.ndarray) -> np.ndarray:
        """q (n, 7) at s (n,) with the joints between a singular start and START_BLEND of the
        first interval interpolated linearly from q0: there |sin| of the singular joint is below
        about 1e-7 and IK's split of the coupled pair loses its digits (the joints are smooth
        there; the TCP leaves the path by far less than 1e-9 m over so short a stretch)."""
        s0, d = self.s[0], START_BLEND * (self.s[1] - self.s[0])
        near = (s > s0) & (s < s0 + d)
        if not np.any(near):
            return q
        qd = self.configuration_at(arm, np.array([s0 + d, s0 + 2 * d]))[0]
        u = ((s[near] - s0) / d)[:, None]
        q = q.copy()
        q[near] = self.q[0] + u * (qd - self.q[0])
        return q
