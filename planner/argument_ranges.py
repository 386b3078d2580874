"""The accepted ranges of :func:`planner.plan`'s numeric arguments that more than one stage
checks: the timing (:func:`planner.time_parameterize`) and the path files (before planning,
:mod:`planner.io.path_file`). A leaf module: both import it without importing each other."""

from __future__ import annotations

__all__ = ["DT_RANGE", "MAX_CARTESIAN_SPEED"]

#: The accepted sample periods, seconds: at most 50 ms (coarser samples would let
#: :meth:`planner.Trajectory.at` leave the path between them), at least 10 us.
DT_RANGE = (1e-5, 0.05)
#: The largest accepted ``cartesian_speed``, m/s (a TCP speed beyond it is no process speed;
#: the joint limits bind far below).
MAX_CARTESIAN_SPEED = 1000.0
