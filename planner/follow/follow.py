"""Follow a Cartesian path with one consistent branch and an arm angle chosen by a QP:
:func:`follow_path` and the order of its attempts.

One attempt is :mod:`planner.follow.attempt`'s, stages 1-6: the samples' geometry and
feasible arm angles, the start, the corridor of every branch, their ranking, the QP with
verification (IK at every sample, every joint inside its limits, no joint step above
``max_joint_step``, FK equal to the pose), and the intervals where the joints jumped cut
finer. Without a start configuration that is all: its refusal is raised.

From q0 (the robot's current joints), :class:`_FromQ0` tries in this order, each named in
``JointPath.found_by`` ("a jump" is verification's refusal, not the exact sets'):

a. stages 1-5 with q0's arm angle held (``prefer="start"``), as sampled;
b. the greedy seed (:func:`planner.follow.greedy.from_greedy`): the greedy numerical
   follower's arm angles seed the QP (why this early: benchmarks/HISTORY.md, 2026-12-25);
c. after a jump only: stages 1-5 with the arm angle kept mid-range (``"middle"``), then stage
   6 with each of the two preferences, resumed from its refusal as sampled (not planned again
   from it: the same answers, bit for bit, the near-singular lines in 70% of the time). With
   ``preferred_psi``, ``elbow`` or ``prefer`` given, a and c are that one preference, refined;
d. after a jump: :func:`planner.follow.joint_grid.from_joint_grid`, the QP seeded with the
   arm angles of the least-joint-motion path on a grid of exact IK whose every step keeps
   every joint within ``max_joint_step`` (the corridor that sees what verification checks);
7. after a jump, if the path has at most ``UNIFORM_MAX_SAMPLES`` samples, none finer than
   ``UNIFORM_PARTS`` times the minimum step: the whole path with every interval cut into
   ``UNIFORM_PARTS``, the greedy seed and then the first preference with stage 6 (where the
   local cuts of stage 6 went after one jump while the path needed finer steps elsewhere);
8. the greedy seed once more, the path cut into ``GREEDY_PARTS`` where the greedy follower
   steps too far, while the step shrinks (a near-singular start's pair that swings within
   the first samples);
9. (:func:`_or_last_stages`, after a singular q0's turned starts too) after a jump, or after
   the exact sets' refusal next to a q0 near a singularity (``NEAR_SAMPLES``,
   ``NEAR_SINGULAR``; their rule that chi_k, chi_k+1 share a run of sample k): the joint
   grid, bridged;
10. last, after a jump or the exact sets' refusal, where the path passes a shoulder or wrist
    singular point: the joint grid across it (:mod:`planner.follow.grid_crossing`), onto the
    branch with that pair's sign flipped.

A singular q0's first step leaves it as the damped least squares step from q0 does
(:func:`planner.follow.start.leaving_chi`). A q0 singular at both pairs that no direction
leaves continuing both, or at one that a jump refuses from q0's own split, is followed from
a q0* that turns of the pair(s) reach with the TCP held (:func:`_follow_singular`,
:mod:`planner.follow.reconfigure`; ``JointPath.start_motion``). An arm with a joint range
wider than a turn is planned in that joint's window about q0, and once more a quarter turn
along where it blocks (:mod:`planner.follow.windows`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from kinematics import SRSArm
from kinematics.arm import as_arm
from kinematics.errors import InvalidArgumentError
from kinematics.geometry import self_motion_geometry
from kinematics.obstacles import body_clearance

from ..errors import InfeasiblePathError
from ..path import CartesianPath
from .attempt import attempt, follow_refining
from .greedy import from_greedy
from .grid_crossing import from_grid_crossing
from .joint_grid import bridged_after, from_joint_grid
from .joint_path import JointPath
from .options import FollowOptions
from .reconfigure import doubly_singular, reconfigured_starts, turned_starts
from .references import references_of
from .samples import MAX_REFINEMENTS, MIN_STEP_RATIO, UNIFORM_MAX_SAMPLES, UNIFORM_PARTS
from .start import start_rows
from .windows import in_windows_about

__all__ = ["follow_path"]


def follow_path(arm: SRSArm, path: CartesianPath, options: FollowOptions | None = None, **overrides) -> JointPath:
    """Plan joint values along ``path``: one branch, the arm angle chosen by a QP, verified.

    Parameters
    ----------
    arm : SRSArm
        The arm.
    path : CartesianPath
        The sampled Cartesian path (world <- TCP poses).
    options : FollowOptions or None
        The options (see :class:`~planner.follow.FollowOptions`); defaults if None.
    **overrides
        Fields of :class:`~planner.follow.FollowOptions` given by name (``branch``, ``q0``,
        ``preferred_psi``, ``prefer``, ``max_psi_step``, ``joint_margin``, ``max_joint_step``, ``weights``,
        ``relinearize``, ``switch_to_x``, ``switch_to_z``, ``elbow``, ``keep_out``, ``link_radius``,
        ``clearance_margin``).

    Returns the :class:`JointPath` (with the samples inserted where the joints moved too fast
    between the path's own, see the module docstring). Raises :class:`~planner.errors.InfeasiblePathError` (with the
    sample, s, waypoint and the blocking joints per branch) if no branch follows the path, and
    :class:`~kinematics.errors.InvalidArgumentError` for a bad option.
    """
    as_arm(arm)
    opts = FollowOptions.build(options, **overrides)
    if not isinstance(path, CartesianPath):
        raise InvalidArgumentError(f"path must be a CartesianPath, got {type(path).__name__}", argument="path")
    if opts.q0 is not None and opts.keep_out:
        clear = body_clearance(arm, opts.q0, opts.keep_out, opts.link_radius)
        if np.any(clear < 0):
            o = int(np.argmin(clear))
            raise InfeasiblePathError(f"the start configuration q0 puts the arm {-clear[o] * 1e3:.1f} mm inside keep-out zone "
                                      f"'{opts.keep_out[o].name}'", sample=0, s=0.0, waypoint=0, zones={(): [opts.keep_out[o].name]},
                                      reason="start configuration")
    if opts.q0 is None:
        return _follow_from(arm, path, opts)
    follow = _follow_singular if len(start_rows(arm, opts.q0)) > 1 else _follow_from
    jp, planning = in_windows_about(arm, opts.q0, lambda a: _or_last_stages(a, path, opts, follow))  # (ranges wider than a turn)
    return jp if planning is arm else replace(jp, joint_center=planning.joint_center.copy())


def _or_last_stages(arm, path: CartesianPath, opts: FollowOptions, follow) -> JointPath:
    """``follow(arm, path, opts)`` from q0, else stage 9, the joint grid with its steps bridged,
    else stage 10, the joint grid across the path's singular points."""
    try:
        return follow(arm, path, opts)
    except InfeasiblePathError as exc:
        jp = bridged_after(arm, path, opts, exc)
        if jp is None and exc.reason in ("verification", "joint limits"):
            jp = from_grid_crossing(arm, path, opts)
        if jp is None:
            raise
        return jp


