"""URDF import: the S-R-S arm of a URDF's 7-joint chain, whatever its frame convention.

:func:`from_urdf` reads the chain from ``base_link`` to ``tip_link`` (parsed by yourdfpy, a
maintained URDF library; meshes are not loaded), puts the URDF at joint values 0, and reads
the arm's structure off the joint axes as lines in space:

* axes 1 and 2 meet at right angles in the shoulder S, and axis 3 meets axis 2 there too;
* axis 4 meets axis 3 at right angles (at distance d3 from S), axis 5 meets axis 4 at right
  angles (d4 from there along axis 4: the elbow offset), and axes 5, 6, 7 meet in the wrist W
  (d5 from the axis-4 point along axis 5), each at right angles to the next.

These are properties of consecutive joints, so they hold in every configuration, and they are
exactly the canonical chain of :mod:`kinematics.arm`. Its frames follow from the axes (the
DH x axes are the cross products of consecutive z axes), and the joint map (signs: URDF axis
along or against the chain's z; offsets: the chain angles at URDF zero) keeps the URDF's own
joint values, limits and names. ``base`` is world (the base link) <- chain frame 0, whose
origin is the foot of the base link's origin on axis 1 (so ``d1`` is the height of S above
it); ``tool`` is flange <- tip link, the flange lying on axis 7 at the foot of the tip's
origin. The model's FK is then checked against the URDF chain's own FK over the joint ranges.

``tolerance`` is in metres for axes that must meet and in radians (the cosine of the angle
between them) for axes that must be perpendicular. A chain that fails by more is refused
(:class:`~kinematics.errors.NotSRSError`, naming the joints and the miss); one that passes
with a looser tolerance is modelled with the nearest S-R-S geometry (points midway between the
axes, frames from the cross products), and the largest TCP position difference found between
the URDF and the model is recorded as ``arm.approximation`` (metres).
"""

from __future__ import annotations

import io
import os
import re
from pathlib import Path

import numpy as np

from .arm import SRSArm
from .errors import ArmangleError, InvalidModelError, NotSRSError
from .joint_windows import JOINT_VALUE_BOUND
from .presets import ACCELERATION_PER_VELOCITY, JERK_PER_ACCELERATION
from .rotations import rotation_about, unit_vector
from .validation import MAX_LENGTH, is_integer, positive_number

__all__ = ["from_urdf"]

#: Random configurations over the joint ranges on which the model is compared with the URDF.
CHECK_SAMPLES = 2000


def load_urdf(source):
    """A yourdfpy URDF of a file path or of URDF XML text."""
    import yourdfpy

    text = str(source) if isinstance(source, (str, os.PathLike)) else None
    if text is None:
        raise InvalidModelError(f"source must be a URDF file path or URDF XML text, got {type(source).__name__}")
    opts = dict(load_meshes=False, build_scene_graph=False, build_collision_scene_graph=False, load_collision_meshes=False)
    try:
        xml = text.lstrip().startswith("<")
        if not xml and not Path(text).is_file():
            raise InvalidModelError(f"no URDF file {text!r} (pass a path or the XML text)")
        with np.errstate(all="ignore"):  # (an rpy of 1e308 makes a NaN origin: refused by name when the chain is read)
            return yourdfpy.URDF.load(io.StringIO(text) if xml else text, **opts)
    except InvalidModelError:
        raise
    except Exception as exc:  # yourdfpy and lxml raise many kinds: one typed error, with theirs
        raise InvalidModelError(f"cannot read the URDF: {type(exc).__name__}: {exc}"[:300]) from exc


