"""Evidence for the refusals of issue 14's from-q0 suites: every line that ``follow_path(q0=q0)``
refuses is searched again, independently of the planner, by a dense search of the (s, psi)
plane of q0's branch, and the refusals that search follows are printed (the planner's gaps).

The search is the test oracle ``tests/dense_search.py`` (its docstring): the path at 1 mm
(five times the suite's samples), 4096 arm angles per sample, exact IK of q0's branch at every
point inside the limits, a step allowed where psi moves at most ``max_psi_step`` per 5 mm and
every joint at most 0.2 rad, a larger step halved in (s, psi) down to 2**-14 of an interval; a
start singular at a pair searched on every branch q0 lies on, the pair free to turn first;
a change of branch mid-path, by a straight segment through a shoulder or wrist singular point
of the path (found by Newton's method), onto the branch it leads to. It does not search a stop
of the TCP. The greedy numerical follower (:func:`kinematics.numerical.greedy_follow`) runs on the
same refusals, as the baseline of the same run.

Run: python benchmarks/refusals.py [--quick]   (about 3 s per refused line)
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
_spec = importlib.util.spec_from_file_location("_bench_util", _HERE / "_util.py")
_util = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_util)

from kinematics import iiwa14  # noqa: E402
from kinematics.numerical import greedy_follow  # noqa: E402
from planner import InfeasiblePathError, follow_path  # noqa: E402

SUITES = {"generic": (100, None), "q2, q6 near 0": (50, ((1, 5), "near")), "q2 = 0": (50, ((1,), "exact")),
          "q6 = 0": (50, ((5,), "exact")), "q2 = q6 = 0": (20, ((1, 5), "exact"))}
_spec = importlib.util.spec_from_file_location("_dense_search", _HERE.parent / "tests" / "dense_search.py")
_search = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_search)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the first 20 lines of each suite")
    args = ap.parse_args(argv)
    arm = iiwa14()
    print("refusals of follow_path(q0=q0) on issue 14's suites, each searched densely (see the docstring)")
    print(f"{'suite':16s} {'lines':>5s} {'refused':>7s} {'greedy follows':>14s} {'dense search follows':>20s} {'s per search':>12s}")
    for name, (n, singular) in SUITES.items():
        lines = _util.lines_from_q0(arm, n, singular=singular)[: 20 if args.quick else n]
        refused, greedy, found, t = [], [], [], 0.0
        for i, (q0, path) in enumerate(lines):
            try:
                follow_path(arm, path, q0=q0)
                continue
            except InfeasiblePathError:
                refused.append(i)
            if greedy_follow(arm, path.poses, q0, max_joint_step=0.2, margin=0.01).ok:
                greedy.append(i)
            t0 = time.perf_counter()
            if _search.search_all(arm, q0, path):
                found.append(i)
            t += time.perf_counter() - t0
        print(f"{name:16s} {len(lines):5d} {len(refused):7d} {len(greedy):14d} {len(found):20d} {t / max(len(refused), 1):12.1f}"
              + (f"   followed by the search: lines {found}" if found else ""))


if __name__ == "__main__":
    main()
