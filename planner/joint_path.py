"""The planner's output before timing: one branch and one joint vector per path sample."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["JointPath"]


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

    @property
    def n_samples(self) -> int:
        return len(self.s)
