"""The banded QP construction equals the QP of the module docstring, built densely."""

import numpy as np
import pytest
import qpsolvers
import scipy.sparse as sp

from planner.follow.qp import QPWeights, solve_arm_angle_qp


def _dense_reference(chi_bar, q_bar, J, lo, hi, target, max_step, w):
    N = len(chi_bar)
    A = np.zeros((7 * (N - 1), N))
    for k in range(N - 1):
        A[7 * k: 7 * k + 7, k] = -J[k]
        A[7 * k: 7 * k + 7, k + 1] = J[k + 1]
    dq = np.diff(q_bar, axis=0).reshape(-1)
    D1 = np.diff(np.eye(N), axis=0)
    D2 = np.diff(np.eye(N), 2, axis=0)
    P = 2 * (A.T @ A + w.smooth * D2.T @ D2 + w.pull * np.eye(N))
    q = 2 * (A.T @ dq + w.smooth * D2.T @ (D2 @ chi_bar) + w.pull * (chi_bar - target))
    G = np.vstack([D1, -D1])
    h = np.concatenate([max_step - D1 @ chi_bar, max_step + D1 @ chi_bar])
    x = qpsolvers.solve_qp(sp.csc_matrix(P), q, G=sp.csc_matrix(G), h=h, lb=lo - chi_bar, ub=hi - chi_bar,
                           solver="osqp", eps_abs=1e-10, eps_rel=1e-10, max_iter=200000, raise_error=False)
    return chi_bar + x, P, q


def test_banded_qp_matches_dense_construction():
    rng = np.random.default_rng(3)
    N = 40
    chi_bar = np.cumsum(rng.uniform(-0.03, 0.03, N))
    q_bar = np.cumsum(rng.normal(0, 0.02, (N, 7)), axis=0)
    J = rng.normal(0, 0.5, (N, 7))
    lo, hi = chi_bar - rng.uniform(0.05, 0.5, N), chi_bar + rng.uniform(0.05, 0.5, N)
    target = chi_bar + 0.3
    w = QPWeights()
    chi = solve_arm_angle_qp(chi_bar, q_bar, J, lo, hi, target, 0.05, w)
    ref, P, q = _dense_reference(chi_bar, q_bar, J, lo, hi, target, 0.05, w)
    obj = lambda c: 0.5 * (c - chi_bar) @ P @ (c - chi_bar) + q @ (c - chi_bar)  # noqa: E731
    assert np.all(chi >= lo - 1e-9) and np.all(chi <= hi + 1e-9)
    assert np.max(np.abs(np.diff(chi))) <= 0.05 + 1e-6
    assert abs(obj(chi) - obj(ref)) <= 1e-6 * max(1.0, abs(obj(ref)))
    np.testing.assert_allclose(chi, ref, atol=1e-4)


def _dense_weighted(chi_bar, q_bar, J, lo, hi, target, max_step, w, rho):
    """The QP of the module docstring with interval weights rho, built densely and solved by
    OSQP to 1e-11: (solution, objective of delta)."""
    N = len(chi_bar)
    A = np.zeros((7 * (N - 1), N))
    for k in range(N - 1):
        A[7 * k: 7 * k + 7, k] = -J[k] / np.sqrt(rho[k])
        A[7 * k: 7 * k + 7, k + 1] = J[k + 1] / np.sqrt(rho[k])
    dq = (np.diff(q_bar, axis=0) / np.sqrt(rho)[:, None]).reshape(-1)
    D2 = np.diff(np.eye(N), 2, axis=0) / np.sqrt((0.5 * (rho[:-1] + rho[1:])) ** 3)[:, None]
    Wp = np.diag(np.concatenate(([rho[0]], 0.5 * (rho[:-1] + rho[1:]), [rho[-1]])))
    P = 2 * (A.T @ A + w.smooth * D2.T @ D2 + w.pull * Wp)
    q = 2 * (A.T @ dq + w.smooth * D2.T @ (D2 @ chi_bar) + w.pull * Wp @ (chi_bar - target))
    D1 = np.diff(np.eye(N), axis=0)
    G = np.vstack([D1, -D1])
    h = np.concatenate([max_step - D1 @ chi_bar, max_step + D1 @ chi_bar])
    x = qpsolvers.solve_qp(sp.csc_matrix(P), q, G=sp.csc_matrix(G), h=h, lb=lo - chi_bar, ub=hi - chi_bar,
                           solver="osqp", eps_abs=1e-11, eps_rel=1e-11, max_iter=400000, polishing=True,
                           raise_error=False)
    obj = lambda c: 0.5 * (c - chi_bar) @ P @ (c - chi_bar) + q @ (c - chi_bar)  # noqa: E731
    return chi_bar + x, obj


