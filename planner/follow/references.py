"""Per-sample choice of the reference plane (z or x) with hysteresis, and the continuous arm
angle chi across reference switches.

The z reference is ill-conditioned where the wrist centre approaches the z0 axis
(``k = |w_hat x z0|`` small: psi_z moves fast for a small elbow motion). A sample uses z
while ``k >= switch_to_x``, switches to x below it, and returns to z only once
``k >= switch_to_z`` (hysteresis, so the reference does not chatter). Where the reference
switches at sample k, psi is converted with phi (Eq. 36): psi_x = psi_z + phi_k, so the elbow
moves continuously. ``chi = psi + c`` with c constant along each run of equal references and
chosen at each switch so that chi is continuous. chi is not smooth there, though: phi changes
along the path, so a motion smooth in the arm angle has the second differences
:func:`switch_bends` in chi across a switch (what the QP measures its smoothness from).
"""

from __future__ import annotations

import numpy as np

from kinematics.angles import wrap_angle
from kinematics.errors import InvalidArgumentError

__all__ = ["choose_references", "references_of", "chi_offsets", "switch_bends", "SWITCH_TO_X", "SWITCH_TO_Z"]

#: Use the x reference where |w_hat x z0| drops below this (about 2.9 degrees from the axis)...
SWITCH_TO_X = 0.05
#: ...and return to z only above this (about 5.7 degrees).
SWITCH_TO_Z = 0.10


def choose_references(kz, switch_to_x=SWITCH_TO_X, switch_to_z=SWITCH_TO_Z) -> np.ndarray:
    """(N,) bool, True where sample k uses the x reference, from k_z (N,) with hysteresis."""
    if not 0 < switch_to_x < switch_to_z < 1:
        raise InvalidArgumentError(
            f"need 0 < switch_to_x < switch_to_z < 1, got {switch_to_x}, {switch_to_z}", argument="switch_to_x"
        )
    use_x = np.zeros(len(kz), dtype=bool)
    kz = np.asarray(kz, dtype=float)
    state = bool(kz[0] < switch_to_x) if len(kz) else False
    flags = [False] * len(kz)
    for k, v in enumerate(kz.tolist()):
        if state and v >= switch_to_z:
            state = False
        elif not state and v < switch_to_x:
            state = True
        flags[k] = state
    use_x[:] = flags
    return use_x


def references_of(geo, switch_to_x=SWITCH_TO_X, switch_to_z=SWITCH_TO_Z) -> np.ndarray:
    """(N,) bool, True where a pose uses the x reference, from the self-motion geometry ``geo``
    (z reference) of N reachable poses: :func:`choose_references` on ``|w_hat x z0|``."""
    w_hat = geo.w / geo.w_norm[:, None]
    return choose_references(np.hypot(w_hat[:, 0], w_hat[:, 1]), switch_to_x, switch_to_z)


def chi_offsets(use_x, phi) -> np.ndarray:
    """(N,) offsets c with chi = psi + c continuous: at a switch into x at sample k,
    ``c -= phi_k``; into z, ``c += phi_k`` (psi_x = psi_z + phi)."""
    use_x = np.asarray(use_x, dtype=bool)
    phi = np.asarray(phi, dtype=float)
    c = np.zeros(len(use_x))
    if len(use_x) > 1:
        switch = use_x[1:] != use_x[:-1]
        c[1:] = np.cumsum(np.where(switch, np.where(use_x[1:], -phi[1:], phi[1:]), 0.0))
    return c


def switch_bends(use_x, phi, c) -> np.ndarray:
    """(N-2,) the second differences of chi that a motion smooth in the arm angle has at each
    sample (radians): 0 inside a run of equal references; where the three samples around
    sample k straddle a switch, that of ``c + conv`` with ``conv_j`` converting sample j to
    sample k's reference (``+phi_j`` for an x sample in a z triple, ``-phi_j`` for a z sample in
    an x triple), so ``chi - (c + conv)`` is the arm angle in one reference on the three. A
    path whose chi had no second difference there would bend the joints by d phi / ds."""
    use_x = np.asarray(use_x, dtype=bool)
    N = len(use_x)
    bends = np.zeros(max(N - 2, 0))
    if N < 3 or not np.any(use_x[1:] != use_x[:-1]):
        return bends
    mid = use_x[1:-1]
    e = []
    for j in (0, 1, 2):
        other = use_x[j : N - 2 + j] != mid
        conv = np.where(other, np.where(mid, -phi[j : N - 2 + j], phi[j : N - 2 + j]), 0.0)
        e.append(c[j : N - 2 + j] + conv)
    return wrap_angle(e[2] - 2.0 * e[1] + e[0])  # (phi wraps at +-pi: each e is known modulo 2 pi)
