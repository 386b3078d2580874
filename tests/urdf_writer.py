"""URDFs written by the tests: an SRSArm in a chosen frame convention, and known robots.

A URDF joint k sits on the chain's axis k in a frame ``J_k = C_{k-1} Tz(t_k) G_k`` at URDF
zero, where ``C_{k-1}`` is the canonical frame k-1 at the arm's joint offsets, ``t_k`` slides
the joint frame along its axis and ``G_k`` turns it (the frame convention); the joint's axis
in its own frame is then ``G_k^T (sign_k z)``. Fixed joints can be put between the moving
ones. The URDF's joint values are the arm's, so ``arm.fk(q)`` is the URDF's FK at q.
"""

import numpy as np
from scipy.spatial.transform import Rotation

ALPHA = np.deg2rad([90.0, 90.0, -90.0, 90.0, -90.0, 90.0, 0.0])


def _rz(t):
    T = np.eye(4)
    T[:2, :2] = [[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]
    return T


def _rx(a):
    T = np.eye(4)
    T[1:3, 1:3] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    return T


def _tz(d):
    T = np.eye(4)
    T[2, 3] = d
    return T


def _origin_xml(T) -> str:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gimbal lock of right-angle conventions: still exact
        rpy = Rotation.from_matrix(T[:3, :3]).as_euler("xyz")
    xyz = " ".join(repr(float(v)) for v in T[:3, 3])
    return f'<origin xyz="{xyz}" rpy="{" ".join(repr(float(v)) for v in rpy)}"/>'


def _turns(rng, convention):
    """A frame turn G (4, 4): random, right angles (as common URDFs have) or none."""
    G = np.eye(4)
    if convention == "random":
        G[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    elif convention == "right":
        G[:3, :3] = Rotation.from_euler("xyz", rng.integers(-2, 3, 3) * np.pi / 2).as_matrix()
    return G


def srs_urdf(arm, rng, convention="random", fixed_joints=True, names=None, shift=None) -> str:
    """URDF XML of ``arm`` (its base and tool included) in a ``convention`` ("random",
    "right" or "none") drawn from ``rng``; ``shift`` {k: (3,)} moves joint k's origin (0-based)
    by a vector in its parent's frame (to make a nearly S-R-S arm)."""
    names = names or [f"joint_{k + 1}" for k in range(7)]
    base = np.eye(4) if arm.base is None else arm.base
    C = base.copy()
    J, G = [], []
    for k in range(7):
        g = _turns(rng, convention)
        t = rng.uniform(-0.1, 0.1) if convention != "none" else 0.0
        J.append(C @ _tz(t) @ g)
        G.append(g)
        C = C @ _rz(arm.joint_offset[k]) @ _tz(arm.d[k]) @ _rx(ALPHA[k])
    tip = C @ (np.eye(4) if arm.tool is None else arm.tool)
    links, joints, parent = ['<link name="base"/>'], [], "base"
    frames = [np.eye(4)] + J
    for k in range(7):
        origin = np.linalg.inv(frames[k]) @ J[k]
        if shift and k in shift:
            origin[:3, 3] += shift[k]
        if fixed_joints and rng.random() < 0.5:  # split the origin by a fixed joint and a link
            F = _turns(rng, convention)
            F[:3, 3] = rng.uniform(-0.05, 0.05, 3)
            joints.append(f'<joint name="fixed_{k}" type="fixed"><parent link="{parent}"/><child link="mid_{k}"/>'
                          f"{_origin_xml(F)}</joint>")
            links.append(f'<link name="mid_{k}"/>')
            parent, origin = f"mid_{k}", np.linalg.inv(F) @ origin
        axis = G[k][:3, :3].T @ (arm.joint_sign[k] * np.array([0.0, 0.0, 1.0]))
        limit = (f'<limit lower="{float(arm.lower[k])!r}" upper="{float(arm.upper[k])!r}" effort="100" '
                 f'velocity="{float(arm.max_velocity[k])!r}"/>')
        joints.append(f'<joint name="{names[k]}" type="revolute"><parent link="{parent}"/><child link="link_{k + 1}"/>'
                      f'{_origin_xml(origin)}<axis xyz="{" ".join(repr(float(v)) for v in axis)}"/>{limit}</joint>')
        links.append(f'<link name="link_{k + 1}"/>')
        parent = f"link_{k + 1}"
    joints.append(f'<joint name="tool" type="fixed"><parent link="{parent}"/><child link="tcp"/>'
                  f"{_origin_xml(np.linalg.inv(J[6]) @ tip)}</joint>")
    links.append('<link name="tcp"/>')
    return '<?xml version="1.0"?>\n<robot name="test-arm">\n' + "\n".join(links + joints) + "\n</robot>\n"


_PANDA = [  # franka_description's joints: xyz, rpy (offset elbow and wrist: not S-R-S)
    ("0 0 0.333", "0 0 0"), ("0 0 0", "-1.5707963267948966 0 0"), ("0 -0.316 0", "1.5707963267948966 0 0"),
    ("0.0825 0 0", "1.5707963267948966 0 0"), ("-0.0825 0.384 0", "-1.5707963267948966 0 0"),
    ("0 0 0", "1.5707963267948966 0 0"), ("0.088 0 0", "1.5707963267948966 0 0"),
]


def _serial_urdf(robot: str, link: str, joint: str, rows, tip: tuple) -> str:
    """A serial chain's URDF text: links ``link.format(k)`` for k = 0..7, revolute joints
    ``joint.format(k)`` for k = 1..7 from ``rows`` (xyz, rpy, lower, upper, effort, velocity),
    then a fixed joint ``tip[0]`` to the link ``tip[1]`` at ``tip[2]`` (xyz)."""
    parts = [f'<link name="{link.format(0)}"/>']
    for k, (xyz, rpy, lower, upper, effort, velocity) in enumerate(rows, start=1):
        parts.append(f'<joint name="{joint.format(k)}" type="revolute"><parent link="{link.format(k - 1)}"/>'
                     f'<child link="{link.format(k)}"/><origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="0 0 1"/>'
                     f'<limit lower="{lower}" upper="{upper}" effort="{effort}" velocity="{velocity}"/></joint>'
                     f'<link name="{link.format(k)}"/>')
    name, child, xyz = tip
    parts.append(f'<joint name="{name}" type="fixed"><parent link="{link.format(len(rows))}"/><child link="{child}"/>'
                 f'<origin xyz="{xyz}" rpy="0 0 0"/></joint><link name="{child}"/>')
    return f'<?xml version="1.0"?>\n<robot name="{robot}">\n' + "\n".join(parts) + "\n</robot>\n"


def panda_urdf() -> str:
    """The kinematic part of a Franka Panda URDF (an offset elbow and an offset wrist)."""
    return _serial_urdf("panda", "panda_link{}", "panda_joint{}", [(xyz, rpy, -2.8, 2.8, 87, 2.1) for xyz, rpy in _PANDA],
                        ("panda_joint8", "panda_link8", "0 0 0.107"))


_PI, _HALF = "3.141592653589793", "1.5707963267948966"
#: An iiwa14 in the rotated-frame convention of the common ROS descriptions (iiwa_stack).
IIWA14_URDF = _serial_urdf("iiwa14", "iiwa_link_{}", "iiwa_joint_{}", [
    ("0 0 0.1575", "0 0 0", -2.96706, 2.96706, 320, 1.483529864),
    ("0 0 0.2025", f"{_HALF} 0 {_PI}", -2.0944, 2.0944, 320, 1.483529864),
    ("0 0.2045 0", f"{_HALF} 0 {_PI}", -2.96706, 2.96706, 176, 1.745329252),
    ("0 0 0.2155", f"{_HALF} 0 0", -2.0944, 2.0944, 176, 1.308996939),
    ("0 0.1845 0", f"-{_HALF} {_PI} 0", -2.96706, 2.96706, 110, 2.268928028),
    ("0 0 0.2155", f"{_HALF} 0 0", -2.0944, 2.0944, 40, 2.35619449),
    ("0 0.081 0", f"-{_HALF} {_PI} 0", -3.05433, 3.05433, 40, 2.35619449),
], ("iiwa_joint_ee", "iiwa_link_ee", "0 0 0.045"))
