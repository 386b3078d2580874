"""Numerical IK by damped least squares: the greedy baseline that analytical following is
measured against, and the first step away from a singular start.

:func:`dls_ik` moves joint values towards one pose with damped least squares on the arm's
Jacobian; :func:`greedy_follow` follows a sequence of poses from a start configuration, each
sample seeded from the previous one (what numerical path following does: MoveIt's
computeCartesianPath, rtb's ``ik_LM`` in a loop, pinocchio's CLIK). Robot joint values in
radians, poses world <- TCP (4, 4) in metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from .angles import wrap_angle
from .arm import SRSArm
from .errors import InvalidArgumentError
from .validation import as_joints, as_pose, is_integer, positive_number

__all__ = ["dls_ik", "greedy_follow", "GreedyResult"]


def _twist_error(target: np.ndarray, T: np.ndarray) -> np.ndarray:
    """(6,) [position error (m); rotation error (rad)], world frame: the rotation error is
    ``sin(angle) axis`` of ``R = target_R T_R^T`` (cheap, and zero exactly where R = I) for
    angles below 90 degrees, the rotation vector beyond (where the sine would stall)."""
    R = target[:3, :3] @ T[:3, :3].T
    if np.trace(R) > 1.0:  # angle < 90 degrees
        rot = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    else:
        rot = Rotation.from_matrix(R).as_rotvec()
    return np.concatenate([target[:3, 3] - T[:3, 3], rot])


def dls_ik(arm: SRSArm, pose: ArrayLike, seed: ArrayLike, damping: float = 1e-3, tol: float = 1e-12,
           max_iter: int = 50, clamp: bool = False) -> tuple:
    """Joint values reaching ``pose`` (4, 4) from ``seed`` (7,) by damped least squares.

    Each iteration solves ``dq = J^T (J J^T + damping^2 I)^-1 e`` for the TCP error e
    (metres; radians); with ``clamp`` the joints are clamped to the limits after each step.
    Returns ``(q (7,), iterations, converged)``, converged when ``|e| < tol``.
    """
    T = as_pose(pose, "pose")
    q = as_joints(seed, "seed").astype(float).copy()
    if T.shape != (4, 4) or q.shape != (7,):
        raise InvalidArgumentError(f"pose must be (4, 4) and seed (7,), got {T.shape} and {q.shape}", argument="pose")
    lam2 = positive_number("damping", damping, allow_zero=True) ** 2
    positive_number("tol", tol)
    max_iter = _count("max_iter", max_iter)
    for it in range(max_iter):
        e = _twist_error(T, arm.fk(q))
        if np.linalg.norm(e) < tol:
            return q, it, True
        J = arm.jacobian(q)
        q = q + J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(6), e)
        if clamp:
            q = np.clip(q, arm.lower, arm.upper)
    return q, max_iter, bool(np.linalg.norm(_twist_error(T, arm.fk(q))) < tol)


def _between(T_a: np.ndarray, T_b: np.ndarray):
    """u -> the pose at fraction u from T_a to T_b (straight line, slerp)."""
    rel = Rotation.from_matrix(T_a[:3, :3].T @ T_b[:3, :3]).as_rotvec()

    def at(u: float) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = T_a[:3, :3] @ Rotation.from_rotvec(u * rel).as_matrix()
        T[:3, 3] = T_a[:3, 3] + u * (T_b[:3, 3] - T_a[:3, 3])
        return T

    return at


@dataclass(frozen=True)
class GreedyResult:
    """What :func:`greedy_follow` did: ``q`` (N, 7) (the samples reached; fewer than N where
    it stopped), ``ok`` (every sample reached within the limits and the jump threshold),
    ``reason`` (why not, "" if ok), ``stop`` (the kind: "", "not reached", "step", "limits" or
    "branch") and ``step`` (the largest joint step into the sample it stopped at, radians; NaN
    if ok)."""

    q: np.ndarray
    ok: bool
    reason: str = ""
    stop: str = ""
    step: float = float("nan")


def _count(name: str, value) -> int:
    """``value`` as an int >= 1, else a typed error naming ``name``."""
    if not is_integer(value) or value < 1:
        raise InvalidArgumentError(f"{name} must be an integer >= 1, got {value!r}", argument=name)
    return int(value)


def _sign_flips(arm, q_a, q_b) -> bool:
    """True if sin(theta2) or sin(theta6) changes sign from q_a to q_b (a branch change), or
    q_a is exactly singular (|sin| < 1e-9: the step leaves a singular configuration, whose
    coupled pair's split may not continue into q_b)."""
    sa, sb = np.sin(arm.to_chain(q_a)[[1, 5]]), np.sin(arm.to_chain(q_b)[[1, 5]])
    return bool(np.any(sa * sb < 0) or np.any(np.abs(sa) < 1e-9))


def _continuous_between(arm, pose_at, u_a, u_b, q_a, q_b, levels, **kw) -> bool:
    """True if the DLS continuation from q_a over 2^levels + 1 poses between the path
    parameters u_a and u_b reaches q_b with steps that shrank with the spacing (a pass through
    a singular point), not with one step as large as before (a jump over a near-singular swing)."""
    coarse = float(np.abs(wrap_angle(q_b - q_a)).max())
    u = np.linspace(u_a, u_b, 2**levels + 1)
    q, worst = q_a, 0.0
    for k in range(1, len(u)):
        nxt, _, ok = dls_ik(arm, pose_at(u[k]), q, **kw)
        if not ok:
            return False
        worst = max(worst, float(np.abs(wrap_angle(nxt - q)).max()))
        q = nxt
    return bool(np.abs(wrap_angle(q - q_b)).max() < 1e-6 and worst <= 0.05 * coarse)


def greedy_follow(arm: SRSArm, poses: ArrayLike, q0: ArrayLike, max_joint_step: float = 0.2, margin: float = 0.0,
                  tol: float = 1e-10, damping: float = 1e-3, max_iter: int = 50, levels: int | None = 8) -> GreedyResult:
    """Follow poses (N, 4, 4) from q0 (7,) with :func:`dls_ik`, each sample seeded from the last.

    Succeeds when every sample converges (``tol``), stays ``margin`` radians inside the joint
    limits and no joint steps more than ``max_joint_step`` radians between samples; and, where
    the branch changes (sin theta2 or sin theta6 changes sign) between two samples or a step
    leaves an exactly singular configuration, the
    continuation over ``2^levels`` poses between them (on the straight line and slerp between
    the two poses) shows a continuous pass, not a jump over the singularity (``levels=None``
    skips that check: the planner does, as it builds the exact pass itself).
    """
    P = as_pose(poses, "poses")
    q = as_joints(q0, "q0").astype(float)
    if P.ndim != 3 or q.shape != (7,):
        raise InvalidArgumentError(f"poses must be (N, 4, 4) and q0 (7,), got {P.shape} and {q.shape}", argument="poses")
    positive_number("max_joint_step", max_joint_step)
    positive_number("margin", margin, allow_zero=True)
    if levels is not None:
        levels = _count("levels", levels)
    out = [q]
    for k in range(1, len(P)):
        q, _, ok = dls_ik(arm, P[k], q, damping=damping, tol=tol, max_iter=max_iter)
        step = float(np.abs(wrap_angle(q - out[-1])).max())
        if not ok:
            return GreedyResult(np.array(out), False, f"sample {k} not reached", "not reached", step)
        if step > max_joint_step:
            return GreedyResult(np.array(out), False, f"a joint steps {step:.3f} rad into sample {k}", "step", step)
        if not arm.within_limits(q, margin):
            return GreedyResult(np.array(out), False, f"sample {k} leaves the joint limits", "limits", step)
        if levels is not None and _sign_flips(arm, out[-1], q) and not _continuous_between(
                arm, _between(P[k - 1], P[k]), 0.0, 1.0, out[-1], q, levels, damping=damping, tol=tol, max_iter=max_iter):
            return GreedyResult(np.array(out), False, f"the branch changes into sample {k} without a continuous pass", "branch", step)
        out.append(q)
    return GreedyResult(np.array(out), True)
