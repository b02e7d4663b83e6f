"""URDF import/export (armcontrol.model.urdf) against the DH models and Pinocchio's own parser."""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armcontrol.model import (
    Link,
    Robot,
    arms,
    coriolis,
    fkine,
    forward_dynamics,
    gravity,
    inertia,
    inverse_dynamics,
    jacobian,
)
from armcontrol.model.spatial import rotx, roty, rotz, rpy_to_rotation
from armcontrol.model.urdf import (
    URDFError,
    load_urdf,
    main,
    rotation_to_rpy,
    shipped_path,
    shipped_urdf_text,
    to_urdf,
)

from arms_for_tests import random_arm, random_state

seeds = st.integers(0, 2**31 - 1)

# A random 7-joint chain: rpy-rotated joint origins, unit axes off the coordinate axes, mixed
# revolute / prismatic / continuous joints, rotated inertial frames, a fixed joint with a massive
# "bracket" link in the middle, a fixed mount at the start (into Robot.base; the root link's mass
# is fixed to the world) and a massive tool link on a fixed flange at the end (into link 7 and
# Robot.tool). Generated once with numpy (seed 20240607), kept as text.
RANDOM7 = """\
<?xml version="1.0"?>
<robot name="random7">
  <link name="world">
    <inertial>
      <origin xyz="0.0575575 -0.155327 0.0108467" rpy="-1.25363 -0.340417 -0.0178141"/>
      <mass value="0.968215"/>
      <inertia ixx="0.0136402" ixy="0" ixz="0" iyy="0.0128298" iyz="0" izz="0.00683718"/>
    </inertial>
  </link>
  <joint name="mount" type="fixed">
    <origin xyz="0.163336 -0.260876 0.13031" rpy="-0.609073 -0.158559 0.0990719"/>
    <parent link="world"/>
    <child link="base"/>
  </joint>
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="-0.149024 0.0768196 0.146183" rpy="1.79027 2.64974 0.256802"/>
      <mass value="2.08312"/>
      <inertia ixx="0.0251648" ixy="0" ixz="0" iyy="0.0488344" iyz="0" izz="0.0265707"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <origin xyz="-0.382599 -0.0228558 0.164161" rpy="-0.444557 -0.969129 -1.58986"/>
    <axis xyz="0.802357 0.22543 -0.552634"/>
    <parent link="base"/>
    <child link="l1"/>
    <limit lower="-2" upper="2" effort="89.7" velocity="3.53"/>
    <dynamics damping="0.596" friction="0.21"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.160808 0.0674568 -0.0078446" rpy="-0.950252 -1.52789 0.275603"/>
      <mass value="1.17384"/>
      <inertia ixx="0.00996609" ixy="0" ixz="0" iyy="0.0134856" iyz="0" izz="0.0213469"/>
    </inertial>
  </link>
  <joint name="j2" type="prismatic">
    <origin xyz="0.383195 -0.134568 0.388557" rpy="-3.00863 1.00725 -0.0572161"/>
    <axis xyz="-0.297088 0.95043 0.091773"/>
    <parent link="l1"/>
    <child link="l2"/>
    <limit lower="-2" upper="2" effort="64.1" velocity="3.84"/>
    <dynamics damping="0.914" friction="0.133"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="-0.124624 -0.115546 0.0611746" rpy="0.0561014 1.24296 -2.44721"/>
      <mass value="0.660111"/>
      <inertia ixx="0.0126607" ixy="0" ixz="0" iyy="0.0136655" iyz="0" izz="0.0139586"/>
    </inertial>
  </link>
  <joint name="j3" type="continuous">
    <origin xyz="-0.0667116 -0.0918177 -0.252517" rpy="1.53641 1.95122 -0.938616"/>
    <axis xyz="0.431697 0.442181 -0.786202"/>
    <parent link="l2"/>
    <child link="l3"/>
    <dynamics damping="0.4" friction="0.049"/>
  </joint>
  <link name="l4">
    <inertial>
      <origin xyz="-0.047872 0.0492998 0.141647" rpy="2.77194 -2.84468 -0.0950189"/>
      <mass value="2.3433"/>
      <inertia ixx="0.0219116" ixy="0" ixz="0" iyy="0.00373068" iyz="0" izz="0.0239683"/>
    </inertial>
  </link>
  <joint name="j4" type="revolute">
    <origin xyz="-0.354422 0.349634 0.27181" rpy="-0.903216 -0.33873 1.75652"/>
    <axis xyz="-0.081895 -0.243539 -0.966428"/>
    <parent link="l3"/>
    <child link="l4"/>
    <limit lower="-2" upper="2" effort="33.3" velocity="3.28"/>
    <dynamics damping="0.952" friction="0.00208"/>
  </joint>
  <link name="bracket">
    <inertial>
      <origin xyz="-0.0312313 0.0781389 -0.025616" rpy="0.78539 2.56313 -0.463139"/>
      <mass value="1.78371"/>
      <inertia ixx="0.035991" ixy="0" ixz="0" iyy="0.0177142" iyz="0" izz="0.0243099"/>
    </inertial>
  </link>
  <joint name="j5" type="fixed">
    <origin xyz="-0.000577931 0.355449 -0.230275" rpy="1.46947 0.795241 0.218151"/>
    <parent link="l4"/>
    <child link="bracket"/>
  </joint>
  <link name="l6">
    <inertial>
      <origin xyz="0.0562015 0.140962 -0.0993477" rpy="0.990084 -2.3003 -1.86015"/>
      <mass value="1.14879"/>
      <inertia ixx="0.00342355" ixy="0" ixz="0" iyy="0.00857853" iyz="0" izz="0.00934625"/>
    </inertial>
  </link>
  <joint name="j6" type="revolute">
    <origin xyz="-0.166764 0.2814 -0.0944161" rpy="2.99933 -2.87379 1.59449"/>
    <axis xyz="0.164938 -0.506575 -0.846273"/>
    <parent link="bracket"/>
    <child link="l6"/>
    <limit lower="-2" upper="2" effort="25.4" velocity="3.1"/>
    <dynamics damping="0.111" friction="0.302"/>
  </joint>
  <link name="l7">
    <inertial>
      <origin xyz="-0.0747858 -0.0278825 0.0902181" rpy="2.18708 0.0639846 0.0424937"/>
      <mass value="2.32608"/>
      <inertia ixx="0.0235" ixy="0" ixz="0" iyy="0.0177414" iyz="0" izz="0.0397117"/>
    </inertial>
  </link>
  <joint name="j7" type="prismatic">
    <origin xyz="0.237712 -0.219541 0.254185" rpy="0.680012 2.16739 1.26719"/>
    <axis xyz="0.740075 0.629251 -0.237341"/>
    <parent link="l6"/>
    <child link="l7"/>
    <limit lower="-2" upper="2" effort="11.5" velocity="3.15"/>
    <dynamics damping="0.713" friction="0.434"/>
  </joint>
  <link name="l8">
    <inertial>
      <origin xyz="-0.0818926 -0.039309 0.0987878" rpy="-0.78863 -1.19083 -0.821436"/>
      <mass value="3.12801"/>
      <inertia ixx="0.0520874" ixy="0" ixz="0" iyy="0.0399561" iyz="0" izz="0.0160131"/>
    </inertial>
  </link>
  <joint name="j8" type="revolute">
    <origin xyz="-0.394753 -0.281933 0.330807" rpy="1.65676 -1.94702 -2.92038"/>
    <axis xyz="-0.668087 0.140129 -0.730769"/>
    <parent link="l7"/>
    <child link="l8"/>
    <limit lower="-2" upper="2" effort="70.3" velocity="1.58"/>
    <dynamics damping="0.142" friction="0.451"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="-0.1548 -0.0769709 0.00870982" rpy="-1.09123 -0.843801 1.76942"/>
      <mass value="1.47911"/>
      <inertia ixx="0.0298104" ixy="0" ixz="0" iyy="0.0274341" iyz="0" izz="0.029575"/>
    </inertial>
  </link>
  <joint name="flange" type="fixed">
    <origin xyz="0.026399 -0.170224 0.0215414" rpy="-2.14345 1.37689 -2.00908"/>
    <parent link="l8"/>
    <child link="tool"/>
  </joint>
</robot>
"""


