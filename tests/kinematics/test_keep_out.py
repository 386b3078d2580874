"""Keep-out zones as arm-angle sets, checked against an independent collision library (coal):
every arm angle a set calls clear is collision-free, every collision-free one (of a dense
sampling) is in it, and the exact cases end their intervals where the clearance is zero."""

import coal  # the independent oracle (a dev dependency): capsule-shape distances
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import BRANCHES, InvalidArgumentError, iiwa7, iiwa14, paper_arm
from kinematics.obstacles import ArmBody, Box, Cylinder, Plane, Sphere, body_clearance, body_points

from ..helpers import examples

GRID = np.linspace(-np.pi, np.pi, 361)[:-1]
#: The sets of certified pairs may miss this much clearance (m) at their boundaries:
#: the Lipschitz bound's tolerance (1 mrad) times the largest elbow circle (< 1 m).
CERTIFIED_SLACK = 2e-3


def _rotation_z_to(d):
    """A rotation whose z axis is the unit of d."""
    z = d / np.linalg.norm(d)
    x = np.cross(z, [1.0, 0, 0] if abs(z[0]) < 0.9 else [0, 1.0, 0])
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _coal_shape(shape):
    """(coal geometry, its transform) of a keep-out shape."""
    T = coal.Transform3s()
    if isinstance(shape, Plane):  # coal's half-space n.x <= d is solid: the forbidden side
        return coal.Halfspace(shape.normal, float(shape.normal @ shape.point)), T
    T.setTranslation(np.asarray(shape.center, dtype=float))
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius), T
    if isinstance(shape, Box):
        T.setRotation(np.asarray(shape.rotation, dtype=float))
        return coal.Box(*map(float, shape.size)), T
    return coal.Cylinder(shape.radius, 1e3 if shape.height is None else shape.height), T


def _coal_distance(a, b, radius, shape):
    """coal's distance (m, negative in contact) between the capsule a-b of ``radius`` and ``shape``."""
    geo, T = _coal_shape(shape)
    d = b - a
    Tc = coal.Transform3s()
    Tc.setTranslation(0.5 * (a + b))
    length = float(np.linalg.norm(d))
    if length > 1e-12:
        Tc.setRotation(_rotation_z_to(d))
    cap = coal.Capsule(max(radius, 1e-9), length) if length > 1e-12 else coal.Sphere(max(radius, 1e-9))
    res = coal.DistanceResult()
    return coal.distance(coal.CollisionObject(cap, Tc), coal.CollisionObject(geo, T), coal.DistanceRequest(), res)


def _oracle(arm, body, q, shapes):
    """Least coal distance of the body at joint values q (n, 7) from any shape, (n,)."""
    pts = body_points(arm, q)
    caps = body.capsules(abs(arm.d4) > 0)
    return np.array([min(_coal_distance(p[i], p[j], r, s) for i, j, r in caps for s in shapes) for p in pts])


_coord = st.floats(-0.8, 0.8)


@st.composite
def _shapes(draw):
    kind = draw(st.sampled_from(["plane", "sphere", "box", "cylinder", "column"]))
    c = np.array([draw(_coord), draw(_coord), draw(st.floats(0.0, 1.2))])
    if kind == "plane":
        n = np.array([draw(st.floats(-1, 1)), draw(st.floats(-1, 1)), draw(st.floats(0.2, 1))])
        return Plane(c * [1, 1, 0.2], n)
    if kind == "sphere":
        return Sphere(c, draw(st.floats(0.03, 0.3)))
    if kind == "box":
        a = draw(st.floats(-np.pi, np.pi))
        R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1.0]])
        return Box(c, [draw(st.floats(0.05, 0.5)) for _ in range(3)], R)
    return Cylinder(c, draw(st.floats(0.03, 0.3)), draw(st.floats(0.1, 1.0)) if kind == "cylinder" else None)


