"""The result type of the 8-solution inverse kinematics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..branches import branch_index
from ..errors import Status

__all__ = ["IKResult"]


@dataclass(frozen=True)
class IKResult:
    """All 8 inverse-kinematics solutions of a batch of poses.

    Attributes
    ----------
    q : (..., 8, 7) array
        Robot joint values, radians, each in its joint's window ((-pi, pi] where the limits
        lie within [-pi, pi]: :mod:`kinematics.joint_windows`); NaN where ``valid`` is False.
    valid : (..., 8) bool
        The pose was solvable (reachable, W != S, reference not singular).
    within_limits : (..., 8) bool
        ``valid`` and every joint inside the arm's position limits.
    branches : (8, 3) int
        (shoulder, elbow, wrist) signs of the chain's (theta2, theta4, theta6) per row
        (:data:`kinematics.BRANCHES`).
    status : (...) int
        :class:`~kinematics.errors.Status` code per pose.
    reference : (...) array of "z"/"x"
        The reference actually used per pose (``"auto"`` resolves to one of them).
    psi : (...) array
        The arm angle used, radians (about ``reference``).
    """

    q: np.ndarray
    valid: np.ndarray
    within_limits: np.ndarray
    branches: np.ndarray
    status: np.ndarray
    reference: np.ndarray
    psi: np.ndarray

    @property
    def reasons(self) -> np.ndarray:
        """(...) array of human-readable status messages."""
        return np.vectorize(Status.MESSAGES.get, otypes=[object])(self.status)

    def solution(self, branch) -> np.ndarray:
        """Joint values (..., 7) of one branch: a (shoulder, elbow, wrist) sign triple or a row index."""
        return self.q[..., branch_index(branch), :]