@pytest.mark.parametrize("smooth,pull", [(0.01, 20.0), (10.0, 20.0), (1000.0, 20.0)])
def test_weighted_qp_with_binding_bounds_matches_the_dense_construction(smooth, pull):
    """rho = 0.25 (a path sampled four times finer than the default): the sums are integrals
    (joint motion / rho, smoothness / rho^3, pull * rho) and the bounds bind, so the banded
    active set decides; against the same QP built densely and solved by OSQP."""
    rng = np.random.default_rng(5)
    N = 60
    chi_bar = np.cumsum(rng.uniform(-0.005, 0.005, N))
    q_bar = np.cumsum(rng.normal(0, 0.005, (N, 7)), axis=0)
    J = rng.normal(0, 0.5, (N, 7))
    lo, hi = chi_bar - 0.02, chi_bar + 0.02
    target = chi_bar + 0.3 * np.sin(np.linspace(0, 5, N))
    rho = np.full(N - 1, 0.25)
    w = QPWeights(smooth=smooth, pull=pull)  # a strong pull towards a target beyond the bounds
    chi = solve_arm_angle_qp(chi_bar, q_bar, J, lo, hi, target, 0.05 * rho, w, rho)
    ref, obj = _dense_weighted(chi_bar, q_bar, J, lo, hi, target, 0.05 * rho, w, rho)
    assert np.sum(np.isclose(chi, lo) | np.isclose(chi, hi)) >= 5  # the bounds bind
    assert obj(chi) <= obj(ref) + 1e-9 * max(1.0, abs(obj(ref)))
    np.testing.assert_allclose(chi, ref, atol=1e-6)


@pytest.mark.parametrize("seed", range(32))
def test_strongly_smoothed_qps_with_many_binding_bounds_reach_the_optimum(seed):
    """Random QPs with narrow boxes, a far target and a strong smoothness weight: exchanging
    blocks of bounds returns to an earlier state on 4 of these 32 (seeds 4, 6, 21, 25) and the
    primal active set finishes;
    every answer is feasible and as good as the dense OSQP solution."""
    rng = np.random.default_rng(seed)
    N = int(rng.integers(30, 160))
    chi_bar = np.cumsum(rng.uniform(-0.01, 0.01, N))
    q_bar = np.cumsum(rng.normal(0, 0.01, (N, 7)), axis=0)
    J = rng.normal(0, 0.5, (N, 7))
    half = rng.uniform(0.002, 0.05, N)
    lo, hi = chi_bar - half, chi_bar + half
    target = chi_bar + rng.uniform(0.1, 0.5) * np.sin(np.linspace(0, rng.uniform(2, 12), N))
    rho = np.full(N - 1, rng.choice([1.0, 0.25]))
    w = QPWeights(smooth=float(rng.choice([1000.0, 1e4, 1e5])), pull=float(rng.choice([1e-3, 1.0, 20.0])))
    chi = solve_arm_angle_qp(chi_bar, q_bar, J, lo, hi, target, 0.05 * rho, w, rho)
    ref, obj = _dense_weighted(chi_bar, q_bar, J, lo, hi, target, 0.05 * rho, w, rho)
    assert np.all(chi >= lo - 1e-12) and np.all(chi <= hi + 1e-12)
    assert np.max(np.abs(np.diff(chi)) - 0.05 * rho) <= 1e-9
    assert obj(chi) <= obj(ref) + 1e-7 * max(1.0, abs(obj(ref)))


