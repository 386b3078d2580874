"""The one call of a trajectory-generation API: waypoints in, a verified timed trajectory out."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .follow import follow_path
from .joint_path import JointPath
from .path import DEFAULT_ROTATION_STEP, DEFAULT_TRANSLATION_STEP, CartesianPath
from .timing import time_parameterize
from .trajectory import Trajectory

__all__ = ["Plan", "plan"]


@dataclass(frozen=True)
class Plan:
    """``path``: the :class:`JointPath`; ``trajectory``: the timed :class:`Trajectory`;
    ``cartesian``: the sampled :class:`CartesianPath`; ``arm``: the arm planned for."""

    path: JointPath
    trajectory: Trajectory
    cartesian: CartesianPath
    arm: object


def plan(
    arm,
    waypoints,
    *,
    translation_step: float = DEFAULT_TRANSLATION_STEP,
    rotation_step: float = DEFAULT_ROTATION_STEP,
    dt: float = 0.001,
    speed_scale: float = 1.0,
    cartesian_speed: float | None = None,
    **follow_options,
) -> Plan:
    """Plan and time a path through world <- TCP ``waypoints`` (M, 4, 4).

    ``follow_options`` go to :func:`planner.follow_path` (``branch``, ``q0``,
    ``preferred_psi``, ``max_psi_step``, ``joint_margin``, ...). Raises
    :class:`~planner.errors.PathError`, :class:`~planner.errors.InfeasiblePathError` or
    :class:`~planner.timing.TimingError`.
    """
    cart = CartesianPath.from_poses(np.asarray(waypoints, dtype=float), translation_step, rotation_step)
    jp = follow_path(arm, cart, **follow_options)
    traj = time_parameterize(arm, jp, dt=dt, speed_scale=speed_scale, cartesian_speed=cartesian_speed)
    return Plan(path=jp, trajectory=traj, cartesian=cart, arm=arm)
