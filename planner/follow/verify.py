"""Stage 5 of following: the QP on one branch, IK at every sample, and the checks a
joint path must pass before it is returned."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kinematics.angles import wrap_angle
from kinematics.branches import BRANCHES
from kinematics.ik import continue_through_singular
from kinematics.ik.singular import SINGULAR_SINE, pair_sines
from kinematics.obstacles import body_clearance
from kinematics.self_motion import self_motion_rates

from .joint_path import branch_joints
from .qp import solve_arm_angle_qp
from .references import switch_bends

__all__ = ["FK_TOLERANCE", "Candidate", "Outcome", "largest_joint_step", "optimise", "verify"]

#: FK of the returned joints must reproduce every sample pose to this (metres, and the
#: rotation matrix entries).
FK_TOLERANCE = 1e-9
#: An exactly singular end sample is matched to the path this fraction of the way to its neighbour.
INSIDE_FRACTION = 1e-12
#: The QP keeps chi this far (radians) inside the ends of its feasible run, where it can.
RUN_END_MARGIN = 0.02
#: Halvings of a QP step tried before a round is given up.
LINE_SEARCH = 6


@dataclass(frozen=True)
class Candidate:
    """A branch that the corridor can follow: its row, the corridor's chi path (N,), the bounds
    (N,) of chi around it and the target (N,) the QP pulls to, radians; ``cost`` its rank;
    ``fixed`` the leading samples whose chi the QP keeps (the start; and the step that leaves
    a singular start)."""

    cost: float
    row: int
    chi_bar: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    target: np.ndarray
    fixed: int = 0


@dataclass(frozen=True)
class Outcome:
    """What :func:`verify` found: ``q`` (N, 7), ``psi`` (N,), ``chi`` (N,), ``failure`` (a
    sentence, "" if the path passed) and ``fast``, the sample intervals (indices k of samples
    k, k + 1) where a joint steps more than the jump threshold."""

    q: np.ndarray
    psi: np.ndarray
    chi: np.ndarray
    failure: str = ""
    fast: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def ok(self) -> bool:
        """True if every check passed."""
        return not self.failure


def _true_cost(samples, chi, q, target, weights, rho, bends) -> float:
    """The QP's objective at chi (N,) with the true joints q (N, 7) (not the linearisation)."""
    dq = wrap_angle(np.diff(q, axis=0))
    cost = float(np.sum(np.einsum("ij,ij->i", dq, dq) / rho))
    if len(chi) > 2:
        ws = 1.0 / (0.5 * (rho[:-1] + rho[1:])) ** 3
        cost += weights.smooth * float(np.sum(ws * (np.diff(chi, 2) - bends) ** 2))
    wp = np.concatenate(([rho[0]], 0.5 * (rho[:-1] + rho[1:]), [rho[-1]]))
    return cost + weights.pull * float(np.sum(wp * (chi - target) ** 2))


def largest_joint_step(q) -> float:
    """The largest joint step (radians) between consecutive rows of q (N, 7): plain differences
    (the robot's own values: a value that wraps a turn jumps by 2 pi)."""
    return float(np.abs(np.diff(q, axis=0)).max()) if len(q) > 1 else 0.0


def optimise(arm, samples, cand: Candidate, start, options) -> tuple:
    """(chi (N,), its joints q (N, 7), optimised): chi chosen by the QP on the candidate's branch
    (``optimised`` False where its first round found no answer: the candidate's chi as it
    was), re-linearised at most
    ``options.relinearize`` times (sequential QP: each step is kept only as far as it lowers the
    true objective, halving it up to ``LINE_SEARCH`` times), the start (row, chi0) fixed where
    given; the QP's sums weighed by the path's :attr:`~planner.CartesianPath.step_ratio`.

    (Tried on 2026-12-24 and not kept: bounding every joint's linearised step by the jump
    threshold in the QP, as constraint rows through OSQP or as weights that keep it banded, and
    a line search that takes no true step beyond it; on 2026-12-25 the same rows added only
    where the answer's true joints stepped beyond it. On the from-q0 suites none followed a line
    more; the bound cost 16-60% more planning time (the lazy rows 1.5-2x on the singular
    suites: they mended 11 of 1197 jump refusals, the others being turns by nearly pi across a
    near-singular arm angle), and the line search alone lengthened the timed motion of 14
    near-singular lines by 4% in all.)"""
    shrink = np.minimum(RUN_END_MARGIN, 0.25 * (cand.hi - cand.lo))
    qlo = np.minimum(cand.lo + shrink, cand.chi_bar)
    qhi = np.maximum(cand.hi - shrink, cand.chi_bar)
    chi = cand.chi_bar.copy()
    if start is not None:
        chi[0] = start[1]
    qlo[: cand.fixed] = qhi[: cand.fixed] = chi[: cand.fixed]
    signs = BRANCHES[cand.row]
    rho = samples.path.step_ratio
    q0 = options.q0 if start is not None else None

    def joints(x):
        """Joints (N, 7) at chi x; the start configuration itself at sample 0 when given."""
        return branch_joints(arm, samples.poses, wrap_angle(x - samples.c), samples.use_x, signs, first=q0)

    bends = switch_bends(samples.use_x, samples.phi, samples.c)  # (zeros without a reference switch)
    q_bar = joints(chi)
    f = _true_cost(samples, chi, q_bar, cand.target, options.weights, rho, bends)
    warm = {}  # the active set of one round starts the next's
    optimised = None
    for _ in range(options.relinearize):
        J = self_motion_rates(arm, q_bar)  # dq/dpsi at the current guess
        J = np.where(np.isfinite(J), J, 0.0)
        step = solve_arm_angle_qp(chi, q_bar, J, qlo, qhi, cand.target, options.max_psi_step, options.weights, rho, bends,
                                  warm) - chi
        optimised = not warm.get("unsolved") if optimised is None else optimised
        for _ in range(LINE_SEARCH):
            trial = chi + step
            q_t = joints(trial)
            f_t = _true_cost(samples, trial, q_t, cand.target, options.weights, rho, bends)
            if f_t <= f:
                break
            step = 0.5 * step
        else:
            break  # no step lowers the objective: chi is (locally) optimal
        chi, q_bar, f = trial, q_t, f_t
        if np.max(np.abs(step)) < 1e-10:
            break
    return chi, q_bar, optimised is not False