def _close(a, b, rtol=1e-10):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    scale = max(1.0, float(np.max(np.abs(b))))
    assert float(np.max(np.abs(a - b))) <= rtol * scale, float(np.max(np.abs(a - b))) / scale


def _frictionless(robot: Robot) -> Robot:
    return robot.replace(links=tuple(L.replace(viscous=0.0, coulomb=0.0) for L in robot.links))


def _pin_q(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Pinocchio configuration for joint angles q (continuous joints take (cos q, sin q))."""
    out = []
    for joint in model.joints[1:]:
        x = q[joint.idx_v]
        out.extend([math.cos(x), math.sin(x)] if joint.nq == 2 else [x])
    return np.array(out)


def _pin_model(source: str, g) -> pin.Model:
    model = (
        pin.buildModelFromXML(source)
        if source.lstrip().startswith("<")
        else pin.buildModelFromUrdf(source)
    )
    model.gravity.linear = np.asarray(g, dtype=float)
    return model


def _assert_same_dynamics(a: Robot, b: Robot, seed: int) -> None:
    """M, V_m, G, inverse and forward dynamics, tool pose and Jacobian agree (1e-10 relative)."""
    q, qd, qdd = random_state(b, seed)
    _close(inertia(a, q), inertia(b, q))
    _close(coriolis(a, q, qd), coriolis(b, q, qd))
    _close(gravity(a, q), gravity(b, q))
    tau = inverse_dynamics(b, q, qd, qdd)
    _close(inverse_dynamics(a, q, qd, qdd), tau)
    _close(forward_dynamics(a, q, qd, tau), qdd)
    _close(fkine(a, q), fkine(b, q))
    _close(jacobian(a, q), jacobian(b, q))


def _assert_matches_pinocchio(robot: Robot, model: pin.Model, tip: str, seed: int) -> None:
    """rnea (friction-free), crba, generalized gravity and the tool pose agree with Pinocchio."""
    data = model.createData()
    q, qd, qdd = random_state(robot, seed)
    qp = _pin_q(model, q)
    _close(inverse_dynamics(_frictionless(robot), q, qd, qdd), pin.rnea(model, data, qp, qd, qdd))
    M = pin.crba(model, data, qp)
    _close(inertia(robot, q), np.triu(M) + np.triu(M, 1).T)
    _close(gravity(robot, q), pin.computeGeneralizedGravity(model, data, qp))
    pin.framesForwardKinematics(model, data, qp)
    _close(fkine(robot, q), data.oMf[model.getFrameId(tip)].homogeneous)


# --- the shipped files -----------------------------------------------------------------------


@pytest.mark.parametrize("name", ["puma560", "two_link"])
def test_shipped_file_is_the_write_command_output(name, tmp_path):
    out = tmp_path / f"{name}.urdf"
    assert main(["write", name, str(out)]) == 0
    text = shipped_path(name).read_text(encoding="utf-8")
    assert out.read_text(encoding="utf-8") == text == shipped_urdf_text(name)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["puma560", "two_link"])
@given(seed=seeds)
def test_shipped_urdf_has_the_dh_dynamics(name, seed):
    dh = arms.get(name)
    urdf = load_urdf(shipped_path(name), gravity=dh.gravity)
    assert urdf.convention == "urdf" and urdf.n == dh.n and urdf.joint_types == dh.joint_types
    _assert_same_dynamics(urdf, dh, seed)


def test_shipped_puma_keeps_limits_friction_and_gears():
    dh, urdf = arms.get("puma560"), load_urdf(shipped_path("puma560"))
    np.testing.assert_array_equal(urdf.qlim, dh.qlim)
    np.testing.assert_array_equal(urdf.viscous, dh.viscous)
    np.testing.assert_array_equal(urdf.coulomb, dh.coulomb)
    np.testing.assert_array_equal(urdf.gear_ratio, dh.gear_ratio)
    assert [L.name for L in urdf.links] == [f"link{i}" for i in range(1, 7)]


@pytest.mark.book
@given(seed=seeds)
def test_two_link_file_gives_the_book_equations_3_47_to_3_49(seed):
    """Ex. 3.2-2 with m1 = m2 = 1 kg, a1 = a2 = 1 m, in the x-y plane with gravity along -y."""
    g = 9.8
    robot = load_urdf(shipped_path("two_link"), gravity=(0.0, -g, 0.0))
    m1 = m2 = a1 = a2 = 1.0
    q, qd, qdd = random_state(robot, seed)
    c2, s2, c1, c12 = math.cos(q[1]), math.sin(q[1]), math.cos(q[0]), math.cos(q[0] + q[1])
    M = np.array(
        [
            [
                (m1 + m2) * a1**2 + m2 * a2**2 + 2 * m2 * a1 * a2 * c2,
                m2 * a2**2 + m2 * a1 * a2 * c2,
            ],
            [m2 * a2**2 + m2 * a1 * a2 * c2, m2 * a2**2],
        ]
    )
    V = np.array([-m2 * a1 * a2 * (2 * qd[0] + qd[1]) * qd[1] * s2, m2 * a1 * a2 * qd[0] ** 2 * s2])
    G = np.array([(m1 + m2) * g * a1 * c1 + m2 * g * a2 * c12, m2 * g * a2 * c12])
    _close(inertia(robot, q), M)
    _close(coriolis(robot, q, qd) @ qd, V)
    _close(gravity(robot, q), G)
    _close(inverse_dynamics(_frictionless(robot), q, qd, qdd), M @ qdd + V + G)


@pytest.mark.slow
@pytest.mark.oracle
@pytest.mark.parametrize("name", ["puma560", "two_link"])
@given(seed=seeds)
def test_shipped_urdf_against_pinocchio_parser(name, seed):
    g = np.array([0.0, -9.8, 0.0]) if name == "two_link" else np.array([0.0, 0.0, -9.81])
    path = str(shipped_path(name))
    _assert_matches_pinocchio(load_urdf(path, gravity=g), _pin_model(path, g), "tool0", seed)


# --- a random chain --------------------------------------------------------------------------

G_RANDOM = np.array([0.3, -0.2, -9.81])


@pytest.mark.slow
@pytest.mark.oracle
@given(seed=seeds)
def test_random_chain_against_pinocchio_parser(seed):
    robot = load_urdf(RANDOM7, gravity=G_RANDOM)
    assert robot.joint_types == "RPRRRPR"
    _assert_matches_pinocchio(robot, _pin_model(RANDOM7, G_RANDOM), "tool", seed)


@pytest.mark.oracle
def test_random_chain_limits_and_friction_against_pinocchio_parser():
    robot, model = load_urdf(RANDOM7), _pin_model(RANDOM7, G_RANDOM)
    np.testing.assert_array_equal(robot.viscous, model.damping)
    np.testing.assert_array_equal(robot.coulomb, model.friction)
    np.testing.assert_array_equal([L.taulim for L in robot.links], model.effortLimit)
    np.testing.assert_array_equal([L.qdlim for L in robot.links], model.velocityLimit)
    assert robot.links[2].qlim == (-math.inf, math.inf)  # j3 is continuous
    assert robot.links[0].qlim == (-2.0, 2.0)


def test_random_chain_folds_fixed_links():
    """The root's mass is fixed to the world; bracket and tool masses join links 4 and 7."""
    robot = load_urdf(RANDOM7)
    masses = {
        m.group(1): float(m.group(2))
        for m in re.finditer(
            r'<link name="(\w+)">\s*<inertial>\s*<origin[^>]*>\s*<mass value="([^"]+)"', RANDOM7
        )
    }
    assert [L.name for L in robot.links] == ["l1", "l2", "l3", "l4", "l6", "l7", "l8"]
    assert robot.links[3].mass == pytest.approx(masses["l4"] + masses["bracket"], rel=1e-14)
    assert robot.links[6].mass == pytest.approx(masses["l8"] + masses["tool"], rel=1e-14)
    assert sum(L.mass for L in robot.links) == pytest.approx(
        sum(masses.values()) - masses["world"], rel=1e-14
    )
    assert not np.allclose(robot.base, np.eye(4)) and not np.allclose(robot.tool, np.eye(4))


def test_inertial_rpy_rotates_the_tensor_into_the_link_frame():
    rpy, I = (0.3, -1.1, 2.0), np.diag([0.1, 0.2, 0.25])
    text = f"""<robot name="one"><link name="a"/><link name="b"><inertial>
      <origin xyz="0.1 0.2 0.3" rpy="{" ".join(map(str, rpy))}"/><mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial></link>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"""
    link = load_urdf(text).links[0]
    R = rpy_to_rotation(rpy)
    _close(link.inertia, R @ I @ R.T, rtol=1e-15)
    _close(link.com, [0.1, 0.2, 0.3], rtol=0)
    _close(link.axis, [1.0, 0.0, 0.0], rtol=0)  # URDF's default axis


@given(
    yaw=st.floats(-4, 4),
    roll=st.floats(-4, 4),
    sign=st.sampled_from([-1.0, 1.0]),
    gap=st.one_of(st.floats(0, 1.6), st.floats(1e-16, 1e-4)),
)
def test_rotation_to_rpy_rebuilds_the_rotation_up_to_gimbal_lock(yaw, roll, sign, gap):
    """Rz Ry Rx of the angles gives R back to round-off, also at |pitch| = π/2 − gap, gap → 0."""
    R = rotz(yaw) @ roty(sign * (math.pi / 2 - gap)) @ rotx(roll)
    rpy = rotation_to_rpy(R)
    _close(rpy_to_rotation(rpy), R, rtol=2e-15)
    assert -math.pi / 2 <= rpy[1] <= math.pi / 2


@pytest.mark.slow
@given(seed=seeds)
def test_urdf_robot_round_trips_through_to_urdf(seed):
    robot = load_urdf(RANDOM7, gravity=G_RANDOM)
    again = load_urdf(to_urdf(robot), gravity=G_RANDOM)
    _assert_same_dynamics(again, robot, seed)
    for a, b in zip(again.links, robot.links, strict=True):
        assert (a.qlim, a.qdlim, a.taulim, a.viscous, a.coulomb) == (
            b.qlim,
            b.qdlim,
            b.taulim,
            b.viscous,
            b.coulomb,
        )


@pytest.mark.slow
@pytest.mark.parametrize("convention", ["standard", "modified"])
@given(seed=seeds, joints=st.text(alphabet="RP", min_size=1, max_size=7))
def test_dh_robot_round_trips_through_to_urdf(convention, seed, joints):
    """to_urdf of a random DH arm (base offset, random tool, friction, limits) loads back equal."""
    rng = np.random.default_rng(seed)
    robot = random_arm(seed, n=len(joints), joints=joints, convention=convention, friction=True)
    tool = np.eye(4)
    tool[:3, :3] = rpy_to_rotation(rng.uniform(-3, 3, 3))
    tool[:3, 3] = rng.uniform(-0.2, 0.2, 3)
    robot = robot.replace(tool=tool).replace_link(0, qlim=(-1.0, 2.0), qdlim=3.0, taulim=50.0)
    back = load_urdf(to_urdf(robot), gravity=robot.gravity)
    _assert_same_dynamics(back, robot, seed)
    first = back.links[0]
    assert (first.qlim, first.qdlim, first.taulim) == ((-1.0, 2.0), 3.0, 50.0)


# --- chains in trees, and what is refused ----------------------------------------------------

FINGER_LINK = """
  <link name="finger"><inertial><mass value="0.1"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>"""
FINGER_JOINT = """
  <joint name="finger_slide" type="prismatic"><parent link="upper"/><child link="finger"/>
    <origin xyz="0 0.1 0.4"/><limit lower="0" upper="0.05" effort="5" velocity="0.1"/></joint>"""
TREE = """<robot name="tree">
  <link name="base"/>
  <link name="upper"><inertial><mass value="2"/><origin xyz="0 0 0.2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <link name="camera"><inertial><mass value="0.5"/><origin xyz="0.05 0 0" rpy="0 0.4 0"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
  <link name="forearm"><inertial><mass value="1"/><origin xyz="0.3 0 0"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
  <joint name="camera_mount" type="fixed"><parent link="upper"/><child link="camera"/>
    <origin xyz="0.1 0 0.3" rpy="0.2 0 0"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="forearm"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>"""


def test_sub_chains_of_the_puma():
    """base_link / tip_link cut the chain; links beyond the tip are named in a warning."""
    path = shipped_path("puma560")
    wrist = load_urdf(path, base_link="link3")
    assert [L.name for L in wrist.links] == ["link4", "link5", "link6"]
    with pytest.warns(UserWarning, match="links 'link4', 'link5', 'link6' hang off the chain"):
        arm = load_urdf(path, tip_link="link3")
    full = load_urdf(path)
    assert [L.name for L in arm.links] == ["link1", "link2", "link3"]
    assert arm.links[2].mass == full.links[2].mass
    _close(load_urdf(path.read_bytes()).links[1].inertia, full.links[1].inertia, rtol=0)


def test_branching_tree_without_tip_names_the_branches():
    with pytest.raises(URDFError, match=r"branches.*'upper'.*'camera'.*'forearm'.*'finger'"):
        load_urdf(TREE + FINGER_LINK + FINGER_JOINT + "</robot>")


@pytest.mark.slow
@pytest.mark.oracle
@given(seed=seeds)
def test_chain_in_a_tree_keeps_fixed_side_links(seed):
    """tip_link picks base → forearm; the camera (fixed to 'upper') counts, the finger (on a
    prismatic side joint) does not and is named in a warning. Oracle: Pinocchio on the tree
    without the finger."""
    with pytest.warns(UserWarning, match="links 'finger' hang off the chain"):
        robot = load_urdf(TREE + FINGER_LINK + FINGER_JOINT + "</robot>", tip_link="forearm")
    assert [L.name for L in robot.links] == ["upper", "forearm"]
    assert robot.links[0].mass == pytest.approx(2.5, rel=1e-15)
    g = (0.0, 0.0, -9.81)
    _assert_matches_pinocchio(robot, _pin_model(TREE + "</robot>", g), "forearm", seed)


def _one_joint(joint_type="revolute", inertial="", extra="", limit=True):
    lim = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if limit else ""
    return (
        f'<robot name="r"><link name="a"/><link name="b">{inertial}</link>'
        f'<joint name="j" type="{joint_type}"><parent link="a"/><child link="b"/>{lim}{extra}'
        f"</joint></robot>"
    )


@pytest.mark.parametrize("joint_type", ["floating", "planar"])
def test_floating_and_planar_joints_are_refused(joint_type):
    with pytest.raises(URDFError, match=f"joint 'j' has type '{joint_type}'"):
        load_urdf(_one_joint(joint_type, limit=False))


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="URDF file not found: .*nothing.urdf"):
        load_urdf(tmp_path / "nothing.urdf")


