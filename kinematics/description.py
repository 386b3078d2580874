"""Robot descriptions: an :class:`~kinematics.SRSArm` as a plain, JSON-ready dict and back.

Trajectory files carry the arm they were planned for in this form, so a preview draws that
arm (a custom geometry and tool included) and a mismatching one is refused. The dict holds
every field of the arm, whatever its origin, plus the name of the built-in preset it equals
(``"preset"``, else None), so reading it back does not depend on a later version's presets:

==================  =====================================================================
key                 value
==================  =====================================================================
``name``            the arm's label
``preset``          key of :data:`kinematics.PRESETS` the arm equals exactly, or None
``joint_names``     7 strings
``d1`` .. ``d7``    ``d1, d3, d4, d5, d7``, metres
``lower, upper``    7 position limits each, radians (robot joint values)
``max_velocity``    7 values, rad/s; ``max_acceleration`` rad/s^2; ``max_jerk`` rad/s^3
``joint_sign``      7 signs; ``joint_offset`` 7 radians: ``theta = sign * q + offset``
``base, tool``      4x4 nested lists (world <- base, flange <- TCP), or None for identity
``approximation``   metres the model may be off its source (optional, default 0)
``joint_center``    7 window centres, radians, or None (optional, default None: see
                    :mod:`kinematics.joint_windows`; not one of :func:`arm_differences`,
                    since it changes only the turn a joint value is reported in)
==================  =====================================================================

Floats are kept as Python floats, which JSON writes to full precision: a description read
back gives the same arm to the last bit.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .arm import SRSArm, as_arm
from .errors import ArmangleError, InvalidModelError
from .presets import PRESETS
from .validation import positive_number

__all__ = ["arm_description", "arm_from_description", "arm_differences", "preset_name"]

_LENGTHS = ("d1", "d3", "d4", "d5", "d7")
_PER_JOINT = ("lower", "upper", "max_velocity", "max_acceleration", "max_jerk", "joint_sign", "joint_offset")
_TRANSFORMS = ("base", "tool")
_KEYS = ("name", "preset", "joint_names") + _LENGTHS + _PER_JOINT + _TRANSFORMS + ("approximation", "joint_center")
_OPTIONAL = ("preset", "approximation", "joint_center")


def arm_differences(a: SRSArm, b: SRSArm, tolerance: float = 1e-12) -> list[str]:
    """The fields in which arms ``a`` and ``b`` differ (beyond ``tolerance``), each as
    ``"d3 0.42 vs 0.4"``; empty when they are the same arm (their names aside)."""
    as_arm(a, "a")
    as_arm(b, "b")
    tolerance = positive_number("tolerance", tolerance, allow_zero=True)
    out = []
    for key in _LENGTHS:
        if abs(getattr(a, key) - getattr(b, key)) > tolerance:
            out.append(f"{key} {getattr(a, key):.6g} vs {getattr(b, key):.6g} m")
    for key in _PER_JOINT:
        va, vb = getattr(a, key), getattr(b, key)
        bad = np.flatnonzero(np.abs(va - vb) > tolerance)
        if bad.size:
            j = int(bad[0])
            out.append(f"{key} of q{j + 1} {va[j]:.6g} vs {vb[j]:.6g}")
    for key in _TRANSFORMS:
        ta, tb = getattr(a, key), getattr(b, key)
        ta = np.eye(4) if ta is None else ta
        tb = np.eye(4) if tb is None else tb
        if np.max(np.abs(ta - tb)) > tolerance:
            out.append(f"{key} differs (by up to {np.max(np.abs(ta - tb)):.3g})")
    if a.joint_names != b.joint_names:
        out.append(f"joint_names {list(a.joint_names)} vs {list(b.joint_names)}")
    return out


def preset_name(arm: SRSArm) -> str | None:
    """The key of :data:`kinematics.PRESETS` whose arm equals ``arm`` exactly (name included), or None."""
    for key, make in PRESETS.items():
        p = make()
        if p.name == arm.name and not arm_differences(arm, p, 0.0):
            return key
    return None


def arm_description(arm: SRSArm) -> dict:
    """``arm`` as a JSON-ready dict (see the module docstring for its keys)."""
    d = {"name": arm.name, "preset": preset_name(arm), "joint_names": list(arm.joint_names)}
    d.update({k: float(getattr(arm, k)) for k in _LENGTHS})
    d.update({k: [float(v) for v in getattr(arm, k)] for k in _PER_JOINT})
    d.update({k: None if getattr(arm, k) is None else getattr(arm, k).tolist() for k in _TRANSFORMS})
    d["approximation"] = arm.approximation
    d["joint_center"] = None if arm.joint_center is None else [float(v) for v in arm.joint_center]
    return d


def arm_from_description(d: Mapping, where: str = "robot") -> SRSArm:
    """The arm of a description ``d`` (as :func:`arm_description` writes it).

    Raises :class:`~kinematics.errors.InvalidModelError` naming the field (``where.key``) that
    is missing, unknown or invalid.
    """
    if not isinstance(d, Mapping):
        raise InvalidModelError(f"{where} must be a table of the arm's fields, got {type(d).__name__}")
    unknown = sorted(set(d) - set(_KEYS))
    if unknown:
        raise InvalidModelError(f"{where}: unknown field(s) {', '.join(map(str, unknown))} (known: {', '.join(_KEYS)})")
    missing = [k for k in _KEYS if k not in d and k not in _OPTIONAL]
    if missing:
        raise InvalidModelError(f"{where}: missing field(s) {', '.join(missing)}")
    kw = {k: d[k] for k in _KEYS if k in d and k != "preset"}
    for key in _LENGTHS + _PER_JOINT + _TRANSFORMS + (("joint_center",) if "joint_center" in kw else ()):
        value = kw[key]
        if value is None and key in _TRANSFORMS + ("joint_center",):
            continue
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidModelError(f"{where}.{key} must be numbers, got {str(value)[:60]!r}") from exc
        kw[key] = float(arr) if key in _LENGTHS and arr.ndim == 0 else arr
    try:
        return SRSArm(**kw)
    except ArmangleError as exc:
        raise InvalidModelError(f"{where}: {exc}") from exc