def urdf_chain(urdf, base_link, tip_link) -> list:
    """The joints (yourdfpy Joint objects) from ``base_link`` to ``tip_link``, in order."""
    by_child = {j.child: j for j in urdf.joint_map.values()}
    links = set(urdf.link_map)
    roots = sorted(links - set(by_child))
    if base_link is None and len(roots) != 1:
        raise InvalidModelError(f"the URDF has {len(roots)} root links ({', '.join(roots)[:200]}): give base_link")
    base = roots[0] if base_link is None else base_link
    for name, link in (("base_link", base), ("tip_link", tip_link)):
        if link is not None and link not in links:
            raise InvalidModelError(f"{name} {link!r} is not a link of the URDF (links: {', '.join(sorted(links))[:200]})")
    if tip_link is None:
        parents = {j.parent for j in urdf.joint_map.values()}
        leaves = sorted(link for link in links if link not in parents and _above(by_child, link, base))
        if len(leaves) != 1:
            raise InvalidModelError(f"the URDF has {len(leaves)} end links below {base!r} ({', '.join(leaves)[:200]}): give tip_link")
        tip_link = leaves[0]
    chain, link = [], tip_link
    while link != base:
        if link not in by_child:
            raise InvalidModelError(f"tip_link {tip_link!r} does not hang below base_link {base!r}")
        chain.append(by_child[link])
        link = by_child[link].parent
    return chain[::-1]


def _above(by_child, link, base) -> bool:
    """Whether ``base`` is ``link`` or one of its ancestors."""
    while link != base and link in by_child:
        link = by_child[link].parent
    return link == base


def _moving(chain) -> list:
    """The revolute joints of ``chain`` (7 of them, else an error)."""
    kinds = {j.name: j.type for j in chain}
    bad = [n for n, k in kinds.items() if k not in ("revolute", "continuous", "fixed")]
    if bad:
        raise InvalidModelError(f"the chain has joints an S-R-S arm does not: {', '.join(f'{n} ({kinds[n]})' for n in bad)}")
    moving = [j for j in chain if j.type != "fixed"]
    if len(moving) != 7:
        hint = " (give tip_link to end the chain at the arm's flange)" if len(moving) > 7 else ""
        raise InvalidModelError(f"the chain has {len(moving)} moving joints ({', '.join(j.name for j in moving)}); "
                                f"an S-R-S arm has 7{hint}")
    return moving


def _origin(j) -> np.ndarray:
    """The joint's origin (4, 4), checked finite and within ``MAX_LENGTH`` of its parent."""
    T = np.eye(4) if j.origin is None else np.asarray(j.origin, float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InvalidModelError(f"joint {j.name}: its origin is not a finite transform")
    if np.abs(T[:3, 3]).max() > MAX_LENGTH:
        raise InvalidModelError(f"joint {j.name}: its origin lies {np.abs(T[:3, 3]).max():.3g} m from its parent link (more than "
                                f"{MAX_LENGTH:g} m: positions are metres)")
    return T


def _axis(j) -> np.ndarray:
    """The joint's unit axis (3,) in its own frame (URDF's default: x), checked."""
    a = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, float).ravel()
    if a.shape != (3,) or not np.all(np.isfinite(a)) or not np.abs(a).max() >= 1e-9:
        raise InvalidModelError(f"joint {j.name}: its axis {a.tolist()} has no direction")
    return unit_vector(a)  # (an axis of 1e200 is a direction too)


def _chain_fk(chain, q) -> np.ndarray:
    """The URDF chain's own FK: base link <- tip link (..., 4, 4) at joint values q (..., 7)."""
    q = np.asarray(q, float)
    T = np.broadcast_to(np.eye(4), q.shape[:-1] + (4, 4)).copy()
    k = 0
    for j in chain:
        T = T @ _origin(j)
        if j.type != "fixed":
            R = np.broadcast_to(np.eye(4), T.shape).copy()
            R[..., :3, :3] = rotation_about(_axis(j), q[..., k])
            T = T @ R
            k += 1
    return T


def _zero_axes(chain) -> tuple:
    """At q = 0: the moving joints' axis directions (7, 3) and points (7, 3) in the base
    link's frame, and the tip's pose (4, 4)."""
    T, dirs, points = np.eye(4), [], []
    for j in chain:
        T = T @ _origin(j)
        if j.type != "fixed":
            dirs.append(T[:3, :3] @ _axis(j))
            points.append(T[:3, 3].copy())
    return np.array(dirs), np.array(points), T


