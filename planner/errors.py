"""Every error of the planner (all ``ValueError`` subclasses, via :class:`ArmangleError`).

Each carries the fields a caller needs to act on it, besides its message:

* :class:`PathError`: a malformed Cartesian path (too few waypoints, duplicates, bad steps).
* :class:`InfeasiblePathError`: no branch and continuous arm angle follow the path inside the
  joint limits (and out of the keep-out zones); ``sample``, ``s``, ``waypoint``, ``blocking``,
  ``zones``, ``reason``.
* :class:`TimingError`: the joint path cannot be timed within the rate limits; ``joint``,
  ``kind``, ``ratio``, ``s``, ``segment``.
* :class:`PathFileError`: a malformed path file; ``field``.
* :class:`TrajectoryFileError`: a malformed trajectory file; ``path``.
* :class:`OutputFileError`: a file that cannot be written (no such folder, no permission); ``path``.
* :class:`InvalidArgumentError` (from :mod:`kinematics.errors`): a bad option value; ``argument``.
"""

from __future__ import annotations

from kinematics.errors import ArmangleError, InvalidArgumentError

__all__ = [
    "ArmangleError", "InvalidArgumentError", "PathError", "InfeasiblePathError", "TimingError",
    "PathFileError", "TrajectoryFileError", "OutputFileError",
]


class PathError(ArmangleError):
    """A Cartesian path is malformed: too few waypoints, duplicates, non-finite values, non-rotations."""


class InfeasiblePathError(ArmangleError):
    """No single branch and continuous arm angle follow the path inside the joint limits.

    Attributes
    ----------
    sample : int or None
        The first sample that no (requested) branch reaches within the limits (or the one out of
        reach).
    s : float or None
        Its path parameter (stretch index + fraction; without blends the waypoint index + fraction).
    waypoint : int or None
        The waypoint out of reach, else the one whose segment ``waypoint -> waypoint + 1`` holds
        the sample (the last segment's at the final sample).
    blocking : dict
        Branch sign triple (shoulder, elbow, wrist) -> list of 1-based joint numbers that block it.
    zones : dict
        Branch sign triple -> list of the names of the keep-out zones that block it.
    reason : str
        "unreachable", "joint limits", "keep-out", "start configuration" or "verification".
    """

    def __init__(self, message, *, sample=None, s=None, waypoint=None, blocking=None, zones=None, reason=""):
        super().__init__(message)
        self.zones = zones or {}
        self.sample = sample
        self.s = s
        self.waypoint = waypoint
        self.blocking = blocking or {}
        self.reason = reason


class TimingError(ArmangleError):
    """The joint path cannot be timed within the limits.

    Attributes
    ----------
    joint : int or None
        1-based joint whose rate (or position) is out of its limit, where one is known.
    kind : str
        "velocity", "acceleration", "jerk", "position", "speed" (the path speed drops to zero),
        "duration" (a segment would take too long) or "solver" (Ruckig failed).
    ratio : float or None
        The rate divided by its limit, where known.
    s : float or None
        The path parameter where it happens.
    segment : int or None
        The segment (from waypoint ``segment``) where it happens.
    """

    def __init__(self, message, *, joint=None, kind="", ratio=None, s=None, segment=None):
        super().__init__(message)
        self.joint = joint
        self.kind = kind
        self.ratio = ratio
        self.s = s
        self.segment = segment


class PathFileError(ArmangleError):
    """A path file is malformed; the message (and ``field``, where known) names the field."""

    def __init__(self, message, *, field=None):
        super().__init__(message)
        self.field = field


class TrajectoryFileError(ArmangleError):
    """A trajectory file cannot be read or written (``path``: the file; ``field``: the field
    or column at fault, where one is)."""

    def __init__(self, message, *, path=None, field=None):
        super().__init__(message)
        self.path = path
        self.field = field


class OutputFileError(ArmangleError):
    """A file cannot be written (``path``: the file); nothing was changed."""

    def __init__(self, message, *, path=None):
        super().__init__(message)
        self.path = path
