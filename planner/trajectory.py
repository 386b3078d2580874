"""The timed joint trajectory: samples every dt, interpolation between samples, exports.

Files: CSV (header ``t, q1..q7, qd1..qd7, qdd1..qdd7``; seconds, radians, rad/s, rad/s^2;
17 significant digits), NPZ (arrays t, q, qd, qdd, jerk, s) and JSON (the same as lists,
plus ``dt`` and ``format``). Each reads back without loss of what it stores.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kinematics.errors import ArmangleError

__all__ = ["Trajectory", "read_trajectory"]

_FORMAT = "armangle-trajectory-1"


@dataclass(frozen=True)
class Trajectory:
    """Joint trajectory sampled every ``dt`` seconds, at rest at both ends.

    ``t`` (T,) s; ``q``, ``qd``, ``qdd``, ``jerk`` (T, 7) in rad, rad/s, rad/s^2, rad/s^3
    (robot joint values); ``s`` (T,) the path parameter of each sample (NaN if unknown).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    jerk: np.ndarray
    s: np.ndarray

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else 0.0

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def at(self, t):
        """(q, qd, qdd) at times t (...), each (..., 7): cubic Hermite between samples for q
        (C1, from q and qd), linear for qd and qdd; clamped to the ends."""
        t = np.clip(np.asarray(t, dtype=float), self.t[0], self.t[-1])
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

    # --- export / import ------------------------------------------------------------
    def to_csv(self, path) -> None:
        header = ["t"] + [f"q{j}" for j in range(1, 8)] + [f"qd{j}" for j in range(1, 8)] + [f"qdd{j}" for j in range(1, 8)]
        data = np.column_stack([self.t, self.q, self.qd, self.qdd])
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for row in data:
                w.writerow([repr(float(v)) for v in row])

    def to_npz(self, path) -> None:
        np.savez(path, t=self.t, q=self.q, qd=self.qd, qdd=self.qdd, jerk=self.jerk, s=self.s)

    def to_json(self, path) -> None:
        doc = {
            "format": _FORMAT, "dt": self.dt, "units": {"t": "s", "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "jerk": "rad/s^3"},
            "t": self.t.tolist(), "q": self.q.tolist(), "qd": self.qd.tolist(), "qdd": self.qdd.tolist(),
            "jerk": self.jerk.tolist(), "s": [None if np.isnan(v) else v for v in self.s.tolist()],
        }
        Path(path).write_text(json.dumps(doc))

    def save(self, path) -> None:
        """Write by extension: .csv, .npz or .json."""
        ext = Path(path).suffix.lower()
        {".csv": self.to_csv, ".npz": self.to_npz, ".json": self.to_json}.get(ext, self._bad_ext)(path)

    def _bad_ext(self, path):
        raise ArmangleError(f"unknown trajectory file type {Path(path).suffix!r} (use .csv, .npz or .json)")


def _from_arrays(t, q, qd, qdd, jerk=None, s=None) -> Trajectory:
    t = np.asarray(t, float)
    q, qd, qdd = (np.asarray(a, float).reshape(len(t), 7) for a in (q, qd, qdd))
    if jerk is None:
        jerk = np.zeros_like(q)
        if len(t) > 3:
            jerk[1:-2] = np.diff(q, 3, axis=0) / np.diff(t).mean() ** 3
    s = np.full(len(t), np.nan) if s is None else np.asarray(s, float)
    return Trajectory(t, q, qd, qdd, np.asarray(jerk, float).reshape(len(t), 7), s)


def read_trajectory(path) -> Trajectory:
    """Read a trajectory written by :meth:`Trajectory.save` (.csv, .npz or .json)."""
    path = Path(path)
    ext = path.suffix.lower()
    try:
        if ext == ".csv":
            with open(path, newline="") as fh:
                rows = list(csv.reader(fh))
            header, body = rows[0], np.array(rows[1:], dtype=float)
            expected = ["t"] + [f"q{j}" for j in range(1, 8)] + [f"qd{j}" for j in range(1, 8)] + [f"qdd{j}" for j in range(1, 8)]
            if header != expected:
                raise ArmangleError(f"{path}: CSV header must be {','.join(expected)}")
            return _from_arrays(body[:, 0], body[:, 1:8], body[:, 8:15], body[:, 15:22])
        if ext == ".npz":
            d = np.load(path)
            return _from_arrays(d["t"], d["q"], d["qd"], d["qdd"], d["jerk"], d["s"])
        if ext == ".json":
            d = json.loads(path.read_text())
            if d.get("format") != _FORMAT:
                raise ArmangleError(f"{path}: not an armangle trajectory (format {d.get('format')!r})")
            s = np.array([np.nan if v is None else v for v in d["s"]], float)
            return _from_arrays(d["t"], d["q"], d["qd"], d["qdd"], d["jerk"], s)
    except (KeyError, ValueError, IndexError) as exc:
        if isinstance(exc, ArmangleError):
            raise
        raise ArmangleError(f"{path}: malformed trajectory file: {exc}") from exc
    raise ArmangleError(f"unknown trajectory file type {ext!r} (use .csv, .npz or .json)")