def _case(arm, body, q, shapes, exact_only=False):
    """Compare the sets of the pose FK(q) with coal over GRID, both elbow solutions."""
    T = arm.fk(q)
    fa = arm.feasible_arm_angles(T, keep_out=shapes, link_radius=body)
    plain = arm.feasible_arm_angles(T)
    for row in (0, 2):  # one branch per elbow solution; the body depends only on it
        qs = arm.ik_branch(np.broadcast_to(T, (len(GRID), 4, 4)), GRID, row, str(fa.reference))
        dist = _oracle(arm, body, qs, shapes)
        joint = plain.intervals((), row).contains(GRID)
        got = fa.intervals((), row).contains(GRID)
        assert not np.any(got & (dist < -1e-9)), f"a colliding arm angle is called clear ({dist[got].min():.2e} m)"
        slack = 1e-6 if exact_only else CERTIFIED_SLACK
        missed = joint & ~got & (dist > slack)
        assert not np.any(missed), f"clear arm angles missing: {GRID[missed][:4]} (distance {dist[missed][:4]})"
    return fa, plain


@settings(max_examples=examples(8), deadline=None)
@given(q=st.lists(st.floats(-2.0, 2.0), min_size=7, max_size=7), shapes=st.lists(_shapes(), min_size=1, max_size=3),
       radius=st.floats(0.0, 0.1), preset=st.sampled_from([iiwa14, paper_arm]))
def test_sets_agree_with_a_collision_library(q, shapes, radius, preset):
    arm = preset()
    _case(arm, ArmBody(radius, radius), np.array(q), shapes)


@settings(max_examples=examples(8), deadline=None)
@given(q=st.lists(st.floats(-2.0, 2.0), min_size=7, max_size=7),
       shape=st.one_of(_shapes().filter(lambda s: not isinstance(s, Box)),
                       st.builds(lambda c, s: Box(c, s), st.tuples(_coord, _coord, st.floats(0, 1.2)), st.tuples(*[st.floats(0.05, 0.5)] * 3))))
def test_the_exact_cases_are_exact(q, shape):
    """iiwa (no elbow offset): a capsule against a plane, a sphere or a column, and the elbow
    point against any shape: every clear arm angle is in the set (no tolerance), and every
    interval ends at a joint limit's critical point or where the clearance is zero (1e-9)."""
    arm = iiwa14()
    exact = isinstance(shape, (Plane, Sphere)) or (isinstance(shape, Cylinder) and shape.height is None)
    body = ArmBody(0.06, 0.05) if exact else ArmBody(0.0, 0.0, elbow_only=True)
    fa, plain = _case(arm, body, np.array(q), [shape], exact_only=True)
    T = arm.fk(np.array(q))
    for row in (0, 2):
        crit = plain.points[row, : plain.count[row]]
        for end in fa.intervals((), row).intervals.ravel():
            if np.min(np.abs(np.angle(np.exp(1j * (crit - end)))), initial=np.inf) < 1e-9 or abs(abs(end) - np.pi) < 1e-12:
                continue
            qe = arm.ik_branch(T, end, row, str(fa.reference))
            c = body_clearance(arm, qe, [shape], body)[0]
            assert abs(c) < 1e-9, f"interval end {end} has clearance {c:.3e} m"


def test_the_elbow_point_against_a_sphere_is_one_circle_arc():
    """A sphere about a point of the elbow's circle blocks exactly the arc of the circle inside it."""
    arm = iiwa7()
    q = np.deg2rad([10, 50, 0, -80, 0, 40, 0])
    T = arm.fk(q)
    E = body_points(arm, q)[2]
    ball = Sphere(E, 0.05)
    body = ArmBody(0.0, 0.0, elbow_only=True)
    fa = arm.feasible_arm_angles(T, keep_out=ball, link_radius=body)
    psi0 = float(arm.arm_angle(q, str(fa.reference)))
    row = int(np.flatnonzero(np.all(BRANCHES == arm.branch(q), axis=1))[0])
    assert not fa.intervals((), row).contains(psi0)
    assert fa.intervals((), row).contains(psi0 + 0.5)