def test_unknown_tip_and_base_links():
    with pytest.raises(URDFError, match=r"tip_link 'hand' is not a link of the URDF; links: 'a'"):
        load_urdf(_one_joint(), tip_link="hand")
    with pytest.raises(URDFError, match="base_link 'floor' is not a link"):
        load_urdf(_one_joint(), base_link="floor")
    with pytest.raises(URDFError, match="tip_link 'a' does not lie below base_link 'b'"):
        load_urdf(_one_joint(), base_link="b", tip_link="a")


def test_a_joint_that_loops_back_is_refused_not_walked_forever():
    """A link that is its own parent (drawn by the hostile URDF test: it made the chain walk
    run forever, growing to 16 GB) and a loop below the base are refused with the joint."""
    self_loop = (
        '<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
        '<parent link="b"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>'
    )
    with pytest.raises(URDFError, match="joint 'j' closes a loop at link 'b'"):
        load_urdf(self_loop, base_link="a", tip_link="b")


def _inertial(ixx: float, iyy: float, izz: float) -> str:
    return (
        f'<inertial><mass value="1"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" '
        f'izz="{izz}"/></inertial>'
    )


@pytest.mark.parametrize(
    "inertial, message",
    [
        (_inertial(1.0, 0.1, 0.1), "link 'b' <inertial>: .*triangle inequality"),
        (_inertial(-1.0, 1.0, 1.0), "link 'b' <inertial>: .*positive semi-definite"),
        ('<inertial><mass value="-2"/></inertial>', "link 'b' <inertial>: .*mass must be >= 0"),
    ],
)
def test_non_physical_inertia_is_refused(inertial, message, tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text(_one_joint(inertial=inertial))
    with pytest.raises(URDFError, match=f"bad.urdf: {message}"):
        load_urdf(path)


@pytest.mark.parametrize(
    "text, message",
    [
        (
            _one_joint(limit=False).replace(
                "</joint>", '<limit lower="1" upper="0" effort="1" velocity="1"/></joint>'
            ),
            r"joint 'j' <limit>: lower must be <= upper",
        ),
        (
            _one_joint(extra='<mimic joint="k" multiplier="-2"/>'),
            r"joint 'j' on the chain is a mimic joint \(q = -2·q\['k'\] \+ 0\); .*"
            r"locked_joints=\{'j': value\}",
        ),
        (_one_joint(extra='<dynamics damping="-1"/>'), "joint 'j' .*viscous must be >= 0"),
        (_one_joint(extra='<axis xyz="0 0 0"/>'), r"joint 'j' <axis>: must be a nonzero vector"),
        (_one_joint(joint_type="fixed"), "no moving joint between 'a' and 'b'"),
        (
            _one_joint().replace('<child link="b"/>', '<child link="c"/>'),
            "child link 'c' is not defined",
        ),
        ("<robot name='x'><link name='a'>", "not a readable URDF"),
    ],
)
def test_bad_elements_give_clear_errors(text, message):
    with pytest.raises(URDFError, match=message):
        load_urdf(text)


def test_limits_of_zero_mean_none():
    robot = load_urdf(_one_joint(limit=False, extra='<limit effort="0" velocity="0"/>'))
    L = robot.links[0]
    assert (L.qlim, L.qdlim, L.taulim) == ((-math.inf, math.inf), math.inf, math.inf)
    assert robot.links[0].mass == 0.0  # no <inertial>: massless


def test_to_urdf_refuses_armature():
    robot = Robot(links=(Link(mass=1.0, armature=0.1, name="rotor"),))
    with pytest.raises(ValueError, match="link 1 \\(rotor\\): armature 0.1 has no URDF field"):
        to_urdf(robot)


def test_parser_messages_become_one_warning():
    with pytest.warns(UserWarning, match="ignored what the URDF spec does not define: tag 'wob"):
        load_urdf(_one_joint(extra="<wobble/>"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_urdf(_one_joint())


# --- real descriptions: tests/data/urdf (written for these tests, see each file's header) -------

DATA = Path(__file__).resolve().parent.parent / "data" / "urdf"
ARM7, ARM6, SCARA4 = (str(DATA / f"{n}.urdf") for n in ("arm7_gripper", "arm6_gripper", "scara4"))
FINGERS = {"finger_joint1": 0.02}  # finger_joint2 mimics finger_joint1: locked with it


def _pin_reduced(path: str, g, locked: dict[str, float]) -> pin.Model:
    """Pinocchio's own model of the URDF with ``locked`` joints held (buildReducedModel)."""
    model = _pin_model(path, g)
    q = pin.neutral(model)
    ids = []
    for joint_name, value in locked.items():
        jid = model.getJointId(joint_name)
        q[model.joints[jid].idx_q] = value
        ids.append(jid)
    return pin.buildReducedModel(model, ids, q) if ids else model


def _loaded(path: str, **options) -> tuple[Robot, list[str]]:
    """The Robot and the messages of the warnings its loading gave."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = load_urdf(path, **options)
    return robot, [str(w.message) for w in caught]


@pytest.mark.oracle
@pytest.mark.parametrize(
    "path, tip, locked",
    [
        (ARM7, "tcp", FINGERS | {"finger_joint2": 0.02}),
        (ARM7, "tcp", FINGERS | {"finger_joint2": 0.02, "joint4": -1.2}),
        (ARM7, "finger_right", FINGERS | {"finger_joint2": 0.02}),
        (ARM6, "gripper_finger", {"gripper_joint": 0.3}),
        (SCARA4, "tool", {}),
    ],
    ids=["arm7-fingers-locked", "arm7-joint4-locked", "arm7-to-mimic-finger", "arm6", "scara4"],
)
@settings(max_examples=10)
@given(seed=seeds)
def test_real_descriptions_against_pinocchio(path, tip, locked, seed):
    """Oracle: Pinocchio's parser, and its buildReducedModel for the locked joints (our loader
    locks a mimic joint with its leader; Pinocchio is told both values)."""
    g = np.array([0.0, 0.0, -9.81])
    ours = {k: v for k, v in locked.items() if k != "finger_joint2"}
    robot, _ = _loaded(path, tip_link=tip, locked_joints=ours)
    model = _pin_reduced(path, g, locked)
    assert robot.n == model.nv
    _assert_matches_pinocchio(robot, model, tip, seed)


def test_gripper_fingers_keep_their_mass_when_locked_and_are_counted_when_dropped():
    masses = {
        m.group(1): float(m.group(2))
        for m in re.finditer(
            r'<link name="(\w+)">\s*<inertial>\s*<origin[^>]*>\s*<mass value="([^"]+)"',
            Path(ARM7).read_text(encoding="utf-8"),
        )
    }
    fingers = masses["finger_left"] + masses["finger_right"]
    dropped, messages = _loaded(ARM7, tip_link="tcp")
    (message,) = [m for m in messages if "hang off" in m]
    assert f"their {fingers:.4g} kg" in message
    # the mimic finger is locked with its leader, so the advice names the leader only
    assert "locked_joints={'finger_joint1': value}" in message
    kept, messages = _loaded(ARM7, tip_link="tcp", locked_joints=FINGERS)
    assert not [m for m in messages if "hang off" in m]
    total = sum(masses.values()) - masses["base"]  # the base link is fixed to the world
    assert sum(L.mass for L in kept.links) == pytest.approx(total, rel=1e-14)
    assert sum(L.mass for L in dropped.links) == pytest.approx(total - fingers, rel=1e-14)


def test_non_standard_attributes_are_reported_once_in_one_line():
    """The file's 7 <dynamics> carry D and K (14 parser messages): one warning line."""
    _, messages = _loaded(ARM7, tip_link="tcp", locked_joints=FINGERS)
    parser = [m for m in messages if m.startswith("URDF parser")]
    assert len(parser) == 1 and "\n" not in parser[0]
    assert "attribute 'D' of <dynamics> ×7, attribute 'K' of <dynamics> ×7" in parser[0]
    _, messages = _loaded(ARM6, tip_link="tool0", locked_joints={"gripper_joint": 0.0})
    assert [m for m in messages if m.startswith("URDF parser")] == [
        f"URDF parser: {ARM6}: ignored what the URDF spec does not define: "
        "tag 'hardwareInterface' of <actuator> ×6"
    ]


def test_fixed_joint_with_a_mimic_tag_is_a_fixed_joint():
    """arm6's gripper finger hangs on a fixed joint carrying <mimic> (as TALOS' do): the chain
    through it loads, and the finger's mass is on the last link."""
    robot, _ = _loaded(ARM6, tip_link="gripper_finger", locked_joints={"gripper_joint": 0.0})
    without, _ = _loaded(ARM6, tip_link="tool0", locked_joints={"gripper_joint": 0.0})
    assert robot.n == without.n == 6
    assert robot.links[-1].mass == pytest.approx(without.links[-1].mass, rel=1e-15)
    assert not np.allclose(robot.tool, without.tool)
    assert robot.gear_ratio.tolist() == [101, 101, 101, 50, 50, 50]


@pytest.mark.filterwarnings("ignore:URDF parser")
def test_mimic_joint_on_the_chain_is_refused_with_how_to_lock_it():
    with pytest.raises(
        URDFError,
        match=r"joint 'finger_joint2' on the chain is a mimic joint \(q = 1·q\['finger_joint1'\] "
        r"\+ 0\); .* locked_joints=\{'finger_joint2': value\} \(or lock 'finger_joint1', "
        r"which locks it too\), or end the chain before it with tip_link='hand'",
    ):
        load_urdf(ARM7, tip_link="finger_right")


@pytest.mark.filterwarnings("ignore:URDF parser")
@pytest.mark.parametrize(
    "locked, message",
    [
        ({"wrist": 0.0}, "locked_joints: 'wrist' is not a joint of the URDF"),
        ({"joint8": 0.0}, "locked_joints: 'joint8' is a fixed joint"),
        ({"joint1": "open"}, r"locked_joints\['joint1'\] must be a number, got 'open'"),
    ],
)
def test_bad_locked_joints_are_refused(locked, message):
    with pytest.raises(URDFError, match=message):
        load_urdf(ARM7, tip_link="tcp", locked_joints=locked)


def test_locked_chain_joint_is_folded_at_its_value():
    """Locking joint 4 at q4 gives the 6-joint arm whose tool pose is the 7-joint one at q4."""
    full, _ = _loaded(ARM7, tip_link="tcp", locked_joints=FINGERS)
    six, _ = _loaded(ARM7, tip_link="tcp", locked_joints=FINGERS | {"joint4": -1.2})
    q = np.array([0.3, -0.4, 0.5, -1.2, 0.7, 1.1, -0.6])
    assert [L.name for L in six.links] == [f"link{i}" for i in (1, 2, 3, 5, 6, 7)]
    _close(fkine(six, np.delete(q, 3)), fkine(full, q), rtol=1e-14)
