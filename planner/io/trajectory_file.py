"""Trajectory files: CSV, NPZ and JSON, written and read as plain arrays.

CSV: a first comment line ``# armangle-trajectory-1 rows=N``, then the header
``t, q1..q7, qd1..qd7, qdd1..qdd7``; seconds, radians, rad/s, rad/s^2; 17 significant digits.
NPZ: arrays t, q, qd, qdd, jerk, s and rows. JSON: the same as lists, plus ``dt``, ``units``,
``rows`` and ``format``. Each reads back without loss of what it stores. Files are written
atomically (:func:`planner.io.atomic.atomic_path`), and a reader refuses a file that holds
fewer rows than it says (a copy cut short); a CSV of the first format (no comment line) must
end at rest. This module knows
nothing of :class:`planner.Trajectory`: :meth:`~planner.Trajectory.save` passes the arrays
in, :func:`planner.read_trajectory` builds the object from what :func:`read_arrays` returns.
"""

from __future__ import annotations

import csv
import json
import os
import zipfile
from pathlib import Path

import numpy as np

from ..errors import TrajectoryFileError
from .atomic import atomic_path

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
    rows = len(t)
    with atomic_path(path) as tmp:
        if ext == ".csv":
            data = np.column_stack([t, q, qd, qdd])
            with open(tmp, "w", newline="") as fh:
                fh.write(f"# {FORMAT} rows={rows}\n")
                w = csv.writer(fh)
                w.writerow(CSV_HEADER)
                for row in data:
                    w.writerow([repr(float(v)) for v in row])
        elif ext == ".npz":
            with open(tmp, "wb") as fh:
                np.savez(fh, t=t, q=q, qd=qd, qdd=qdd, jerk=jerk, s=s, rows=np.array(rows))
        else:
            dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
            doc = {
                "format": FORMAT, "rows": rows, "dt": dt,
                "units": {"t": "s", "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "jerk": "rad/s^3"},
                "t": t.tolist(), "q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist(),
                "jerk": jerk.tolist(), "s": [None if np.isnan(v) else v for v in s.tolist()],
            }
            tmp.write_text(json.dumps(doc))


def _csv(path: Path) -> dict:
    """The arrays of a CSV trajectory, checking its row count (or, without one, the rest at its end)."""
    with open(path, newline="", encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    rows_said = None
    if lines and lines[0].startswith("#"):
        meta = lines.pop(0)[1:].split()
        if not meta or meta[0] != FORMAT or not any(m.startswith("rows=") for m in meta):
            raise TrajectoryFileError(f"{path}: line 1 must be '# {FORMAT} rows=N', got {' '.join(meta)[:60]!r}", path=str(path))
        rows_said = int(next(m for m in meta if m.startswith("rows="))[5:])
    first = 2 if rows_said is not None else 1  # the file's line number of the header
    if not lines:
        raise TrajectoryFileError(f"{path}: the CSV header is missing", path=str(path))
    header = lines[0].split(",")
    if header != CSV_HEADER:
        raise TrajectoryFileError(f"{path}: line {first}: the CSV header must be {','.join(CSV_HEADER)}", path=str(path))
    body = [ln.split(",") for ln in lines[1:] if ln.strip()]
    try:
        data = np.array(body, dtype=float).reshape(len(body), len(CSV_HEADER))
    except ValueError:  # say which line and column
        for i, cells in enumerate(body):
            line = first + 1 + i
            if len(cells) != len(CSV_HEADER):
                raise TrajectoryFileError(f"{path}: line {line} has {len(cells)} columns, not {len(CSV_HEADER)}",
                                          path=str(path)) from None
            for j, c in enumerate(cells):
                if not _is_float(c):
                    raise TrajectoryFileError(f"{path}: line {line}, column {CSV_HEADER[j]}: not a number: {c[:30]!r}",
                                              path=str(path)) from None
        raise
    if rows_said is not None and rows_said != len(data):
        raise TrajectoryFileError(f"{path}: holds {len(data)} rows but says {rows_said} (cut short?)", path=str(path))
    if rows_said is None and len(data) and np.any(data[-1, 8:22] != 0.0):
        raise TrajectoryFileError(f"{path}: the last row is not at rest (a trajectory cut short?)", path=str(path))
    return {"t": data[:, 0], "q": data[:, 1:8], "qd": data[:, 8:15], "qdd": data[:, 15:22]}


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _check_rows(path, d, arrays) -> None:
    """Refuse a file whose arrays hold fewer rows than its ``rows`` field says."""
    rows = d.get("rows")
    if rows is None:
        return
    n = {len(arrays[k]) for k in ("t", "q", "qd", "qdd")}
    if n != {int(rows)}:
        raise TrajectoryFileError(f"{path}: holds {sorted(n)} rows but says {int(rows)} (cut short?)", path=str(path))


def read_arrays(path: str | os.PathLike) -> dict:
    """The arrays of a trajectory file: a dict with t, q, qd, qdd and, where stored, jerk and s."""
    path = Path(path)
    ext = _extension(path)
    try:
        if ext == ".csv":
            return _csv(path)
        if ext == ".npz":
            with np.load(path) as d:
                out = {k: d[k] for k in ("t", "q", "qd", "qdd", "jerk", "s")}
                _check_rows(path, {"rows": d["rows"]} if "rows" in d else {}, out)
            return out
        d = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise TrajectoryFileError(f"{path}: not an armangle trajectory (format {d.get('format') if isinstance(d, dict) else None!r})",
                                      path=str(path))
        out = {k: d[k] for k in ("t", "q", "qd", "qdd", "jerk")}
        out["s"] = np.array([np.nan if v is None else v for v in d["s"]], float)
        _check_rows(path, d, out)
        return out
    except TrajectoryFileError:
        raise
    except OSError as exc:
        raise TrajectoryFileError(f"cannot read {path}: {exc.strerror or exc}", path=str(path)) from exc
    except (KeyError, ValueError, IndexError, TypeError, EOFError, UnicodeDecodeError, RecursionError, zipfile.BadZipFile) as exc:
        raise TrajectoryFileError(f"{path}: malformed trajectory file: {type(exc).__name__}: {exc}"[:300], path=str(path)) from exc
