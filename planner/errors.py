"""Typed errors of the planner (all ``ValueError`` subclasses, via ArmangleError)."""

from __future__ import annotations

from kinematics.errors import ArmangleError

__all__ = ["PathError", "InfeasiblePathError"]


class PathError(ArmangleError):
    """A Cartesian path is malformed: too few waypoints, duplicates, non-finite values, non-rotations."""


class InfeasiblePathError(ArmangleError):
    """No single branch and continuous arm angle follow the path inside the joint limits.

    Attributes
    ----------
    sample : int
        First sample index beyond which no (requested) branch continues (or that is unreachable).
    s : float
        Its path parameter (waypoint index + fraction along the segment).
    waypoint : int
        The waypoint the sample belongs to (the segment ``waypoint -> waypoint + 1``).
    blocking : dict
        Branch sign triple (shoulder, elbow, wrist) -> list of 1-based joint numbers that block it.
    reason : str
        "unreachable", "joint limits" or "start configuration".
    """

    def __init__(self, message, *, sample=None, s=None, waypoint=None, blocking=None, reason=""):
        super().__init__(message)
        self.sample = sample
        self.s = s
        self.waypoint = waypoint
        self.blocking = blocking or {}
        self.reason = reason
