"""The CSV form of trajectory files (see :mod:`planner.io.trajectory_file` for the layout).

Writes the second format; reads both. The first format's header is ``t, q1..q7, qd1..qd7,
qdd1..qdd7`` after an optional ``# armangle-trajectory-1 rows=N`` line (without it, the file
must end at rest). A bad cell is reported with its line and column.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from ..errors import TrajectoryFileError

__all__ = ["CSV_HEADER", "CSV_HEADER_1", "KUKA_COLUMNS", "write_csv", "read_csv"]

_J = range(1, 8)
#: The columns of the second format.
CSV_HEADER = (["t_s"] + [f"q{j}_rad" for j in _J] + [f"qd{j}_rad_s" for j in _J] + [f"qdd{j}_rad_s2" for j in _J]
              + [f"jerk{j}_rad_s3" for j in _J] + ["s", "psi_rad", "psi_reference", "branch"])
#: The columns an iiwa's file has after :data:`CSV_HEADER` (:func:`kinematics.kuka_redundancy`).
KUKA_COLUMNS = ["e1_rad", "kuka_status", "kuka_turn"]
#: The columns of the first format.
CSV_HEADER_1 = ["t"] + [f"q{j}" for j in _J] + [f"qd{j}" for j in _J] + [f"qdd{j}" for j in _J]
_UNITS_LINE = ("# t_s = time_from_start; q, qd, qdd, jerk = positions (rad), velocities (rad/s), accelerations "
               "(rad/s^2), jerks (rad/s^3) of the joints robot.joint_names in order; s = stretch index + fraction (stretches run from rest to rest); "
               "psi_rad = arm angle about psi_reference (z or x); branch = signs of (shoulder, elbow, wrist)")
_KUKA_UNITS = ("; e1_rad, kuka_status, kuka_turn = the KUKA LBR iiwa's redundancy angle (A3), status and turn bits "
               "(see the README), derived from q")
_NUMERIC = 31  # the numeric columns of the second format (t .. psi)


def write_csv(tmp: Path, a: dict, fmt: str) -> None:
    """Write the filled arrays ``a`` (see :func:`planner.io.trajectory_file.write_arrays`) to ``tmp``."""
    numbers = np.column_stack([a["t"], a["q"], a["qd"], a["qdd"], a["jerk"], a["s"], a["psi"]])
    with open(tmp, "w", newline="") as fh:
        fh.write(f"# {fmt} rows={len(numbers)}\n")
        fh.write(f"# robot: {json.dumps(a['robot'])}\n")
        if a.get("keep_out") is not None:
            fh.write(f"# keep_out: {json.dumps(a['keep_out'])}\n")
        kuka = a.get("kuka")
        fh.write(_UNITS_LINE + ("" if kuka is None else _KUKA_UNITS) + "\n")
        csv.writer(fh).writerow(CSV_HEADER + ([] if kuka is None else KUKA_COLUMNS))
        # the numbers by float.__repr__ (the shortest text that reads back exactly), joined by
        # hand (rows end in \r\n, as the csv module ends the header): references and branch
        # names need no quoting; in blocks, to bound the memory
        rows, refs, branches = numbers.tolist(), a["reference"].tolist(), a["branch"].tolist()
        if kuka is not None:  # the iiwa's columns after the branch
            branches = [f"{br},{float.__repr__(e1)},{st},{tu}" for br, e1, st, tu in
                        zip(branches, kuka.e1.tolist(), kuka.status.tolist(), kuka.turn.tolist())]
        for k in range(0, len(rows), _BLOCK):
            fh.write("".join(f"{','.join(map(float.__repr__, row))},{ref},{br}\r\n"
                             for row, ref, br in zip(rows[k : k + _BLOCK], refs[k : k + _BLOCK], branches[k : k + _BLOCK])))


#: Rows formatted at a time by :func:`write_csv`.
_BLOCK = 4096


def _header_lines(path: Path, lines: list, fmt: str) -> tuple:
    """(format, rows said, {robot, keep_out} descriptions (None where absent), index of the
    header line) of a CSV's lines."""
    if not lines or not lines[0].startswith("#"):
        return "armangle-trajectory-1", None, None, 0
    meta = lines[0][1:].split()
    if not meta or meta[0] not in ("armangle-trajectory-1", fmt) or not any(m.startswith("rows=") for m in meta):
        raise TrajectoryFileError(f"{path}: line 1 must be '# {fmt} rows=N', got {' '.join(meta)[:60]!r}", path=str(path))
    rows = int(next(m for m in meta if m.startswith("rows="))[5:])
    found, i = {"robot": None, "keep_out": None}, 1
    while i < len(lines) and lines[i].startswith("#"):
        for key in found:
            if lines[i].startswith(f"# {key}:"):
                try:
                    found[key] = json.loads(lines[i][len(key) + 3:])
                except ValueError as exc:
                    raise TrajectoryFileError(f"{path}: line {i + 1}: the {key} line is not valid JSON: {exc}",
                                              path=str(path), field=key) from exc
        i += 1
    return meta[0], rows, found, i


