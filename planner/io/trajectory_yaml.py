"""The YAML text of a trajectory document (:func:`planner.io.trajectory_file.write_arrays`).

PyYAML represents every scalar through Python objects, even with libyaml's C emitter: about
30 us a number, 40 s for a 44 s trajectory at 1 kHz. Here the document's small parts (the
robot, units, keep-out zones, joint names) go through PyYAML and its per-sample lists are
written by hand in flow style, each number as ``float.__repr__`` (the shortest text that reads
back exactly) with a decimal point before an exponent, as PyYAML writes them (YAML 1.1 reads
``1e-05`` as a string), and the short strings (references, branch names such as ``---``)
single-quoted. ``yaml.safe_load`` of the text equals the document; a test checks that.

Reading is the same the other way round (PyYAML's loader takes about 1 ms a sample): where a
file has exactly this layout, :func:`yaml_document` parses the per-sample lines itself (each
number checked against YAML 1.1's plain float and int forms, so it reads what PyYAML would)
and gives PyYAML the rest; any other YAML (edited by hand, written by another tool) is loaded
by PyYAML whole.
"""

from __future__ import annotations

import math
import re

import yaml

__all__ = ["yaml_text", "yaml_document"]

# libyaml's C dumper and loader where PyYAML has them, else the Python ones (the small parts)
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
#: An exponent right after the digits of an integer mantissa (``1e-05``), which needs ``.0``.
_BARE_EXPONENT = re.compile(r"(?<![.\d])(\d+)e")
#: The lines of one trajectory point (the writer's layout, which the reader expects).
_POINT = ("  - positions: ", "    velocities: ", "    accelerations: ", "    effort: ", "    time_from_start: ")


def _dump(doc: dict) -> str:
    return yaml.dump(doc, Dumper=_DUMPER, sort_keys=False, default_flow_style=None, width=1 << 30)


def _number(v) -> str:
    """One float (or None) as YAML 1.1."""
    if v is None:
        return "null"
    if not math.isfinite(v):
        return ".nan" if v != v else (".inf" if v > 0 else "-.inf")
    return _BARE_EXPONENT.sub(r"\1.0e", float.__repr__(float(v)))


def _numbers(values) -> str:
    """A flow sequence of finite floats (a fast path) or of floats and None."""
    try:
        text = ", ".join(map(float.__repr__, values))
    except TypeError:  # None (a NaN of s or psi) among them
        return "[" + ", ".join(map(_number, values)) + "]"
    if "inf" in text or "nan" in text:
        return "[" + ", ".join(map(_number, values)) + "]"
    return "[" + (_BARE_EXPONENT.sub(r"\1.0e", text) if "e" in text else text) + "]"


def _ints(values) -> str:
    return "[" + ", ".join(str(int(v)) for v in values) + "]"


def _strings(values) -> str:
    return "[" + ", ".join("'" + str(v).replace("'", "''") + "'" for v in values) + "]"


def yaml_text(doc: dict) -> str:
    """The YAML text of a trajectory document (the dict of ``_json_doc``: its keys in order,
    ``joint_trajectory.points`` and the per-sample lists ``jerk``, ``s``, ``psi``,
    ``reference``, ``branch`` and ``kuka``'s written by hand)."""
    jt = doc["joint_trajectory"]
    lines = [_dump({k: doc[k] for k in ("format", "rows", "dt", "robot", "units")}).rstrip("\n")]
    lines.append("joint_trajectory:")
    lines += ["  " + ln for ln in _dump({"header": jt["header"], "joint_names": jt["joint_names"]}).rstrip("\n").split("\n")]
    lines.append("  points:" + (" []" if not jt["points"] else ""))
    for p in jt["points"]:
        stamp = p["time_from_start"]
        values = [_numbers(p[k]) for k in ("positions", "velocities", "accelerations", "effort")]
        values.append(f"{{sec: {int(stamp['sec'])}, nanosec: {int(stamp['nanosec'])}}}")
        lines += [prefix + v for prefix, v in zip(_POINT, values)]
    lines.append("jerk:" + (" []" if not doc["jerk"] else ""))
    lines += [f"- {_numbers(row)}" for row in doc["jerk"]]
    lines += [f"s: {_numbers(doc['s'])}", f"psi: {_numbers(doc['psi'])}", f"reference: {_strings(doc['reference'])}",
              f"branch: {_strings(doc['branch'])}"]
    # (a mapping of scalars only would be dumped in flow style: {keep_out: null})
    lines.append("keep_out: null" if doc["keep_out"] is None else _dump({"keep_out": doc["keep_out"]}).rstrip("\n"))
    kuka = doc.get("kuka")
    if kuka is not None:
        lines += ["kuka:", f"  e1: {_numbers(kuka['e1'])}", f"  status: {_ints(kuka['status'])}", f"  turn: {_ints(kuka['turn'])}"]
    elif "kuka" in doc:
        lines.append("kuka: null")
    return "\n".join(lines) + "\n"


