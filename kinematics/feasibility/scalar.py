"""Single-pose fast path of the feasible arm angles, in plain Python floats.

Same result as the other methods of :func:`kinematics.feasibility.feasible_arm_angles` for one pose, computed as
*events* instead of parities, so that one call costs ~150 microseconds instead of the fixed
cost of ~700 small NumPy operations:

* The shoulder joints depend on the elbow solution and the shoulder sign only, the wrist joints
  on the elbow and the wrist sign: the 8 branches share 4 shoulder and 4 wrist event lists.
* The other sign of a spherical joint is (theta_a + pi, -theta_b, theta_c + pi), so one line
  ``N cos b - D sin b = 0`` (theta = b mod pi) gives the limit crossings of both signs: the
  sign of ``N sin b + D cos b`` at a root says which one crosses b there.
* Each crossing is an *event*: the joint enters its range (moving into it through a limit) or
  leaves it, decided by the sign of d theta / d psi at the root. A sweep over the sorted events
  of a branch counts the joints inside; an arc is feasible where all six psi-dependent joints
  are inside and the elbow is.

Poses where this is not clean return None and the caller uses the batch path: a singular arm
angle, a shoulder or wrist singular for every psi (coupled joints), a limit touched
tangentially (a double root), a joint whose events do not alternate, or a critical angle on
the +-pi seam. ``tests/test_feasibility_scalar.py`` checks that both paths agree.
"""

from __future__ import annotations

import math

from ..angles import TWO_PI as _TWO_PI
from ..angles import wrap_about_float as _wrap_about
from ..angles import wrap_lower_float as _wrap_lower
from ..errors import Status
from ..ik.scalar import elbow_gamma, pose_frame
from .limits import DEDUP as _DEDUP
from .limits import DEGENERATE_TOLERANCE as _DEGENERATE
from .limits import DOUBLE_ROOT as _DOUBLE_ROOT
from .limits import FLAT_SINUSOID, joint_arcs
from .limits import SINGULAR_ANGLE_TOLERANCE as _SINGULAR_ANGLE_TOLERANCE

__all__ = ["solve_single"]

_PI = math.pi


class _Unclean(Exception):
    """The pose needs the batch path."""


def _roots(a, b, c):
    """Roots in [-pi, pi) of a sin psi + b cos psi + c = 0 (as kinematics.joint_sinusoids.sinusoid_roots)."""
    R = math.hypot(a, b)
    if R <= FLAT_SINUSOID:
        if abs(c) <= FLAT_SINUSOID:
            raise _Unclean  # a joint that sits on its limit for every psi
        return ()
    ratio = -c / R
    if abs(ratio) > 1.0 + 1e-12:
        return ()
    if abs(ratio) > 1.0 - _DOUBLE_ROOT:
        raise _Unclean
    phi = math.atan2(a, b)
    d = math.acos(ratio)
    return _wrap_lower(phi - d), _wrap_lower(phi + d)


def _inside(theta, joint):
    """Robot value of chain angle theta inside the (shrunk) limits of ``joint`` (a :class:`JointArc`)."""
    q = _wrap_about(joint.sign * (theta - joint.offset), joint.center)
    return joint.lo <= q <= joint.hi


def _tangent_events(N, D, joint):
    """Events of theta_j = atan2(sigma N, sigma D) for sigma = +1 and -1: two lists of (psi, +-1)."""
    ev = ([], [])  # sigma = +1, sigma = -1
    na, nb, nc = N
    da, db, dc = D
    if joint.empty:  # empty range: never inside, no events
        return ev, (0, 0)
    if not joint.full:
        for _b, cb, sb, is_start in joint.ends:
            for r in _roots(na * cb - da * sb, nb * cb - db * sb, nc * cb - dc * sb):
                s, c = math.sin(r), math.cos(r)
                Nr, Dr = na * s + nb * c + nc, da * s + db * c + dc
                der = (na * c - nb * s) * Dr - Nr * (da * c - db * s)
                if abs(der) < 1e-12:
                    raise _Unclean
                ev[0 if Nr * sb + Dr * cb > 0 else 1].append((r, 1 if (der > 0) == is_start else -1))
    return ev, _initial_states(ev, joint, True, nb + nc, db + dc)


