"""The options of :func:`planner.follow_path`, validated once: :class:`FollowOptions`."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import numpy as np

from kinematics.branches import branch_index
from kinematics.errors import ArmangleError, InvalidArgumentError
from kinematics.geometry import AUTO_SWITCH_THRESHOLD
from kinematics.obstacles import arm_body, as_keep_out
from kinematics.validation import as_float_array, as_joints, is_integer, length, positive_number, sine_bound

from .elbow import parse_elbow
from .qp import QPWeights
from .references import SWITCH_TO_X, SWITCH_TO_Z

__all__ = ["FollowOptions", "PREFER"]

#: The values of :attr:`FollowOptions.prefer`.
PREFER = ("auto", "start", "middle")


@dataclass(frozen=True)
class FollowOptions:
    """How :func:`planner.follow_path` chooses the branch and the arm angle.

    Parameters
    ----------
    branch : (3,) signs (shoulder, elbow, wrist), a row index 0..7, or None
        Fix the branch; None chooses it (or takes it from q0).
    q0 : (7,) robot joint values or None
        Start configuration; must reproduce the first pose (1e-6 m / rad).
    preferred_psi : float, (M,) per waypoint, or None
        Elbow preference as psi_z (radians, in [-pi, pi]), interpolated along s; pulls the QP and
        the branch cost. None: with q0, stay near q0's arm angle; without, keep the arm angle
        in the middle of its feasible range.
    prefer : "auto", "start" or "middle"
        Without ``preferred_psi``, where the arm angle is pulled: "start" holds q0's arm angle
        (needs q0), "middle" keeps it in the middle of its feasible range; "auto" tries "start"
        and then "middle" with q0, "middle" without (``benchmarks/planner.py`` compares them).
    max_psi_step : float
        Largest change of the (continuous) arm angle between consecutive samples, radians, > 0.
    joint_margin : float
        The corridor keeps every joint this far (radians, >= 0) inside its limits.
    max_joint_step : float
        Largest accepted joint change between consecutive samples, radians (the jump check), > 0.
    min_sine : float
        With ``min_sine`` in (0, 1), the corridor first keeps ``|sin theta2|`` and
        ``|sin theta6|`` (shoulder and wrist) at least this: there no joint turns faster than
        ``1 / min_sine`` radians per radian of arm angle
        (:mod:`kinematics.singular_neighbourhoods`), and ``max_psi_step / max_joint_step``
        (0.25 with the defaults) guarantees that no step of the arm angle moves a joint beyond
        the jump threshold; where no branch follows the path that way, it passes through the
        neighbourhoods. 0 (the default): off (``benchmarks/planner.py``, its "min_sine" suite:
        on the from-q0 suites it followed no more lines, lengthened the motion of the lines it
        changed and cost planning time). A small value can do harm: where the path would pass
        through a singular point (the shoulder or wrist sign flips, the joints smooth through
        it), the path then skirts it at ``|sin| = min_sine``, where the pair turns at up to
        ``1 / min_sine`` per radian of arm angle (generic from-q0 line 32: 0.58 s timed
        through the wrist singular point, 5.8 s with ``min_sine=0.01``).
    weights : QPWeights
        Weights of the arm-angle QP.
    relinearize : int
        QP rounds (each re-linearised at the previous solution), >= 1.
    switch_to_x, switch_to_z : float
        Hysteresis of the reference choice on ``|w_hat x z0|``:
        ``AUTO_SWITCH_THRESHOLD < switch_to_x < switch_to_z < 1``.
    elbow : "up", "down", "left", "right", a point (3,) metres, a list of them (one per waypoint), or None
        Elbow preference in words (the base's +z, -z, +y, -y) or a target point (world): the
        arm angle that puts the elbow furthest that way (nearest the point) at each sample,
        blended between waypoints, pulls the QP and the branch cost as ``preferred_psi`` does
        (give one of the two).
    keep_out : shape or list of shapes
        Keep-out zones (:mod:`kinematics.obstacles`: ``Plane``, ``Sphere``, ``Box``,
        ``Cylinder``; world frame, metres) that the arm's capsules must stay out of.
    link_radius : float, (upper arm, forearm), ArmBody or None
        Capsule radii (metres) of the arm's body; None: the arm's default
        (:data:`kinematics.obstacles.DEFAULT_LINK_RADIUS`).
    clearance_margin : float
        The corridor keeps the capsules this much further (metres, >= 0) from every keep-out
        zone, so that the motion between samples stays clear too; the samples themselves are
        verified with the radii as given.
    """

    branch: object = None
    q0: np.ndarray | None = None
    preferred_psi: object = None
    prefer: str = "auto"
    max_psi_step: float = 0.05
    joint_margin: float = 0.01
    max_joint_step: float = 0.2
    min_sine: float = 0.0
    weights: QPWeights = field(default_factory=QPWeights)
    relinearize: int = 2
    switch_to_x: float = SWITCH_TO_X
    switch_to_z: float = SWITCH_TO_Z
    elbow: object = None
    keep_out: tuple = ()
    link_radius: object = None
    clearance_margin: float = 0.01

    def __post_init__(self):
        """Validate every option (raises :class:`InvalidArgumentError` naming it)."""
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if self.branch is not None:
            set_("branch", branch_index(self.branch))
        if self.q0 is not None:
            try:
                q0 = as_joints(self.q0, "q0")
            except ArmangleError as exc:
                raise InvalidArgumentError(str(exc), argument="q0") from exc
            if q0.shape != (7,):
                raise InvalidArgumentError(f"q0 must have shape (7,), got {q0.shape}", argument="q0")
            set_("q0", q0)
        if not isinstance(self.prefer, str) or self.prefer not in PREFER:
            raise InvalidArgumentError(f"prefer must be one of {', '.join(PREFER)}, got {self.prefer!r}", argument="prefer")
        if self.prefer == "start" and self.q0 is None:
            raise InvalidArgumentError('prefer="start" needs a start configuration q0', argument="prefer")
        for name in ("max_psi_step", "max_joint_step", "switch_to_x", "switch_to_z"):
            set_(name, positive_number(name, getattr(self, name)))
        set_("joint_margin", positive_number("joint_margin", self.joint_margin, allow_zero=True))
        set_("min_sine", sine_bound("min_sine", self.min_sine))
        if not AUTO_SWITCH_THRESHOLD < self.switch_to_x < self.switch_to_z < 1:
            raise InvalidArgumentError(
                f"need {AUTO_SWITCH_THRESHOLD:g} < switch_to_x < switch_to_z < 1, got {self.switch_to_x}, {self.switch_to_z}",
                argument="switch_to_x",
            )
        if not is_integer(self.relinearize) or self.relinearize < 1:
            raise InvalidArgumentError(f"relinearize must be an integer >= 1, got {self.relinearize!r}", argument="relinearize")
        set_("elbow", parse_elbow(self.elbow))
        if self.elbow is not None and self.preferred_psi is not None:
            raise InvalidArgumentError("give preferred_psi or elbow, not both", argument="elbow")
        set_("keep_out", as_keep_out(self.keep_out))
        if self.link_radius is not None:
            set_("link_radius", arm_body(None, self.link_radius))
        set_("clearance_margin", length("clearance_margin", self.clearance_margin, allow_zero=True))
        if not isinstance(self.weights, QPWeights):
            raise InvalidArgumentError(f"weights must be a QPWeights, got {self.weights!r}", argument="weights")

    def preferred_per_waypoint(self, n_waypoints: int) -> np.ndarray | None:
        """The preferred psi_z (n_waypoints,) radians, or None; a typed error if it does not fit."""
        if self.preferred_psi is None:
            return None
        try:
            pz = as_float_array(self.preferred_psi, "preferred_psi")
        except ArmangleError:
            pz = np.array(np.nan)
        if pz.ndim == 0:
            pz = np.full(n_waypoints, float(pz))
        if pz.shape != (n_waypoints,) or not np.all(np.isfinite(pz)):
            raise InvalidArgumentError(
                f"preferred_psi must be a finite scalar or one value per waypoint ({n_waypoints}), radians; "
                f"got {self.preferred_psi!r}", argument="preferred_psi",
            )
        if np.any(np.abs(pz) > np.pi + 1e-9):
            worst = float(pz[np.argmax(np.abs(pz))])
            raise InvalidArgumentError(
                f"preferred_psi must lie in [-pi, pi] radians, got {worst:g} (degrees given? {worst:g} deg = "
                f"{np.deg2rad(worst):.4f} rad)", argument="preferred_psi",
            )
        return pz

    @classmethod
    def build(cls, options: FollowOptions | None = None, **overrides) -> FollowOptions:
        """``options`` (or the defaults) with fields ``overrides`` replaced; an unknown name is a
        typed error that lists the valid ones."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise InvalidArgumentError(
                f"unknown option(s) {', '.join(unknown)} (valid: {', '.join(sorted(names))})", argument=unknown[0]
            )
        if options is None:
            return cls(**overrides)
        if not isinstance(options, cls):
            raise InvalidArgumentError(f"options must be a FollowOptions, got {options!r}", argument="options")
        return replace(options, **overrides) if overrides else options
