"""Input validation shared by the kinematics and planner packages.

Each function checks one kind of argument (poses, joint vectors, angles, per-joint values)
and returns it as a float array, or raises the typed errors of :mod:`kinematics.errors`
with the argument's name. Poses are accepted when their rotation blocks satisfy
``max|R^T R - I| <= ROTATION_TOLERANCE`` and ``det R > 0``.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import InvalidArgumentError, NonFiniteError, NotARotationError, ShapeError

#: Largest accepted deviation of a rotation block from orthonormality,
#: ``max|R^T R - I|``, and of the bottom row of a homogeneous matrix from ``[0, 0, 0, 1]``.
ROTATION_TOLERANCE = 1e-6
#: The largest length accepted anywhere, metres: a link, a joint's offset, a base or tool
#: translation, a waypoint's position. No arm reaches this far, so a larger number is a unit
#: error (millimetres given as metres); far larger ones overflowed the geometry.
MAX_LENGTH = 1e3

__all__ = [
    "MAX_LENGTH", "ROTATION_TOLERANCE", "as_float_array", "require_finite", "check_rotation", "as_pose", "as_joint_array", "as_joints",
    "as_angles", "as_finite_array", "as_index", "as_one_index", "bounded_number", "finite_number", "is_integer", "is_real_number",
    "length", "positive_number",
    "sine_bound", "per_joint",
    "poses_and_angles", "validate_pose_list",
]


def as_float_array(value, name: str) -> np.ndarray:
    """``value`` as a float array; :class:`ShapeError` naming ``name`` if it is not real numbers
    (strings, complex numbers, booleans, ragged lists, integers too large for a float)."""
    if isinstance(value, (str, bytes)):
        raise ShapeError(f"{name} must be numeric array-like, got a string {value[:40]!r}")
    try:
        raw = np.asarray(value)
        if raw.dtype.kind in "cbOUSV":
            # an object array holds Python ints beyond int64 (taken, as floats) or other objects
            # (refused one by one: a sequence inside, such as range(10**9), is not expanded)
            if raw.dtype.kind == "O" and all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
                                             for v in raw.flat):
                return np.asarray(raw.tolist(), dtype=float)
            raise TypeError(raw.dtype)
        return np.asarray(raw, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        kind = {"c": "complex numbers", "b": "booleans", "U": "strings", "S": "bytes"}.get(
            getattr(locals().get("raw"), "dtype", np.dtype("O")).kind, "ragged lists, mixed types or numbers beyond float range")
        raise ShapeError(f"{name} must be real numbers (an array of floats), got {kind}") from exc


def require_finite(arr: np.ndarray, name: str) -> None:
    """Raise :class:`NonFiniteError` naming ``name`` and the first bad index unless all finite."""
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))
        where = f" (first at index {tuple(int(i) for i in bad[0])})" if arr.ndim else ""
        raise NonFiniteError(f"{name} contains NaN or infinity{where}" if arr.ndim else f"{name} is NaN or infinite")


def _orthonormality(R: np.ndarray):
    """(max|R^T R - I|, det R), each (...), for (..., 3, 3) blocks, written element-wise.
    Entries beyond 1e154 overflow (inf, or NaN where two infinities cancel: compare NaN-safe)."""
    (a0, b0, c0), (a1, b1, c1), (a2, b2, c2) = np.moveaxis(R, (-2, -1), (0, 1))
    with np.errstate(over="ignore", invalid="ignore"):
        err = np.abs(a0 * a0 + a1 * a1 + a2 * a2 - 1.0)
        for v in (
            b0 * b0 + b1 * b1 + b2 * b2 - 1.0,
            c0 * c0 + c1 * c1 + c2 * c2 - 1.0,
            a0 * b0 + a1 * b1 + a2 * b2,
            a0 * c0 + a1 * c1 + a2 * c2,
            b0 * c0 + b1 * c1 + b2 * c2,
        ):
            err = np.maximum(err, np.abs(v))
        det = (a1 * b2 - a2 * b1) * c0 + (a2 * b0 - a0 * b2) * c1 + (a0 * b1 - a1 * b0) * c2
    return err, det


def check_rotation(R: np.ndarray, name: str, tol: float = ROTATION_TOLERANCE) -> None:
    """Raise NotARotationError unless every (..., 3, 3) block is in SO(3) within ``tol``."""
    err, det = _orthonormality(R)
    bad = ~((err <= tol) & (det > 0))  # (NaN is bad: entries of 1e200 had passed as a rotation)
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        raise NotARotationError(
            f"{name}{list(idx) if idx else ''} is not a rotation: max|R^T R - I| = "
            f"{float(np.atleast_1d(err)[0] if not idx else err[idx]):.3g}, det = "
            f"{float(np.atleast_1d(det)[0] if not idx else det[idx]):.6g} (tolerance {tol:g})"
        )


def validate_pose_list(T, tol) -> str | None:
    """Return an error message for a 4x4 list-of-lists pose, or None if it is a rigid transform."""
    for row in T:
        for v in row:
            if not math.isfinite(v):
                return "nonfinite"
    if abs(T[3][0]) > tol or abs(T[3][1]) > tol or abs(T[3][2]) > tol or abs(T[3][3] - 1.0) > tol:
        return "bottom"
    (a0, b0, c0, _), (a1, b1, c1, _), (a2, b2, c2, _) = T[0], T[1], T[2]
    if (
        abs(a0 * a0 + a1 * a1 + a2 * a2 - 1.0) > tol
        or abs(b0 * b0 + b1 * b1 + b2 * b2 - 1.0) > tol
        or abs(c0 * c0 + c1 * c1 + c2 * c2 - 1.0) > tol
        or abs(a0 * b0 + a1 * b1 + a2 * b2) > tol
        or abs(a0 * c0 + a1 * c1 + a2 * c2) > tol
        or abs(b0 * c0 + b1 * c1 + b2 * c2) > tol
        or (a1 * b2 - a2 * b1) * c0 + (a2 * b0 - a0 * b2) * c1 + (a0 * b1 - a1 * b0) * c2 <= 0
    ):
        return "rotation"
    return None


def as_pose(value, name: str = "pose", tol: float = ROTATION_TOLERANCE) -> np.ndarray:
    """Validate a (..., 4, 4) homogeneous rigid transform; return it as a float array.

    A single float (4, 4) array is checked in plain floats (:func:`validate_pose_list`), which
    costs a tenth of the array checks; any problem is reported by the array checks.
    """
    if type(value) is np.ndarray and value.shape == (4, 4) and value.dtype == np.float64:
        if validate_pose_list(value.tolist(), tol) is None:
            return value
    T = as_float_array(value, name)
    if T.ndim < 2 or T.shape[-2:] != (4, 4):
        raise ShapeError(f"{name} must have shape (..., 4, 4), got {T.shape}")
    require_finite(T, name)
    bottom = T[..., 3, :]
    if np.any(np.abs(bottom[..., :3]) > tol) or np.any(np.abs(bottom[..., 3] - 1.0) > tol):
        raise NotARotationError(f"{name} is not a homogeneous transform: bottom row is not [0, 0, 0, 1]")
    check_rotation(T[..., :3, :3], name, tol)
    return T


def as_joint_array(value, name: str = "q") -> np.ndarray:
    """``value`` as a (..., 7) float array (NaN and infinities allowed), else a typed error naming ``name``."""
    q = as_float_array(value, name)
    if q.ndim < 1 or q.shape[-1] != 7:
        raise ShapeError(f"{name} must have shape (..., 7), got {q.shape}")
    return q


def as_joints(value, name: str = "q") -> np.ndarray:
    """Validate a (..., 7) joint array (radians), every entry finite."""
    q = as_joint_array(value, name)
    require_finite(q, name)
    return q


def as_finite_array(value, name: str) -> np.ndarray:
    """``value`` as a float array of any shape, every entry finite; else a typed error naming ``name``."""
    a = as_float_array(value, name)
    require_finite(a, name)
    return a


def as_angles(value, name: str = "psi") -> np.ndarray:
    """Validate an array of angles (radians), any shape."""
    return as_finite_array(value, name)


def as_index(value, name: str, n: int) -> np.ndarray:
    """``value`` (an integer or an integer array, any shape) as int64 indices into n items, each
    in [0, n) (negative ones are not taken: they would silently count from the end); else a
    typed error naming ``name``."""
    if isinstance(value, (str, bytes)):
        raise InvalidArgumentError(f"{name} must be an integer index, got a string {value[:40]!r}", argument=name)
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(f"{name} must be an integer index or an array of them, got {value!r:.60}", argument=name) from exc
    if raw.size == 0 and raw.dtype.kind in "fiu":  # (an empty list is float64: no index, whatever its type)
        return raw.astype(np.int64)
    if raw.dtype.kind not in "iu":
        raise InvalidArgumentError(f"{name} must be an integer index or an array of them, got {value!r:.60}", argument=name)
    if raw.size and (raw.min() < 0 or raw.max() >= n):
        raise InvalidArgumentError(f"{name} must lie in [0, {n - 1}], got {value!r:.60}", argument=name)
    return raw.astype(np.int64)


def as_one_index(value, name: str, n: int) -> int:
    """``value`` as one index into n items (:func:`as_index` of a scalar), else a typed error naming ``name``."""
    k = as_index(value, name, n)
    if k.ndim:
        raise InvalidArgumentError(f"{name} must be one index in [0, {n - 1}], got shape {k.shape}", argument=name)
    return int(k)


def per_joint(value, name: str, n: int = 7) -> np.ndarray:
    """A scalar or length-n vector as a finite (n,) array."""
    a = as_float_array(value, name)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ShapeError(f"{name} must be a scalar or have shape ({n},), got {a.shape}")
    require_finite(a, name)
    return a


def poses_and_angles(pose, psi) -> tuple:
    """Validate poses (..., 4, 4) and angles (...) and broadcast them; returns (T, psi, shape)."""
    T = as_pose(pose, "pose")
    a = as_angles(psi, "psi")
    try:
        shape = np.broadcast_shapes(T.shape[:-2], a.shape)
    except ValueError as exc:
        raise ShapeError(f"pose batch shape {T.shape[:-2]} and psi shape {a.shape} do not broadcast") from exc
    return np.broadcast_to(T, shape + (4, 4)), np.broadcast_to(a, shape), shape


def sine_bound(name: str, value) -> float:
    """``value`` as a float in [0, 1) (a bound on |sin| of a joint), else a typed error naming ``name``."""
    v = positive_number(name, value, allow_zero=True)
    if v >= 1.0:
        raise InvalidArgumentError(f"{name} must be below 1, got {v!r}", argument=name)
    return v


def bounded_number(name: str, value, lo: float, hi: float, low_open: bool = False) -> float:
    """``value`` (a real number, not a bool) as a float in [lo, hi] ((lo, hi] with ``low_open``),
    else :class:`InvalidArgumentError` naming ``name`` and the range."""
    if not (is_real_number(value) and (lo < value if low_open else lo <= value) and value <= hi):
        raise InvalidArgumentError(f"{name} must be a number in {'(' if low_open else '['}{lo:g}, {hi:g}], got {value!r:.60}",
                                   argument=name)
    return float(value)


def is_integer(value) -> bool:
    """True for an int or a NumPy integer (not a bool)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def is_real_number(value) -> bool:
    """True for a finite real number (int, float or their NumPy scalars, not a bool) within float range."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer beyond float range
        return False


def finite_number(name: str, value) -> float:
    """``value`` as a float if :func:`is_real_number`, else :class:`InvalidArgumentError` naming ``name``."""
    if not is_real_number(value):
        what = "finite" if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool) else "a number"
        raise InvalidArgumentError(f"{name} must be {what}, got {value!r:.60}", argument=name)
    return float(value)


def positive_number(name: str, value, allow_zero: bool = False) -> float:
    """``value`` as a finite float > 0 (>= 0 with ``allow_zero``), else a typed error naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidArgumentError(f"{name} must be a number, got {value!r:.60}", argument=name)
    v = float(value) if is_real_number(value) else math.inf
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InvalidArgumentError(f"{name} must be finite and {bound}, got {v!r}", argument=name)
    return v


def length(name: str, value, allow_zero: bool = False) -> float:
    """``value`` as a length in metres: :func:`positive_number`, and at most ``MAX_LENGTH``."""
    v = positive_number(name, value, allow_zero)
    if v > MAX_LENGTH:
        raise InvalidArgumentError(f"{name} must be at most {MAX_LENGTH:g} m, got {v:.3g} (lengths are metres)", argument=name)
    return v
