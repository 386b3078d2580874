"""URDF import: round trips of random S-R-S geometries in random frame conventions, the
iiwa14 of the common ROS description, a nearly S-R-S arm, and arms that are not S-R-S."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import InvalidModelError, NotSRSError, from_urdf, iiwa14

from ..helpers import examples
from ..strategies import arms
from ..urdf_writer import IIWA14_URDF, panda_urdf, srs_urdf


def _urdf_fk(text, q):
    """yourdfpy's own FK of the URDF (the oracle): base <- tcp/end link at each q (N, 7)."""
    import io

    import yourdfpy

    u = yourdfpy.URDF.load(io.StringIO(text), load_meshes=False, build_collision_scene_graph=False,
                           load_collision_meshes=False)
    tip = [n for n in u.link_map if n not in {j.parent for j in u.joint_map.values()}][0]
    out = []
    for qk in q:
        u.update_cfg(qk)
        out.append(u.get_transform(tip, u.base_link))
    return np.array(out)


def _with_base_and_tool(arm, rng):
    base, tool = np.eye(4), np.eye(4)
    from scipy.spatial.transform import Rotation

    base[:3, :3], base[:3, 3] = Rotation.random(random_state=rng).as_matrix(), rng.uniform(-0.5, 0.5, 3)
    tool[:3, :3], tool[:3, 3] = Rotation.random(random_state=rng).as_matrix(), rng.uniform(-0.1, 0.1, 3)
    return arm.with_(base=base, tool=tool)


@settings(max_examples=examples(15), deadline=None)
@given(arm=arms(), seed=st.integers(0, 2**31), convention=st.sampled_from(["random", "right", "none"]))
def test_round_trip_of_random_srs_arms_in_any_frame_convention(arm, seed, convention):
    """SRSArm -> URDF (rotated and slid joint frames, fixed joints between) -> from_urdf: the
    same FK for the URDF's joint values, to 1e-9 m, and the URDF's FK agrees (yourdfpy)."""
    rng = np.random.default_rng(seed)
    arm = _with_base_and_tool(arm, rng)
    names = [f"j{k}_{seed % 97}" for k in range(7)]
    text = srs_urdf(arm, rng, convention, names=names)
    got = from_urdf(text)
    q = rng.uniform(arm.lower, arm.upper, (50, 7))
    assert np.max(np.abs(got.fk(q) - arm.fk(q))) < 1e-9
    assert got.approximation == 0.0 and got.joint_names == tuple(names)
    # d4's sign is a choice of the chain's z3 direction (the joint map follows it); its size is not
    assert abs(got.d3 - arm.d3) < 1e-9 and abs(abs(got.d4) - abs(arm.d4)) < 1e-9 and abs(got.d5 - arm.d5) < 1e-9
    assert np.max(np.abs(_urdf_fk(text, q[:5]) - arm.fk(q[:5]))) < 1e-9


def test_the_iiwa14_of_the_common_ros_description_is_the_preset():
    arm = from_urdf(IIWA14_URDF)
    ref = iiwa14()
    q = np.random.default_rng(0).uniform(ref.lower, ref.upper, (500, 7))
    assert np.max(np.abs(arm.fk(q) - ref.fk(q))) < 1e-12  # the URDF's joint values are KUKA's
    assert np.max(np.abs(_urdf_fk(IIWA14_URDF, q[:20]) - arm.fk(q[:20]))) < 1e-12
    assert arm.joint_names == tuple(f"iiwa_joint_{k}" for k in range(1, 8)) and arm.name == "iiwa14"
    np.testing.assert_allclose(arm.upper, np.deg2rad([170, 120, 170, 120, 170, 120, 175]), atol=1e-4)
    np.testing.assert_allclose(arm.max_velocity, ref.max_velocity, atol=1e-8)
    np.testing.assert_allclose(arm.max_jerk, ref.max_jerk, atol=1e-6)  # the presets' ratios
    assert (arm.d1, arm.d3, arm.d5, arm.d7) == pytest.approx((0.36, 0.42, 0.40, 0.126), abs=1e-12)


