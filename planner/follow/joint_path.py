"""The planner's output before timing: one branch and one joint vector per path sample
(:class:`JointPath`), and the IK of one branch along a path (:func:`branch_joints`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline, make_interp_spline

from kinematics import SRSArm
from kinematics.angles import wrap_angle
from kinematics.arm import as_arm
from kinematics.branches import BRANCHES
from kinematics.ik import continue_through_singular
from kinematics.ik.singular import PAIRS, SINGULAR_SINE, pair_sines, pair_turn, turn_pair
from kinematics.validation import as_finite_array, as_index

from ..path import CartesianPath

__all__ = ["JointPath", "branch_joints", "joint_path_of", "START_BLEND"]

#: Next to a singular crossing, the joints are interpolated linearly over this fraction of the
#: sample interval (see :meth:`JointPath.configuration_at`).
START_BLEND = 1e-4
#: From a singular start, the joints are blended into IK's over this fraction of the first
#: interval (see ``JointPath._blend_start``).
START_SPREAD = 0.5
#: ... and at most to where the singular pair's middle joint has |sin| = this.
SPREAD_SINE = 1e-5
#: Samples of the neighbouring runs (of equal reference) that each run's arm-angle spline also
#: passes through, converted to the run's reference with ``phi``: the spline of the run after a
#: reference switch then continues the motion before it, and the joints keep their rates there.
SWITCH_PAD = 2
#: The degree of the arm-angle spline of a path through singular points (``crossings``).
#: There the coupled pair's angles are atan2 of two numbers that vanish linearly at the point,
#: each divided by s - s*, so a joint's k-th derivative in s depends on the arm angle's
#: (k + 1)-th: a cubic spline, whose third derivative jumps at its knots (one at every
#: crossing sample), gave the pair a step in d2q/ds2 there, an acceleration step, and the
#: timing slowed the whole stretch around it (generic line 84 of ``benchmarks/planner.py``:
#: jerk 32x its limit on the samples, timed 8.56 s; 2.52 s with a quintic; benchmarks/HISTORY.md).
CROSSING_DEGREE = 5


def _smoothstep(t):
    """The quintic smoothstep ``10 t^3 - 15 t^4 + 6 t^5`` (0 to 1 on [0, 1], its first and second
    derivatives 0 at both ends), elementwise."""
    return t**3 * (10.0 - 15.0 * t + 6.0 * t * t)


def branch_joints(arm: SRSArm, poses: np.ndarray, psi: np.ndarray, use_x: np.ndarray, branch: ArrayLike,
                  first: np.ndarray | None = None, force: np.ndarray | None = None) -> np.ndarray:
    """Joint values (N, 7) of one branch along a path: IK of poses (N, 4, 4) at arm angles
    psi (N,), about x0 where ``use_x`` (N,) else z0, made continuous through exactly singular
    samples (:func:`kinematics.ik.continue_through_singular`). ``branch``: a (shoulder,
    elbow, wrist) sign triple, a row index, or (N, 3) signs per sample (a path through singular
    points); ``first`` (7,): the joints of sample 0 (a start configuration), which the samples
    after it continue from; ``force`` (N, 2): see :func:`~kinematics.ik.continue_through_singular`."""
    q = np.empty((len(psi), 7))
    per_sample = np.ndim(branch) == 2
    rows = np.unique(branch, axis=0) if per_sample else [branch]
    for row in rows:
        on = np.all(np.asarray(branch) == row, axis=1) if per_sample else np.ones(len(psi), bool)
        for flag, ref in ((False, "z"), (True, "x")):
            m = on & (use_x == flag)
            if np.all(m):
                q = arm.ik_branch(poses, psi, row, ref)
            elif np.any(m):
                q[m] = arm.ik_branch(poses[m], psi[m], row, ref)
    if first is None:
        return continue_through_singular(arm, q, force)
    q[0] = first  # doubled, so that continuity never moves it
    if force is not None:
        force = np.concatenate([force[:1], force])
    return continue_through_singular(arm, np.concatenate([q[:1], q]), force)[1:]


@dataclass(frozen=True)
class JointPath:
    """A verified joint-space path following a :class:`~planner.path.CartesianPath`.

    Attributes
    ----------
    s : (N,) path parameter (:attr:`CartesianPath.s`: stretch index + fraction).
    poses : (N, 4, 4) world <- TCP sample poses.
    q : (N, 7) robot joint values, radians, all inside the joint limits.
    psi : (N,) arm angle of each sample, radians, about ``reference[k]``.
    reference : (N,) "z" or "x" per sample.
    branch : (3,) (shoulder, elbow, wrist) signs of the chain at the start (for the whole path
        unless it passes through a singular point: see ``branches``).
    arc_length : (N,) cumulative TCP translation, metres.
    chi : (N,) the arm angle made continuous across reference switches (psi plus a constant per
        run of equal references), radians; what the QP optimised.
    feasible_branches : (8,) bool, which branches could follow the path (rows of BRANCHES).
    cartesian : the :class:`~planner.path.CartesianPath` followed.
    start_slope : d chi / ds at s = 0 (radians per unit of s), or None: from a singular start
        configuration the slope by which the path leaves it (the coupled pair's split fixes
        it), which the arm-angle spline of :meth:`configuration_at` keeps.
    branches : (N, 3) or None, the branch of every sample where the path passes through a
        shoulder or wrist singularity (the sign of sin theta2 or sin theta6 flips there, the
        joints stay continuous); None if ``branch`` holds everywhere.
    crossings : (C,) or None, the samples at those singular points (located to rounding).
    start_motion : (2, 7) or None, [q0, q[0]]: from a start configuration q0 singular at the
        shoulder and the wrist at once, the turn of one coupled pair (the TCP held, on the
        straight joint line between them) to the first sample ``q[0]``, which the timing puts
        before the path (:mod:`planner.follow.reconfigure`); None otherwise (``q[0]`` is q0).
    phi : (N,) or None, ``psi_x - psi_z`` at each sample's pose (radians, Eq. (36)): with it,
        the arm angle between samples is interpolated per run of equal references, each run's
        spline through ``SWITCH_PAD`` samples of its neighbours converted to its reference, and
        blended from one run's to the next over the two sample intervals around a switch (a
        single spline of chi would bend the joints at every switch by d phi / ds there).
    found_by : str, which stage of :func:`~planner.follow.follow_path` found it (see its module
        docstring): ``"as sampled"`` (stages 1-5), ``"refined"`` (stage 6: intervals cut
        where the joints stepped too far), ``"greedy seed"`` or ``"joint grid"`` (the QP seeded
        by the greedy numerical follower or by the grid of exact IK, from q0), ``"greedy seed,
        cut where it stepped too far"`` (stage 8 from q0), ``"joint grid, bridged"`` (stage 9,
        samples inserted where a pair swings fast), ``"joint grid through singular points"``
        (stage 10, a change of branch at a singular point of the path; ``"around"`` where its
        grid path keeps q0's branch, a pair swinging fast near one), each prefixed
        ``"every interval cut, "`` after stage 7; from q0 with ``prefer="auto"`` the first two
        name the preference too (``"q0's arm angle held, as sampled"``, ``"arm angle
        mid-range, refined"``); ``"shoulder pair turned first, "`` (``"wrist pair"``,
        ``"both pairs"``) before it where the path starts after a turn of coupled pairs
        (``start_motion``). Empty where the path was not made by
        ``follow_path``.
    joint_center : (7,) or None, the centres of the joints' windows (``SRSArm.joint_center``,
        :mod:`kinematics.joint_windows`) the path was planned in, where they are not the arm's
        own: from a start q0, an arm with a joint range wider than a turn is planned with that
        joint's window centred at q0 (``SRSArm.centred_at``); :meth:`configuration_at` solves
        IK in the same windows. None: the arm's own.
    arm_angle_optimised : bool, whether the arm angle is the QP's answer; False where it is a
        seed's as it was (the corridor's, the greedy follower's or the joint grid's), verified
        like any other but not smoothed: the QP found no answer (neither its active sets nor
        OSQP), or was not run (the greedy follower's pass through a singular point). ``armangle
        plan`` says so.
    """

    s: np.ndarray
    poses: np.ndarray
    q: np.ndarray
    psi: np.ndarray
    reference: np.ndarray
    branch: np.ndarray
    arc_length: np.ndarray
    chi: np.ndarray
    feasible_branches: np.ndarray
    cartesian: CartesianPath | None = None
    start_slope: float | None = None
    branches: np.ndarray | None = None
    crossings: np.ndarray | None = None
    start_motion: np.ndarray | None = None
    phi: np.ndarray | None = None
    found_by: str = ""
    joint_center: np.ndarray | None = None
    arm_angle_optimised: bool = True

    def branch_of(self, k) -> np.ndarray:
        """(..., 3) the branch of samples k (the one of the interval that starts there): ``branch``
        everywhere, unless the path passes through singular points (``crossings``, sample
        indices), where the shoulder or wrist sign flips."""
        k = as_index(k, "k", self.n_samples)
        if self.branches is None:
            return np.broadcast_to(self.branch, k.shape + (3,))
        return self.branches[k]

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.s)

    @property
    def chi_offset(self) -> np.ndarray:
        """(N,) c with chi = psi + c (constant along each run of equal references)."""
        return self.chi - self.psi

    @cached_property
    def _runs(self) -> tuple:
        """(run index (N,) of every sample, [spline of chi over s per run]), built once: cubic,
        or of degree ``CROSSING_DEGREE`` on a path through singular points.

        One spline through every sample where the reference never switches (or ``phi`` is not
        known); else one per run of equal references, through the run's samples and up to
        ``SWITCH_PAD`` of each neighbour's, converted to the run's reference (psi_x = psi_z +
        phi) and its chi offset. The first spline's slope at s = 0 is ``start_slope`` when given."""
        ref = np.asarray(self.reference)
        run = np.concatenate([[0], np.cumsum(ref[1:] != ref[:-1])]) if self.phi is not None else np.zeros(len(ref), int)
        splines = []
        for r in range(int(run[-1]) + 1):
            a, b = np.flatnonzero(run == r)[[0, -1]]
            j = np.arange(max(0, a - SWITCH_PAD), min(self.n_samples - 1, b + 1 + SWITCH_PAD) + 1)
            chi = self.chi[j].copy()
            other = run[j] != r
            if np.any(other):
                phi = np.where(ref[a] == "x", self.phi[j], -self.phi[j])[other]
                c = self.chi[a] - self.psi[a]
                value = self.psi[j][other] + phi + c
                chi[other] = value + 2.0 * np.pi * np.round((self.chi[j][other] - value) / (2.0 * np.pi))
            clamped = a == 0 and self.start_slope is not None and len(j) >= 3
            spline = CubicSpline(self.s[j], chi, bc_type=((1, self.start_slope), "not-a-knot") if clamped else "not-a-knot")
            splines.append(self._through_crossings(spline, self.s[j], chi))
        return run, splines

    def _through_crossings(self, cubic: CubicSpline, s: np.ndarray, chi: np.ndarray):
        """On a path through singular points, the spline of degree ``CROSSING_DEGREE`` through
        the samples (s, chi) with the cubic's slope and curvature at both ends (so a singular
        start leaves by ``start_slope`` as before), else ``cubic`` itself."""
        if self.crossings is None or not len(self.crossings) or len(s) <= CROSSING_DEGREE:
            return cubic
        ends = [[(1, float(cubic(x, 1))), (2, float(cubic(x, 2)))] for x in (s[0], s[-1])]
        return make_interp_spline(s, chi, k=CROSSING_DEGREE, bc_type=(ends[0], ends[1]))

    @cached_property
    def _switch_blends(self) -> list:
        """[(s_lo, s_hi, run before, run after, spline of phi over s)] per reference switch at a
        sample k: the zone (s_{k-1}, s_{k+1}) where :meth:`_arm_angle` blends the two runs'
        splines (in the x reference; a zone that would overlap the one before is left out)."""
        run, splines = self._runs
        if len(splines) == 1:
            return []
        ref = np.asarray(self.reference)
        blends, last = [], -np.inf
        for k in np.flatnonzero(ref[1:] != ref[:-1]) + 1:
            lo, hi = k - 1, min(k + 1, self.n_samples - 1)
            if self.s[lo] < last:
                continue
            j = np.arange(max(0, lo - SWITCH_PAD), min(self.n_samples - 1, hi + SWITCH_PAD) + 1)
            blends.append((self.s[lo], self.s[hi], int(run[k - 1]), int(run[k]), CubicSpline(self.s[j], np.unwrap(self.phi[j]))))
            last = self.s[hi]
        return blends

    def configuration_at(self, arm: SRSArm, s: ArrayLike) -> np.ndarray:
        """Joint values (..., 7) at path parameters s (...): IK of the Cartesian path's pose at s
        with the arm angle interpolated smoothly (a cubic spline of chi over s per run of equal
        references, a quintic on a path through singular points, blended at a switch:
        :meth:`arm_angle_at`) on this path's branch, so the TCP
        is exactly on the path between samples too. At a sample's own s the
        planned joints ``q`` are returned (the same split of a singular shoulder or wrist);
        every joint in the window the path was planned in (``joint_center``)."""
        as_arm(arm)
        if self.joint_center is not None and not np.array_equal(arm.joint_center, self.joint_center):
            arm = arm.with_(joint_center=self.joint_center)
        return self._configuration(arm, np.clip(as_finite_array(s, "s"), self.s[0], self.s[-1]), True)

    def arm_angle_at(self, s: ArrayLike, arm: SRSArm | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(psi, reference) at path parameters s (...): the arm angle (radians) that
        :meth:`configuration_at` solves IK with, and its reference ("z" or "x") per entry. Next to
        a reference switch that needs phi at s: ``arm`` gives it exactly (as
        :meth:`configuration_at` has it); without it, a spline of the samples' phi (within
        5e-4 rad of it on the 14 switching lines measured on 2026-12-24)."""
        if arm is not None:
            as_arm(arm)
        s = np.clip(as_finite_array(s, "s"), self.s[0], self.s[-1])
        return self._arm_angle(s, self._interval(s), arm)

    def _arm_angle(self, s: np.ndarray, k: np.ndarray, arm: SRSArm | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(psi, reference) at clipped s in the intervals k: by the spline of each interval's run,
        and within a sample interval of a reference switch, in the x reference, the two runs'
        (the z run's converted with phi at s: exact with ``arm``, else a spline of the samples')
        blended by a quintic smoothstep, so the arm angle and the joints are twice continuously
        differentiable through the switch."""
        run, splines = self._runs
        if len(splines) == 1:
            return splines[0](s) - self.chi_offset[k], self.reference[k]
        chi = np.empty(np.shape(s))
        for r, spline in enumerate(splines):
            m = run[k] == r
            chi[m] = spline(s[m])
        psi, ref = chi - self.chi_offset[k], np.asarray(self.reference)[k]
        for lo, hi, ra, rb, phi in self._switch_blends:
            m = (s > lo) & (s < hi)
            if np.any(m):
                phi_s = phi(s[m]) if arm is None else arm.reference_offset(self.cartesian.pose_at(s[m]).reshape(-1, 4, 4))
                a, b = (self._run_psi_x(r, s[m], phi_s) for r in (ra, rb))
                t = (s[m] - lo) / (hi - lo)
                psi[m] = b + (1.0 - _smoothstep(t)) * wrap_angle(a - b)
                ref[m] = "x"
        return psi, ref

    def _run_psi_x(self, r: int, s: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """The arm angle about x (radians) at s (n,) by run r's spline (phi (n,): psi_x - psi_z at s)."""
        run, splines = self._runs
        i = int(np.flatnonzero(run == r)[0])
        psi = splines[r](s) - (self.chi[i] - self.psi[i])
        return psi if self.reference[i] == "x" else psi + phi

    def _interval(self, s: np.ndarray) -> np.ndarray:
        """Index (...) of the sample that starts the interval holding each (clipped) s."""
        return np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.n_samples - 1)

    def _configuration(self, arm: SRSArm, s: np.ndarray, blend: bool) -> np.ndarray:
        """:meth:`configuration_at` on clipped s, blending near singular samples if ``blend``."""
        k = self._interval(s)
        psi, reference = self._arm_angle(s, k, arm)
        use_x = np.asarray(reference) == "x"
        poses = self.cartesian.pose_at(s).reshape(-1, 4, 4)
        x = use_x.ravel()
        if self.branches is None:
            q = arm.ik_branch(poses, psi.ravel(), self.branch, "z")
            if np.any(x):
                q[x] = arm.ik_branch(poses[x], psi.ravel()[x], self.branch, "x")
        else:
            q = branch_joints(arm, poses, psi.ravel(), x, self.branches[k.ravel()])
        if s.ndim == 1:  # a sequence: continuous through exactly singular entries, as the planner's samples
            q = continue_through_singular(arm, q)
        at_sample = (self.s[k] == s).ravel()  # the planned samples themselves (singular splits included)
        q[at_sample] = self.q[k.ravel()[at_sample]]
        if blend and (self.start_slope is not None or self.crossings is not None):
            q = self._blend_singular(arm, s.ravel(), q)
        return q.reshape(s.shape + (7,))

    def _blend_singular(self, arm: SRSArm, s: np.ndarray, q: np.ndarray) -> np.ndarray:
        """q (n, 7) at s (n,) next to a singular sample: from a singular start, the split
        blended into IK's (:meth:`_blend_start`); on both sides of a crossing, the joints within
        START_BLEND of a sample interval interpolated linearly from that sample's planned
        joints, the singular joint and its coupled pair (:func:`_singular_joints`): there |sin|
        of the singular joint is below about 1e-7 and IK's split of the coupled pair loses its
        digits (the joints are smooth there; the TCP leaves the path by far less than 1e-9 m
        over so short a stretch). The other joints stay IK's: a wrist near its own singularity
        beside a shoulder crossing turns fast, and a straight line across its curve (d2q/ds2
        of 1e6) put a kink in its rates that the timing slowed the start for (2026-12-25)."""
        q = q.copy()
        if self.start_slope is not None:
            q = self._blend_start(arm, s, q)
        sides = []  # (sample, direction)
        for kc in ([] if self.crossings is None else self.crossings):
            sides += [(int(kc), -1), (int(kc), 1)]
        for kc, direction in sides:
            other = kc + direction
            if not 0 <= other < self.n_samples:
                continue
            sk, d = self.s[kc], START_BLEND * (self.s[other] - self.s[kc])  # d carries the direction
            near = (s - sk) * np.sign(d) > 0
            near &= np.abs(s - sk) < abs(d)
            if not np.any(near):
                continue
            qd = self._configuration(arm, np.array([sk + d, sk + 2 * d]) if d > 0 else np.array([sk + 2 * d, sk + d]), False)
            qd = qd[0] if d > 0 else qd[1]
            u = ((s[near] - sk) / d)[:, None]
            j = _singular_joints(arm, self.q[kc])
            q[np.ix_(near, j)] = self.q[kc, j] + u * (qd[j] - self.q[kc, j])
        return q

    def _blend_start(self, arm: SRSArm, s: np.ndarray, q: np.ndarray) -> np.ndarray:
        """q (n, 7) at s (n,) from a singular start with the split of each singular coupled pair
        (its turn along the null direction) blended over ``(0, b)`` from the line between the
        start's split and IK's at b to IK's, by a quintic smoothstep (twice differentiable where
        it meets IK); b is ``START_SPREAD`` of the first interval, or less, to where the pair's
        middle joint has |sin| = ``SPREAD_SINE``. IK's split is noisy there (a part in 10^7 where
        |sin| is 1e-8) and the split it continues with need not be the start's (1.7e-5 rad apart
        on q2 = 0 line 17 of ``benchmarks/planner.py``, which the timing could not time). The
        other joints are IK's; a turn of the pair moves the TCP by about |sin| times the turn."""
        b = self._start_spread(arm)
        near = (s > self.s[0]) & (s < self.s[0] + b)
        if not np.any(near):
            return q
        qb = self._configuration(arm, np.array([self.s[0] + b]), False)[0]
        t = (s[near] - self.s[0]) / b
        w = _smoothstep(t)
        q0, qn = self.q[0], q[near]
        theta0 = arm.to_chain(q0)
        for pair, (_, _, mid) in PAIRS.items():
            if abs(np.sin(theta0[mid])) < SINGULAR_SINE:  # the blended turn less IK's own
                qn = turn_pair(arm, qn, pair, (1.0 - w) * (t * pair_turn(arm, q0, qb, pair) - pair_turn(arm, q0, qn, pair)))
        q[near] = qn
        return q

    def _start_spread(self, arm: SRSArm) -> float:
        """b of :meth:`_blend_start` (units of s): the largest of ``START_SPREAD`` of the first
        interval halved up to 40 times at which every singular pair's middle joint has |sin| <=
        ``SPREAD_SINE`` (0 if none)."""
        span = START_SPREAD * (self.s[1] - self.s[0])
        trial = self.s[0] + span * 0.5 ** np.arange(40)
        sines = pair_sines(arm, self._configuration(arm, trial[:, None], False)[:, 0])
        singular = pair_sines(arm, self.q[0]) < SINGULAR_SINE
        ok = np.all(sines[:, singular] <= SPREAD_SINE, axis=1)
        return float(trial[np.argmax(ok)] - self.s[0]) if np.any(ok) else 0.0


def _singular_joints(arm: SRSArm, q: np.ndarray) -> list:
    """Robot joint indices of every singular middle joint of q (7,) (|sin| below
    ``SINGULAR_SINE``) and of its coupled pair (:data:`kinematics.ik.singular.PAIRS`)."""
    theta = arm.to_chain(q)
    return sorted(j for a, b, mid in PAIRS.values() if abs(np.sin(theta[mid])) < SINGULAR_SINE for j in (a, b, mid))


def joint_path_of(path: CartesianPath, smp, out, row: int, feasible_branches, slope=None, branches=None,
                  crossings=None) -> JointPath:
    """The :class:`JointPath` of a verified outcome ``out`` (q, psi, chi) on branch ``row``
    (or per-sample ``branches`` through ``crossings``) along ``path`` with the samples' arrays
    ``smp`` (poses, use_x); ``slope``: a singular start's."""
    return JointPath(
        s=path.s.copy(), poses=smp.poses, q=out.q, psi=out.psi, reference=np.where(smp.use_x, "x", "z"),
        branch=(BRANCHES[row] if branches is None else branches[0]).copy(), arc_length=path.arc_length.copy(),
        chi=out.chi, feasible_branches=feasible_branches, cartesian=path, start_slope=slope,
        branches=None if branches is None else branches.copy(), crossings=crossings, phi=smp.phi.copy(),
    )