#: A flow sequence of plain YAML 1.1 numbers as this module writes them (a float has a point;
#: an int is digits) or nulls, and nothing else.
_NUMBER = r"(?:[-+]?(?:[0-9]+\.[0-9]*(?:[eE][-+][0-9]+)?|0|[1-9][0-9]*)|null)"  # (YAML 1.1 reads 012 as octal)
_NUMBER_LIST = re.compile(rf"\[(?:{_NUMBER}(?:, {_NUMBER})*)?\]")
_QUOTED_LIST = re.compile(r"\[(?:'[^',]*'(?:, '[^',]*')*)?\]")
_STAMP = re.compile(r"\{sec: ([0-9]+), nanosec: ([0-9]+)\}")


def _parse_numbers(text: str) -> list:
    """The numbers of a flow sequence that matched :data:`_NUMBER_LIST` (None for null)."""
    if text == "[]":
        return []
    return [None if v == "null" else (float(v) if "." in v else int(v)) for v in text[1:-1].split(", ")]


def _parse_strings(text: str) -> list:
    return [] if text == "[]" else [v[1:-1] for v in text[1:-1].split(", ")]


def _points(lines: list) -> list | None:
    """The trajectory points from their lines in this module's layout, or None."""
    if len(lines) % 5:
        return None
    points = []
    for k in range(0, len(lines), 5):
        fields = []
        for prefix, line in zip(_POINT, lines[k : k + 5]):
            if not line.startswith(prefix):
                return None
            fields.append(line[len(prefix):])
        if not all(_NUMBER_LIST.fullmatch(f) for f in fields[:4]):
            return None
        stamp = _STAMP.fullmatch(fields[4])
        if stamp is None:
            return None
        points.append({"positions": _parse_numbers(fields[0]), "velocities": _parse_numbers(fields[1]),
                       "accelerations": _parse_numbers(fields[2]), "effort": _parse_numbers(fields[3]),
                       "time_from_start": {"sec": int(stamp[1]), "nanosec": int(stamp[2])}})
    return points


def _fast_document(text: str) -> dict | None:
    """The document of a text in :func:`yaml_text`'s layout, or None if it is not in it."""
    lines = text.split("\n")
    try:
        p0, j0 = lines.index("  points:"), lines.index("jerk:")
    except ValueError:
        return None
    k = j0 + 1
    while k < len(lines) and lines[k].startswith("- ["):
        k += 1
    rows, tail = [ln[2:] for ln in lines[j0 + 1 : k]], {}
    for i, key in enumerate(("s", "psi", "reference", "branch")):
        if k + i >= len(lines) or not lines[k + i].startswith(key + ": "):
            return None
        tail[key] = lines[k + i][len(key) + 2:]
    points = _points(lines[p0 + 1 : j0])
    if points is None or not all(_NUMBER_LIST.fullmatch(r) for r in rows) or not all(
            _NUMBER_LIST.fullmatch(tail[key]) for key in ("s", "psi")) or not all(
            _QUOTED_LIST.fullmatch(tail[key]) for key in ("reference", "branch")):
        return None
    try:
        doc = yaml.load("\n".join(lines[:p0] + ["  points: []"] + lines[k + 4 :]), Loader=_LOADER)
    except yaml.YAMLError:
        return None
    if not isinstance(doc, dict) or not isinstance(doc.get("joint_trajectory"), dict) or set(doc) & {"jerk", "s", "psi", "reference",
                                                                                                    "branch"}:
        return None
    doc["joint_trajectory"]["points"] = points
    return {**doc, "jerk": [_parse_numbers(r) for r in rows], "s": _parse_numbers(tail["s"]), "psi": _parse_numbers(tail["psi"]),
            "reference": _parse_strings(tail["reference"]), "branch": _parse_strings(tail["branch"])}


def yaml_document(text: str):
    """The YAML document of ``text``: fast for this module's layout, by PyYAML otherwise (whose
    ``yaml.YAMLError`` a caller handles)."""
    fast = _fast_document(text)
    return fast if fast is not None else yaml.load(text, Loader=_LOADER)
