"""The pose-dependent geometry of the self-motion: w, theta4, the reference plane, the
absolute reference attitude 0R3^{psi=0} (the paper's Section 5) and the coefficient
matrices of Eqs. (14) and (24). Everything here is in the robot base frame and batched over
poses; IK, the feasible sets and the self-motion derivatives are built on it.

Conventions (fixed by the paper's tables, see ERRATA.md):

* ``w = W - S`` in the robot base frame (Eq. 6); ``w_hat = w / |w|``.
* Reference vector V: ``z`` = (0, 0, 1) or ``x`` = (1, 0, 0) of the robot base frame.
  ``n_hat`` is the unit of ``w x (w x V)`` (Eq. 32, second form): perpendicular to w, in the
  reference plane, pointing *away* from V. ``b_hat = w_hat x n_hat``. The local frame
  ``F = [w_hat, n_hat, b_hat]`` is a rotation.
* The arm angle psi is right-handed about ``w_hat``; psi = 0 puts the elbow E on the
  ``n_hat`` side of line SW (the far side from V). Everything rotates with
  ``R(w_hat, psi)`` (Eq. 11 with the unit vector, erratum 1).
* alpha (Eq. 38 read as acos, erratum 2) is the angle at S between SW and SE (computed
  from the same beta as theta4, so that the two stay consistent);
  ``0o3 = -R(l_hat, -alpha) w_hat`` with ``l = w x V`` (erratum 3), i.e. in local
  coordinates ``o3 = -(cos a, sin a cos psi, sin a sin psi)``.
* Elbow solutions, in this order: index 0 is ``theta4 = pi + beta`` (wrapped: negative),
  index 1 is ``theta4 = pi - beta`` (positive) (Eq. 10).
* With ``(c_g, s_g) = (d5 sin theta4, d4) / sqrt(d4^2 + d5^2 sin^2 theta4)`` the other axes
  of frame 3 are ``n3 = c_g t + s_g b(psi)``, ``a3 = s_g t - c_g b(psi)`` with
  ``t = (sin a, -cos a cos psi, -cos a sin psi)``, ``b(psi) = (0, -sin psi, cos psi)``: the
  closed form of Eqs. (43)-(46), numerically stable, and continuous into the degenerate
  case ``d4 = 0, sin theta4 = 0`` (S, E, W collinear) where ``(c_g, s_g) = (+-1, 0)`` with the
  sign of the elbow solution.

The coefficient matrices satisfy ``0R3(psi) = A3 sin psi + B3 cos psi + C3`` (Eq. 14) and
``4R7(psi) = Aw sin psi + Bw cos psi + Cw`` (Eq. 24 corrected: erratum 4, ``4R7`` is
``(0R3 3R4)^T 0R7``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .errors import InvalidArgumentError, Status, raise_for_status
from .validation import as_pose

if TYPE_CHECKING:
    from .arm import SRSArm

__all__ = [
    "REFERENCES",
    "AUTO_SWITCH_THRESHOLD",
    "SINGULAR_THRESHOLD",
    "REACH_TOLERANCE",
    "WRIST_AT_SHOULDER",
    "parse_reference",
    "local_frame",
    "choose_reference",
    "elbow_gamma",
    "SelfMotionGeometry",
    "self_motion_geometry",
    "reference_attitude",
]

#: Reference vectors of the two absolute reference planes, in the robot base frame.
REFERENCES = {"z": np.array([0.0, 0.0, 1.0]), "x": np.array([1.0, 0.0, 0.0])}

#: ``reference="auto"`` uses the x reference (psi means psi_x, phi = 0, the paper's Fig. 11)
#: where ``|w_hat x z0| < AUTO_SWITCH_THRESHOLD``, i.e. where the wrist centre is within
#: 1 mrad of the z0 axis as seen from the shoulder. (The paper's 1e-6 on the unnormalised
#: ``k_s`` leaves its own Eq. (56) pose, at k_s ~ 1e-4, on the ill-conditioned side.)
AUTO_SWITCH_THRESHOLD = 1e-3

#: An explicitly requested reference is singular (undefined plane) where ``|w_hat x V|`` is
#: below this; the pose is then reported with :attr:`Status.SINGULAR_REFERENCE`.
SINGULAR_THRESHOLD = 1e-12

#: Tolerance on the cosine of the elbow angle beta (Eq. 7) before a pose is unreachable;
#: within it the cosine is clipped (exactly stretched or folded arms stay solvable).
REACH_TOLERANCE = 1e-12

#: |w| below this (metres) means the wrist centre coincides with the shoulder.
WRIST_AT_SHOULDER = 1e-9


def parse_reference(reference: str) -> str:
    """``reference`` if it is ``"z"``, ``"x"`` or ``"auto"``; else :class:`InvalidArgumentError`."""
    if not isinstance(reference, str) or reference not in ("z", "x", "auto"):
        raise InvalidArgumentError(f"reference must be 'z', 'x' or 'auto', got {reference!r}", argument="reference")
    return reference


def _normalise(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def local_frame(w_hat, use_x) -> tuple:
    """F = [w_hat, n_hat, b_hat] (..., 3, 3) and k = |w_hat x V| (...) for V = x where use_x else z."""
    V = np.where(np.asarray(use_x)[..., None], REFERENCES["x"], REFERENCES["z"])
    n = w_hat * np.sum(w_hat * V, axis=-1, keepdims=True) - V
    k = np.linalg.norm(n, axis=-1)
    n_hat = n / np.where(k > 0, k, 1.0)[..., None]
    # near the reference's axis (k small) n / k magnifies rounding: take out what is left along
    # w_hat and normalise again, so that F is a rotation to rounding for every pose (and FK of
    # IK exact), however ill-conditioned the reference
    n_hat = n_hat - w_hat * np.sum(n_hat * w_hat, axis=-1, keepdims=True)
    n_hat = n_hat / np.where(k > 0, np.linalg.norm(n_hat, axis=-1), 1.0)[..., None]
    b_hat = np.cross(w_hat, n_hat)
    return np.stack([w_hat, n_hat, b_hat], axis=-1), k


def choose_reference(w_hat, reference: str) -> np.ndarray:
    """Boolean array (...): True where the x reference is used."""
    if reference == "x":
        return np.ones(w_hat.shape[:-1], dtype=bool)
    if reference == "z":
        return np.zeros(w_hat.shape[:-1], dtype=bool)
    kz = np.hypot(w_hat[..., 0], w_hat[..., 1])
    return kz < AUTO_SWITCH_THRESHOLD


def elbow_gamma(arm, theta4) -> tuple:
    """(c_g, s_g) for chain elbow angles theta4 (...); see the module docstring."""
    s4 = np.sin(theta4)
    x, y = arm.d5 * s4, np.broadcast_to(arm.d4, np.shape(theta4))
    r = np.hypot(x, y)
    degenerate = r < 1e-12 * arm.d5
    sign = np.where(theta4 >= 0, 1.0, -1.0)
    cg = np.where(degenerate, sign, x / np.where(degenerate, 1.0, r))
    sg = np.where(degenerate, 0.0, y / np.where(degenerate, 1.0, r))
    return cg, sg


@dataclass(frozen=True)
class SelfMotionGeometry:
    """Pose-dependent quantities of the self-motion, batched over poses (shape ``...``).

    Arrays: ``w`` (..., 3) metres; ``w_norm`` (...); ``use_x`` (...) bool; ``k`` (...) =
    ``|w_hat x V|``; ``F`` (..., 3, 3); ``cos_alpha``, ``sin_alpha`` (...); ``theta4`` (..., 2)
    chain elbow angles; ``cos_gamma``, ``sin_gamma`` (..., 2); ``R7`` (..., 3, 3) the flange
    attitude 0R7; ``status`` (...) int. :meth:`coefficients` gives A3, B3, C3 of Eq. (14).
    Entries of poses whose status is not OK hold harmless placeholder values.
    """

    w: np.ndarray
    w_norm: np.ndarray
    use_x: np.ndarray
    k: np.ndarray
    F: np.ndarray
    cos_alpha: np.ndarray
    sin_alpha: np.ndarray
    theta4: np.ndarray
    cos_gamma: np.ndarray
    sin_gamma: np.ndarray
    R7: np.ndarray
    status: np.ndarray

    def coefficients(self) -> tuple:
        """(A3, B3, C3), each (..., 2, 3, 3), with 0R3 = A3 sin psi + B3 cos psi + C3 (Eq. 14)."""
        cg, sg = self.cos_gamma, self.sin_gamma
        ca, sa = self.cos_alpha[..., None], self.sin_alpha[..., None]
        zero = np.zeros_like(cg)
        # rows of the local matrices (local components w, n, b x columns n3, o3, a3)
        row0 = np.stack([cg * sa, -ca + zero, sg * sa], axis=-1)  # w-component, constant
        rc1 = np.stack([-cg * ca, -sa + zero, -sg * ca], axis=-1)  # n-component of the cos psi term
        rc2 = np.stack([sg, zero, -cg], axis=-1)  # b-component of the cos psi term
        F = self.F
        w_col, n_col, b_col = F[..., None, :, 0, None], F[..., None, :, 1, None], F[..., None, :, 2, None]
        C3 = w_col * row0[..., None, :]
        B3 = n_col * rc1[..., None, :] + b_col * rc2[..., None, :]
        A3 = -n_col * rc2[..., None, :] + b_col * rc1[..., None, :]
        return A3, B3, C3

    def shoulder_rotation(self, psi) -> np.ndarray:
        """0R3 (..., 2, 3, 3) at arm angles psi (...), columns (n3, o3, a3) in the base frame."""
        s, c = np.sin(psi)[..., None], np.cos(psi)[..., None]
        w_hat, n_hat, b_hat = self.F[..., :, 0], self.F[..., :, 1], self.F[..., :, 2]
        n_psi, b_psi = c * n_hat + s * b_hat, c * b_hat - s * n_hat
        ca, sa = self.cos_alpha[..., None], self.sin_alpha[..., None]
        o3 = -(ca * w_hat + sa * n_psi)
        t = sa * w_hat - ca * n_psi
        cg, sg = self.cos_gamma[..., None], self.sin_gamma[..., None]
        t, b_psi = t[..., None, :], b_psi[..., None, :]
        n3 = cg * t + sg * b_psi
        a3 = sg * t - cg * b_psi
        return np.stack([n3, np.broadcast_to(o3[..., None, :], n3.shape), a3], axis=-1)

    def elbow_rotation_transposed(self) -> np.ndarray:
        """3R4^T (..., 2, 3, 3) for the two elbow solutions."""
        s4, c4 = np.sin(self.theta4), np.cos(self.theta4)
        R43 = np.zeros(self.theta4.shape + (3, 3))
        R43[..., 0, 0], R43[..., 0, 1] = c4, s4
        R43[..., 1, 2] = 1.0
        R43[..., 2, 0], R43[..., 2, 1] = s4, -c4
        return R43

    def wrist_coefficients(self) -> tuple:
        """(Aw, Bw, Cw), each (..., 2, 3, 3), with 4R7 = Aw sin psi + Bw cos psi + Cw (Eq. 24)."""
        R43, R7 = self.elbow_rotation_transposed(), self.R7[..., None, :, :]
        return tuple(R43 @ (np.swapaxes(M, -1, -2) @ R7) for M in self.coefficients())


def self_motion_geometry(arm, flange, reference: str) -> SelfMotionGeometry:
    """Geometry for base <- flange poses ``flange`` (..., 4, 4) (already validated)."""
    R7, P7 = flange[..., :3, :3], flange[..., :3, 3]
    w = P7 - np.array([0.0, 0.0, arm.d1]) - arm.d7 * R7[..., :, 2]
    wn = np.linalg.norm(w, axis=-1)
    status = np.zeros(wn.shape, dtype=int)
    at_shoulder = wn < WRIST_AT_SHOULDER
    d3, d4, d5 = arm.d3, arm.d4, arm.d5
    cb = (d3 * d3 + d5 * d5 + d4 * d4 - wn * wn) / (2.0 * d3 * d5)
    unreachable = np.abs(cb) > 1.0 + REACH_TOLERANCE
    status[unreachable] = Status.UNREACHABLE
    status[at_shoulder] = Status.WRIST_AT_SHOULDER
    bad = status != Status.OK
    wn_safe = np.where(bad, 1.0, wn)
    w_hat = np.where(bad[..., None], np.array([1.0, 0.0, 0.0]) if reference != "x" else np.array([0.0, 0.0, 1.0]), w / wn_safe[..., None])
    cb = np.clip(cb, -1.0, 1.0)
    beta = np.arccos(cb)
    theta4 = np.stack([beta - np.pi, np.pi - beta], axis=-1)
    # alpha from the same beta (not from Eq. 38 directly): in frame 3, w = (d5 s4, -d3 - d5 c4, d4),
    # so cos(alpha) ~ d3 + d5 c4 and sin(alpha) ~ sqrt(d4^2 + d5^2 s4^2). Keeping alpha and theta4
    # consistent makes FK(IK) exact even where beta is ill-conditioned (stretched/folded elbow).
    ca, sa = d3 - d5 * cb, np.hypot(d4, d5 * np.sin(beta))
    r = np.hypot(ca, sa)
    r = np.where(r > 0, r, 1.0)
    ca, sa = ca / r, sa / r

    use_x = choose_reference(w_hat, reference)
    F, k = local_frame(w_hat, use_x)
    singular = (k < SINGULAR_THRESHOLD) & ~bad
    status[singular] = Status.SINGULAR_REFERENCE
    if np.any(singular):  # keep placeholder values finite
        F = np.where(singular[..., None, None], np.eye(3), F)

    cg, sg = elbow_gamma(arm, theta4)  # (..., 2)
    return SelfMotionGeometry(w, wn, use_x, k, F, ca, sa, theta4, cg, sg, R7, status)


def reference_attitude(arm: SRSArm, pose: ArrayLike, reference: str = "auto") -> np.ndarray:
    """The absolute reference attitude 0R3^{psi=0} (..., 2, 3, 3) of world <- TCP pose(s).

    Index 0 of the second-to-last-but-two axis is the elbow solution theta4 < 0 (the paper's
    ``theta4 = pi + beta``, Eq. 54), index 1 is theta4 > 0 (Eq. 55). In the robot base frame.
    Raises :class:`~kinematics.errors.UnreachablePoseError` /
    :class:`~kinematics.errors.SingularReferenceError` if any pose cannot be solved.
    """
    reference = parse_reference(reference)
    T = as_pose(pose, "pose")
    geo = self_motion_geometry(arm, arm.flange_pose(T), reference)
    raise_for_status(geo.status)
    return geo.shoulder_rotation(np.zeros(geo.w_norm.shape))
