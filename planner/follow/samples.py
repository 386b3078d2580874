"""Stage 1 of following: the pose geometry, the reference and the feasible arm angles of
every sample of a path (:class:`Samples`), and the refusal of a path that leaves the reach."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from kinematics.arm_angle import geometry_offset
from kinematics.errors import Status
from kinematics.geometry import self_motion_geometry
from kinematics.obstacles import ArmBody, arm_body
from kinematics.singular_neighbourhoods import away_from_singular

from ..errors import InfeasiblePathError
from ..path import CartesianPath
from .options import FollowOptions
from .references import chi_offsets, references_of

__all__ = ["Samples", "sample_path", "MAX_RUNS", "FEASIBILITY_CHUNK", "REFINE_PARTS", "MAX_REFINEMENTS", "MIN_STEP_RATIO", "REFINE_PROGRESS",
           "UNIFORM_PARTS", "UNIFORM_MAX_SAMPLES"]

#: Feasible runs kept per sample and branch.
MAX_RUNS = 6
#: Poses per call of the feasible sets (their intermediate arrays take ~10 kB a pose: chunks
#: keep the peak memory of a long path bounded).
FEASIBILITY_CHUNK = 2048

#: Where the joints of every candidate step beyond the jump threshold between two samples,
#: those intervals (and their neighbours) are cut into this many and the path planned again ...
REFINE_PARTS = 4
#: ... at most this many times, and never below this fraction of the default sampling step
#: (1/256 of 5 mm and 0.5 degrees: 0.02 mm and 0.002 degrees).
MAX_REFINEMENTS = 4
MIN_STEP_RATIO = 1.0 / 256
#: ... and only while each round shrinks the largest jump (below this fraction of the last's;
#: 0.75 stopped too early near singular starts: 25 instead of 34 of 50 near-singular lines).
REFINE_PROGRESS = 1.0
#: Last, a path refused for a jump is planned once more with every interval cut into this many
#: (where the local cuts went elsewhere: 5 of 24 refused near-singular and q6 = 0 lines of
#: ``benchmarks/planner.py`` are followed at 1 mm), if it has at most ``UNIFORM_MAX_SAMPLES``
#: samples (the retry costs about this many times the planning).
UNIFORM_PARTS = 5
UNIFORM_MAX_SAMPLES = 2000


@dataclass(frozen=True)
class Samples:
    """Per-sample arrays of a path: poses (N, 4, 4), use_x (N,) bool, phi and c (N,) radians
    (chi = psi + c), and the feasible runs (N, 8, MAX_RUNS) of psi per branch (inside the joint
    limits and, with keep-out zones, with the capsules of ``body`` grown by the clearance
    margin ``margin`` (m) out of every shape of ``keep_out``); ``away_lo``, ``away_hi`` the
    same runs away from the singular neighbourhoods (``|sin theta2|, |sin theta6| >= min_sine``,
    :mod:`kinematics.singular_neighbourhoods`), None where they would be the same runs (no
    sample comes that near a singularity) or were not asked for."""

    path: CartesianPath
    poses: np.ndarray
    use_x: np.ndarray
    phi: np.ndarray
    c: np.ndarray
    run_lo: np.ndarray
    run_hi: np.ndarray
    keep_out: tuple = ()
    body: ArmBody | None = None
    margin: float = 0.0
    away_lo: np.ndarray | None = None
    away_hi: np.ndarray | None = None

    def away(self) -> Samples | None:
        """These samples with the runs away from the singular neighbourhoods, or None."""
        return None if self.away_lo is None else replace(self, run_lo=self.away_lo, run_hi=self.away_hi, away_lo=None, away_hi=None)


def sample_path(arm, path: CartesianPath, opts: FollowOptions, away: bool = False) -> Samples:
    """Stage 1: geometry, references, chi offsets and feasible runs of every sample; with
    ``away``, also the runs away from the singular neighbourhoods (``opts.min_sine``)."""
    poses = path.poses
    geo = self_motion_geometry(arm, arm.flange_pose(poses), "z")
    bad = np.flatnonzero((geo.status != Status.OK) & (geo.status != Status.SINGULAR_REFERENCE))
    if len(bad):
        raise _unreachable(arm, path, geo, bad)
    use_x = references_of(geo, opts.switch_to_x, opts.switch_to_z)
    phi = geometry_offset(geo)  # Eq. (36), from the geometry at hand (arm.reference_offset recomputes it)
    run_lo = np.empty((len(poses), 8, MAX_RUNS))
    run_hi = np.empty((len(poses), 8, MAX_RUNS))
    body = arm_body(arm, opts.link_radius) if opts.keep_out else None
    grown = replace(body, upper=body.upper + opts.clearance_margin, fore=body.fore + opts.clearance_margin) if body else None
    sine = opts.min_sine if away else 0.0
    away_lo, away_hi = (np.empty_like(run_lo), np.empty_like(run_hi)) if sine else (None, None)
    cut = False
    for flag, ref in ((False, "z"), (True, "x")):
        rows = np.flatnonzero(use_x == flag)
        for part in np.array_split(rows, -(-len(rows) // FEASIBILITY_CHUNK)) if len(rows) else ():
            fa = arm.feasible_arm_angles(poses[part], ref, margin=opts.joint_margin, keep_out=opts.keep_out or None,
                                         link_radius=grown)
            run_lo[part], run_hi[part] = fa.runs(MAX_RUNS)
            if not sine:
                continue
            fa_away = away_from_singular(arm, poses[part], fa, sine)
            cut |= fa_away is not fa
            away_lo[part], away_hi[part] = fa_away.runs(MAX_RUNS) if fa_away is not fa else (run_lo[part], run_hi[part])
    return Samples(path, poses, use_x, phi, chi_offsets(use_x, phi), run_lo, run_hi, opts.keep_out, body,
                   opts.clearance_margin, away_lo if cut else None, away_hi if cut else None)


def _unreachable(arm, path: CartesianPath, geo, bad) -> InfeasiblePathError:
    """The refusal of a path that leaves the arm's reach: the first waypoint out of reach if a
    waypoint itself is, else the first sample; with its distance from the shoulder (m) and the
    arm's reach, and a hint when the numbers suggest millimetres given for metres."""
    out = np.flatnonzero(np.isin(path.sample_of_waypoint, bad))
    k = int(path.sample_of_waypoint[out[0]]) if len(out) else int(bad[0])
    where = (f"waypoint {int(out[0])} at {_xyz(path.poses[k, :3, 3])} m" if len(out) else
             f"sample {k} (s = {path.s[k]:.4f}, on the segment from waypoint {path.waypoint_of(k)}) at "
             f"{_xyz(path.poses[k, :3, 3])} m")
    if int(geo.status[k]) != Status.UNREACHABLE:
        why = Status.MESSAGES[int(geo.status[k])]
    else:
        near = float(np.hypot(arm.d3 - arm.d5, arm.d4))
        far = float(np.hypot(arm.d3 + arm.d5, arm.d4))
        dist = float(geo.w_norm[k])
        why = (f"its wrist centre would be {dist:.3f} m from the shoulder, and the {arm.name} reaches "
               f"{near:.3f} to {far:.3f} m")
        if dist > 10 * far:
            why += " (positions are metres: were millimetres given?)"
    return InfeasiblePathError(f"{where} is not reachable: {why}", sample=k, s=float(path.s[k]),
                               waypoint=int(out[0]) if len(out) else path.waypoint_of(k), reason="unreachable")


def _xyz(p) -> str:
    """A position as '(x, y, z)' with millimetre resolution."""
    return "(" + ", ".join(f"{float(v):.3f}" for v in p) + ")"