def test_far_shapes_change_nothing_and_the_whole_circle_can_be_blocked():
    arm = iiwa14()
    T = arm.fk(np.full(7, 0.3))
    plain = arm.feasible_arm_angles(T)
    far = arm.feasible_arm_angles(T, keep_out=[Sphere([5, 5, 5], 0.1), Plane([0, 0, -3], [0, 0, 1])])
    np.testing.assert_array_equal(far.measure(), plain.measure())
    around = arm.feasible_arm_angles(T, keep_out=Sphere([0, 0, 0.36], 0.05))  # the shoulder is inside
    assert np.all(around.measure() == 0)


def test_batch_and_reference_x_agree_with_single_poses():
    """The batch (NumPy) path and the one-pose float path give the same sets."""
    arm = iiwa14()
    rng = np.random.default_rng(4)
    T = arm.fk(rng.uniform(arm.lower, arm.upper, (12, 7)))
    T[0] = np.diag([1.0, -1.0, -1.0, 1.0])
    T[0, :3, 3] = [0.0, 0.0, 0.6]  # the wrist centre on the z0 axis: "auto" is psi_x
    shapes = [Plane([0, 0, 0.2], [0.1, 0, 1]), Sphere([0.4, 0, 0.6], 0.2), Cylinder([0, 0.4, 0.5], 0.1)]
    elbow = [Box([0.3, 0.3, 0.5], [0.4, 0.3, 0.3]), Cylinder([0.2, -0.3, 0.5], 0.2, 0.3), Sphere([0, 0.3, 0.6], 0.1)]
    mounted = iiwa14(base=np.array([[0, -1, 0, 0.1], [1, 0, 0, 0.2], [0, 0, 1, 0.3], [0, 0, 0, 1.0]]))
    for robot, zones, body in ((arm, shapes, None), (arm, elbow, ArmBody(0.0, 0.0, elbow_only=True)), (mounted, shapes, 0.05)):
        poses = T if robot is arm else robot.fk(rng.uniform(arm.lower, arm.upper, (12, 7)))
        batch = robot.feasible_arm_angles(poses, keep_out=zones, link_radius=body)  # the NumPy path
        assert robot is not arm or batch.reference[0] == "x"
        for i in range(12):
            one = robot.feasible_arm_angles(poses[i], keep_out=zones, link_radius=body)  # the float path
            for b in range(8):
                np.testing.assert_allclose(batch.intervals(i, b).intervals, one.intervals((), b).intervals, atol=1e-9)


@pytest.mark.parametrize("make,match", [
    (lambda: Sphere([0, 0], 0.1), "center must be 3 numbers"),
    (lambda: Sphere([0, 0, 0], -1), "radius must be finite and > 0"),
    (lambda: Plane([0, 0, 0], [0, 0, 0]), "normal must not be the zero vector"),
    (lambda: Box([0, 0, 0], [1, 0, 1]), "size must be positive"),
    (lambda: Box([0, 0, 0], [1, 1, 1], np.ones((3, 3))), "not a rotation"),
    (lambda: Cylinder([0, 0, np.nan], 0.1), "center contains NaN"),
    (lambda: Cylinder([0, 0, 0], 0.1, height=0), "height must be finite and > 0"),
    (lambda: iiwa14().feasible_arm_angles(np.eye(4), keep_out="table"), "keep_out must be a shape"),
    (lambda: iiwa14().feasible_arm_angles(np.eye(4), keep_out=[3]), r"keep_out\[0\] must be a Plane"),
    (lambda: iiwa14().feasible_arm_angles(np.eye(4), keep_out=[], link_radius=(0.1, 0.1, 0.1)), "link_radius must be a number or a pair"),
    (lambda: iiwa14().feasible_arm_angles(np.eye(4), keep_out=[], link_radius=-0.1), "link_radius must be finite"),
    # beyond any cell: a unit error, and 1e300 overflowed the distances into NumPy warnings
    (lambda: Sphere([1e300, 0, 0], 0.1), "center's entries must be at most 1000 m"),
    (lambda: Sphere([1, 0, 0], 1e300), "radius must be at most 1000 m"),
    (lambda: Box([0, 0, 0], [1e300, 1, 1]), "size's entries must be at most 1000 m"),
    (lambda: Cylinder([0, 0, 0], 0.1, height=2e3), "height must be at most 1000 m"),
    (lambda: Plane([0, 0, -1e300], [0, 0, 1]), "point's entries must be at most 1000 m"),
])
def test_bad_shapes_and_bodies_are_typed_errors(make, match):
    with pytest.raises(InvalidArgumentError, match=match):
        make()


