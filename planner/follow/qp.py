"""The small QP that chooses the arm angle along a path (one variable per sample).

Variables: ``delta_k = chi_k - chi_bar_k`` around a feasible guess chi_bar (from the corridor).

Objective (radians squared):

* joint motion ``sum_k || (q_bar_{k+1} - q_bar_k) + J_{k+1} delta_{k+1} - J_k delta_k ||^2``, the
  joint step between samples linearised with the self-motion derivative ``J_k = dq/dpsi``;
* ``w_smooth * sum_k (chi_{k+1} - 2 chi_k + chi_{k-1})^2``;
* ``w_pull * sum_k (chi_k - target_k)^2`` (a preferred arm angle, or the corridor's middle).

These are sums over the samples, so the chosen arm angle depends on how finely the path is
sampled (weighing them as integrals removes that, but makes the problem ill-conditioned for
OSQP's ADMM at fine sampling; see the README's open points).

Constraints: ``lo_k <= chi_k <= hi_k`` (the feasible run around the guess, shrunk by a margin
where it can be) and ``|chi_{k+1} - chi_k| <= max_step``. Built sparse (scipy.sparse) and solved
by OSQP through qpsolvers. The Hessian is pentadiagonal, so the minimiser without constraints
costs one banded Cholesky solve; clipped to the box it is OSQP's warm start, which cuts ADMM's
iterations on this ill-conditioned (smoothness-dominated) problem from hundreds to tens.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import qpsolvers
import scipy.sparse as sp
from scipy.linalg import LinAlgError, solveh_banded

from kinematics.angles import wrap_angle
from kinematics.errors import InvalidArgumentError

__all__ = ["solve_arm_angle_qp", "QPWeights"]


@dataclass(frozen=True)
class QPWeights:
    """Weights of the arm-angle QP (dimensionless, finite, >= 0; all terms are in rad^2).

    ``smooth`` weighs chi's second differences, ``pull`` the distance to the target.
    """

    smooth: float = 10.0
    pull: float = 1e-3

    def __post_init__(self):
        """Validate the weights (raises :class:`InvalidArgumentError`)."""
        for name in ("smooth", "pull"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not (math.isfinite(v) and v >= 0):
                raise InvalidArgumentError(f"QPWeights.{name} must be a finite number >= 0, got {v!r}", argument=name)
            object.__setattr__(self, name, float(v))


def _difference(n, order):
    """The (n - order, n) difference matrix of the given order (sparse)."""
    D = sp.eye(n, format="csr")
    for _ in range(order):
        D = D[1:] - D[:-1]
    return D


def _second_difference_gram(n):
    """Diagonals 0, 1, 2 of D2^T D2 for the (n-2, n) second-difference matrix D2."""
    d0 = np.full(n, 6.0)
    d0[[0, -1]] = 1.0
    d0[[1, -2]] = 5.0
    d1 = np.full(n - 1, -4.0)
    d1[[0, -1]] = -2.0
    d2 = np.ones(n - 2)
    return d0, d1, d2


#: OSQP iterations allowed: 20000 up to 2000 samples, then fewer in proportion (at least 1000),
#: so that a densely sampled path's QP (ill-conditioned: its sums are integrals) costs time
#: linear in its samples; an inexact exit is handled like any other (see solve_arm_angle_qp).
MAX_ITERATION_WORK = 4e7


def _max_iterations(n: int) -> int:
    """OSQP's iteration cap for a QP of n variables."""
    return int(min(20000, max(1000, MAX_ITERATION_WORK // max(n, 1))))


def _unconstrained_minimiser(P, qv):
    """argmin 1/2 x^T P x + qv^T x for the pentadiagonal P (banded Cholesky), or None if P is not definite."""
    P = P.tocsr()
    ab = np.zeros((3, P.shape[0]))
    for d in range(3):  # upper banded storage: ab[2 - d, d:] = diagonal d
        ab[2 - d, d:] = P.diagonal(d)
    try:
        x = solveh_banded(ab, -qv)
    except (LinAlgError, ValueError):
        return None
    return x if np.all(np.isfinite(x)) else None


def solve_arm_angle_qp(chi_bar, q_bar, J, lo, hi, target, max_step, weights: QPWeights) -> np.ndarray:
    """Return the optimised chi (N,), radians.

    ``chi_bar`` (N,) the feasible guess; ``q_bar`` (N, 7) joints at chi_bar; ``J`` (N, 7)
    dq/dpsi there; ``lo``, ``hi`` (N,) bounds of chi; ``target`` (N,); ``max_step`` (scalar or
    (N-1,)) the bound on |chi_{k+1} - chi_k|. Where no constraint is active the banded solve is
    the exact minimiser and OSQP is not called; else falls back to ``chi_bar`` if OSQP does not
    solve it to the step bound (the box is enforced by clipping).
    """
    N = len(chi_bar)
    if N < 3:
        return chi_bar.copy()
    dq = np.diff(q_bar, axis=0)  # (N-1, 7)
    dq = wrap_angle(dq)
    # the joint-motion term ||dq_k + J_{k+1} d_{k+1} - J_k d_k||^2 is tridiagonal in delta:
    # A^T A has diagonal |J_k|^2 (twice inside the path) and off-diagonal -J_k . J_{k+1}
    JJ = np.einsum("ij,ij->i", J, J)
    diag0 = np.zeros(N)
    diag0[:-1] += JJ[:-1]
    diag0[1:] += JJ[1:]
    diag1 = -np.einsum("ij,ij->i", J[:-1], J[1:])
    Jdq_next = np.einsum("ij,ij->i", J[1:], dq)  # J_{k+1} . dq_k
    Jdq_this = np.einsum("ij,ij->i", J[:-1], dq)  # J_k . dq_k
    At_dq = np.zeros(N)
    At_dq[1:] += Jdq_next
    At_dq[:-1] -= Jdq_this
    # smoothness: D2^T D2 is pentadiagonal with rows (1, -4, 6, -4, 1) away from the ends
    d2_0, d2_1, d2_2 = _second_difference_gram(N)
    s, p = weights.smooth, weights.pull
    bands = [2.0 * (diag0 + s * d2_0 + p), 2.0 * (diag1 + s * d2_1), 2.0 * s * d2_2]
    P = sp.diags([bands[2], bands[1], bands[0], bands[1], bands[2]], [-2, -1, 0, 1, 2], format="csc")
    D2x = chi_bar[2:] - 2.0 * chi_bar[1:-1] + chi_bar[:-2]
    D2tD2x = np.zeros(N)
    D2tD2x[:-2] += D2x
    D2tD2x[1:-1] -= 2.0 * D2x
    D2tD2x[2:] += D2x
    qv = 2.0 * (At_dq + s * D2tD2x + p * (chi_bar - target))
    step = np.diff(chi_bar)
    D1 = _difference(N, 1)
    G = sp.vstack([D1, -D1]).tocsc()
    h = np.concatenate([max_step - step, max_step + step])
    lb, ub = lo - chi_bar, hi - chi_bar
    x0 = _unconstrained_minimiser(P, qv)
    if x0 is not None and np.all((x0 >= lb) & (x0 <= ub)) and np.all(np.abs(np.diff(chi_bar + x0)) <= max_step):
        return chi_bar + x0  # no constraint is active: the banded solve is the exact minimiser
    sol = _osqp(P, qv, G, h, lb, ub, None if x0 is None else np.clip(x0, lb, ub), N)
    if sol is None or not np.all(np.isfinite(sol)):
        return chi_bar.copy()
    # keep the solution only if it satisfies the step bound (the box is enforced by clipping)
    if np.max(np.abs(np.diff(chi_bar + sol)) - max_step) > 1e-6:  # max_step: scalar or per interval
        return chi_bar.copy()
    return np.clip(chi_bar + sol, lo, hi)


def _osqp(P, qv, G, h, lb, ub, x0, n):
    """OSQP through qpsolvers (an inexact exit returns its last iterate, checked by the caller)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an inexact OSQP exit is handled by the caller
        return qpsolvers.solve_qp(
            P, qv, G=G, h=h, lb=lb, ub=ub, solver="osqp", initvals=x0,
            eps_abs=1e-9, eps_rel=1e-9, max_iter=_max_iterations(n), polish=False, verbose=False,
        )
