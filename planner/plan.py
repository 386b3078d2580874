"""The one call of a trajectory-generation API: waypoints in, a verified timed trajectory out."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from kinematics import SRSArm
from kinematics.arm import as_arm
from kinematics.obstacles import ArmBody, arm_body, body_clearance

from .errors import InfeasiblePathError
from .follow import FollowOptions, JointPath, follow_path
from .path import DEFAULT_ROTATION_STEP, DEFAULT_TRANSLATION_STEP, CartesianPath
from .timing import SpeedReport, TimingConfig, Trajectory, speed_report, time_parameterize
from .timing.parameterize import dwell_seconds

__all__ = ["Plan", "plan"]


@dataclass(frozen=True)
class Plan:
    """``path``: the :class:`JointPath`; ``trajectory``: the timed :class:`Trajectory`;
    ``cartesian``: the sampled :class:`CartesianPath`; ``arm``: the arm planned for;
    ``keep_out``: the keep-out zones it keeps clear of, ``body``: the arm's capsules
    (:class:`~kinematics.obstacles.ArmBody`, None without zones), ``clearance``: the least
    clearance (m) of the trajectory's samples from each zone (None without zones);
    ``report``: with a ``cartesian_speed``, the :class:`~planner.timing.SpeedReport` (the
    share of the path at that speed, and where and why it is slower)."""

    path: JointPath
    trajectory: Trajectory
    cartesian: CartesianPath
    arm: SRSArm
    keep_out: tuple = ()
    body: ArmBody | None = None
    clearance: np.ndarray | None = None
    report: SpeedReport | None = None


def plan(
    arm: SRSArm,
    waypoints: ArrayLike,
    *,
    translation_step: float = DEFAULT_TRANSLATION_STEP,
    rotation_step: float = DEFAULT_ROTATION_STEP,
    blend_radius: float | ArrayLike = 0.0,
    stop: ArrayLike | None = None,
    via: Mapping | None = None,
    center: Mapping | None = None,
    spline: bool = False,
    dwell: ArrayLike | None = None,
    dt: float = 0.001,
    speed_scale: float = 1.0,
    cartesian_speed: float | None = None,
    options: FollowOptions | None = None,
    timing: TimingConfig | None = None,
    **follow_options,
) -> Plan:
    """Plan and time a path through world <- TCP ``waypoints`` (M, 4, 4), metres.

    ``translation_step`` (m) and ``rotation_step`` (rad) sample the path, ``blend_radius``
    (m, a scalar or one per waypoint), ``stop`` (one boolean per waypoint) and ``via``
    ({waypoint: [x, y, z]}: an arc through that point into the waypoint) and ``center`` (the same,
    an arc about that centre) or ``spline`` (C2 splines through every waypoint, for dense
    paths) shape it; ``dwell`` (seconds, one per waypoint) keeps the arm at rest at a waypoint
    (a waypoint with a dwell is a stop) (:meth:`CartesianPath.from_poses`): the motion
    passes every blended waypoint without stopping and rests at the others; ``dt`` (s), ``speed_scale``, ``cartesian_speed``
    (m/s) and ``timing`` go to :func:`planner.time_parameterize`; ``options`` and
    ``follow_options`` (fields of :class:`FollowOptions` by name: ``branch``, ``q0``,
    ``preferred_psi``, ``max_psi_step``, ``joint_margin``, ...) to :func:`planner.follow_path`.
    Raises :class:`~planner.errors.PathError`, :class:`~planner.errors.InfeasiblePathError`,
    :class:`~planner.errors.TimingError` or :class:`~kinematics.errors.InvalidArgumentError`.
    """
    as_arm(arm)
    opts = FollowOptions.build(options, **follow_options)
    shape = dict(blend_radius=blend_radius, via=via, center=center, spline=spline)
    cart = CartesianPath.from_poses(waypoints, translation_step, rotation_step, stop=stop, **shape)
    if dwell is not None:  # a waypoint with a dwell is a stop
        rest = dwell_seconds(dwell, len(cart.waypoints)) > 0
        if np.any(rest & ~cart.stops):
            cart = CartesianPath.from_poses(waypoints, translation_step, rotation_step, stop=(cart.stops | rest).tolist(), **shape)
    jp = follow_path(arm, cart, opts)
    traj = time_parameterize(arm, jp, dt=dt, speed_scale=speed_scale, cartesian_speed=cartesian_speed, config=timing,
                             dwell=dwell)
    body = clearance = None
    if opts.keep_out:
        body = arm_body(arm, opts.link_radius)
        clearance = _check_clear(arm, traj, opts.keep_out, body)
        traj = replace(traj, keep_out=opts.keep_out, body=body)  # trajectory files record them
    report = None if cartesian_speed is None else speed_report(traj, cart, cartesian_speed, arm)
    return Plan(path=jp, trajectory=traj, cartesian=cart, arm=arm, keep_out=opts.keep_out, body=body, clearance=clearance,
                report=report)


def _check_clear(arm: SRSArm, traj: Trajectory, keep_out: tuple, body: ArmBody) -> np.ndarray:
    """The least clearance (m) of the trajectory's samples from each keep-out zone, when every
    sample keeps the arm's capsules out of every zone; else an :class:`InfeasiblePathError`
    names the first sample, its time and the zone."""
    clear = body_clearance(arm, traj.q, keep_out, body)
    if np.any(clear < 0):
        k, o = np.argwhere(clear < 0)[0]
        raise InfeasiblePathError(
            f"the timed trajectory enters keep-out zone '{keep_out[o].name}' at t = {traj.t[k]:.3f} s "
            f"(sample {int(k)}, by {-clear[k, o] * 1e3:.2f} mm): raise clearance_margin", sample=int(k),
            s=float(traj.s[k]), reason="keep-out")
    return clear.min(axis=0)