def _follow_singular(arm, path: CartesianPath, opts: FollowOptions) -> JointPath:
    """From a singular q0 (exactly, at the shoulder, the wrist or both): at both, where no
    direction leaves q0 continuing both pairs, from the first q0* that a turn of one coupled
    pair reaches with the TCP held (:func:`~planner.follow.reconfigure.reconfigured_starts`)
    that plans; else from q0 itself, and where a jump refuses that (or no such q0* planned),
    from the first q0* that turns of the singular pairs reach (``turned_starts``) that a first
    try or the greedy seed follows (those of every start before the cascade of any);
    ``start_motion = [q0, q0*]``. If none does, q0's own refusal."""
    geo = self_motion_geometry(arm, arm.flange_pose(path.poses[:1]), "z")
    use_x0 = bool(references_of(geo, opts.switch_to_x, opts.switch_to_z)[0])
    starts, refusal = [], None
    if doubly_singular(arm, opts.q0):
        direct, starts = reconfigured_starts(arm, path, opts.q0, use_x0)
        starts = [] if direct else starts
    if not starts:
        try:
            return _follow_from(arm, path, opts)
        except InfeasiblePathError as exc:
            if exc.reason != "verification":
                raise
            refusal = exc
    jp = (_from_starts(arm, path, opts, starts, (0, 1))
          or _from_starts(arm, path, opts, turned_starts(arm, path, opts.q0, use_x0, opts.max_psi_step), (0, 1))
          or _from_starts(arm, path, opts, starts, (2,)))  # (the cheap tries of every start before a cascade)
    if jp is not None:
        return jp
    if refusal:
        raise refusal
    return _follow_from(arm, path, opts, grid=False)  # refused: q0's own reason (the grid added none on the suite)


