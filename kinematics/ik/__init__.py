"""Exact analytical inverse kinematics with the (dual) arm angle.

Public: :func:`inverse_kinematics` (all 8 solutions, :class:`IKResult`),
:func:`inverse_kinematics_branch` (one branch), :func:`continue_through_singular` (a joint
sequence made continuous through exactly singular shoulders and wrists). Modules:
``solve`` (entry points), ``batch`` (component-wise kernel), ``scalar`` (single-pose fast
path), ``singular`` (coupled joints), ``result`` (the result type).
"""

from .result import IKResult
from .singular import continue_through_singular
from .solve import inverse_kinematics, inverse_kinematics_branch

__all__ = ["IKResult", "inverse_kinematics", "inverse_kinematics_branch", "continue_through_singular"]