def _numbers(path: Path, body: list, header: list, first_line: int, n_numeric: int) -> np.ndarray:
    """The numeric columns of ``body`` (rows of cells) as floats, naming the first bad cell."""
    try:
        return np.array([cells[:n_numeric] for cells in body], dtype=float).reshape(len(body), n_numeric)
    except ValueError:
        for i, cells in enumerate(body):
            line = first_line + i
            if len(cells) != len(header):
                raise TrajectoryFileError(f"{path}: line {line} has {len(cells)} columns, not {len(header)}",
                                          path=str(path)) from None
            for j, c in enumerate(cells[:n_numeric]):
                try:
                    float(c)
                except ValueError:
                    raise TrajectoryFileError(f"{path}: line {line}, column {header[j]}: not a number: {c[:30]!r}",
                                              path=str(path), field=header[j]) from None
        raise


def read_csv(path: Path, fmt: str) -> dict:
    """The arrays of a CSV trajectory of either format, with ``rows`` (None if not said),
    ``robot`` and ``keep_out`` (the descriptions, or None) for the caller to check."""
    with open(path, newline="", encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    found, rows, described, h = _header_lines(path, lines, fmt)
    header = CSV_HEADER if found == fmt else CSV_HEADER_1
    if h >= len(lines):
        raise TrajectoryFileError(f"{path}: the CSV header is missing", path=str(path))
    if found == fmt and lines[h].split(",") == header + KUKA_COLUMNS:
        header = header + KUKA_COLUMNS  # an iiwa's file: its derived columns are not read back
    if lines[h].split(",") != header:
        raise TrajectoryFileError(f"{path}: line {h + 1}: the CSV header must be {','.join(header)}", path=str(path))
    body = list(csv.reader([ln for ln in lines[h + 1:] if ln.strip()]))
    n_numeric = _NUMERIC if found == fmt else len(header)
    data = _numbers(path, body, header, h + 2, n_numeric)
    if any(len(cells) != len(header) for cells in body):
        k = next(i for i, cells in enumerate(body) if len(cells) != len(header))
        raise TrajectoryFileError(f"{path}: line {h + 2 + k} has {len(body[k])} columns, not {len(header)}", path=str(path))
    if rows is not None and rows != len(data):
        raise TrajectoryFileError(f"{path}: holds {len(data)} rows but says {rows} (cut short?)", path=str(path))
    if found != fmt and rows is None and len(data) and np.any(data[-1, 8:22] != 0.0):
        raise TrajectoryFileError(f"{path}: the last row is not at rest (a trajectory cut short?)", path=str(path))
    out = {"t": data[:, 0], "q": data[:, 1:8], "qd": data[:, 8:15], "qdd": data[:, 15:22], "rows": rows}
    if found == fmt:
        out.update(jerk=data[:, 22:29], s=data[:, 29], psi=data[:, 30], **described,
                   reference=[c[31] for c in body], branch=[c[32] for c in body])
    return out