def test_a_plane_normal_of_huge_entries_is_normalised():
    """(its norm, 1e300 * sqrt 2, overflowed to inf, which made it the zero vector)"""
    assert np.allclose(Plane([0, 0, 0], [1e300, 1e300, 0]).normal, [2**-0.5, 2**-0.5, 0], atol=1e-15)


def test_a_shape_beside_the_forearm_only_blocks_it():
    """A ball far from the shoulder (beyond the upper arm's reach) but on the forearm at one
    arm angle: that arm angle is blocked (the shortcut for far shapes needs both S and W far)."""
    arm = iiwa14()
    q = np.deg2rad([0, 60, 0, -30, 0, 30, 0])
    S, E, _, W = body_points(arm, q)
    side = np.cross(E - W, [0, 0, 1])
    ball = Sphere(W + 0.6 * (E - W) + 0.05 * side / np.linalg.norm(side), 0.06)
    assert ball.signed_distance(S) > arm.d3 + 0.075
    body = ArmBody(0.075, 0.07)
    fa, _ = _case(arm, body, q, [ball])
    row = int(np.flatnonzero(np.all(BRANCHES == arm.branch(q), axis=1))[0])
    assert not fa.intervals((), row).contains(float(arm.arm_angle(q, str(fa.reference))))


def test_empty_and_partly_unreachable_batches():
    arm = iiwa14()
    zones = [Sphere([0.3, 0, 0.5], 0.1), Plane([0, 0, 0], [0, 0, 1])]
    assert arm.feasible_arm_angles(np.zeros((0, 4, 4)), keep_out=zones).points.shape[0] == 0
    T = arm.fk(np.full((2, 3, 7), 0.2))
    T[0, 1, :3, 3] = [5.0, 5.0, 5.0]  # out of reach: no arm angle, and no error in a batch
    fa = arm.feasible_arm_angles(T, keep_out=zones)
    assert fa.measure().shape == (2, 3, 8) and np.all(fa.measure()[0, 1] == 0) and np.all(fa.measure()[1] > 0)


def test_a_breakpoint_on_a_singular_arm_angle_does_not_move_it():
    """q6 = 0: the pose's own arm angle (here ~0) is a singular one; a zone's breakpoint within
    1e-15 of it must leave it where the joint sets put it (found by the deep profile)."""
    arm = iiwa14()
    q = np.array([0.0, -1.5726411902708346, 0.0, -1.7586470397392358, 0.0, 0.0, 0.0])
    shapes = [Sphere([0, 0, 0], 0.10419340251345936), Plane([0, 0, 0], [0, 0, 1]), Cylinder([2.22044605e-16, -0.25, 0], 0.125)]
    fa, plain = _case(arm, ArmBody(0.0, 0.0), q, shapes)
    T = arm.fk(q)
    batch = arm.feasible_arm_angles(T[None], keep_out=shapes, link_radius=ArmBody(0.0, 0.0))
    for sets in (fa.intervals((), 0), batch.intervals(0, 0)):
        np.testing.assert_array_equal(sets.singular, plain.intervals((), 0).singular)
