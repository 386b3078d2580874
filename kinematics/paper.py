"""The paper's case-study data (Eqs. 48-56, Tables II, III, VI), shipped with the package.

``kinematics/data/paper_tables.json`` is a copy of the paper's tables (degrees, metres,
poses rounded to 4 decimals as printed; Table III rows 7-8 corrected per the errata).
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

import numpy as np

from .rotations import nearest_pose

__all__ = ["paper_tables", "paper_case_pose", "paper_singular_pose"]


@lru_cache(maxsize=1)
def paper_tables() -> dict:
    """The parsed tables (a dict; see the JSON file for its layout)."""
    return json.loads(resources.files("kinematics").joinpath("data/paper_tables.json").read_text())


def _case(name: str) -> dict:
    return next(c for c in paper_tables()["cases"] if c["name"] == name)


def paper_case_pose() -> np.ndarray:
    """Eq. (48) projected onto SE(3) (the printed matrix is rounded to 4 decimals)."""
    return nearest_pose(np.array(_case("table_II")["pose"]))


def paper_singular_pose() -> np.ndarray:
    """Eq. (56) projected onto SE(3): W on the z0 axis to the printed precision."""
    return nearest_pose(np.array(_case("table_VI")["pose"]))