def _cosine_events(f, joint):
    """Events of theta_j = sigma acos(f) for sigma = +1 and -1."""
    fa, fb, fc = f
    amp = math.hypot(fa, fb)
    if amp < _DEGENERATE and abs(abs(fc) - 1.0) < _DEGENERATE:
        raise _Unclean  # singular for every psi: coupled joints
    if amp > 1e-12 and (abs(amp + fc - 1.0) < _SINGULAR_ANGLE_TOLERANCE or abs(fc - amp + 1.0) < _SINGULAR_ANGLE_TOLERANCE):
        raise _Unclean  # an isolated singular arm angle
    ev = ([], [])
    if joint.empty:
        return ev, (0, 0)
    if not joint.full:
        for b, cb, _sb, is_start in joint.ends:
            if 0.0 < b < _PI:
                k, sigma = 0, 1.0
            elif -_PI < b < 0.0:
                k, sigma = 1, -1.0
            else:
                continue  # theta = 0 or pi is reached only at a singular arm angle
            for r in _roots(fa, fb, fc - cb):
                d1 = fa * math.cos(r) - fb * math.sin(r)
                if abs(d1) < 1e-12:
                    raise _Unclean
                ev[k].append((r, 1 if (-sigma * d1 > 0) == is_start else -1))
    return ev, _initial_states(ev, joint, False, fb + fc)


def _initial_states(ev, joint, tangent, a, b=0.0):
    """Inside-states (0/1) at -pi of ``joint`` for sigma = +1 and -1; sorts the event lists.

    From the first event where there are events; otherwise the joint is inside everywhere
    (full range) or nowhere, decided by its value at psi = 0: ``atan2(sigma a, sigma b)``
    (``tangent``) or ``sigma acos(a)``.
    """
    full = joint.full
    init = [0, 0]
    for k in (0, 1):
        e = ev[k]
        if e:
            e.sort()
            init[k] = _alternating(e)
        elif full:
            init[k] = 1
        else:
            sigma = 1.0 - 2.0 * k
            theta = math.atan2(sigma * a, sigma * b) if tangent else sigma * math.acos(min(1.0, max(-1.0, a)))
            init[k] = 1 if _inside(theta, joint) else 0
    return init[0], init[1]


def _alternating(events):
    """Inside-state (0/1) at -pi of a joint with sorted events; raise unless they alternate."""
    prev = events[-1][1]
    for _, d in events:
        if d == prev:
            raise _Unclean
        prev = d
    return 1 if events[0][1] < 0 else 0


def _sweep(events, init, elbow_ok):
    """Critical arm angles and the feasibility of the arc after each one, for one branch."""
    events.sort()
    count = init
    points, feasible = [], []
    last = None
    for psi, d in events:
        count += d
        if last is not None and psi - last <= _DEDUP:
            feasible[-1] = elbow_ok and count == 6
        else:
            points.append(psi)
            feasible.append(elbow_ok and count == 6)
        last = psi
    if count != init:
        raise _Unclean
    if not points:
        return [-_PI], [elbow_ok and init == 6]
    if len(points) > 1 and points[0] + _TWO_PI - points[-1] <= _DEDUP:
        raise _Unclean  # a critical angle on the seam
    return points, feasible


def solve_single(arm, T, reference, margin) -> tuple:
    """Arcs of the 8 branches for a validated base <- flange pose T (4x4 list of lists).

    Returns (points, feasible, status, use_x): lists of 8 lists (rows = IK branches); None
    for both if the batch path must decide (see the module docstring) or the status is not OK.
    """
    status, use_x, frame = pose_frame(arm, T, reference)
    if status != Status.OK:
        return None, None, status, use_x
    beta, ca, sa, u, n, b = frame
    joints = joint_arcs(arm, margin)
    try:
        cols = tuple(zip(*(row[:3] for row in T[:3])))  # the columns of 0R7
        return _branches(arm, joints, beta, ca, sa, u, n, b, cols, use_x)
    except _Unclean:
        return None, None, Status.OK, use_x