def _sparse_objective(chi_bar, q_bar, J, target, w, rho):
    """(P, q) of the QP of the module docstring in delta = chi - chi_bar, built sparse (for
    paths too long for the dense construction)."""
    N = len(chi_bar)
    rows = np.repeat(np.arange(7 * (N - 1)), 2)
    cols = np.stack([np.repeat(np.arange(N - 1), 7), np.repeat(np.arange(1, N), 7)], axis=1).reshape(-1)
    s = 1 / np.sqrt(np.repeat(rho, 7))
    vals = np.stack([-J[:-1].reshape(-1) * s, J[1:].reshape(-1) * s], axis=1).reshape(-1)
    A = sp.csr_matrix((vals, (rows, cols)), shape=(7 * (N - 1), N))
    dq = (np.diff(q_bar, axis=0) / np.sqrt(rho)[:, None]).reshape(-1)
    D2 = sp.diags(1 / np.sqrt((0.5 * (rho[:-1] + rho[1:])) ** 3)) @ sp.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(N - 2, N))
    wp = np.concatenate(([rho[0]], 0.5 * (rho[:-1] + rho[1:]), [rho[-1]]))
    P = 2 * (A.T @ A + w.smooth * D2.T @ D2 + w.pull * sp.diags(wp))
    q = 2 * (A.T @ dq + w.smooth * D2.T @ (D2 @ chi_bar) + w.pull * wp * (chi_bar - target))
    return P.tocsr(), q


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("pinned", [False, True])
def test_a_long_finely_sampled_qp_whose_bounds_bind_is_solved_exactly(seed, pinned):
    """12 000 samples at a 25th of the default step, joints that vary smoothly along the path
    (as a robot's do), a target outside a narrow dip of the bounds and (from q0) the first
    sample pinned (lo = hi): the answer meets the optimality conditions of the bound QP to
    rounding, and is the block active set's (to 1e-8 rad). That one took 29 to 461 banded solves on these
    (on the 12 624-sample demo path 349, 1.05 s, and from q0 it gave up and OSQP left the QP
    unsolved, the corridor's guess kept); the peak active set takes 2 to 6."""
    from planner.follow.qp import _box_active_set

    rng = np.random.default_rng(seed)
    N = 12_000
    rho = np.full(N - 1, 0.04)
    s = np.linspace(0.0, 1.0, N)
    k = np.arange(1, 8)
    J = np.sin(np.outer(s, k) * rng.uniform(1, 4, 7) + rng.uniform(0, 6, 7)) * rng.uniform(0.2, 1.5, 7)
    q_bar = np.cumsum(0.0004 * np.cos(np.outer(s, k) + rng.uniform(0, 6, 7)), axis=0)
    chi_bar = 0.5 * np.sin(2 * s + rng.uniform(0, 6))
    half = 0.4 - 0.39 * np.exp(-((s - rng.uniform(0.2, 0.8)) / 0.02) ** 2)
    lo, hi = chi_bar - half, chi_bar + half
    if pinned:
        lo[0] = hi[0] = chi_bar[0]
    target = np.full(N, chi_bar[0] if pinned else 0.0)
    w = QPWeights()
    chi = solve_arm_angle_qp(chi_bar, q_bar, J, lo, hi, target, 0.05 * rho, w, rho)
    P, q = _sparse_objective(chi_bar, q_bar, J, target, w, rho)
    g = P @ (chi - chi_bar) + q
    at_lo, at_hi = chi <= lo, chi >= hi
    assert 1 <= at_lo.sum() + at_hi.sum() <= 10  # the bounds bind, in the dip
    scale = max(np.abs(q).max(), abs(P).max() * np.abs(chi - chi_bar).max())  # (the gradient's terms, to rounding)
    free = ~(at_lo | at_hi)
    assert np.abs(g[free]).max() <= 1e-9 * scale  # stationary where free
    assert np.all(g[at_lo & (lo < hi)] >= -1e-9 * scale) and np.all(g[at_hi & (lo < hi)] <= 1e-9 * scale)
    assert np.max(np.abs(np.diff(chi)) - 0.05 * rho) <= 1e-12
    assert not pinned or chi[0] == chi_bar[0]
    bands = [P.diagonal(0), P.diagonal(1), P.diagonal(2)]
    block = _box_active_set(P, bands, q, lo - chi_bar, hi - chi_bar)
    np.testing.assert_allclose(chi, chi_bar + block, atol=1e-8)  # (a variable at a bound with a multiplier of ~0 may differ)
