"""Every joint as a closed-form function of the arm angle psi, for one pose and branch.

With 0R3 = A3 sin psi + B3 cos psi + C3 (Eq. 14) and 4R7 = Aw sin psi + Bw cos psi + Cw
(Eq. 24, corrected), each entry is a sinusoid ``a sin psi + b cos psi + c``. In the chain:

* tangent type: theta1 = atan2(-s r11, -s r01), theta3 = atan2(-s r22, s r20),
  theta5 = atan2(w m12, w m02), theta7 = atan2(w m21, -w m20), with s, w the shoulder and
  wrist signs (0-based matrix indices; r = 0R3, m = 4R7);
* cosine type: theta2 = s acos(r21), theta6 = w acos(m22);
* theta4 does not depend on psi.

Shapes: coefficient arrays are (..., 8, 4, 3) for the tangent joints (1, 3, 5, 7), numerator
and denominator, and (..., 8, 2, 3) for the cosine joints (2, 6): ``[a, b, c]`` in the last
axis; rows are the IK branches (:data:`kinematics.BRANCHES`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..angles import wrap_angle
from ..branches import BRANCHES
from ..errors import InvalidArgumentError
from .limits import DEGENERATE_TOLERANCE, FLAT_SINUSOID

__all__ = ["JointSinusoids", "joint_sinusoids", "sinusoid", "sinusoid_roots", "TANGENT_JOINTS", "COSINE_JOINTS"]

TANGENT_JOINTS = (0, 2, 4, 6)
COSINE_JOINTS = (1, 5)

_ELBOW = (BRANCHES[:, 1] > 0).astype(int)  # (8,) 0 for theta4 < 0
_SHOULDER = BRANCHES[:, 0].astype(float)
_WRIST = BRANCHES[:, 2].astype(float)


def sinusoid(coef, psi, derivative: int = 0) -> np.ndarray:
    """Evaluate ``a sin psi + b cos psi + c`` (or its derivative) with coef (..., 3)."""
    a, b, c = coef[..., 0], coef[..., 1], coef[..., 2]
    s, co = np.sin(psi), np.cos(psi)
    if derivative == 0:
        return a * s + b * co + c
    if derivative == 1:
        return a * co - b * s
    if derivative == 2:
        return -(a * s + b * co)
    raise InvalidArgumentError(f"derivative must be 0, 1 or 2, got {derivative!r}", argument="derivative")


def sinusoid_roots(coef, tol: float = FLAT_SINUSOID) -> np.ndarray:
    """The (up to) two roots in (-pi, pi] of ``a sin psi + b cos psi + c = 0``; (..., 2), NaN where none.

    ``a sin + b cos = R cos(psi - phi)`` with ``R = hypot(a, b)``, ``phi = atan2(a, b)``. A
    constant function (R below ``tol``) has no isolated roots.
    """
    a, b, c = coef[..., 0], coef[..., 1], coef[..., 2]
    R = np.hypot(a, b)
    phi = np.arctan2(a, b)
    ratio = -c / np.where(R > tol, R, 1.0)
    ok = (R > tol) & (np.abs(ratio) <= 1.0 + 1e-12)
    d = np.arccos(np.clip(ratio, -1.0, 1.0))
    roots = np.stack([phi - d, phi + d], axis=-1)
    roots = wrap_angle(roots)
    return np.where(ok[..., None], roots, np.nan)


def _entries(A, B, C, idx):
    """Sinusoid coefficients (..., 2, len(idx), 3) of the matrix entries idx from A, B, C (..., 2, 3, 3)."""
    rows, cols = zip(*idx)
    return np.stack([A[..., rows, cols], B[..., rows, cols], C[..., rows, cols]], axis=-1)


@dataclass(frozen=True)
class JointSinusoids:
    """Coefficient arrays of the joints as functions of psi (see the module docstring)."""

    tan_num: np.ndarray  # (..., 8, 4, 3)
    tan_den: np.ndarray  # (..., 8, 4, 3)
    tan_scale: np.ndarray  # (..., 8, 4): theta = scale * atan2(num, den) + shift
    tan_shift: np.ndarray  # (..., 8, 4)
    cos_arg: np.ndarray  # (..., 8, 2, 3)
    cos_sign: np.ndarray  # (8, 2)
    theta4: np.ndarray  # (..., 8)

    def chain_angles_at(self, rows, psi) -> np.ndarray:
        """Chain angles (M, 7) at psi (M,) for flat (pose, branch) row indices ``rows`` (M,)."""
        lead = self.theta4.size
        coef = np.concatenate([self.tan_num, self.tan_den, self.cos_arg], axis=-2).reshape(lead, 10, 3)[rows]
        s, c = np.sin(psi)[:, None], np.cos(psi)[:, None]
        vals = s * coef[:, :, 0]
        vals += c * coef[:, :, 1]
        vals += coef[:, :, 2]
        tan = np.arctan2(vals[:, 0:4], vals[:, 4:8])
        scale = self.tan_scale.reshape(lead, 4)
        if np.any(scale != 1.0):
            tan = scale[rows] * tan + self.tan_shift.reshape(lead, 4)[rows]
        cos = np.broadcast_to(self.cos_sign, self.theta4.shape + (2,)).reshape(lead, 2)[rows] * np.arccos(
            np.clip(vals[:, 8:10], -1.0, 1.0)
        )
        cos[cos <= -np.pi] = np.pi  # (-pi, pi] like IK
        out = np.empty((len(rows), 7))
        out[:, [0, 2, 4, 6]] = tan
        out[:, [1, 5]] = cos
        out[:, 3] = self.theta4.reshape(lead)[rows]
        return out

    def derivatives(self, psi, order: int = 1) -> np.ndarray:
        """d theta / d psi (order 1) or d2 theta / d psi2 (order 2), chain, (..., 8, K, 7)."""
        psi = np.asarray(psi, dtype=float)[..., None]
        N, D = (sinusoid(c[..., None, :, :], psi) for c in (self.tan_num, self.tan_den))
        N1, D1 = (sinusoid(c[..., None, :, :], psi, 1) for c in (self.tan_num, self.tan_den))
        v = N * N + D * D
        u = N1 * D - N * D1
        f = sinusoid(self.cos_arg[..., None, :, :], psi)
        f1 = sinusoid(self.cos_arg[..., None, :, :], psi, 1)
        g = np.maximum(1.0 - f * f, 0.0)
        sgn = self.cos_sign[:, None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            if order == 1:
                tan = self.tan_scale[..., None, :] * u / v
                cos = -sgn * f1 / np.sqrt(g)
            elif order == 2:
                N2, D2 = (sinusoid(c[..., None, :, :], psi, 2) for c in (self.tan_num, self.tan_den))
                du = N2 * D - N * D2
                dv = 2.0 * (N * N1 + D * D1)
                tan = self.tan_scale[..., None, :] * (du * v - u * dv) / (v * v)
                f2 = sinusoid(self.cos_arg[..., None, :, :], psi, 2)
                cos = -sgn * (f2 * g + f * f1 * f1) / (g * np.sqrt(g))
            else:
                raise InvalidArgumentError(f"order must be 1 or 2, got {order!r}", argument="order")
        zero = np.zeros(tan.shape[:-1])
        return np.stack([tan[..., 0], cos[..., 0], tan[..., 1], zero, tan[..., 2], cos[..., 1], tan[..., 3]], axis=-1)


def joint_sinusoids(geo, joint_offset) -> JointSinusoids:
    """Joint sinusoids of a :class:`~kinematics.geometry.SelfMotionGeometry`.

    Where the shoulder is singular for *every* psi (theta2 = 0 or pi whatever psi, e.g. an
    iiwa with q2 = q4 = 0), IK splits the coupled angle evenly in robot joint values (see
    :func:`kinematics.ik.singular.split_coupled`): with ``g = atan2(-r10 - c2 r02, c2 r00 - r12)``
    (theta3 for theta1 = 0), ``kappa = -c2`` and ``h = wrap(kappa g - o1 - kappa o3)``,
    theta1 = h / 2 + o1 and theta3 = kappa h / 2 + o3. ``h`` is again a tangent-type function
    (the numerator and denominator of g rotated), represented with ``tan_scale = 1/2 or
    kappa/2`` and ``tan_shift = o``. Likewise for the wrist: ``g = atan2(m10 - c6 m01,
    c6 m00 + m11)``, ``kappa = c6``, theta5 = h / 2 + o5, theta7 = kappa h / 2 + o7.
    """
    A3, B3, C3 = geo.coefficients()
    Aw, Bw, Cw = geo.wrist_coefficients()
    r = _entries(A3, B3, C3, [(1, 1), (0, 1), (2, 2), (2, 0), (2, 1), (1, 0), (0, 2), (0, 0), (1, 2)])
    m = _entries(Aw, Bw, Cw, [(1, 2), (0, 2), (2, 1), (2, 0), (2, 2), (1, 0), (0, 1), (0, 0), (1, 1)])
    r, m = r[..., _ELBOW, :, :], m[..., _ELBOW, :, :]  # (..., 8, 9, 3)
    s = _SHOULDER[:, None]
    w = _WRIST[:, None]
    num = np.stack([-s * r[..., 0, :], -s * r[..., 2, :], w * m[..., 0, :], w * m[..., 2, :]], axis=-2)
    den = np.stack([-s * r[..., 1, :], s * r[..., 3, :], w * m[..., 1, :], -w * m[..., 3, :]], axis=-2)
    scale = np.ones(num.shape[:-1])
    shift = np.zeros(num.shape[:-1])
    cos_arg = np.stack([r[..., 4, :], m[..., 4, :]], axis=-2)
    off = np.asarray(joint_offset, dtype=float)
    for which, (src, j_a, j_b, o_a, o_b) in enumerate(((r, 0, 1, off[0], off[2]), (m, 2, 3, off[4], off[6]))):
        f = cos_arg[..., which, :]
        amp = np.hypot(f[..., 0], f[..., 1])
        c = np.sign(f[..., 2])
        degenerate = (amp < DEGENERATE_TOLERANCE) & (np.abs(np.abs(f[..., 2]) - 1.0) < DEGENERATE_TOLERANCE)
        if not np.any(degenerate):
            continue
        cc = c[..., None]
        if which == 0:  # shoulder
            g_num, g_den = -src[..., 5, :] - cc * src[..., 6, :], cc * src[..., 7, :] - src[..., 8, :]
            kappa = -c
        else:  # wrist
            g_num, g_den = src[..., 5, :] - cc * src[..., 6, :], cc * src[..., 7, :] + src[..., 8, :]
            kappa = c
        rot = o_a + kappa * o_b
        k3, cr, sr = kappa[..., None], np.cos(rot)[..., None], np.sin(rot)[..., None]
        h_num = k3 * g_num * cr - g_den * sr
        h_den = g_den * cr + k3 * g_num * sr
        d3 = degenerate[..., None]
        for j, sc, o in ((j_a, 0.5 * np.ones_like(c), o_a), (j_b, 0.5 * kappa, o_b)):
            num[..., j, :] = np.where(d3, h_num, num[..., j, :])
            den[..., j, :] = np.where(d3, h_den, den[..., j, :])
            scale[..., j] = np.where(degenerate, sc, scale[..., j])
            shift[..., j] = np.where(degenerate, o, shift[..., j])
    cos_sign = np.stack([_SHOULDER, _WRIST], axis=-1)
    theta4 = np.where(geo.theta4 <= -np.pi, np.pi, geo.theta4)[..., _ELBOW]
    return JointSinusoids(num, den, scale, shift, cos_arg, cos_sign, theta4)
