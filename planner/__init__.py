"""armangle.planner: joint-limit-aware Cartesian path following (work in progress).

For now this package holds the ``armangle`` command line (:mod:`planner.cli`).
"""

__all__: list[str] = []
