"""Angle wrapping: the one implementation used everywhere in armangle.

Two conventions, each as a NumPy (vectorised) and a plain-float function:

* :func:`wrap_angle` / :func:`wrap_float` to the half-open interval (-pi, pi] (joint values,
  chain angles, arm angles returned to users);
* :func:`wrap_lower` / :func:`wrap_lower_float` to [-pi, pi) (critical arm angles of the
  feasible sets, whose arcs start at -pi);
* :func:`wrap_about` / :func:`wrap_about_float` to (center - pi, center + pi] (a joint's
  values in its window, :mod:`kinematics.joint_windows`; :func:`wrap_angle` bit for bit where
  the center is 0).

Radians in, radians out; shapes are kept.
"""

from __future__ import annotations

import math

import numpy as np

from .validation import as_float_array

__all__ = ["TWO_PI", "wrap_angle", "wrap_lower", "wrap_float", "wrap_lower_float", "wrap_about", "wrap_about_float"]

#: 2 pi, radians.
TWO_PI = 2.0 * math.pi


def _angles(x) -> np.ndarray:
    """x as a float array: at once for a float64 array (the library's own calls), else checked
    to be real numbers (:class:`~kinematics.errors.ShapeError` naming "angle")."""
    return x if type(x) is np.ndarray and x.dtype == np.float64 else as_float_array(x, "angle")


def wrap_angle(x) -> np.ndarray:
    """Wrap angles (any shape) to the half-open interval (-pi, pi], radians (an angle one
    rounding step inside an end, whose quotient by 2 pi rounds across it, is kept inside; NaN
    for NaN and infinite ones)."""
    x = _angles(x)
    y = x - TWO_PI * np.ceil((x - np.pi) / TWO_PI)
    return np.where(y > np.pi, y - TWO_PI, np.where(y <= -np.pi, y + TWO_PI, y))


def wrap_lower(x) -> np.ndarray:
    """Wrap angles (any shape) to the half-open interval [-pi, pi), radians (kept inside as
    :func:`wrap_angle` keeps its own; NaN for NaN and infinite ones)."""
    x = _angles(x)
    y = x - TWO_PI * np.floor((x + np.pi) / TWO_PI)
    return np.where(y < -np.pi, y + TWO_PI, np.where(y >= np.pi, y - TWO_PI, y))


def wrap_float(x: float) -> float:
    """:func:`wrap_angle` of one Python float (no NumPy overhead)."""
    y = x - TWO_PI * math.ceil((x - math.pi) / TWO_PI)
    return y - TWO_PI if y > math.pi else (y + TWO_PI if y <= -math.pi else y)


def wrap_lower_float(x: float) -> float:
    """:func:`wrap_lower` of one Python float (no NumPy overhead)."""
    y = x - TWO_PI * math.floor((x + math.pi) / TWO_PI)
    return y + TWO_PI if y < -math.pi else (y - TWO_PI if y >= math.pi else y)


def wrap_about(x, center) -> np.ndarray:
    """Wrap angles x (any shape) to (center - pi, center + pi], radians, ``center`` a number or
    an array broadcasting with x: ``center + wrap_angle(x - center)``, and exactly
    :func:`wrap_angle` of x where the center is 0."""
    x = _angles(x)
    c = np.asarray(center, dtype=float)
    if not np.any(c):
        return wrap_angle(x)
    return np.where(c == 0.0, wrap_angle(x), c + wrap_angle(x - c))


def wrap_about_float(x: float, center: float) -> float:
    """:func:`wrap_about` of one Python float about one center (no NumPy overhead)."""
    if center == 0.0:
        return x if -math.pi < x <= math.pi else wrap_float(x)
    return x if center - math.pi < x <= center + math.pi else center + wrap_float(x - center)