def _closest(p1, a1, p2, a2) -> tuple:
    """Closest points c1 (on line p1 + t a1) and c2 (on line p2 + u a2) of two non-parallel lines."""
    w = p1 - p2
    b, d, e = a1 @ a2, a1 @ w, a2 @ w
    den = 1.0 - b * b
    t = (b * e - d) / den
    u = (e - b * d) / den
    return p1 + t * a1, p2 + u * a2


def _meet(k, m, dirs, points, names, tolerance) -> tuple:
    """Where axes k and m (0-based) meet at right angles: (point on k, point on m); refuses a
    pair that is not perpendicular or does not meet, within ``tolerance``."""
    cos = abs(float(dirs[k] @ dirs[m]))
    if cos > tolerance:
        raise NotSRSError(f"{names[m]}'s axis is not at right angles to {names[k]}'s: "
                          f"{np.degrees(np.arccos(min(cos, 1.0))):.4f} deg", joints=(names[k], names[m]), miss=cos)
    c1, c2 = _closest(points[k], dirs[k], points[m], dirs[m])
    miss = float(np.linalg.norm(c1 - c2))
    if miss > tolerance:
        raise NotSRSError(f"{names[m]}'s axis misses {names[k]}'s by {miss * 1e3:.3f} mm", joints=(names[k], names[m]), miss=miss)
    return c1, c2


def _same_point(a, b, what, joints, tolerance) -> None:
    miss = float(np.linalg.norm(a - b))
    if miss > tolerance:
        raise NotSRSError(f"{what}: the axes meet {miss * 1e3:.3f} mm apart", joints=joints, miss=miss)


def _geometry(dirs, points, names, tolerance) -> dict:
    """Shoulder S, elbow points P3 and P4, wrist W, the chain's z axes (7, 3) (z0..z6) and
    d3, d4, d5 of the axes at q = 0 (see the module docstring)."""
    s1, s2 = _meet(0, 1, dirs, points, names, tolerance)
    t2, t3 = _meet(1, 2, dirs, points, names, tolerance)
    _same_point(s2, t2, f"the shoulder ({names[0]}, {names[1]}, {names[2]})", names[:3], tolerance)
    e3, e4 = _meet(2, 3, dirs, points, names, tolerance)
    f4, f5 = _meet(3, 4, dirs, points, names, tolerance)
    g5, g6 = _meet(4, 5, dirs, points, names, tolerance)
    h6, h7 = _meet(5, 6, dirs, points, names, tolerance)
    _same_point(g6, h6, f"the wrist ({names[4]}, {names[5]}, {names[6]})", names[4:], tolerance)
    S = (s1 + s2 + t2 + t3) / 4
    P3, P4, W = (e3 + e4) / 2, (f4 + f5) / 2, (g5 + g6 + h6 + h7) / 4
    z = dirs.copy()
    for k, (a, b) in ((2, (S, P3)), (4, (P4, W))):  # z2 points from S to the elbow, z4 from there to W
        if (b - a) @ z[k] < 0:
            z[k] = -z[k]
    d3, d4, d5 = float((P3 - S) @ z[2]), float((P4 - P3) @ z[3]), float((W - P4) @ z[4])
    for name, value, joints in (("upper arm d3", d3, names[2:4]), ("forearm d5", d5, names[3:5])):
        if value <= tolerance:
            raise NotSRSError(f"the {name} is {value * 1e3:.3f} mm long: the elbow lies in the shoulder or wrist",
                              joints=joints, miss=value)
    return {"S": S, "P3": P3, "P4": P4, "W": W, "z": z, "d3": d3, "d4": d4, "d5": d5}


def _unit(v) -> np.ndarray:
    return v / np.linalg.norm(v)


