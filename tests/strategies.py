"""Hypothesis strategies: random S-R-S geometries, joint maps and joint vectors."""

import numpy as np
from hypothesis import strategies as st

from kinematics import SRSArm


@st.composite
def arms(draw):
    d4_kind = draw(st.sampled_from(["neg", "zero", "pos"]))
    d4 = {"neg": -draw(st.floats(0.01, 0.4)), "zero": 0.0, "pos": draw(st.floats(0.01, 0.4))}[d4_kind]
    sign = np.array(draw(st.lists(st.sampled_from([-1.0, 1.0]), min_size=7, max_size=7)))
    offset = np.array(draw(st.lists(st.sampled_from([0.0, np.pi / 2, -np.pi / 2, np.pi]), min_size=7, max_size=7)))
    return SRSArm(
        d1=draw(st.floats(0.0, 0.5)),
        d3=draw(st.floats(0.2, 1.0)),
        d4=d4,
        d5=draw(st.floats(0.2, 1.0)),
        d7=draw(st.floats(0.0, 0.3)),
        joint_sign=sign,
        joint_offset=offset,
        lower=np.full(7, -np.pi),
        upper=np.full(7, np.pi),
    )


_angle = st.floats(-np.pi, np.pi, allow_nan=False)
_near_zero = st.one_of(st.floats(1e-4, 1e-2), st.floats(-1e-2, -1e-4))


@st.composite
def chain_angles(draw):
    """Chain angles with, sometimes, one of theta2 / theta4 / theta6 near a singularity (0 or pi).

    (Two near-singular joints at once compound: the IK is then exact in the pose but q is
    recovered only to about eps / (sin a sin b); those states are covered by test_singular.)
    """
    t = np.array(draw(st.lists(_angle, min_size=7, max_size=7)))
    for j in draw(st.sampled_from([(), (1,), (3,), (5,)])):
        kind = draw(st.sampled_from(["near0", "nearpi"]))
        if kind == "near0":
            t[j] = draw(_near_zero)
        elif kind == "nearpi":
            t[j] = np.pi - abs(draw(_near_zero)) if draw(st.booleans()) else -np.pi + abs(draw(_near_zero))
    return t
