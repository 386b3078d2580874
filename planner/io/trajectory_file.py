"""Trajectory files: CSV, NPZ and JSON, written and read as plain arrays.

CSV: header ``t, q1..q7, qd1..qd7, qdd1..qdd7``; seconds, radians, rad/s, rad/s^2; 17
significant digits. NPZ: arrays t, q, qd, qdd, jerk, s. JSON: the same as lists, plus ``dt``,
``units`` and ``format``. Each reads back without loss of what it stores. This module knows
nothing of :class:`planner.Trajectory`: :meth:`~planner.Trajectory.save` passes the arrays
in, :func:`planner.read_trajectory` builds the object from what :func:`read_arrays` returns.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import numpy as np

from ..errors import TrajectoryFileError

__all__ = ["FORMAT", "EXTENSIONS", "CSV_HEADER", "write_arrays", "read_arrays"]

#: The ``format`` tag of the JSON files.
FORMAT = "armangle-trajectory-1"
#: The file types by extension.
EXTENSIONS = (".csv", ".npz", ".json")
#: The CSV columns.
CSV_HEADER = ["t"] + [f"q{j}" for j in range(1, 8)] + [f"qd{j}" for j in range(1, 8)] + [f"qdd{j}" for j in range(1, 8)]


def _extension(path) -> str:
    ext = Path(path).suffix.lower()
    if ext not in EXTENSIONS:
        raise TrajectoryFileError(f"unknown trajectory file type {Path(path).suffix!r} (use .csv, .npz or .json)", path=str(path))
    return ext


def write_arrays(path: str | os.PathLike, t, q, qd, qdd, jerk, s, fmt: str | None = None) -> None:
    """Write a trajectory's arrays (t (T,), q, qd, qdd, jerk (T, 7), s (T,)) as ``fmt``
    (".csv", ".npz" or ".json"; by default the extension of ``path``)."""
    ext = _extension(path) if fmt is None else _extension("x" + fmt)
    if ext == ".csv":
        data = np.column_stack([t, q, qd, qdd])
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(CSV_HEADER)
            for row in data:
                w.writerow([repr(float(v)) for v in row])
    elif ext == ".npz":
        np.savez(path, t=t, q=q, qd=qd, qdd=qdd, jerk=jerk, s=s)
    else:
        dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
        doc = {
            "format": FORMAT, "dt": dt, "units": {"t": "s", "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "jerk": "rad/s^3"},
            "t": t.tolist(), "q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist(),
            "jerk": jerk.tolist(), "s": [None if np.isnan(v) else v for v in s.tolist()],
        }
        Path(path).write_text(json.dumps(doc))


def read_arrays(path: str | os.PathLike) -> dict:
    """The arrays of a trajectory file: a dict with t, q, qd, qdd and, where stored, jerk and s."""
    path = Path(path)
    ext = _extension(path)
    try:
        if ext == ".csv":
            with open(path, newline="") as fh:
                rows = list(csv.reader(fh))
            header, body = rows[0], np.array(rows[1:], dtype=float)
            if header != CSV_HEADER:
                raise TrajectoryFileError(f"{path}: CSV header must be {','.join(CSV_HEADER)}", path=str(path))
            return {"t": body[:, 0], "q": body[:, 1:8], "qd": body[:, 8:15], "qdd": body[:, 15:22]}
        if ext == ".npz":
            d = np.load(path)
            return {k: d[k] for k in ("t", "q", "qd", "qdd", "jerk", "s")}
        d = json.loads(path.read_text())
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise TrajectoryFileError(f"{path}: not an armangle trajectory (format {d.get('format') if isinstance(d, dict) else None!r})",
                                      path=str(path))
        out = {k: d[k] for k in ("t", "q", "qd", "qdd", "jerk")}
        out["s"] = np.array([np.nan if v is None else v for v in d["s"]], float)
        return out
    except TrajectoryFileError:
        raise
    except (KeyError, ValueError, IndexError, TypeError) as exc:
        raise TrajectoryFileError(f"{path}: malformed trajectory file: {exc}", path=str(path)) from exc