def _from_starts(arm, path: CartesianPath, opts: FollowOptions, starts: list, kinds: tuple) -> JointPath | None:
    """The path from the first of ``starts`` (q0* (7,) each) that plans, with ``start_motion =
    [q0, q0*]``, by the attempts ``kinds`` in turn over every start: 0 its first try (its first
    preference, as sampled), 1 its greedy seed (what followed most of them on the suites), 2
    its whole cascade; None if none does."""
    attempts = (lambda o: _named(follow_refining(arm, path, _preferences(o)[0], 0), _preferences(o)),
                lambda o: from_greedy(arm, path, o),
                lambda o: _follow_from(arm, path, o, grid=False))  # (the joint grid followed none of these on the suite)
    for try_start in (attempts[k] for k in kinds):
        for q_star in starts:
            try:
                jp = try_start(replace(opts, q0=q_star))
            except InfeasiblePathError:
                continue
            if jp is not None:  # (the greedy seed's None: it did not follow)
                moved = q_star != opts.q0
                turned = TURNED[bool(moved[0] or moved[2]), bool(moved[4] or moved[6])]
                return replace(jp, start_motion=np.stack([opts.q0, q_star]), found_by=turned + (jp.found_by or "greedy seed"))
    return None


#: How ``JointPath.found_by`` begins where coupled pairs turned first (``start_motion``), by
#: whether the shoulder's pair (q1, q3) and the wrist's (q5, q7) moved.
TURNED = {(True, False): "shoulder pair turned first, ", (False, True): "wrist pair turned first, ",
          (True, True): "both pairs turned first, "}
#: How ``JointPath.found_by`` names the preferences tried from q0 with ``prefer="auto"``.
_PREFERENCE = {"start": "q0's arm angle held, ", "middle": "arm angle mid-range, "}


def _named(jp: JointPath, tries: list, i: int = 0, before: str = "") -> JointPath:
    """``jp`` (found by :func:`~planner.follow.attempt.follow_refining` with preference ``tries[i]``) with its
    ``found_by`` naming the preference where there was a choice, after ``before``."""
    return replace(jp, found_by=before + (_PREFERENCE[tries[i].prefer] if len(tries) > 1 else "") + jp.found_by)


def _preferences(opts: FollowOptions) -> list:
    """The options of each preference tried in turn: from q0 without a preference, holding q0's
    arm angle and then keeping it mid-range; else ``opts`` alone."""
    if opts.q0 is not None and opts.prefer == "auto" and opts.preferred_psi is None and opts.elbow is None:
        return [replace(opts, prefer="start"), replace(opts, prefer="middle")]
    return [opts]


def _follow_from(arm, path: CartesianPath, opts: FollowOptions, grid: bool = True) -> JointPath:
    """Stages 1-6; from q0 the attempts a-d, 7 and 8 of the module docstring in turn (d only
    if ``grid``). Raises the refusal of the first preference, refined."""
    if opts.q0 is None:
        return follow_refining(arm, path, opts, MAX_REFINEMENTS)
    cascade = _FromQ0(arm, path, opts)
    stages = (cascade.preferences, cascade.joint_grid, cascade.every_interval_cut, cascade.greedy_cut)
    for stage in stages if grid else stages[:1] + stages[2:]:
        jp = stage()
        if jp is not None:
            return jp
    raise cascade.refusal()