def _ends_from_inside(arm, samples, q, chi, row) -> np.ndarray:
    """q (N, 7) with an exactly singular first (last) sample's coupled joints matched to the path
    just after (before) it, as the timing's samples meet them, instead of to the next sample."""
    N = len(q)
    sines = pair_sines(arm, q[[0, -1]])
    if N < 2 or not np.any(sines < SINGULAR_SINE):
        return q
    q = q.copy()
    s = samples.path.s
    for end, other in ((0, 1), (N - 1, N - 2)):
        if not np.any(sines[0 if end == 0 else 1] < SINGULAR_SINE):
            continue
        f = INSIDE_FRACTION
        s_in = s[end] + f * (s[other] - s[end])
        chi_in = chi[end] + f * (chi[other] - chi[end])
        use_x = samples.use_x[end:end + 1]
        q_in = branch_joints(arm, samples.path.pose_at(np.array([s_in])), wrap_angle(chi_in - samples.c[end:end + 1]),
                             use_x, BRANCHES[row])
        q[end] = continue_through_singular(arm, np.stack([q[end], q_in[0]]))[0]
    return q


def verify(arm, samples, row, chi, q0, max_joint_step, branch=None, force=None, q=None) -> Outcome:
    """IK on branch ``row`` (or the per-sample signs ``branch`` (N, 3), with the singular
    samples ``force`` (N, 2)) at chi (N,) and the checks: every joint inside its limits, no
    joint step above ``max_joint_step`` radians, the arm's capsules out of the samples'
    keep-out zones, FK equal to every sample pose to
    ``FK_TOLERANCE`` (singular samples included: :mod:`planner.follow.crossings` locates
    them to rounding). ``q``: the
    joints at chi when already computed (by :func:`optimise`; the same call)."""
    psi = wrap_angle(chi - samples.c)
    if q is None:
        q = branch_joints(arm, samples.poses, psi, samples.use_x, BRANCHES[row] if branch is None else branch,
                          first=q0, force=force)
    if q0 is None and branch is None:
        q = _ends_from_inside(arm, samples, q, chi, row)
    inside = arm.within_limits(q)
    if not inside.all():
        return Outcome(q, psi, chi, f"joint limits violated at sample {int(np.flatnonzero(~inside)[0])}")
    steps = np.abs(np.diff(q, axis=0))  # (plain: a joint value that wraps a turn, at its window's edge, jumps)
    if steps.size and steps.max() > max_joint_step:
        k, j = np.unravel_index(np.argmax(steps), steps.shape)
        fast = np.flatnonzero(steps.max(axis=1) > max_joint_step)
        return Outcome(q, psi, chi, f"joint {arm.joint_label(j)} jumps {steps[k, j]:.3f} rad between samples {k} and {k + 1}", fast)
    if samples.keep_out:
        clear = body_clearance(arm, q, samples.keep_out, samples.body)
        if np.any(clear < 0):
            k, o = np.unravel_index(np.argmin(clear), clear.shape)
            return Outcome(q, psi, chi, f"the arm enters keep-out zone '{samples.keep_out[o].name}' at sample {int(k)} "
                                        f"(by {-clear[k, o] * 1e3:.1f} mm)")
    fk = arm.fk(q)
    poses = samples.poses
    err = max(np.abs(fk[:, :3, 3] - poses[:, :3, 3]).max(), np.abs(fk[:, :3, :3] - poses[:, :3, :3]).max())
    if err > FK_TOLERANCE:
        return Outcome(q, psi, chi, f"FK deviates from the path by {err:.2e}")
    return Outcome(q, psi, chi)
