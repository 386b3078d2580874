"""Typed exceptions of armangle.

Every error the library raises on bad input is a subclass of :class:`ArmangleError`,
itself a :class:`ValueError`, so callers may catch either. Each message names the
argument and what is wrong with it.
"""

from __future__ import annotations

__all__ = [
    "ArmangleError",
    "ShapeError",
    "NonFiniteError",
    "NotARotationError",
    "InvalidModelError",
    "UnreachablePoseError",
    "SingularReferenceError",
]


class ArmangleError(ValueError):
    """Base class of all armangle input and solvability errors."""


class ShapeError(ArmangleError):
    """An array argument has the wrong shape (or cannot be broadcast)."""


class NonFiniteError(ArmangleError):
    """An array argument contains NaN or infinity."""


class NotARotationError(ArmangleError):
    """A matrix that must be a rotation (or a rigid transform) is not one."""


class InvalidModelError(ArmangleError):
    """An arm description is inconsistent (lengths, joint maps or limits)."""


class UnreachablePoseError(ArmangleError):
    """A single pose cannot be solved: out of reach, or the wrist centre is at the shoulder."""


class SingularReferenceError(ArmangleError):
    """The requested reference vector is parallel to the shoulder-wrist line (algorithm singularity)."""
