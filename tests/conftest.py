import pytest
from hypothesis import settings

import kinematics

settings.register_profile("ci", max_examples=150, deadline=None, derandomize=True)
settings.load_profile("ci")


@pytest.fixture
def paper():
    return kinematics.paper_arm()


@pytest.fixture
def iiwa():
    return kinematics.iiwa14()
