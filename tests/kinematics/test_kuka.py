"""KUKA LBR iiwa redundancy values (E1, status, turn): known configurations, the wrist root
point from an iiwa URDF's own FK (yourdfpy) as the oracle of status bit 0, and the errors."""

import io

import numpy as np
import pytest

from kinematics import ArmangleError, from_urdf, iiwa7, iiwa14, kuka_redundancy, paper_arm
from kinematics.kuka import is_lbr_iiwa

from ..urdf_writer import IIWA14_URDF

D = np.deg2rad


@pytest.mark.parametrize("q, e1, status, turn", [
    # leaning forward, elbow bent the usual way (A4 < 0), A6 > 0: ground area; turn: A4's bit
    ([0, 30, 0, -60, 0, 60, 0], 0.0, 0b010, 0b0001000),
    # leaning back over the base (W behind A1's axis), A4 > 0, A6 < 0
    ([0, -30, 0, 60, 0, -60, 0], 0.0, 0b101, 0b0100010),
    # the candle: W on A1's axis (ground area), A6 = 0 counts as <= 0
    ([0, 0, 0, 0, 0, 0, 0], 0.0, 0b100, 0),
    # A1 turned by 90 deg and 170 deg: the A1 frame turns with it, the status does not change
    ([90, 30, 25, -60, 0, 60, 0], 25.0, 0b010, 0b0001000),
    ([-170, 30, -25, -60, -10, 60, -45], -25.0, 0b010, 0b1011101),
    # leaning forward but folded back over the base: W behind A1's axis
    ([0, 20, 0, 120, 0, 30, 0], 0.0, 0b001, 0),
])
def test_known_configurations(q, e1, status, turn):
    r = kuka_redundancy(iiwa14(), D(q))
    assert float(r.e1) == pytest.approx(D(e1)) and int(r.status) == status and int(r.turn) == turn


def test_status_bit_0_is_the_wrist_root_point_behind_a1_in_the_urdfs_own_fk():
    """The oracle: the origin of iiwa_link_6 (where the axes of A5, A6 and A7 meet) by
    yourdfpy's FK of an iiwa14 URDF in the rotated-frame convention, its x in the frame of
    A1; bits 1 and 2 and the turn from the signs, E1 = A3. Over random joint values, for the
    preset and for the arm read from the URDF (same joint values)."""
    import yourdfpy

    u = yourdfpy.URDF.load(io.StringIO(IIWA14_URDF), load_meshes=False, build_collision_scene_graph=False,
                           load_collision_meshes=False)
    arms = [iiwa14(), from_urdf(IIWA14_URDF)]
    rng = np.random.default_rng(7)
    q = rng.uniform(arms[0].lower, arms[0].upper, (300, 7))
    w = []
    for qk in q:
        u.update_cfg(qk)
        w.append(u.get_transform("iiwa_link_6", u.base_link)[:3, 3])
    w = np.array(w)
    x_a1 = np.cos(q[:, 0]) * w[:, 0] + np.sin(q[:, 0]) * w[:, 1]
    assert np.mean(x_a1 < 0) > 0.2 and np.mean(x_a1 > 0) > 0.2  # both areas drawn
    expected = (x_a1 < 0).astype(int) | (q[:, 3] < 0) << 1 | (q[:, 5] <= 0) << 2
    turn = ((q < 0) * (1 << np.arange(7))).sum(axis=1)
    for arm in arms:
        assert is_lbr_iiwa(arm)
        r = kuka_redundancy(arm, q)
        assert r.status.shape == r.turn.shape == r.e1.shape == (300,)
        np.testing.assert_array_equal(r.status, expected)
        np.testing.assert_array_equal(r.turn, turn)
        np.testing.assert_array_equal(r.e1, q[:, 2])


def test_a_base_transform_does_not_change_the_status():
    """The wrist root point is taken in the robot's base frame, not the world's."""
    base = np.eye(4)
    base[:3, :3] = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])  # turned 90 deg about z
    base[:3, 3] = [2.0, -1.0, 0.5]
    q = np.random.default_rng(3).uniform(iiwa7().lower, iiwa7().upper, (50, 7))
    plain, moved = kuka_redundancy(iiwa7(), q), kuka_redundancy(iiwa7(base=base), q)
    np.testing.assert_array_equal(plain.status, moved.status)
    assert kuka_redundancy(iiwa7(), np.zeros((2, 3, 7))).status.shape == (2, 3)


def test_only_iiwas_are_iiwas_and_bad_joints_are_typed_errors():
    assert is_lbr_iiwa(iiwa7()) and not is_lbr_iiwa(paper_arm())
    for bad in (np.zeros(6), [0, 0, 0, np.nan, 0, 0, 0], "q"):
        with pytest.raises(ArmangleError, match="q"):
            kuka_redundancy(iiwa14(), bad)
    with pytest.raises(ArmangleError, match="arm must be an SRSArm"):
        kuka_redundancy("iiwa14", np.zeros(7))
