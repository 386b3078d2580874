"""The small QP that chooses the arm angle along a path (one variable per sample).

Variables: ``delta_k = chi_k - chi_bar_k`` around a feasible guess chi_bar (from the corridor).

Objective (radians squared):

* joint motion ``sum_k || (q_bar_{k+1} - q_bar_k) + J_{k+1} delta_{k+1} - J_k delta_k ||^2``, the
  joint step between samples linearised with the self-motion derivative ``J_k = dq/dpsi``;
* ``w_smooth * sum_k (chi_{k+1} - 2 chi_k + chi_{k-1})^2``;
* ``w_pull * sum_k (chi_k - target_k)^2`` (a preferred arm angle, or the corridor's middle).

Constraints: ``lo_k <= chi_k <= hi_k`` (the feasible run around the guess, shrunk by a margin
where it can be) and ``|chi_{k+1} - chi_k| <= max_step``. Built sparse (scipy.sparse) and solved
by OSQP through qpsolvers.
"""

from __future__ import annotations

import warnings

import numpy as np
import qpsolvers
import scipy.sparse as sp

__all__ = ["solve_arm_angle_qp", "QPWeights"]


class QPWeights:
    """Weights of the arm-angle QP (dimensionless; all terms are in rad^2)."""

    def __init__(self, smooth: float = 10.0, pull: float = 1e-3):
        self.smooth = float(smooth)
        self.pull = float(pull)


def _difference(n, order):
    D = sp.eye(n, format="csr")
    for _ in range(order):
        D = D[1:] - D[:-1]
    return D


def solve_arm_angle_qp(chi_bar, q_bar, J, lo, hi, target, max_step, weights: QPWeights):
    """Return the optimised chi (N,). ``q_bar`` (N, 7) joints at chi_bar, ``J`` (N, 7) dq/dpsi."""
    N = len(chi_bar)
    if N < 3:
        return chi_bar.copy()
    dq = np.diff(q_bar, axis=0)  # (N-1, 7)
    dq = (dq + np.pi) % (2 * np.pi) - np.pi
    # residual r = dq + A delta, A block rows: -J_k at column k, +J_{k+1} at column k+1
    rows = np.arange(7 * (N - 1))
    k = np.repeat(np.arange(N - 1), 7)
    j = np.tile(np.arange(7), N - 1)
    A = sp.csr_matrix(
        (np.concatenate([-J[k, j], J[k + 1, j]]), (np.concatenate([rows, rows]), np.concatenate([k, k + 1]))),
        shape=(7 * (N - 1), N),
    )
    D1 = _difference(N, 1)
    D2 = _difference(N, 2)
    P = 2.0 * (A.T @ A + weights.smooth * (D2.T @ D2) + weights.pull * sp.eye(N))
    qv = 2.0 * (A.T @ dq.reshape(-1) + weights.smooth * (D2.T @ (D2 @ chi_bar)) + weights.pull * (chi_bar - target))
    step = D1 @ chi_bar
    G = sp.vstack([D1, -D1]).tocsc()
    h = np.concatenate([max_step - step, max_step + step])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an inexact OSQP exit is handled below
        sol = qpsolvers.solve_qp(
            sp.csc_matrix(P), qv, G=G, h=h, lb=lo - chi_bar, ub=hi - chi_bar, solver="osqp",
            eps_abs=1e-9, eps_rel=1e-9, max_iter=20000, polish=False, verbose=False,
        )
    if sol is None or not np.all(np.isfinite(sol)):
        return chi_bar.copy()
    # keep the solution only if it satisfies the step bound (the box is enforced by clipping)
    if np.max(np.abs(np.diff(chi_bar + sol)) - max_step) > 1e-6:
        return chi_bar.copy()
    chi = chi_bar + sol
    return np.clip(chi, lo, hi)
