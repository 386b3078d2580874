"""The S-R-S arm: geometry of the canonical chain, joint maps, limits, base and tool.

:class:`SRSArm` holds the data and validates it once; its methods are thin fronts for the
algorithms of the other modules (FK and Jacobian in :mod:`kinematics.chain`, IK in
:mod:`kinematics.ik`, arm angles in :mod:`kinematics.arm_angle`, feasible sets in
:mod:`kinematics.feasibility`, self-motion derivatives in :mod:`kinematics.self_motion`).

Canonical chain (the paper's Table I, standard DH ``Rz(theta) Tz(d) Rx(alpha)``):

====  =========  ======  ===
link  alpha      a       d
====  =========  ======  ===
1     +90 deg    0       d1
2     +90 deg    0       0
3     -90 deg    0       d3
4     +90 deg    0       d4   (elbow offset along the joint-4 axis; < 0, 0 or > 0)
5     -90 deg    0       d5
6     +90 deg    0       0
7     0          0       d7
====  =========  ======  ===

The chain's joint variables ``theta`` enter with no offset. A real robot keeps its own
joint values ``q``: ``theta = wrap(sign * q + offset)``, wrapped to (-pi, pi], and ``q =
sign * (theta - offset)`` in the joint's window (:mod:`kinematics.joint_windows`: (-pi, pi]
where its limits lie within [-pi, pi]). Limits, rates and everything returned to users are in
the robot's joint values. Frames: the chain's frame 0 is the robot *base* frame; ``base`` (world <- base)
and ``tool`` (flange <- TCP) are optional rigid transforms; poses passed to and returned by
the arm are world <- TCP. Units: metres, radians, seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

from . import arm_angle as _arm_angle
from . import chain, self_motion
from .angles import wrap_about, wrap_angle
from .errors import ArmangleError, InvalidArgumentError, InvalidModelError, ShapeError
from .feasibility import FeasibleArmAngles, feasible_arm_angles
from .geometry import reference_attitude
from .ik import IKResult, inverse_kinematics, inverse_kinematics_branch
from .joint_windows import centred_at, windows
from .obstacles.clear_sets import keep_out_of
from .singular_neighbourhoods import away_from_singular
from .validation import (
    MAX_LENGTH,
    as_float_array,
    as_joint_array,
    as_joints,
    as_one_index,
    as_pose,
    finite_number,
    is_real_number,
    per_joint,
)

__all__ = ["SRSArm", "DEFAULT_JOINT_NAMES", "MIN_LINK", "RATE_RANGES", "as_arm"]

#: The joint names of an arm that gives none.
DEFAULT_JOINT_NAMES = tuple(f"q{j}" for j in range(1, 8))
#: The shortest upper arm ``d3`` and forearm ``d5``, metres (shorter ones are a unit error, and
#: d3 = d5 = 1e-300 underflowed the elbow triangle).
MIN_LINK = 1e-3
#: The accepted range of each joint rate limit, rad/s, rad/s^2, rad/s^3: far beyond any robot's
#: either way (1e300 overflowed the timing's squares, 1e-300 divided by zero).
RATE_RANGES = {"max_velocity": (1e-6, 1e3, "rad/s"), "max_acceleration": (1e-6, 1e6, "rad/s^2"),
               "max_jerk": (1e-3, 1e9, "rad/s^3")}


def as_arm(value, name: str = "arm") -> SRSArm:
    """``value`` if it is an :class:`SRSArm`, else :class:`InvalidArgumentError` naming ``name``."""
    if not isinstance(value, SRSArm):
        raise InvalidArgumentError(f"{name} must be an SRSArm, got {type(value).__name__}", argument=name)
    return value


def _four_by_four(value, name: str) -> np.ndarray:
    """``value`` as a float array (..., 4, 4) (not checked to be rigid), else a typed error naming ``name``."""
    a = as_float_array(value, name)
    if a.ndim < 2 or a.shape[-2:] != (4, 4):
        raise ShapeError(f"{name} must have shape (..., 4, 4), got {a.shape}")
    return a


def _frozen(a: np.ndarray) -> np.ndarray:
    """A read-only float copy of ``a``."""
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _rigid(value, name: str) -> np.ndarray | None:
    """``value`` validated as one 4x4 rigid transform (frozen), or None."""
    if value is None:
        return None
    try:
        T = as_pose(value, name)
    except ArmangleError as exc:
        raise InvalidModelError(f"{name} must be a 4x4 rigid transform: {exc}", field=name) from exc
    if T.shape != (4, 4):
        raise InvalidModelError(f"{name} must be a single 4x4 transform, got shape {T.shape}", field=name)
    if np.abs(T[:3, 3]).max() > MAX_LENGTH:
        raise InvalidModelError(f"{name}'s translation must be at most {MAX_LENGTH:g} m, got {np.abs(T[:3, 3]).max():.3g} m "
                                "(lengths are metres)", field=name)
    return _frozen(T)


def _joint_names(value) -> tuple:
    """``value`` validated as 7 distinct non-empty strings."""
    try:
        names = None if isinstance(value, str) or not hasattr(value, "__len__") else tuple(value)
    except TypeError:  # a 0-d array
        names = None
    if names is None or len(names) != 7:
        raise InvalidModelError(f"joint_names must be 7 strings, got {value!r}"[:200], field="joint_names")
    if not all(isinstance(n, str) and n.strip() for n in names):
        raise InvalidModelError(f"joint_names must be non-empty strings, got {list(names)!r}"[:200], field="joint_names")
    if len(set(names)) != 7:
        raise InvalidModelError(f"joint_names must be distinct, got {list(names)!r}"[:200], field="joint_names")
    return names


@dataclass(frozen=True, eq=False)
class SRSArm:
    """An immutable S-R-S arm (see the module docstring for the chain and conventions).

    Parameters
    ----------
    d1, d3, d4, d5, d7 : float
        Chain lengths in metres: shoulder height ``d1``, upper arm ``d3``, elbow offset
        ``d4`` (any sign), forearm ``d5``, flange distance from the wrist ``d7``; each at most
        ``MAX_LENGTH`` (1000 m) long, ``d3`` and ``d5`` at least ``MIN_LINK`` (1 mm).
    lower, upper : (7,) array
        Joint position limits in the robot's joint values, radians, ``lower < upper``, each
        within ``JOINT_VALUE_BOUND`` (4 pi) of 0; a range may lie beyond +-pi and be wider
        than a turn (see :mod:`kinematics.joint_windows`).
    max_velocity, max_acceleration, max_jerk : (7,) array or scalar
        Rate limits per joint (rad/s, rad/s^2, rad/s^3), each within its ``RATE_RANGES``
        (1e-6 to 1e3 rad/s, 1e-6 to 1e6 rad/s^2, 1e-3 to 1e9 rad/s^3).
    joint_sign, joint_offset : (7,) array
        Map from robot joint values to chain angles, ``theta = sign * q + offset``; signs are +-1.
    base : (4, 4) array or None
        World <- robot base rigid transform (None: identity), translation at most 1000 m.
    tool : (4, 4) array or None
        Flange (chain frame 7) <- TCP rigid transform (None: identity), translation at most 1000 m.
    name : str
        A label used in messages and previews.
    joint_names : sequence of 7 str
        The robot's names of its joints, in order (default ``q1`` .. ``q7``); trajectory files
        carry them (as a ROS ``JointTrajectory``'s ``joint_names``).
    approximation : float
        How far this model may be from the robot it was built from, metres: the largest TCP
        position difference from the source (e.g. a nearly S-R-S URDF, see
        :func:`kinematics.from_urdf`) over the joint ranges; 0 for an exact model.
    joint_center : (7,) array or None
        The centre of each joint's window ``(center - pi, center + pi]``, radians, the turn in
        which the arm reports the joint's values (IK, :meth:`from_chain`); None: 0 where the
        limits lie within [-pi, pi], else their middle (:mod:`kinematics.joint_windows`;
        :meth:`centred_at` moves the windows of ranges wider than a turn to a configuration).
    """

    d1: float
    d3: float
    d4: float
    d5: float
    d7: float
    lower: np.ndarray = field(default_factory=lambda: np.full(7, -np.deg2rad(170.0)))
    upper: np.ndarray = field(default_factory=lambda: np.full(7, np.deg2rad(170.0)))
    max_velocity: np.ndarray = field(default_factory=lambda: np.full(7, 1.5))
    max_acceleration: np.ndarray = field(default_factory=lambda: np.full(7, 6.0))
    max_jerk: np.ndarray = field(default_factory=lambda: np.full(7, 60.0))
    joint_sign: np.ndarray = field(default_factory=lambda: np.ones(7))
    joint_offset: np.ndarray = field(default_factory=lambda: np.zeros(7))
    base: np.ndarray | None = None
    tool: np.ndarray | None = None
    name: str = "srs-arm"
    joint_names: tuple = DEFAULT_JOINT_NAMES
    approximation: float = 0.0
    joint_center: np.ndarray | None = None
    # derived once in __post_init__ (not arguments): inverses of base and tool, the windows'
    # centres and planning ranges, and plain-float copies (sign, offset, lower, upper,
    # -2 sign offset, center) of the joint maps for the fast paths
    _base_inv: np.ndarray | None = field(init=False, repr=False, compare=False, default=None)
    _tool_inv: np.ndarray | None = field(init=False, repr=False, compare=False, default=None)
    _scalar_maps: tuple = field(init=False, repr=False, compare=False, default=())
    _center: np.ndarray | None = field(init=False, repr=False, compare=False, default=None)
    _window: np.ndarray | None = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        """Validate and freeze every field (raises :class:`InvalidModelError`)."""
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        for key in ("d1", "d3", "d4", "d5", "d7"):
            try:
                set_(key, finite_number(key, getattr(self, key)))
            except ArmangleError as exc:
                raise InvalidModelError(f"{exc} (metres)", field=key) from exc
            if abs(getattr(self, key)) > MAX_LENGTH:
                raise InvalidModelError(f"{key} must be at most {MAX_LENGTH:g} m long, got {getattr(self, key):.3g} m "
                                        "(lengths are metres)", field=key)
        if self.d3 < MIN_LINK or self.d5 < MIN_LINK:
            raise InvalidModelError(f"d3 and d5 must be at least {MIN_LINK * 1e3:g} mm, got d3={self.d3:.6g}, "
                                    f"d5={self.d5:.6g} m", field="d3" if self.d3 < MIN_LINK else "d5")
        for key in ("lower", "upper", "max_velocity", "max_acceleration", "max_jerk", "joint_sign", "joint_offset"):
            try:
                arr = per_joint(getattr(self, key), key)
            except ArmangleError as exc:
                raise InvalidModelError(str(exc), field=key) from exc
            set_(key, _frozen(arr))
        if np.any(self.lower >= self.upper):
            j = int(np.argmax(self.lower >= self.upper))
            raise InvalidModelError(
                f"joint {j + 1}: lower limit {self.lower[j]:.6g} rad is not below upper limit {self.upper[j]:.6g} rad", field="lower"
            )
        self._set_windows()
        for key, (lo, hi, unit) in RATE_RANGES.items():
            arr = getattr(self, key)
            if np.any(arr <= 0):
                j = int(np.argmax(arr <= 0))
                raise InvalidModelError(f"{key} of joint {j + 1} must be positive, got {arr[j]}", field=key)
            if np.any((arr < lo) | (arr > hi)):
                j = int(np.argmax((arr < lo) | (arr > hi)))
                raise InvalidModelError(f"{key} of joint {j + 1} must be within [{lo:g}, {hi:g}] {unit}, got {arr[j]:.3g}",
                                        field=key)
        if np.any(np.abs(self.joint_offset) > 2.0 * np.pi):
            j = int(np.argmax(np.abs(self.joint_offset) > 2.0 * np.pi))
            raise InvalidModelError(f"joint_offset of joint {j + 1} must be within [-2 pi, 2 pi] radians, got {self.joint_offset[j]:g}",
                                    field="joint_offset")
        if not np.all(np.abs(self.joint_sign) == 1.0):
            raise InvalidModelError(f"joint_sign entries must be +1 or -1, got {self.joint_sign}", field="joint_sign")
        set_("joint_names", _joint_names(self.joint_names))
        if not (is_real_number(self.approximation) and self.approximation >= 0):
            raise InvalidModelError(f"approximation must be a finite number of metres >= 0, got {self.approximation!r:.60}",
                                    field="approximation")
        set_("approximation", float(self.approximation))
        if not isinstance(self.name, str):
            raise InvalidModelError(f"name must be a string, got {type(self.name).__name__}", field="name")
        set_("base", _rigid(self.base, "base"))
        set_("tool", _rigid(self.tool, "tool"))
        set_("_base_inv", None if self.base is None else _frozen(np.linalg.inv(self.base)))
        set_("_tool_inv", None if self.tool is None else _frozen(np.linalg.inv(self.tool)))
        # k = -2 sign offset: the robot-value shift of a negated chain angle (-theta -> k - q)
        set_("_scalar_maps", tuple(a.tolist() for a in (
            self.joint_sign, self.joint_offset, self.lower, self.upper, -2.0 * self.joint_sign * self.joint_offset,
            self._center)))

    def _set_windows(self):
        """The windows' centres and planning ranges, checked (:func:`kinematics.joint_windows.windows`)."""
        center, lo, hi = windows(self.lower, self.upper, self.joint_center)
        object.__setattr__(self, "_center", _frozen(center))
        object.__setattr__(self, "_window", _frozen(np.stack([lo, hi])))
        if self.joint_center is not None:
            object.__setattr__(self, "joint_center", self._center)

    def joint_label(self, j: int) -> str:
        """The name of joint ``j`` (0-based) in messages and plots: ``"q4"``, followed by the
        robot's own name where it has one (``"q4 (iiwa_joint_4)"``)."""
        j = as_one_index(j, "j", 7)
        label = f"q{j + 1}"
        own = self.joint_names[j]
        return label if own == label else f"{label} ({own})"

    # ----- joint maps -------------------------------------------------------------
    @property
    def d(self) -> np.ndarray:
        """The chain's d column (7,), metres."""
        return np.array([self.d1, 0.0, self.d3, self.d4, self.d5, 0.0, self.d7])

    def to_chain(self, q: ArrayLike) -> np.ndarray:
        """Robot joint values (..., 7) -> chain angles (..., 7), wrapped to (-pi, pi] (NaN where not finite)."""
        return wrap_angle(self.joint_sign * as_joint_array(q, "q") + self.joint_offset)

    def from_chain(self, theta: ArrayLike) -> np.ndarray:
        """Chain angles (..., 7) -> robot joint values (..., 7), each in its joint's window (to
        (-pi, pi] where the limits lie within [-pi, pi]; NaN where not finite)."""
        return self.wrap_joints(self.joint_sign * (as_joint_array(theta, "theta") - self.joint_offset))

    def wrap_joints(self, q: ArrayLike) -> np.ndarray:
        """Joint values (..., 7) moved by whole turns into each joint's window
        ``(center - pi, center + pi]`` (:mod:`kinematics.joint_windows`), radians."""
        return wrap_about(as_joint_array(q, "q"), self._center)

    @property
    def joint_window(self) -> np.ndarray:
        """(2, 7): the planning range of each joint, its limits inside its window (lower; upper), radians."""
        return self._window

    def centred_at(self, q: ArrayLike) -> SRSArm:
        """A copy with the window of each range wider than a turn moved to hold joint values ``q``
        (7,) (:func:`kinematics.joint_windows.centred_at`); this arm itself where none moves."""
        if (q := as_joints(q, "q")).shape != (7,):
            raise InvalidArgumentError(f"q must be 7 finite joint values, got shape {q.shape}", argument="q")
        center = centred_at(self.lower, self.upper, self._center, q)
        return self if np.array_equal(center, self._center) else replace(self, joint_center=center)

    def within_limits(self, q: ArrayLike, margin: ArrayLike = 0.0) -> np.ndarray:
        """(...) bool: every joint of ``q`` (..., 7) inside [lower + margin, upper - margin] (NaN: False)."""
        q = as_joint_array(q, "q")
        m = per_joint(margin, "margin")
        with np.errstate(invalid="ignore"):
            return np.all((q >= self.lower + m) & (q <= self.upper - m), axis=-1)

    # ----- world/base/flange/TCP ---------------------------------------------------
    def flange_pose(self, pose: ArrayLike) -> np.ndarray:
        """World <- TCP pose(s) (..., 4, 4) -> base <- flange (the chain's frame 7)."""
        T = _four_by_four(pose, "pose")
        if self.base is not None:
            T = self._base_inv @ T
        if self.tool is not None:
            T = T @ self._tool_inv
        return T

    def tcp_pose(self, flange: ArrayLike) -> np.ndarray:
        """Base <- flange pose(s) (..., 4, 4) -> world <- TCP."""
        T = _four_by_four(flange, "flange")
        if self.tool is not None:
            T = T @ self.tool
        if self.base is not None:
            T = self.base @ T
        return T

    # ----- kinematics (implemented in the method's modules) -------------------------
    def fk(self, q: ArrayLike) -> np.ndarray:
        """TCP pose(s) (..., 4, 4) in the world frame for joint values ``q`` (..., 7), radians."""
        return chain.forward_kinematics(self, q)

    def sew(self, q: ArrayLike) -> np.ndarray:
        """Shoulder, elbow and wrist points (..., 3, 3) (rows S, E, W) in the world frame, metres."""
        return chain.shoulder_elbow_wrist(self, q)

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Geometric Jacobian (..., 6, 7) of the TCP in the world frame, rows [linear; angular]."""
        return chain.jacobian(self, q)

    def arm_angle(self, q: ArrayLike, reference: str = "auto") -> np.ndarray:
        """Arm angle (...) of joint values ``q`` (..., 7) about the reference ``"auto"``, ``"z"`` or ``"x"``."""
        return _arm_angle.arm_angle(self, q, reference)

    def dual_arm_angle(self, q: ArrayLike) -> np.ndarray:
        """(..., 2) array of (psi_z, psi_x), radians."""
        return _arm_angle.dual_arm_angle(self, q)

    def branch(self, q: ArrayLike) -> np.ndarray:
        """(..., 3) signs (+1/-1) of the chain's (theta2, theta4, theta6): shoulder, elbow, wrist."""
        return _arm_angle.branch(self, q)

    def reference_attitude(self, pose: ArrayLike, reference: str = "auto") -> np.ndarray:
        """0R3 at psi = 0 (..., 2, 3, 3) for the elbow solutions (theta4 < 0, theta4 > 0)."""
        return reference_attitude(self, pose, reference)

    def reference_offset(self, pose: ArrayLike) -> np.ndarray:
        """phi (...) with psi_x = psi_z + phi (Eq. 36), radians."""
        return _arm_angle.reference_offset(self, pose)

    def ik(self, pose: ArrayLike, psi: ArrayLike, reference: str = "auto") -> IKResult:
        """All 8 joint solutions for TCP pose(s) (..., 4, 4) and arm angle(s) psi (...); see :func:`kinematics.ik.inverse_kinematics`."""
        return inverse_kinematics(self, pose, psi, reference)

    def ik_branch(self, pose: ArrayLike, psi: ArrayLike, branch: ArrayLike, reference: str = "auto") -> np.ndarray:
        """Joint values (..., 7) of one branch (a sign triple or a row index) for TCP pose(s)
        (..., 4, 4) and arm angle(s) psi (...), NaN where unsolvable; see
        :func:`kinematics.ik.inverse_kinematics_branch`."""
        return inverse_kinematics_branch(self, pose, psi, branch, reference)

    def feasible_arm_angles(
        self, pose: ArrayLike, reference: str = "auto", margin: ArrayLike = 0.0, method: str = "auto",
        keep_out=None, link_radius=None, min_sine: float = 0.0,
    ) -> FeasibleArmAngles:
        """Feasible arm angles for each of the 8 branches: inside the joint limits (see
        :func:`kinematics.feasibility.feasible_arm_angles`) and, with ``keep_out`` (a shape or a
        list of :mod:`kinematics.obstacles` shapes), with the arm's capsules of ``link_radius``
        (metres: a number, a pair (upper arm, forearm) or an ``ArmBody``; None: the arm's
        default) out of every shape (see :mod:`kinematics.obstacles.clear_sets` for which
        cases are exact and which certified); with ``min_sine`` in (0, 1), also where
        ``|sin theta2|`` and ``|sin theta6|`` are at least ``min_sine``, away from the shoulder
        and wrist singularities (:mod:`kinematics.singular_neighbourhoods`)."""
        fa = feasible_arm_angles(self, pose, reference, margin, method)
        if keep_out is not None or link_radius is not None:
            fa = keep_out_of(self, pose, fa, keep_out, link_radius)
        return away_from_singular(self, pose, fa, min_sine)

    def self_motion_derivative(self, pose: ArrayLike, psi: ArrayLike, reference: str = "auto", order: int = 1) -> np.ndarray:
        """d^order q / d psi^order (..., 8, 7) at (pose, psi); see :func:`kinematics.self_motion.self_motion_derivative`."""
        return self_motion.self_motion_derivative(self, pose, psi, reference, order)

    def self_motion_derivatives(self, pose: ArrayLike, psi: ArrayLike, reference: str = "auto", order: int = 1) -> np.ndarray | tuple:
        """Deprecated (returns a tuple for ``order=2``): use :meth:`self_motion_derivative`."""
        return self_motion.self_motion_derivatives(self, pose, psi, reference, order)

    def with_(self, **changes) -> SRSArm:
        """A copy with some fields replaced (validated again)."""
        return replace(self, **changes)

    def __repr__(self) -> str:
        """Name and lengths."""
        return (
            f"SRSArm(name={self.name!r}, d1={self.d1}, d3={self.d3}, d4={self.d4}, d5={self.d5}, d7={self.d7})"
        )
