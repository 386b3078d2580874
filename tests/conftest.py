"""Test configuration: the hypothesis profiles and shared fixtures.

Profiles (``HYPOTHESIS_PROFILE=...``): ``ci`` (default) runs a fixed, derandomized set of
examples so that CI is quick and repeatable; ``deep`` draws random seeds (print_blob shows
how to reproduce a failure) and 20x the examples of every property test, for a run before an
issue that touches the maths is resolved; pytest's ``--hypothesis-seed=N`` fixes its seed.
"""

import os

import pytest
from hypothesis import settings

import kinematics

from .helpers import DEEP_FACTOR

#: Examples of a property test without settings of its own: CI's quick fixed set; the deep
#: profile takes 150 x DEEP_FACTOR (the kinematics properties are cheap per example, but at 150
#: each the suite spent 15 s of its minute on them).
CI_EXAMPLES, DEEP_EXAMPLES = 60, 150 * DEEP_FACTOR
settings.register_profile("ci", max_examples=CI_EXAMPLES, deadline=None, derandomize=True)
settings.register_profile("deep", max_examples=DEEP_EXAMPLES, deadline=None, derandomize=False, database=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def paper():
    return kinematics.paper_arm()


@pytest.fixture
def iiwa():
    return kinematics.iiwa14()