def _across(v, z, fallback) -> np.ndarray:
    """``v`` made perpendicular to the unit ``z`` (``fallback`` where v is along z), unit."""
    for c in (v, fallback, np.array([1.0, 0, 0]), np.array([0, 1.0, 0])):
        w = c - (c @ z) * z
        if np.linalg.norm(w) > 1e-6:
            return _unit(w)
    raise AssertionError("unreachable: two of the fallbacks are perpendicular")


def _frames(g, tip) -> tuple:
    """The chain's x axes (8, 3) (x0..x7), base (4, 4), flange at q = 0 (4, 4), d1, d7."""
    z = g["z"]
    alpha_sign = (1, 1, -1, 1, -1, 1)  # alpha of links 1..6: +90, +90, -90, +90, -90, +90
    x = [_across(np.array([1.0, 0, 0]), z[0], np.array([0, 1.0, 0]))]
    for i in range(1, 7):
        c = np.cross(z[i - 1], z[i]) * alpha_sign[i - 1]
        x.append(_unit(c))
    x.append(_across(tip[:3, 0], z[6], tip[:3, 1]))
    O0 = g["S"] - (g["S"] @ z[0]) * z[0]  # the foot of the base link's origin on axis 1
    d1 = float((g["S"] - O0) @ z[0])
    d7 = float((tip[:3, 3] - g["W"]) @ z[6])
    base = np.eye(4)
    base[:3, :3] = np.column_stack([x[0], np.cross(z[0], x[0]), z[0]])
    base[:3, 3] = O0
    flange = np.eye(4)
    flange[:3, :3] = np.column_stack([x[7], np.cross(z[6], x[7]), z[6]])
    flange[:3, 3] = g["W"] + d7 * z[6]
    return np.array(x), base, flange, d1, d7


def _limits(moving, max_velocity) -> tuple:
    """(lower, upper, velocity) (7,) each of the URDF's joints: a continuous joint's range, and
    a range beyond them, cut to +-``JOINT_VALUE_BOUND`` (two turns either way: a path moves a
    joint by at most a turn, :mod:`kinematics.joint_windows`, so that is no loss; URDFs write
    +-1e4 for "unlimited")."""
    lower, upper, vel = [], [], []
    bound = JOINT_VALUE_BOUND
    for j in moving:
        lim = j.limit
        if j.type == "continuous" or lim is None or lim.lower is None or lim.upper is None:
            lo, hi = -bound, bound
        else:
            lo, hi = float(lim.lower), float(lim.upper)
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise InvalidModelError(f"joint {j.name}: its limits [{lo:g}, {hi:g}] rad are not a finite range")
        if lo >= bound or hi <= -bound:
            raise InvalidModelError(f"joint {j.name}: its limits [{lo:g}, {hi:g}] rad lie beyond +-{bound:.6g} rad (two turns)")
        lo, hi = max(lo, -bound), min(hi, bound)
        lower.append(lo)
        upper.append(hi)
        v = None if lim is None or lim.velocity is None else float(lim.velocity)
        vel.append(v)
    if max_velocity is not None:
        try:
            vel = list(np.broadcast_to(np.asarray(max_velocity, float), (7,)))
        except (TypeError, ValueError) as exc:
            raise InvalidModelError(f"max_velocity must be one positive number or 7 (rad/s), got {max_velocity!r}"[:200]) from exc
    missing = [j.name for j, v in zip(moving, vel) if v is None or not (np.isfinite(v) and v > 0)]
    if missing:
        raise InvalidModelError(f"no positive velocity limit for {', '.join(missing)} in the URDF: pass max_velocity")
    return np.array(lower), np.array(upper), np.array(vel)


