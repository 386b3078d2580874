"""The small QP that chooses the arm angle along a path (one variable per sample).

Variables: ``delta_k = chi_k - chi_bar_k`` around a feasible guess chi_bar (from the corridor).

Objective (radians squared):

* joint motion ``sum_k || (q_bar_{k+1} - q_bar_k) + J_{k+1} delta_{k+1} - J_k delta_k ||^2 / rho_k``,
  the joint step between samples linearised with the self-motion derivative ``J_k = dq/dpsi``;
* ``w_smooth * sum_k (chi_{k+1} - 2 chi_k + chi_{k-1} - b_k)^2 / rho^3``, with ``b_k`` 0 except
  where the three samples straddle a reference switch (then the second difference is the arm
  angle's in one reference, :func:`planner.follow.references.switch_bends`);
* ``w_pull * sum_k rho (chi_k - target_k)^2`` (a preferred arm angle, or the corridor's middle).

``rho`` is each interval's length relative to the default sampling (1 there,
:attr:`planner.CartesianPath.step_ratio`): the sums are then the integrals of dq/ds, d2chi/ds2
and chi - target over the path, which do not change as the sampling gets finer.

Constraints: ``lo_k <= chi_k <= hi_k`` (the feasible run around the guess, shrunk by a margin
where it can be) and ``|chi_{k+1} - chi_k| <= max_step``. The Hessian is pentadiagonal, so the
minimiser without constraints costs one banded Cholesky solve: it is the answer where no
constraint is active; where only bounds bind, an active set on the same banded solve finds
the exact optimum in a few rounds (each round fixes the furthest excursion of each run of
variables out of their box, so its rounds did not grow with the demo path's sampling; it
starts from the previous QP round's answer, and the block and primal active sets stand
behind it); otherwise OSQP (through qpsolvers, the problem built
sparse) solves it, warm-started from the clipped minimiser. ADMM alone needs thousands of
iterations on the integral weights of a finely sampled path, where the smoothness term
outweighs the pull by (1 / rho)^4.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import qpsolvers
import scipy.sparse as sp
from scipy.linalg import LinAlgError, solveh_banded

from kinematics.angles import wrap_angle
from kinematics.errors import InvalidArgumentError
from kinematics.validation import is_real_number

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
            if not (is_real_number(v) and v >= 0):
                raise InvalidArgumentError(f"QPWeights.{name} must be a finite number >= 0, got {v!r}", argument=name)
            object.__setattr__(self, name, float(v))


def _difference(n, order):
    """The (n - order, n) difference matrix of the given order (sparse)."""
    D = sp.eye(n, format="csr")
    for _ in range(order):
        D = D[1:] - D[:-1]
    return D


def _second_difference_gram(w):
    """Diagonals 0, 1, 2 of D2^T diag(w) D2 for the (n-2, n) second-difference matrix D2 and
    row weights w (n-2,) (rows (1, -2, 1); with w = 1 the bands (1, -4, 6, -4, 1))."""
    n = len(w) + 2
    d0, d1, d2 = np.zeros(n), np.zeros(n - 1), w.copy()
    d0[:-2] += w
    d0[1:-1] += 4.0 * w
    d0[2:] += w
    d1[:-1] -= 2.0 * w
    d1[1:] -= 2.0 * w
    return d0, d1, d2


#: OSQP iterations allowed: ``MAX_ITERATIONS`` up to 8000 samples, then fewer in proportion
#: (at least 1000), so that a densely sampled path's QP (ill-conditioned: its sums are
#: integrals) costs time linear in its samples; an inexact exit is handled like any other (see
#: solve_arm_angle_qp). 5000, not the 20000 before 2026-12-20: on the from-q0 suites of
#: ``benchmarks/planner.py`` the QPs that OSQP had not solved by 5000 iterations (most of them
#: from singular starts) never led to a followed line, and the cap took 10-23% off the time per
#: line of the singular suites with the same lines followed (2026-12-20).
MAX_ITERATIONS = 5000
MAX_ITERATION_WORK = 4e7
#: OSQP iterations of a second try where the first stopped unsolved and the QP crosses a
#: reference switch: where chi moves at ``max_step`` next to the switch, the step bound (in each
#: run's own reference) and the smoothness of the arm angle across it pull apart and ADMM needs
#: more iterations (on 40 seeded lines past the z0 axis, 4 of the 12 that switch stopped
#: unsolved at 5000 and kept the corridor's guess, with a joint's rate jumping by up to 0.46 rad
#: per unit of s at the switch; 20000 solved all of them, and all but one second round).
SWITCH_ITERATIONS = 20000


def _max_iterations(n: int) -> int:
    """OSQP's iteration cap for a QP of n variables."""
    return int(min(MAX_ITERATIONS, max(1000, MAX_ITERATION_WORK // max(n, 1))))


#: The active set's rounds times variables at most (each round is one banded solve).
ACTIVE_SET_WORK = 5e6
#: The peak active set's rounds times variables at most (:func:`_peak_active_set`), before
#: the block one takes over.
PEAK_WORK = 1e7
#: ... which fixes every variable out of its box once none is out by more than this (radians).
PEAK_SMALL = 1e-8


def _sub_bands(d0, d1, d2, free):
    """Upper banded storage (3, n) of P[free][:, free] for the pentadiagonal P of diagonals
    d0 (N,), d1 (N-1,), d2 (N-2,) and sorted indices ``free`` (n,)."""
    n = len(free)
    ab = np.zeros((3, n))
    ab[2] = d0[free]
    if n > 1:
        gap = np.diff(free)
        a = free[:-1]
        ab[1, 1:] = np.where(gap == 1, d1[np.minimum(a, len(d1) - 1)], np.where(gap == 2, d2[np.minimum(a, len(d2) - 1)], 0.0))
    if n > 2:
        gap2 = free[2:] - free[:-2]
        ab[0, 2:] = np.where(gap2 == 2, d2[np.minimum(free[:-2], len(d2) - 1)], 0.0)
    return ab


def _free_solve(P, bands, qv, x, fixed):
    """x with its free variables (``fixed == 0``) at the minimiser over them, the others
    kept (at their bounds), or None if the banded solve fails."""
    free = np.flatnonzero(fixed == 0)
    y = x.copy()
    if len(free):
        rhs = -(qv + P @ np.where(fixed != 0, x, 0.0))[free]
        try:
            y[free] = solveh_banded(_sub_bands(*bands, free), rhs)
        except (LinAlgError, ValueError):
            return None
    return y


def _wrong_sign(g, fixed):
    """Fixed variables whose multipliers (the gradient ``g``) have the wrong sign: a variable
    at its lower bound that the objective pushes up, or at its upper bound down."""
    tol = 1e-12 * max(1.0, float(np.abs(g).max()))
    return (fixed != 0) & (np.where(fixed < 0, -g, g) > tol)


def _peak_active_set(P, bands, qv, lb, ub, fixed=None):
    """The box QP of :func:`_box_active_set` by an active set that fixes, each round, only the
    variable that leaves its box furthest in every run of neighbours that do (under the
    smoothness term a fixed variable pulls its neighbours in with it), and frees every fixed
    one whose multiplier has the wrong sign; None after ``max(60, PEAK_WORK / n)`` rounds or a
    cycle.

    Where the block active set's rounds grew with the path (349 on 12 624 samples of the demo
    path, 1.05 s, where the answer has one variable at a bound) it takes 2 rounds (5 ms), and
    26 where the block and the primal sets failed from q0 (benchmarks/HISTORY.md, 2026-12-25)."""
    n = len(qv)
    x = np.zeros(n)
    fixed = np.zeros(n, dtype=np.int8) if fixed is None else fixed.astype(np.int8)
    seen = set()
    for _ in range(max(60, int(PEAK_WORK // max(n, 1)))):
        x = _free_solve(P, bands, qv, np.where(fixed < 0, lb, np.where(fixed > 0, ub, x)), fixed)
        if x is None:
            return None
        out = np.where(fixed == 0, np.maximum(lb - x, x - ub), 0.0)
        bad = out > 1e-12
        if np.any(bad):
            if out.max() < PEAK_SMALL:  # only rounding-sized excursions left: fix them all at once
                fixed[bad] = np.where(x[bad] < lb[bad], -1, 1)
                continue
            ends = np.flatnonzero(np.diff(np.r_[0, bad.astype(np.int8), 0]))
            for a, b in zip(ends[::2], ends[1::2]):
                k = a + int(np.argmax(out[a:b]))
                fixed[k] = -1 if x[k] < lb[k] else 1
            continue
        done = _release(P, qv, x, lb, ub, fixed, seen)
        if done is not None:
            return np.clip(x, lb, ub) if done else None  # (False: a cycle)
    return None


def _release(P, qv, x, lb, ub, fixed, seen) -> bool | None:
    """At a minimiser x over the free variables that keeps the box: True if no fixed variable's
    multiplier has the wrong sign (x is the answer), False if freeing them would return to a
    set of fixed variables seen before (a cycle; ``seen`` holds them), else None, those freed
    in ``fixed``. A variable with lb = ub (a pinned start) stays fixed."""
    release = _wrong_sign(P @ x + qv, fixed) & (lb < ub)
    if not np.any(release):
        return True
    state = fixed.tobytes()
    if state in seen:
        return False
    seen.add(state)
    fixed[release] = 0
    return None


def _box_active_set(P, bands, qv, lb, ub, max_rounds=None, fixed=None):
    """argmin 1/2 x'Px + qv'x with lb <= x <= ub for the pentadiagonal SPD P (diagonals
    ``bands`` = (d0, d1, d2)), or None, on the banded Cholesky.

    First an active set that moves whole blocks: each round solves on the free variables and
    fixes every one that leaves its box at its bound; when none does, it frees every fixed one
    whose multiplier has the wrong sign. Where many bounds bind (fine sampling) it needs a few
    rounds where ADMM needs thousands of iterations, but under a strong smoothness weight it
    can return to a set of fixed variables it had before: then (or after ``max(60,
    ACTIVE_SET_WORK / n)`` rounds) a primal active set finishes from its point
    (:func:`_primal_active_set`), which does not cycle; beyond its rounds, OSQP takes over.
    ``fixed`` (n,) int8: the variables fixed at the start (-1 at lb, +1 at ub), a guess (the
    previous QP round's answer); None: none."""
    n = len(qv)
    max_rounds = max(60, int(ACTIVE_SET_WORK // max(n, 1))) if max_rounds is None else max_rounds
    x = np.zeros(n)
    fixed = np.zeros(n, dtype=np.int8) if fixed is None else fixed.astype(np.int8)  # 0 free, -1 at lb, +1 at ub
    seen = set()
    for _ in range(max_rounds):
        x = _free_solve(P, bands, qv, np.where(fixed < 0, lb, np.where(fixed > 0, ub, x)), fixed)
        if x is None:
            return None
        low, high = (fixed == 0) & (x < lb - 1e-12), (fixed == 0) & (x > ub + 1e-12)
        if np.any(low | high):
            fixed[low], fixed[high] = -1, 1
            continue
        done = _release(P, qv, x, lb, ub, fixed, seen)
        if done:
            return np.clip(x, lb, ub)
        if done is not None:
            break  # a cycle: the primal active set finishes
    start = np.clip(x, lb, ub)
    return _primal_active_set(P, bands, qv, lb, ub, start, np.where(start <= lb, -1, np.where(start >= ub, 1, 0)).astype(np.int8),
                              max_rounds)


def _primal_active_set(P, bands, qv, lb, ub, x, fixed, max_rounds):
    """The box QP of :func:`_box_active_set` from the feasible point x with the variables
    ``fixed`` at their bounds, or None: each round steps towards the minimiser over the free
    variables as far as the box allows, fixing those that reach a bound; at the minimiser it
    frees the one variable whose multiplier is most wrong (the textbook primal active set:
    the objective never rises, and it falls after every release)."""
    for _ in range(max_rounds):
        y = _free_solve(P, bands, qv, x, fixed)
        if y is None:
            return None
        d = y - x
        with np.errstate(divide="ignore", invalid="ignore"):
            reach = np.where(d < 0, (lb - x) / d, np.where(d > 0, (ub - x) / d, np.inf))
        reach[fixed != 0] = np.inf
        alpha = min(1.0, float(reach.min()))
        x = np.clip(x + alpha * d, lb, ub)
        if alpha < 1.0:
            hit = reach <= alpha * (1.0 + 1e-12) + 1e-15
            fixed[hit] = np.where(d[hit] < 0, -1, 1)
            x[hit] = np.where(d[hit] < 0, lb[hit], ub[hit])
            continue
        g = P @ x + qv
        wrong = _wrong_sign(g, fixed) & (lb < ub)
        if not np.any(wrong):
            return x
        k = int(np.argmax(np.where(wrong, np.abs(g), -1.0)))
        fixed[k] = 0
    return None


def _osqp(P, qv, G, h, lb, ub, x0, max_iter):
    """OSQP's answer to the QP (through qpsolvers), or None where it stops unsolved."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an inexact OSQP exit is handled by the caller
        return qpsolvers.solve_qp(P, qv, G=G, h=h, lb=lb, ub=ub, solver="osqp", initvals=x0, eps_abs=1e-9, eps_rel=1e-9,
                                  max_iter=max_iter, polishing=False, raise_error=False, verbose=False)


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


def _feasible_fraction(step, dx, max_step) -> float:
    """The largest t in [0, 1] with ``|step + t dx| <= max_step`` on every interval (``step``
    (N-1,) keeps it at t = 0): how far the guess may move towards the answer of the bounds
    alone, ``dx`` its steps, where OSQP left the QP unsolved; the objective falls all the way
    (it is convex, and lowest at t = 1 on that segment)."""
    m = np.broadcast_to(np.asarray(max_step, dtype=float), step.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = np.where(dx > 0, (m - step) / dx, np.where(dx < 0, (-m - step) / dx, np.inf))
    return float(np.clip(np.min(reach, initial=1.0), 0.0, 1.0))


def _pinned_steps(max_step, step, lo, hi):
    """``max_step`` (a number or (N-1,)), with the intervals between two pinned samples (lo =
    hi: a singular start and the step that leaves it) given their own step ``step`` (N-1,):
    no decision of the QP, and where it exceeds ``max_step`` the QP had no feasible point
    (OSQP stopped unsolved, and the candidate's chi was kept unoptimised; benchmarks/HISTORY.md,
    2026-12-25)."""
    pinned = lo == hi
    both = pinned[:-1] & pinned[1:]
    if not np.any(both):
        return max_step
    return np.where(both, np.maximum(max_step, np.abs(step)), max_step)


def _bound_solution(P, bands, qv, lb, ub, guess):
    """The box QP's exact minimiser by the peak active set, else the block one (each started
    from the bound states ``guess`` (n,) int8 where it fits), or None."""
    guess = guess if guess is not None and len(guess) == len(qv) else None
    xa = _peak_active_set(P, bands, qv, lb, ub, guess)
    return xa if xa is not None else _box_active_set(P, bands, qv, lb, ub, fixed=guess)


def solve_arm_angle_qp(chi_bar, q_bar, J, lo, hi, target, max_step, weights: QPWeights, rho=None, bends=None,
                       warm: dict | None = None) -> np.ndarray:
    """Return the optimised chi (N,), radians.

    ``chi_bar`` (N,) the feasible guess; ``q_bar`` (N, 7) joints at chi_bar; ``J`` (N, 7)
    dq/dpsi there; ``lo``, ``hi`` (N,) bounds of chi; ``target`` (N,); ``max_step`` (scalar or
    (N-1,)) the bound on |chi_{k+1} - chi_k|; ``rho`` (N-1,) the intervals' lengths relative to
    the default sampling (ones if None; see the module docstring); ``bends`` (N-2,) the second
    differences the smoothness term measures chi's from (zeros if None; at a reference switch,
    :func:`planner.follow.references.switch_bends`). Falls back to ``chi_bar`` if OSQP does not
    solve it to the step bound (the box is enforced by clipping). ``warm``: a dict that carries
    the answer's bound states (``"active"``, (N,) int8: -1 at lo, +1 at hi) from one call to the
    next of a sequential QP, where they start the active set, and ``"unsolved"`` (True) where
    it fell back to ``chi_bar``.
    """
    N = len(chi_bar)
    if N < 3:
        return chi_bar.copy()
    rho = np.ones(N - 1) if rho is None else np.asarray(rho, dtype=float)
    wj = 1.0 / rho  # per interval: the joint-motion term
    ws = 1.0 / (0.5 * (rho[:-1] + rho[1:])) ** 3  # per second difference
    wp = np.concatenate(([rho[0]], 0.5 * (rho[:-1] + rho[1:]), [rho[-1]]))  # per sample
    dq = wrap_angle(np.diff(q_bar, axis=0))  # (N-1, 7)
    # the joint-motion term ||dq_k + J_{k+1} d_{k+1} - J_k d_k||^2 / rho_k is tridiagonal in
    # delta: A^T A has diagonal |J_k|^2 (twice inside the path) and off-diagonal -J_k . J_{k+1}
    JJ = np.einsum("ij,ij->i", J, J)
    diag0 = np.zeros(N)
    diag0[:-1] += wj * JJ[:-1]
    diag0[1:] += wj * JJ[1:]
    diag1 = -wj * np.einsum("ij,ij->i", J[:-1], J[1:])
    Jdq_next = np.einsum("ij,ij->i", J[1:], dq)  # J_{k+1} . dq_k
    Jdq_this = np.einsum("ij,ij->i", J[:-1], dq)  # J_k . dq_k
    At_dq = np.zeros(N)
    At_dq[1:] += wj * Jdq_next
    At_dq[:-1] -= wj * Jdq_this
    # smoothness: D2^T W D2 is pentadiagonal (rows (1, -4, 6, -4, 1) away from the ends for W = 1)
    d2_0, d2_1, d2_2 = _second_difference_gram(ws)
    s, p = weights.smooth, weights.pull
    bands = [2.0 * (diag0 + s * d2_0 + p * wp), 2.0 * (diag1 + s * d2_1), 2.0 * s * d2_2]
    P = sp.diags([bands[2], bands[1], bands[0], bands[1], bands[2]], [-2, -1, 0, 1, 2], format="csc")
    D2x = chi_bar[2:] - 2.0 * chi_bar[1:-1] + chi_bar[:-2]
    D2x = ws * (D2x if bends is None else D2x - bends)
    D2tD2x = np.zeros(N)
    D2tD2x[:-2] += D2x
    D2tD2x[1:-1] -= 2.0 * D2x
    D2tD2x[2:] += D2x
    qv = 2.0 * (At_dq + s * D2tD2x + p * wp * (chi_bar - target))
    step = np.diff(chi_bar)
    max_step = _pinned_steps(max_step, step, lo, hi)
    D1 = _difference(N, 1)
    G = sp.vstack([D1, -D1]).tocsc()
    h = np.concatenate([max_step - step, max_step + step])
    lb, ub = lo - chi_bar, hi - chi_bar
    x0 = _unconstrained_minimiser(P, qv)
    if x0 is not None and np.all((x0 >= lb) & (x0 <= ub)) and np.all(np.abs(np.diff(chi_bar + x0)) <= max_step):
        return chi_bar + x0  # no constraint is active: the banded solve is the exact minimiser
    xa = _bound_solution(P, bands, qv, lb, ub, None if warm is None else warm.get("active"))
    if xa is not None and np.all(np.abs(np.diff(chi_bar + xa)) <= max_step + 1e-12):
        if warm is not None:
            warm["active"] = np.where(xa <= lb, -1, np.where(xa >= ub, 1, 0)).astype(np.int8)
        return np.clip(chi_bar + xa, lo, hi)  # only bounds are active: the active set's exact minimiser
    x0 = None if x0 is None else np.clip(x0, lb, ub)
    sol = _osqp(P, qv, G, h, lb, ub, x0, _max_iterations(N))
    if sol is None and bends is not None and np.any(bends):
        sol = _osqp(P, qv, G, h, lb, ub, x0, SWITCH_ITERATIONS)
    if sol is None or not np.all(np.isfinite(sol)) or np.max(np.abs(np.diff(chi_bar + sol)) - max_step) > 1e-6:
        # unsolved (or beyond the step bound): towards the bounds' answer as far as the steps allow
        t = 0.0 if xa is None else _feasible_fraction(step, np.diff(xa), max_step)
        if warm is not None and t <= 0.0:
            warm["unsolved"] = True
        return np.clip(chi_bar + t * xa, lo, hi) if t > 0.0 else chi_bar.copy()
    chi = chi_bar + sol
    return np.clip(chi, lo, hi)
