"""Keep-out zones as small typed shapes in the world frame (metres): what each one is, its
signed distance, and the distance from it to a line segment.

* :class:`Plane` ``(point, normal)``: everything on the side the normal points *away* from is
  forbidden (a table top: normal up; a wall; a ceiling: normal down).
* :class:`Sphere` ``(center, radius)``.
* :class:`Box` ``(center, size, rotation=I)``: ``size`` the full edge lengths along the box's
  own axes, ``rotation`` world <- box (an axis-aligned box by default).
* :class:`Cylinder` ``(center, radius, height=None)``: a vertical cylinder (axis along world
  z) centred on ``center``; ``height`` its full length, ``None`` for an unbounded column.

Every shape is convex, so its signed distance (negative inside) is a convex function of the
point, and along a segment it has one minimum: :func:`segment_distance` finds it in closed
form for spheres, planes and unbounded cylinders, and by golden-section search, with a
certified error bound, for boxes and cylinders of finite height. Shapes are validated when made (:class:`~kinematics.errors.InvalidArgumentError`
naming the field); ``name`` labels the shape in messages.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ArmangleError, InvalidArgumentError
from ..rotations import unit_vector
from ..validation import MAX_LENGTH, as_float_array, check_rotation, length, require_finite

__all__ = ["Plane", "Sphere", "Box", "Cylinder", "SHAPES", "SHAPE_TYPES", "as_keep_out", "segment_distance"]

#: Golden-section steps of :func:`segment_distance` (the bracket shrinks to 0.618^30 ~ 5e-7 of the
#: segment: the bound it reports is at most 0.3 um below the distance found for a 0.6 m link).
GOLDEN_STEPS = 30
_INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0


def _vector(value, name: str, metres: bool = True) -> np.ndarray:
    """A finite (3,) vector, or a typed error naming ``name``; ``metres``: each entry at most
    ``MAX_LENGTH`` in size (a point, a centre, a size: farther is a unit error, and 1e300
    overflowed the distances)."""
    try:
        v = as_float_array(value, name)
        if v.shape != (3,):
            raise InvalidArgumentError(f"{name} must be 3 numbers (metres), got shape {v.shape}", argument=name)
        require_finite(v, name)
    except InvalidArgumentError:
        raise
    except ArmangleError as exc:
        raise InvalidArgumentError(str(exc), argument=name) from exc
    if metres and np.abs(v).max() > MAX_LENGTH:
        raise InvalidArgumentError(f"{name}'s entries must be at most {MAX_LENGTH:g} m in size, got {v.tolist()} (lengths are metres)",
                                   argument=name)
    v = v.copy()
    v.setflags(write=False)
    return v


def _label(name) -> str:
    if not isinstance(name, str):
        raise InvalidArgumentError(f"name must be a string, got {type(name).__name__}", argument="name")
    return name


@dataclass(frozen=True, eq=False)
class Plane:
    """The half-space behind a plane is forbidden: a point p is clear where
    ``(p - point) . normal >= 0`` (``normal`` is normalised when made)."""

    point: np.ndarray
    normal: np.ndarray
    name: str = "plane"

    def __post_init__(self):
        object.__setattr__(self, "point", _vector(self.point, "point"))
        n = _vector(self.normal, "normal", metres=False)
        if not np.abs(n).max() > 1e-12:
            raise InvalidArgumentError("normal must not be the zero vector", argument="normal")
        n = unit_vector(n)
        n.setflags(write=False)
        object.__setattr__(self, "normal", n)
        object.__setattr__(self, "name", _label(self.name))

    def signed_distance(self, p) -> np.ndarray:
        """(...) metres from points p (..., 3) to the forbidden half-space (negative inside)."""
        return (np.asarray(p) - self.point) @ self.normal


@dataclass(frozen=True, eq=False)
class Sphere:
    """A ball of ``radius`` (m) about ``center``."""

    center: np.ndarray
    radius: float
    name: str = "sphere"

    def __post_init__(self):
        object.__setattr__(self, "center", _vector(self.center, "center"))
        object.__setattr__(self, "radius", length("radius", self.radius))
        object.__setattr__(self, "name", _label(self.name))

    def signed_distance(self, p) -> np.ndarray:
        """(...) metres from points p (..., 3) to the ball (negative inside)."""
        return np.linalg.norm(np.asarray(p) - self.center, axis=-1) - self.radius


@dataclass(frozen=True, eq=False)
class Box:
    """A box of full edge lengths ``size`` (3,) along its own axes, centred on ``center``;
    ``rotation`` (3, 3) is world <- box (identity: axis-aligned)."""

    center: np.ndarray
    size: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    name: str = "box"

    def __post_init__(self):
        object.__setattr__(self, "center", _vector(self.center, "center"))
        size = _vector(self.size, "size")
        if np.any(size <= 0):
            raise InvalidArgumentError(f"size must be positive edge lengths (m), got {size.tolist()}", argument="size")
        object.__setattr__(self, "size", size)
        try:
            R = as_float_array(self.rotation, "rotation")
            if R.shape != (3, 3):
                raise InvalidArgumentError(f"rotation must be a 3x3 matrix, got shape {R.shape}", argument="rotation")
            require_finite(R, "rotation")
            check_rotation(R, "rotation")
        except InvalidArgumentError:
            raise
        except ArmangleError as exc:
            raise InvalidArgumentError(str(exc), argument="rotation") from exc
        R = R.copy()
        R.setflags(write=False)
        object.__setattr__(self, "rotation", R)
        object.__setattr__(self, "name", _label(self.name))

    def signed_distance(self, p) -> np.ndarray:
        """(...) metres from points p (..., 3) to the box (negative inside)."""
        local = np.abs((np.asarray(p) - self.center) @ self.rotation) - 0.5 * self.size
        outside = np.linalg.norm(np.maximum(local, 0.0), axis=-1)
        return outside + np.minimum(local.max(axis=-1), 0.0)


@dataclass(frozen=True, eq=False)
class Cylinder:
    """A vertical cylinder (axis along world z through ``center``) of ``radius`` (m) and full
    length ``height`` (m) centred on ``center``; ``height=None`` is an unbounded column."""

    center: np.ndarray
    radius: float
    height: float | None = None
    name: str = "cylinder"

    def __post_init__(self):
        object.__setattr__(self, "center", _vector(self.center, "center"))
        object.__setattr__(self, "radius", length("radius", self.radius))
        if self.height is not None:
            object.__setattr__(self, "height", length("height", self.height))
        object.__setattr__(self, "name", _label(self.name))

    def signed_distance(self, p) -> np.ndarray:
        """(...) metres from points p (..., 3) to the cylinder (negative inside)."""
        d = np.asarray(p) - self.center
        radial = np.hypot(d[..., 0], d[..., 1]) - self.radius
        if self.height is None:
            return radial
        axial = np.abs(d[..., 2]) - 0.5 * self.height
        return np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0)) + np.minimum(np.maximum(radial, axial), 0.0)


SHAPES = (Plane, Sphere, Box, Cylinder)
#: The shapes by the type names that path and trajectory files use.
#: Keep-out shapes accepted in one list at most (every one is checked at every sample).
MAX_SHAPES = 1000
SHAPE_TYPES = {"plane": Plane, "sphere": Sphere, "box": Box, "cylinder": Cylinder}


def as_keep_out(value, name: str = "keep_out") -> tuple:
    """``value`` (one shape or a sequence of them) as a tuple of shapes, or a typed error."""
    if value is None:
        return ()
    if isinstance(value, SHAPES):
        return (value,)
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise InvalidArgumentError(f"{name} must be a shape or a list of shapes (Plane, Sphere, Box, Cylinder), "
                                   f"got {type(value).__name__}", argument=name)
    try:
        shapes = tuple(itertools.islice(value, MAX_SHAPES + 1))  # (an endless iterator is not read to the end)
    except TypeError as exc:  # e.g. a 0-d array, which has __iter__ but cannot be iterated
        raise InvalidArgumentError(f"{name} must be a shape or a list of shapes (Plane, Sphere, Box, Cylinder), "
                                   f"got {type(value).__name__}", argument=name) from exc
    if len(shapes) > MAX_SHAPES:
        raise InvalidArgumentError(f"{name} must have at most {MAX_SHAPES:,} shapes", argument=name)
    for i, s in enumerate(shapes):
        if not isinstance(s, SHAPES):
            raise InvalidArgumentError(f"{name}[{i}] must be a Plane, Sphere, Box or Cylinder, got {type(s).__name__}",
                                       argument=name)
    return shapes


def segment_distance(shape, a, b) -> tuple:
    """The least signed distance (m) of ``shape`` to the segments a-b (each (..., 3)).

    Returns ``(value, error)``, each (...): the true least distance lies in
    ``[value - error, value]`` (``error`` is 0 for planes, spheres and unbounded cylinders, exact in
    closed form; for boxes and cylinders of finite height it bounds the golden-section search of the convex function).
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    ab = b - a
    if isinstance(shape, Plane):
        return np.minimum(shape.signed_distance(a), shape.signed_distance(b)), np.zeros(a.shape[:-1])
    if isinstance(shape, Sphere):
        L2 = np.sum(ab * ab, axis=-1)
        t = np.clip(np.sum((shape.center - a) * ab, axis=-1) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
        return shape.signed_distance(a + t[..., None] * ab), np.zeros(a.shape[:-1])
    if isinstance(shape, Cylinder) and shape.height is None:  # a 2-D point-segment distance
        ab2, ac2 = ab[..., :2], shape.center[:2] - a[..., :2]
        L2 = np.sum(ab2 * ab2, axis=-1)
        t = np.clip(np.sum(ac2 * ab2, axis=-1) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
        return shape.signed_distance(a + t[..., None] * ab), np.zeros(a.shape[:-1])
    lo, hi = np.zeros(a.shape[:-1]), np.ones(a.shape[:-1])
    x1, x2 = hi - _INV_PHI, lo + _INV_PHI
    f1 = shape.signed_distance(a + x1[..., None] * ab)
    f2 = shape.signed_distance(a + x2[..., None] * ab)
    for _ in range(GOLDEN_STEPS):
        left = f1 <= f2  # the minimum lies in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        x2n = np.where(left, x1, lo + _INV_PHI * (hi - lo))
        x1n = np.where(left, hi - _INV_PHI * (hi - lo), x2)
        f_new = shape.signed_distance(a + np.where(left, x1n, x2n)[..., None] * ab)
        f1, f2 = np.where(left, f_new, f2), np.where(left, f1, f_new)
        x1, x2 = x1n, x2n
    ends = np.minimum(shape.signed_distance(a), shape.signed_distance(b))
    value = np.minimum(np.minimum(f1, f2), ends)
    # the minimiser lies in [lo, hi]: the signed distance is 1-Lipschitz in the point, so the
    # least value is at most |ab| (hi - lo) below the best point found there
    return value, np.linalg.norm(ab, axis=-1) * (hi - lo)