def from_urdf(source: str | os.PathLike, base_link: str | None = None, tip_link: str | None = None,
              tolerance: float = 1e-6, *, max_velocity=None, max_acceleration=None, max_jerk=None,
              name: str | None = None, seed: int = 0) -> SRSArm:
    """The :class:`~kinematics.SRSArm` of a URDF's chain (see the module docstring).

    Parameters
    ----------
    source : path or str
        A URDF file, or its XML text.
    base_link, tip_link : str or None
        The chain's ends (default: the URDF's root and its single end link).
    tolerance : float
        Metres for axes that must meet, radians for axes that must be perpendicular.
    max_velocity : (7,) or None
        rad/s; default the URDF's velocity limits.
    max_acceleration, max_jerk : (7,) or None
        rad/s^2 and rad/s^3; default the presets' ratios to the velocity
        (:data:`~kinematics.presets.ACCELERATION_PER_VELOCITY`, :data:`~kinematics.presets.JERK_PER_ACCELERATION`).
    name : str or None
        The arm's label (default: the URDF robot's name).
    seed : int
        Seed of the random configurations on which the model is compared with the URDF.

    Raises :class:`~kinematics.errors.NotSRSError` for a chain that is not S-R-S within
    ``tolerance`` and :class:`~kinematics.errors.InvalidModelError` for a URDF that cannot
    be read or has no usable chain.
    """
    try:
        positive_number("tolerance", tolerance)
    except ArmangleError as exc:
        raise InvalidModelError(f"tolerance must be a positive number (metres and radians), got {tolerance!r}"[:200]) from exc
    for key, value in (("base_link", base_link), ("tip_link", tip_link), ("name", name)):
        if value is not None and not isinstance(value, str):
            raise InvalidModelError(f"{key} must be a string, got {type(value).__name__}")
    if not is_integer(seed):
        raise InvalidModelError(f"seed must be an integer, got {seed!r}")
    urdf = load_urdf(source)
    chain = urdf_chain(urdf, base_link, tip_link)
    moving = _moving(chain)
    names = [j.name for j in moving]
    dirs, points, tip = _zero_axes(chain)
    g = _geometry(dirs, points, names, tolerance)
    x, base, flange, d1, d7 = _frames(g, tip)
    z = g["z"]
    theta0 = [np.arctan2(np.cross(x[i], x[i + 1]) @ z[i], x[i] @ x[i + 1]) for i in range(7)]
    sign = np.where(np.einsum("ij,ij->i", dirs, z) > 0, 1.0, -1.0)
    lower, upper, vel = _limits(moving, max_velocity)
    acc = ACCELERATION_PER_VELOCITY * vel if max_acceleration is None else max_acceleration
    try:
        jerk = JERK_PER_ACCELERATION * np.asarray(acc, float) if max_jerk is None else max_jerk
    except (TypeError, ValueError) as exc:
        raise InvalidModelError(f"max_acceleration must be one positive number or 7 (rad/s^2), got {acc!r}"[:200]) from exc
    try:
        arm = SRSArm(d1=d1, d3=g["d3"], d4=g["d4"], d5=g["d5"], d7=d7, lower=lower, upper=upper, max_velocity=vel,
                     max_acceleration=acc, max_jerk=jerk, joint_sign=sign, joint_offset=np.array(theta0),
                     base=None if np.allclose(base, np.eye(4), rtol=0, atol=1e-15) else base,
                     tool=np.linalg.inv(flange) @ tip, name=name or urdf.robot.name or "urdf-arm", joint_names=names)
    except InvalidModelError as exc:  # "joint 6" is the URDF's own joint there
        named = re.sub(r"\bjoint ([1-7])\b", lambda m: f"joint {names[int(m.group(1)) - 1]}", str(exc))
        raise InvalidModelError(named, field=exc.field) from exc
    return arm.with_(approximation=_approximation(arm, chain, seed))


def _approximation(arm, chain, seed) -> float:
    """The largest TCP position difference (m) between ``arm`` and the URDF chain over
    :data:`CHECK_SAMPLES` random configurations in the joint ranges and the zero configuration,
    rounded down to 0 below 1e-9 m (rounding)."""
    rng = np.random.default_rng(seed)
    q = np.vstack([np.zeros(7), rng.uniform(arm.lower, arm.upper, (CHECK_SAMPLES, 7))])
    err = float(np.max(np.linalg.norm(arm.fk(q)[:, :3, 3] - _chain_fk(chain, q)[:, :3, 3], axis=1)))
    return 0.0 if err < 1e-9 else err
