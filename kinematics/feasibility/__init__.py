"""The exact set of joint-limit-feasible arm angles of a pose, for each of the 8 branches.

Public: :func:`feasible_arm_angles` (``method=`` "auto", "scalar", "events" or "parity"),
the result types :class:`FeasibleArmAngles` and :class:`ArmAngleIntervals`, and
:func:`joint_sinusoids` (every joint as a closed-form function of psi). Modules: ``solve``
(the entry point and its dispatcher), ``result``, ``sinusoids``, ``limits`` (tolerances and
the joint-arc table), ``scalar``, ``events`` and ``parity`` (the three methods).
"""

from .result import ArmAngleIntervals, FeasibleArmAngles
from .sinusoids import JointSinusoids, joint_sinusoids
from .solve import METHODS, feasible_arm_angles

__all__ = ["ArmAngleIntervals", "FeasibleArmAngles", "JointSinusoids", "joint_sinusoids", "feasible_arm_angles", "METHODS"]
