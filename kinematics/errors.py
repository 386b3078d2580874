"""Typed exceptions and per-pose status codes of armangle's kinematics.

Every error the library raises on bad input is a subclass of :class:`ArmangleError`,
itself a :class:`ValueError`, so callers may catch either. Each message names the
argument and what is wrong with it; :class:`InvalidArgumentError` also carries the
argument's name as a field. Batched solvers report unsolvable poses with a :class:`Status`
code per pose instead of raising; :func:`raise_for_status` turns the first bad code into
the matching error (used for single poses).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "ArmangleError",
    "InvalidArgumentError",
    "ShapeError",
    "NonFiniteError",
    "NotARotationError",
    "InvalidModelError",
    "UnreachablePoseError",
    "SingularReferenceError",
    "Status",
    "raise_for_status",
]


class ArmangleError(ValueError):
    """Base class of all armangle input and solvability errors."""


class InvalidArgumentError(ArmangleError):
    """An argument has a value outside what it accepts (``argument``: its name)."""

    def __init__(self, message: str, *, argument: str | None = None):
        super().__init__(message)
        self.argument = argument


class ShapeError(ArmangleError):
    """An array argument has the wrong shape (or cannot be broadcast)."""


class NonFiniteError(ArmangleError):
    """An array argument contains NaN or infinity."""


class NotARotationError(ArmangleError):
    """A matrix that must be a rotation (or a rigid transform) is not one."""


class InvalidModelError(ArmangleError):
    """An arm description is inconsistent (lengths, joint maps or limits); ``field``: the
    :class:`~kinematics.SRSArm` field at fault (``"d3"``, ``"lower"``, ``"max_jerk"``, ...),
    where there is one."""

    def __init__(self, message: str, *, field: str | None = None):
        super().__init__(message)
        self.field = field


class NotSRSError(InvalidModelError):
    """A kinematic chain (a URDF's, say) is not S-R-S: ``joints`` names the joints whose axes
    fail the test and ``miss`` says by how much (metres for axes that must meet, radians for
    axes that must be perpendicular)."""

    def __init__(self, message: str, *, joints: tuple = (), miss: float | None = None):
        super().__init__(message)
        self.joints = tuple(joints)
        self.miss = miss


class UnreachablePoseError(ArmangleError):
    """A single pose cannot be solved: out of reach, or the wrist centre is at the shoulder."""


class SingularReferenceError(ArmangleError):
    """The requested reference vector is parallel to the shoulder-wrist line (algorithm singularity)."""


class Status:
    """Per-pose status codes of the pose geometry, IK and feasibility results."""

    OK = 0
    UNREACHABLE = 1
    WRIST_AT_SHOULDER = 2
    SINGULAR_REFERENCE = 3

    MESSAGES = {
        0: "ok",
        1: "unreachable: the wrist centre is out of the arm's reach (|w| outside [|d3 - d5|, d3 + d5] with the elbow offset)",
        2: "the wrist centre coincides with the shoulder (w = 0): the arm angle is undefined",
        3: "algorithm singularity: the wrist centre lies on the requested reference axis (use reference='auto')",
    }


def raise_for_status(status) -> None:
    """Raise the typed error of the first non-OK :class:`Status` code in ``status`` (any shape)."""
    status = np.asarray(status)
    if np.all(status == Status.OK):
        return
    idx = np.argwhere(status != Status.OK)[0]
    code = int(status[tuple(idx)])
    where = f" (pose index {tuple(int(i) for i in idx)})" if status.ndim else ""
    cls = SingularReferenceError if code == Status.SINGULAR_REFERENCE else UnreachablePoseError
    raise cls(Status.MESSAGES[code] + where)