class _FromQ0:
    """The attempts from q0, in the module docstring's order: each method returns the
    :class:`JointPath` (its ``found_by`` naming the attempt) or None; the refusals are kept."""

    def __init__(self, arm, path: CartesianPath, opts: FollowOptions):
        self.arm, self.path, self.opts = arm, path, opts
        self.tries = _preferences(opts)
        self.errors: list = []
        self.memo: dict = {}  # (the greedy follower's joints on the path as sampled, for 8)

    @property
    def jumped(self) -> bool:
        """Whether a jump refused an attempt (else the exact sets did: finer steps cannot help)."""
        return any(e.reason == "verification" for e in self.errors)

    def refusal(self) -> InfeasiblePathError:
        """What is raised when every attempt fails: the first preference's refusal, refined
        (else the first refusal)."""
        n = len(self.tries)
        return self.errors[n] if len(self.errors) > n else self.errors[0]

    def preferences(self) -> JointPath | None:
        """a-c: each preference as sampled, the greedy seed after the first refusal, then each
        preference refined, resumed from its refusal as sampled; the exact sets' refusal ends
        them (it does not depend on the preference)."""
        tries = self.tries
        if len(tries) > 1:
            attempts = [(i, 0) for i in range(len(tries))] + [(i, MAX_REFINEMENTS) for i in range(len(tries))]
        else:
            attempts = [(0, MAX_REFINEMENTS)]
        as_sampled = {}  # a preference's refusal as sampled, where the refinement of it resumes
        for n, (i, rounds) in enumerate(attempts):
            try:
                if rounds == 0:
                    result = as_sampled[i] = attempt(self.arm, self.path, tries[i])
                    if isinstance(result, JointPath):
                        return replace(result, found_by=_PREFERENCE[tries[i].prefer] + "as sampled")
                    raise result[0]
                return _named(follow_refining(self.arm, self.path, tries[i], rounds, as_sampled.get(i)), tries, i)
            except InfeasiblePathError as exc:
                if exc.reason in ("start configuration", "unreachable"):
                    raise
                self.errors.append(exc)
            if n == 0:
                seeded = from_greedy(self.arm, self.path, self.opts, memo=self.memo)
                if seeded is not None:
                    return replace(seeded, found_by="greedy seed")
            if self.errors[-1].reason != "verification":
                return None
        return None

    def joint_grid(self) -> JointPath | None:
        """d: after a jump, the QP seeded by the joint grid."""
        seeded = from_joint_grid(self.arm, self.path, self.opts) if self.jumped else None
        return None if seeded is None else replace(seeded, found_by="joint grid")

    def every_interval_cut(self) -> JointPath | None:
        """7: after a jump, the path with every interval cut: the greedy seed, then the first
        preference refined (the other never followed what these two did not, on the suites)."""
        path = self.path
        coarse = MIN_STEP_RATIO * UNIFORM_PARTS * (1 - 1e-9)
        if not (self.jumped and path.n_samples <= UNIFORM_MAX_SAMPLES and np.all(path.step_ratio > coarse)):
            return None
        finer = path.refined(np.arange(path.n_samples - 1), UNIFORM_PARTS)
        seeded = from_greedy(self.arm, finer, self.opts)
        if seeded is not None:
            return replace(seeded, found_by="every interval cut, greedy seed")
        try:
            return _named(follow_refining(self.arm, finer, self.tries[0], MAX_REFINEMENTS), self.tries, 0,
                          "every interval cut, ")
        except InfeasiblePathError:
            return None

    def greedy_cut(self) -> JointPath | None:
        """8: the greedy seed with the path cut where the greedy follower stepped too far."""
        seeded = from_greedy(self.arm, self.path, self.opts, adaptive=True, memo=self.memo)
        return None if seeded is None else replace(seeded, found_by="greedy seed, cut where it stepped too far")
