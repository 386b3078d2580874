"""The built-in demo paths under their original name (kept for the README's example):
see :mod:`planner.path.demo`."""

from .path.demo import arc_around_base, demo_waypoints, line_over_base

__all__ = ["arc_around_base", "line_over_base", "demo_waypoints"]
