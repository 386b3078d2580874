"""The timed joint trajectory: samples every dt, interpolation between samples, files.

Files are written and read by :mod:`planner.io.trajectory_file` (CSV, NPZ, JSON); they carry
the arm (:func:`kinematics.arm_description`), the arm angle, its reference and the branch of
every sample as well as the joints.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from kinematics import KukaRedundancy, SRSArm, kuka_redundancy
from kinematics.arm import DEFAULT_JOINT_NAMES
from kinematics.errors import InvalidArgumentError
from kinematics.kuka import is_lbr_iiwa
from kinematics.obstacles import ArmBody
from kinematics.validation import as_finite_array

from ..errors import TrajectoryFileError
from ..io.ros import joint_trajectory
from ..io.trajectory_file import read_arrays, write_arrays

__all__ = ["Trajectory", "read_trajectory"]


@dataclass(frozen=True)
class Trajectory:
    """Joint trajectory sampled every ``dt`` seconds, at rest at both ends.

    ``t`` (T,) s; ``q``, ``qd``, ``qdd``, ``jerk`` (T, 7) in rad, rad/s, rad/s^2, rad/s^3
    (robot joint values); ``s`` (T,) the path parameter of each sample (NaN if unknown);
    ``psi`` (T,) the arm angle, radians, about ``reference`` (T,) ("z" or "x"); ``branch`` (T,)
    the branch of each sample as its signs (shoulder, elbow, wrist), e.g. ``"+-+"``; ``arm``
    the arm it was planned for. The last four are None when unknown (a file of the first format).
    ``keep_out`` the keep-out zones it was planned clear of and ``body`` the arm's capsules
    checked against them (:mod:`kinematics.obstacles`; empty and None without zones).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    jerk: np.ndarray
    s: np.ndarray
    psi: np.ndarray | None = None
    reference: np.ndarray | None = None
    branch: np.ndarray | None = None
    arm: SRSArm | None = None
    keep_out: tuple = ()
    body: ArmBody | None = None

    @property
    def dt(self) -> float:
        """Sample period, seconds (0 for a single sample)."""
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else 0.0

    @property
    def duration(self) -> float:
        """Seconds from the first to the last sample."""
        return float(self.t[-1] - self.t[0])

    def at(self, t: ArrayLike) -> tuple:
        """(q, qd, qdd) at times t (...), each (..., 7): cubic Hermite between samples for q
        (C1, from q and qd), linear for qd and qdd; clamped to the ends."""
        t = np.clip(as_finite_array(t, "t"), self.t[0], self.t[-1])
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2)
        h = self.t[i + 1] - self.t[i]
        u = ((t - self.t[i]) / h)[..., None]
        h = h[..., None]
        q0, q1, v0, v1 = self.q[i], self.q[i + 1], self.qd[i], self.qd[i + 1]
        h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
        q = h00 * q0 + h10 * h * v0 + h01 * q1 + h11 * h * v1
        qd = (1 - u) * v0 + u * v1
        qdd = (1 - u) * self.qdd[i] + u * self.qdd[i + 1]
        return q, qd, qdd

    def _arrays(self) -> dict:
        """The fields as :func:`planner.io.trajectory_file.write_arrays` takes them."""
        return {k: getattr(self, k) for k in ("t", "q", "qd", "qdd", "jerk", "s", "psi", "reference", "branch", "arm",
                                             "keep_out", "body")}

    def to_joint_trajectory(self) -> dict:
        """The trajectory as a ROS 2 ``trajectory_msgs/msg/JointTrajectory`` in a plain dict
        (see :func:`planner.io.ros.joint_trajectory`), with the arm's joint names."""
        names = DEFAULT_JOINT_NAMES if self.arm is None else self.arm.joint_names
        return joint_trajectory(self.t, self.q, self.qd, self.qdd, names)

    def kuka_redundancy(self) -> KukaRedundancy:
        """A KUKA LBR iiwa's E1 (T,) radians, status (T,) and turn (T,) per sample
        (:func:`kinematics.kuka_redundancy`: the definitions and their source); the files of an
        iiwa's trajectory carry them too. Raises :class:`~kinematics.errors.InvalidArgumentError`
        for a trajectory without an arm or of an arm that is not an iiwa."""
        if self.arm is None or not is_lbr_iiwa(self.arm):
            name = "no arm" if self.arm is None else f"the arm {self.arm.name!r}"
            raise InvalidArgumentError(f"E1, status and turn are defined for the KUKA LBR iiwa; this trajectory has {name}",
                                       argument="arm")
        return kuka_redundancy(self.arm, self.q)

    def save(self, path: str | os.PathLike) -> None:
        """Write by extension: .csv, .npz, .json, .yaml or .mcap (see :mod:`planner.io.trajectory_file`)."""
        write_arrays(path, self._arrays())

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write a CSV file whatever the extension of ``path``."""
        write_arrays(path, self._arrays(), ".csv")

    def to_npz(self, path: str | os.PathLike) -> None:
        """Write an NPZ file whatever the extension of ``path``."""
        write_arrays(path, self._arrays(), ".npz")

    def to_json(self, path: str | os.PathLike) -> None:
        """Write a JSON file whatever the extension of ``path``."""
        write_arrays(path, self._arrays(), ".json")


def read_trajectory(path: str | os.PathLike) -> Trajectory:
    """Read a trajectory written by :meth:`Trajectory.save` (.csv, .npz, .json or .yaml)."""
    d = read_arrays(path)
    try:
        t = np.asarray(d["t"], float)
        q, qd, qdd = (np.asarray(d[k], float).reshape(len(t), 7) for k in ("q", "qd", "qdd"))
        jerk = d.get("jerk")
        if jerk is None:
            jerk = np.zeros_like(q)
            if len(t) > 3:
                jerk[1:-2] = np.diff(q, 3, axis=0) / np.diff(t).mean() ** 3
        s = np.full(len(t), np.nan) if d.get("s") is None else np.asarray(d["s"], float).reshape(len(t))
        extra = {k: None if d.get(k) is None else np.asarray(d[k]).reshape(len(t)) for k in ("psi", "reference", "branch")}
        if extra["psi"] is not None:
            extra["psi"] = extra["psi"].astype(float)
        return Trajectory(t, q, qd, qdd, np.asarray(jerk, float).reshape(len(t), 7), s, arm=d.get("arm"),
                          keep_out=d.get("keep_out", ()), body=d.get("body"), **extra)
    except (ValueError, TypeError) as exc:
        raise TrajectoryFileError(f"{path}: malformed trajectory file: {exc}", path=str(path)) from exc
