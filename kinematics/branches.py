"""The 8 IK branches: their order, their sign triples, their names.

A branch is a (shoulder, elbow, wrist) triple of signs of the chain's (theta2, theta4,
theta6). Rows of every 8-branch result (IK solutions, feasible sets, self-motion
derivatives) follow the paper's tables: elbow (theta4 < 0 first), shoulder (theta2 > 0
first), wrist (theta6 > 0 first), so row ``i = 4 e + 2 s + w`` with 0 meaning theta4 < 0,
theta2 > 0, theta6 > 0. Wherever an argument is called ``branch`` it may be a sign triple or
a row index 0..7.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .errors import InvalidArgumentError, ShapeError
from .validation import as_float_array

__all__ = ["BRANCHES", "branch_index", "branch_name", "short_branch_names"]

#: (8, 3) sign triples (shoulder = sign theta2, elbow = sign theta4, wrist = sign theta6) of the rows.
BRANCHES = np.array([[s, e, w] for e in (-1, 1) for s in (1, -1) for w in (1, -1)], dtype=int)
BRANCHES.setflags(write=False)

_ROWS = {tuple(b): i for i, b in enumerate(BRANCHES.tolist())}


def branch_index(branch) -> int:
    """Row index (0..7) of a branch: a (shoulder, elbow, wrist) triple of signs +-1, its short
    name (``"+-+"``, as :func:`branch_name` with ``short=True`` writes it), or a row index.

    Raises :class:`~kinematics.errors.InvalidArgumentError` for anything else.
    """
    if isinstance(branch, (int, np.integer)) and not isinstance(branch, bool):
        if 0 <= int(branch) < 8:
            return int(branch)
    elif isinstance(branch, str):
        if len(branch) == 3 and set(branch) <= {"+", "-"}:
            return _ROWS[tuple(1 if c == "+" else -1 for c in branch)]
    elif not isinstance(branch, (str, bytes)):
        try:
            b = np.asarray(branch)
        except (TypeError, ValueError):
            b = None
        if b is not None and b.shape == (3,) and b.dtype.kind in "iuf" and np.all(np.abs(b) == 1):
            return _ROWS[tuple(int(v) for v in b)]
    raise InvalidArgumentError(
        f"branch must be three signs +-1 (shoulder, elbow, wrist), a name such as '+-+' or a row index 0..7, "
        f"got {branch!r}",
        argument="branch",
    )


def branch_name(branch, short: bool = False) -> str:
    """Human-readable name of a branch, e.g. ``"(shoulder +, elbow -, wrist +)"``, or with
    ``short`` its three signs ``"+-+"`` (which :func:`branch_index` reads back)."""
    if short:
        return str(short_branch_names(BRANCHES[branch_index(branch)]))
    s, e, w = BRANCHES[branch_index(branch)].tolist()
    f = lambda v: "+" if v > 0 else "-"  # noqa: E731
    return f"(shoulder {f(s)}, elbow {f(e)}, wrist {f(w)})"


def short_branch_names(signs: ArrayLike) -> np.ndarray:
    """The short names (...) such as ``"+-+"`` of sign triples ``signs`` (..., 3) (shoulder,
    elbow, wrist; any sign > 0 is "+"), vectorised."""
    a = as_float_array(signs, "signs")
    if a.ndim < 1 or a.shape[-1] != 3:
        raise ShapeError(f"signs must have shape (..., 3), got {a.shape}")
    c = np.where(a > 0, "+", "-")
    return np.char.add(np.char.add(c[..., 0], c[..., 1]), c[..., 2])
