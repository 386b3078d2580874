import numpy as np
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


def angle_diff(a, b):
    return np.abs(kinematics.wrap_angle(np.asarray(a) - np.asarray(b)))


def pose_error(T1, T2):
    """(translation error metres, rotation error radians), elementwise max over the batch."""
    from kinematics.rotations import rotation_angle_between

    dp = np.linalg.norm(T1[..., :3, 3] - T2[..., :3, 3], axis=-1)
    dr = rotation_angle_between(T1[..., :3, :3], T2[..., :3, :3])
    return float(np.max(dp)), float(np.max(dr))