def _shifted_iiwa(dx):
    return IIWA14_URDF.replace('<origin xyz="0 0 0.2025"', f'<origin xyz="{dx} 0 0.2025"')


def test_a_nearly_srs_arm_is_refused_then_modelled_with_its_error_recorded():
    """Joint 2 moved 0.436 mm off joint 1's axis (as in a ROS-Industrial iiwa description)."""
    text = _shifted_iiwa(0.000436)
    with pytest.raises(NotSRSError, match=r"iiwa_joint_2's axis misses iiwa_joint_1's by 0.436 mm") as info:
        from_urdf(text)
    assert info.value.joints == ("iiwa_joint_1", "iiwa_joint_2") and info.value.miss == pytest.approx(0.000436, rel=1e-6)
    arm = from_urdf(text, tolerance=1e-3)
    assert 1e-4 < arm.approximation < 2e-3  # about the offset, not more
    q = np.random.default_rng(1).uniform(arm.lower, arm.upper, (30, 7))
    err = np.linalg.norm(arm.fk(q)[:, :3, 3] - _urdf_fk(text, q)[:, :3, 3], axis=1)
    assert np.max(err) <= arm.approximation * 1.5


def test_a_panda_is_not_srs_and_says_where():
    with pytest.raises(NotSRSError, match=r"panda_joint4's axis misses panda_joint3's by 82.500 mm"):
        from_urdf(panda_urdf())


@pytest.mark.parametrize("change,match", [
    (lambda t: t.replace('type="revolute"', 'type="prismatic"', 1), "prismatic"),
    (lambda t: t.replace("<robot", "<robt", 1), "cannot read the URDF"),
    (lambda t: t.replace('</robot>', '<link name="spare"/><joint name="x" type="fixed"><parent link="iiwa_link_3"/>'
                                     '<child link="spare"/></joint></robot>'), "2 end links.*give tip_link"),
])
def test_unusable_urdfs_are_refused_with_the_reason(change, match):
    with pytest.raises(InvalidModelError, match=match):
        from_urdf(change(IIWA14_URDF))


def test_chain_ends_and_arguments_are_checked(tmp_path):
    with pytest.raises(InvalidModelError, match="6 moving joints"):
        from_urdf(IIWA14_URDF, tip_link="iiwa_link_6")
    finger = ('<joint name="finger" type="revolute"><parent link="iiwa_link_ee"/><child link="finger_link"/>'
              '<axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint><link name="finger_link"/></robot>')
    with pytest.raises(InvalidModelError, match="8 moving joints.*give tip_link"):
        from_urdf(IIWA14_URDF.replace("</robot>", finger))
    assert from_urdf(IIWA14_URDF.replace("</robot>", finger), tip_link="iiwa_link_ee").d7 == pytest.approx(0.126)
    with pytest.raises(InvalidModelError, match="tip_link 'nope' is not a link"):
        from_urdf(IIWA14_URDF, tip_link="nope")
    with pytest.raises(InvalidModelError, match="no URDF file"):
        from_urdf(str(tmp_path / "missing.urdf"))
    with pytest.raises(InvalidModelError, match="tolerance must be a positive number"):
        from_urdf(IIWA14_URDF, tolerance=0)
    for kw, match in ((dict(max_velocity="fast"), "max_velocity must be"), (dict(max_acceleration=[1, 2]), "max_acceleration"),
                      (dict(max_jerk=-1.0), "max_jerk"), (dict(tip_link=["a"]), "tip_link must be a string"),
                      (dict(name=3), "name must be a string"), (dict(seed="x"), "seed must be an integer")):
        with pytest.raises(InvalidModelError, match=match):
            from_urdf(IIWA14_URDF, **kw)
    f = tmp_path / "a.urdf"
    f.write_text(IIWA14_URDF)
    assert from_urdf(f, tip_link="iiwa_link_7").d7 == pytest.approx(0.081)  # a file path; the flange link as tip


_VALUE = st.one_of(st.sampled_from(["", "nan", "inf", "-1e400", "1 2", "a b c", "0 0 0", "1e308 1e308 1e308", "x"]),
                   st.floats(allow_nan=True, allow_infinity=True).map(repr), st.text(max_size=12))