def _branches(arm, joints, beta, ca, sa, u, n, b, cols, use_x):
    """The event sweep of the 8 branches (see the module docstring); raises _Unclean.

    Long by design: one pass of plain-float arithmetic over the pose's sinusoid coefficients.
    """
    ux, uy, uz = u
    nx, ny, nz = n
    bx, by, bz = b
    # o3 = -(ca w + sa n(psi)) with n(psi) = cos psi n + sin psi b: [sin, cos, const] per component
    o3z = (-sa * bz, -sa * nz, -ca * uz)
    ev1, in1 = _tangent_events((sa * by, sa * ny, ca * uy), (sa * bx, sa * nx, ca * ux), joints[0])  # (-o3y, -o3x)
    ev2, in2 = _cosine_events(o3z, joints[1])
    # dot products of the local axes with the columns of 0R7, and o3 . r_j as [sin, cos, const]
    dots = [(ux * cx + uy * cy + uz * cz, nx * cx + ny * cy + nz * cz, bx * cx + by * cy + bz * cz) for cx, cy, cz in cols]
    (u0, n0, b0), (u1, n1, b1), (u2, n2, b2) = dots
    oa0, ob0, oc0 = -sa * b0, -sa * n0, -ca * u0
    oa1, ob1, oc1 = -sa * b1, -sa * n1, -ca * u1
    oa2, ob2, oc2 = -sa * b2, -sa * n2, -ca * u2
    points, feasible = [None] * 8, [None] * 8
    for e, t4 in enumerate((beta - _PI, _PI - beta)):
        s4, c4 = math.sin(t4), math.cos(t4)
        cg, sg = elbow_gamma(arm.d4, arm.d5, t4, s4)
        cgca, sgca, cgsa, sgsa = cg * ca, sg * ca, cg * sa, sg * sa
        # theta3 = atan2(-a3z, n3z); n3 = [-cg ca b - sg n, -cg ca n + sg b, cg sa w], a3 = [-sg ca b + cg n, -sg ca n - cg b, sg sa w]
        ev3, in3 = _tangent_events(
            (sgca * bz - cg * nz, sgca * nz + cg * bz, -sgsa * uz), (-cgca * bz - sg * nz, -cgca * nz + sg * bz, cgsa * uz), joints[2]
        )
        # n3 . r_j and a3 . r_2
        na0, nb0, nc0 = -cgca * b0 - sg * n0, -cgca * n0 + sg * b0, cgsa * u0
        na1, nb1, nc1 = -cgca * b1 - sg * n1, -cgca * n1 + sg * b1, cgsa * u1
        na2, nb2, nc2 = -cgca * b2 - sg * n2, -cgca * n2 + sg * b2, cgsa * u2
        m12 = (-sgca * b2 + cg * n2, -sgca * n2 - cg * b2, sgsa * u2)
        # 4R7 entries (3R4^T = [[c4, s4, 0], [0, 0, 1], [s4, -c4, 0]]; X_ij = col_i(0R3) . r_j)
        m02 = (c4 * na2 + s4 * oa2, c4 * nb2 + s4 * ob2, c4 * nc2 + s4 * oc2)
        m22 = (s4 * na2 - c4 * oa2, s4 * nb2 - c4 * ob2, s4 * nc2 - c4 * oc2)
        minus_m20 = (c4 * oa0 - s4 * na0, c4 * ob0 - s4 * nb0, c4 * oc0 - s4 * nc0)
        m21 = (s4 * na1 - c4 * oa1, s4 * nb1 - c4 * ob1, s4 * nc1 - c4 * oc1)
        ev5, in5 = _tangent_events(m12, m02, joints[4])
        ev6, in6 = _cosine_events(m22, joints[5])
        ev7, in7 = _tangent_events(m21, minus_m20, joints[6])
        t4w = _PI if t4 <= -_PI else t4
        elbow_ok = _inside(t4w, joints[3])
        for i_s in range(2):
            sh = ev1[i_s] + ev2[i_s] + ev3[i_s]
            sh_in = in1[i_s] + in2[i_s] + in3[i_s]
            for i_w in range(2):
                row = 4 * e + 2 * i_s + i_w
                points[row], feasible[row] = _sweep(
                    sh + ev5[i_w] + ev6[i_w] + ev7[i_w], sh_in + in5[i_w] + in6[i_w] + in7[i_w], elbow_ok
                )
    return points, feasible, Status.OK, use_x
