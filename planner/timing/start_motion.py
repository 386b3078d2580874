"""The joint motion before the path from a start singular at the shoulder and the wrist
(:attr:`planner.follow.JointPath.start_motion`): the straight joint line from q0 to the
path's first sample, on which the TCP stays where it is (only one coupled pair turns, see
:mod:`planner.follow.reconfigure`), timed from rest to rest.

Ruckig times the line's fraction u in [0, 1] as one degree of freedom (offline ``calculate``,
sampled with the public ``Trajectory.at_time``; never ``intermediate_positions``) under the
joint limits divided by each joint's share of the line, ``|q0*_j - q0_j|``; the profile is
stretched to whole samples (as :mod:`planner.timing.fallback` does) and checked by finite
differences, its limits lowered until every sample is inside them.
"""

from __future__ import annotations

import math

import numpy as np
from ruckig import InputParameter, Result, Ruckig
from ruckig import Trajectory as RuckigTrajectory

from ..errors import TimingError
from .config import RateLimits
from .rates import sample_ratios, slowdown_needed

__all__ = ["start_motion_samples"]

#: Rounds of lowering the line's limits before the motion is refused.
ROUNDS = 8


def start_motion_samples(start_motion: np.ndarray, lim: RateLimits, dt: float, share: float) -> np.ndarray:
    """Joint samples (n, 7) every ``dt`` from rest at ``start_motion[0]`` (q0) on the straight line
    to ``start_motion[1]``, where the motion arrives at rest and stays two samples (the path's
    first sample, the next one, is not included); ``share`` of the limits ``lim`` is used. Raises :class:`TimingError` if
    Ruckig cannot time it."""
    q0, q1 = np.asarray(start_motion[0], float), np.asarray(start_motion[1], float)
    delta = q1 - q0
    moving = np.abs(delta) > 0
    if not np.any(moving):
        return np.zeros((0, 7))
    span = np.abs(delta[moving])
    limits = [share * float(np.min(x[moving] / span)) for x in (lim.v, lim.a, lim.j)]
    otg, inp = Ruckig(1), InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [1.0], [0.0], [0.0]
    for _ in range(ROUNDS):
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [limits[0]], [limits[1]], [limits[2]]
        traj = RuckigTrajectory(1)
        if otg.calculate(inp, traj) not in (Result.Working, Result.Finished):
            raise TimingError(f"Ruckig could not time the start's turn of a coupled joint pair (limits {limits})", kind="solver")
        n = max(math.ceil(traj.duration / dt - 1e-9), 1)
        u = np.array([traj.at_time(t)[0][0] for t in (np.arange(n + 1) * (traj.duration / n)).tolist()])
        u = np.clip(u, 0.0, 1.0)
        u[0], u[-1] = 0.0, 1.0
        q = q0 + u[:, None] * delta
        rest = np.vstack([np.repeat(q[:1], 3, axis=0), q, np.repeat(q[-1:], 3, axis=0)])  # at rest on both sides
        need = slowdown_needed(sample_ratios(rest, dt, lim))
        if need <= 1.0:  # two more rest samples: no finite difference spans this motion and the path's
            return np.vstack([q, q[-1:], q[-1:]])[:-1]
        limits = [limits[0] / need, limits[1] / need**2, limits[2] / need**3]
    raise TimingError("the start's turn of a coupled joint pair could not be timed within the joint limits", kind="solver")