def test_a_joint_origin_beyond_reach_of_any_arm_is_refused_by_name():
    """An origin 1.8e308 m out overflowed the axes' geometry into an internal AssertionError
    (deep profile, seed 20261259); a kilometre and more is a unit error."""
    text = IIWA14_URDF.replace('xyz="0 0.1845 0"', 'xyz="0 1.7976931348623155e+308 0"', 1)
    assert text != IIWA14_URDF
    with pytest.raises(InvalidModelError, match=r"its origin lies 1.8e\+308 m from its parent link \(more than 1000 m"):
        from_urdf(text)


@settings(max_examples=examples(60), deadline=None)
@given(data=st.data())
def test_a_damaged_urdf_gives_a_typed_error_never_a_raw_one(data):
    """Attribute values replaced by junk, elements dropped: from_urdf either builds an arm or
    raises InvalidModelError (NotSRSError among them), nothing else, and no NumPy warning (an
    rpy of 1e308 overflowed inside the parser, an axis of 1e200 in its norm, which then called
    it "no direction")."""
    import re

    text = IIWA14_URDF
    attrs = list(re.finditer(r'(xyz|rpy|lower|upper|velocity|type|link|name)="([^"]*)"', text))
    for m in sorted(data.draw(st.lists(st.sampled_from(attrs), max_size=3, unique_by=lambda m: m.start())),
                    key=lambda m: -m.start()):
        junk = data.draw(_VALUE).replace('"', "").replace("<", "").replace("&", "")
        text = text[: m.start(2)] + junk + text[m.end(2):]
    if data.draw(st.booleans()):
        joints = list(re.finditer(r"<joint .*?</joint>", text, re.S))
        m = data.draw(st.sampled_from(joints))
        text = text[: m.start()] + text[m.end():]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            arm = from_urdf(text)
    except InvalidModelError:
        return
    assert np.all(np.isfinite(arm.fk(np.zeros(7))))


def test_a_continuous_joint_and_an_unlimited_range_span_two_turns_and_plan_from_beyond_pi():
    """A continuous last joint, and a first joint of +-1e4 rad (as URDFs write "unlimited"): each
    range is cut to two turns either way; a path from q0 beyond pi on both plans the robot's
    own values, continuous (:mod:`kinematics.joint_windows`). Before, both joints were
    planned in (-pi, pi], and the start's 3.6 rad was refused as outside the limits."""
    from planner import plan

    text = IIWA14_URDF.replace('<joint name="iiwa_joint_7" type="revolute">', '<joint name="iiwa_joint_7" type="continuous">')
    text = text.replace('lower="-2.96706" upper="2.96706" effort="320"', 'lower="-1e4" upper="1e4" effort="320"', 1)
    arm = from_urdf(text)
    bound = 4 * np.pi
    assert (arm.lower[0], arm.upper[0], arm.lower[6], arm.upper[6]) == (-bound, bound, -bound, bound)
    q0 = np.array([3.6, 0.5, 0.0, -1.2, 0.0, 1.0, -9.0])
    T0 = arm.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.05, 0.05]
    result = plan(arm, np.stack([T0, T1]), q0=q0)
    q = result.trajectory.q
    np.testing.assert_allclose(q[0], q0, atol=1e-9)
    assert np.abs(np.diff(q, axis=0)).max() < 0.01 and np.all(arm.within_limits(q))
    with pytest.raises(InvalidModelError, match="iiwa_joint_1: its limits .* beyond"):
        from_urdf(text.replace('lower="-1e4" upper="1e4"', 'lower="20" upper="30"'))


def test_a_joint_s_number_out_of_range_is_named_by_the_urdf_s_joint_name():
    """(it said "joint 6", the arm's numbering, not the URDF's name)"""
    with pytest.raises(InvalidModelError, match=r"max_velocity of joint iiwa_joint_6 must be within") as info:
        from_urdf(IIWA14_URDF.replace('velocity="2.35619449"', 'velocity="1e-9"', 1))
    assert info.value.field == "max_velocity"
