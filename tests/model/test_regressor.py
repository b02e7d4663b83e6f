"""Linearity in the parameters (3.158): Y φ equals the two-velocity form; base parameters."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armcontrol.model import (
    ModelError,
    arms,
    base_parameters,
    parameter_names,
    parameters,
    regressor,
    regressor_desired,
    robot_from_parameters,
    two_velocity,
)
from armcontrol.model.arms import ARMS, puma560
from armcontrol.model.urdf import load_urdf

from arms_for_tests import random_arm, random_state
from oracles import to_pinocchio

DATA = Path(__file__).resolve().parent.parent / "data" / "urdf"


def _arm(seed, n):
    joints = "".join(np.random.default_rng(seed).choice(["R", "P"], size=n))
    robot = random_arm(seed, n=n, joints=joints, friction=True)
    return robot.replace_link(0, armature=0.2)


@given(
    st.integers(0, 10_000),
    st.integers(1, 7),
    st.integers(0, 10_000),
    st.sampled_from(["standard", "modified"]),
)
def test_regressor_times_parameters_is_the_two_velocity_form(seed, n, s, convention):
    robot = _arm(seed, n).replace(convention=convention)
    q, qd, a = random_state(robot, s)
    v = np.sin(np.arange(n) * 1.3 + s)
    Y = regressor(robot, q, qd, v, a)
    assert Y.shape == (n, 13 * n)
    np.testing.assert_allclose(
        Y @ parameters(robot), two_velocity(robot, q, qd, v, a), rtol=1e-10, atol=1e-10
    )


@pytest.mark.slow
@given(st.integers(0, 10_000), st.integers(1, 6))
def test_regressor_does_not_depend_on_parameters(seed, n):
    """The same Y serves any parameter values: Y(robot) φ' = two_velocity(robot with φ')."""
    robot = _arm(seed, n)
    other = robot.perturbed(0.5, seed=seed)
    q, qd, a = random_state(robot, seed + 1)
    np.testing.assert_allclose(
        regressor(robot, q, qd, qd, a) @ parameters(other),
        two_velocity(other, q, qd, qd, a),
        rtol=1e-10,
        atol=1e-10,
    )


def test_desired_regressor_is_the_regressor_on_the_reference():
    robot = _arm(5, 4)
    qd_, qdd_, qddd_ = random_state(robot, 9)
    np.testing.assert_array_equal(
        regressor_desired(robot, qd_, qdd_, qddd_), regressor(robot, qd_, qdd_, qdd_, qddd_)
    )


def test_parameters_round_trip_through_a_robot():
    robot = _arm(8, 6)
    phi = parameters(robot)
    back = robot_from_parameters(robot, phi)
    np.testing.assert_allclose(parameters(back), phi, rtol=1e-12, atol=1e-14)
    assert len(parameter_names(robot)) == phi.size
    assert parameter_names(robot)[:3] == ["m_1", "mcx_1", "mcy_1"]


def test_non_physical_parameters_are_refused():
    robot = _arm(8, 3)
    phi = parameters(robot)
    bad = phi.copy()
    bad[13] = -1.0  # mass of link 2
    with pytest.raises(ModelError, match="link 2: .*mass must be >= 0"):
        robot_from_parameters(robot, bad)
    bad = phi.copy()
    bad[13 * 2 + 9] += 50.0  # Izz of link 3 far too large: triangle inequality
    with pytest.raises(ModelError, match="link 3"):
        robot_from_parameters(robot, bad)
    with pytest.raises(ModelError, match="length 13"):
        robot_from_parameters(robot, phi[:-1])


# --- base parameters (book §3.3.4; Gautier 1990) -------------------------------------------------
#
# Proofs that would have caught a wrong rank or a wrong K: Y_b(q) P φ′ = Y(q) φ′ for random φ′
# at states the sampling never saw, and the rank equal to an independent numerical rank, that
# of Pinocchio's joint-torque regressor (plus the armature and friction columns, which are
# diag(a), diag(q̇), diag(sgn q̇) by definition) stacked over more states than base_parameters
# uses, on every named arm, on random DH arms of both conventions with ±π/2 twists, and on
# URDF arms whose joint origins are ±π/2 rpy rotations.

#: Y_b P φ′ = Y φ′ holds to round-off: K's error is about cond(R₁₁)·ε ≈ (σ₁/σ_r)·ε, 1e-13 for
#: the σ_r/σ₁ ≳ 1e-3 of these arms; 1e-9 relative leaves room and fails on any wrong K (the
#: errors this replaced were of order one).
RECONSTRUCTION = 1e-9


def _reconstruction_error(robot, bp, seed=1234, count=20) -> float:
    """max |Y_b P φ′ − Y φ′| / max |Y φ′| over random φ′ (N(0, 1) entries, so every column
    matters, also those a physical φ makes small) at held-out states: a wider box than the
    sampling's (q in ±4, q̇, v, a in ±3), v ≠ q̇."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(count):
        phi = rng.normal(size=13 * robot.n)
        q = rng.uniform(-4, 4, robot.n)
        qd, v, a = rng.uniform(-3, 3, size=(3, robot.n))
        Y = regressor(robot, q, qd, v, a)
        exact = Y @ phi
        worst = max(
            worst,
            float(np.max(np.abs(bp.reduce(Y) @ bp.of(phi) - exact))) / float(np.max(np.abs(exact))),
        )
    return worst


def _pin_configuration(model, q):
    out = []
    for joint in model.joints[1:]:
        x = q[joint.idx_v]
        out.extend([np.cos(x), np.sin(x)] if joint.nq == 2 else [x])
    return np.array(out)


def _independent_rank(model, samples=80, seed=99) -> tuple[int, np.ndarray]:
    """The numerical rank of Pinocchio's regressor [Y_pin, diag(a), diag(q̇), diag(sgn q̇)]
    stacked over ``samples`` states (numpy's default threshold), and its σ_i/σ₁."""
    rng = np.random.default_rng(seed)
    n = model.nv
    data = model.createData()
    rows = []
    for _ in range(samples):
        q, qd, a = rng.uniform(-3, 3, size=(3, n))
        Yp = pin.computeJointTorqueRegressor(model, data, _pin_configuration(model, q), qd, a)
        rows.append(
            np.hstack([np.reshape(Yp, (n, 10 * n)), np.diag(a), np.diag(qd), np.diag(np.sign(qd))])
        )
    W = np.vstack(rows)
    sigma = np.linalg.svd(W, compute_uv=False)
    return int(np.linalg.matrix_rank(W)), sigma / sigma[0]


def _assert_base_parameters_right(robot, model):
    bp = base_parameters(robot)
    rank, sigma = _independent_rank(model)
    # the oracle's own decision is clear-cut (else agreeing with it would prove little)
    assert sigma[rank - 1] > 1e-6 and sigma[rank] < 1e-12, (sigma[rank - 1], sigma[rank])
    assert bp.rank == rank == bp.independent.size
    assert _reconstruction_error(robot, bp) <= RECONSTRUCTION
    np.testing.assert_array_equal(bp.P[:, bp.independent], np.eye(bp.rank))
    return bp


@pytest.mark.slow
@pytest.mark.oracle
@pytest.mark.parametrize("name", list(ARMS))
def test_base_parameters_of_every_named_arm(name):
    robot = arms.get(name)
    bp = _assert_base_parameters_right(robot, to_pinocchio(robot))
    # the gap the docstring states: every genuine combination far above the threshold, the
    # first dropped one at rounding level
    kept, dropped = bp.gap
    assert kept > 1e-3 and dropped < 1e-15 and bp.tolerance < 1e-13


def _right_angle_dh_arm(seed: int, n: int, convention: str):
    """A random DH arm whose twists are 0, ±π/2 or π and whose a, d are often 0: the structure
    (parallel and perpendicular axes, intersecting axes) that leaves exact zeros and exact
    dependencies in Y, computed with cos(π/2) = 6e-17."""
    rng = np.random.default_rng(seed)
    robot = random_arm(seed, n=n, convention=convention, friction=True)
    links = []
    for L in robot.links:
        links.append(
            L.replace(
                alpha=float(rng.choice([0.0, np.pi / 2, -np.pi / 2, np.pi])),
                a=L.a * float(rng.integers(0, 2)),
                d=L.d * float(rng.integers(0, 2)),
                theta=float(rng.choice([0.0, np.pi / 2, L.theta])),
            )
        )
    return robot.replace(links=tuple(links))


@pytest.mark.slow
@pytest.mark.oracle
@pytest.mark.parametrize("convention", ["standard", "modified"])
@settings(max_examples=12)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(2, 7))
def test_base_parameters_of_random_dh_arms_with_right_angle_twists(convention, seed, n):
    robot = _right_angle_dh_arm(seed, n, convention)
    _assert_base_parameters_right(robot, to_pinocchio(robot))


_RPY = ("0", "1.5707963267948966", "-1.5707963267948966", "3.141592653589793")
_AXES = ("1 0 0", "0 1 0", "0 0 1", "-1 0 0", "0 -1 0", "0 0 -1")


def _right_angle_urdf(seed: int, n: int) -> str:
    """A random serial URDF whose joint origins are rotations by 0, ±π/2, π about x, y, z (rpy
    written as the doubles nearest ±π/2, π), axes ±x/±y/±z, translations with zero entries,
    revolute, continuous and prismatic joints, rotated inertial frames."""
    rng = np.random.default_rng(seed)
    parts = ['<robot name="right_angles"><link name="l0"/>']
    for i in range(1, n + 1):
        m = rng.uniform(0.5, 3.0)
        d = rng.uniform(0.05, 0.4, 3)
        inertia = np.array([d[1] ** 2 + d[2] ** 2, d[0] ** 2 + d[2] ** 2, d[0] ** 2 + d[1] ** 2])
        inertia *= m / 12
        com = " ".join(f"{v:.4f}" for v in rng.uniform(-0.2, 0.2, 3))
        rpy = " ".join(f"{v:.3f}" for v in rng.uniform(-3, 3, 3))
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="{com}" rpy="{rpy}"/><mass value="{m:.4f}"/>'
            f'<inertia ixx="{inertia[0]:.6g}" ixy="0" ixz="0" iyy="{inertia[1]:.6g}" iyz="0" '
            f'izz="{inertia[2]:.6g}"/></inertial></link>'
        )
        kind = str(rng.choice(["revolute", "continuous", "prismatic"], p=[0.5, 0.2, 0.3]))
        xyz = " ".join(f"{v:.3f}" for v in rng.uniform(-0.4, 0.4, 3) * rng.integers(0, 2, 3))
        joint_rpy = " ".join(str(rng.choice(_RPY)) for _ in range(3))
        limit = (
            "" if kind == "continuous" else '<limit lower="-2" upper="2" effort="1" velocity="1"/>'
        )
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="{xyz}" rpy="{joint_rpy}"/><axis xyz="{rng.choice(_AXES)}"/>{limit}'
            "</joint>"
        )
    return "".join(parts) + "</robot>"


@pytest.mark.slow
@pytest.mark.oracle
@settings(max_examples=15)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(2, 7))
def test_base_parameters_of_random_urdf_arms_with_right_angle_rpy(seed, n):
    text = _right_angle_urdf(seed, n)
    robot = load_urdf(text)
    model = pin.buildModelFromXML(text)
    _assert_base_parameters_right(robot, model)


@pytest.mark.slow
@pytest.mark.oracle
@pytest.mark.filterwarnings("ignore:URDF parser")
@pytest.mark.parametrize(
    "file, tip, locked",
    [
        ("arm7_gripper", "tcp", {"finger_joint1": 0.02, "finger_joint2": 0.02}),
        ("arm6_gripper", "gripper_finger", {"gripper_joint": 0.3}),
        ("scara4", "tool", {}),
    ],
)
def test_base_parameters_of_the_real_descriptions(file, tip, locked):
    """tests/data/urdf: the Panda's and the UR5's joint placements, a SCARA, ±π/2 and π rpy."""
    path = DATA / f"{file}.urdf"
    robot = load_urdf(path, tip_link=tip, locked_joints=locked)
    model = pin.buildModelFromUrdf(str(path))
    q = pin.neutral(model)
    ids = [model.getJointId(j) for j in locked]
    for jid, value in zip(ids, locked.values(), strict=True):
        q[model.joints[jid].idx_q] = value
    _assert_base_parameters_right(robot, pin.buildReducedModel(model, ids, q) if ids else model)


#: Arms whose symbolic derivation takes seconds (the Puma's, ~10 s, is marked slow).
SYMBOLIC = ["two_link", "polar", "cylindrical", "cartesian_pp", "scara", "stanford", "triple_step"]


def _symbolic_check(name):
    """The symbolic engine's Y (exact: cos(π/2) = 0 in sympy) agrees: its identically zero
    columns are in no base parameter, its stacked numerical rank is bp.rank, and Y_b P φ′ =
    Y φ′ holds for its Y at held-out states."""
    from armcontrol.model.symbolic import lagrange_euler

    robot = arms.get(name)
    bp = base_parameters(robot)
    dyn = lagrange_euler(robot)
    Ysym = dyn.regressor
    zero = [j for j in range(Ysym.shape[1]) if all(e == 0 for e in Ysym[:, j])]
    assert zero and not np.any(bp.P[:, zero])
    compiled = dyn.compile()
    rng = np.random.default_rng(5)
    rows, worst = [], 0.0
    for _ in range(60):
        q = rng.uniform(-4, 4, robot.n)
        qd, v, a = rng.uniform(-3, 3, size=(3, robot.n))
        Y = np.asarray(compiled.regressor(q, qd, v, a), dtype=float)
        rows.append(Y)
        phi = rng.normal(size=13 * robot.n)
        exact = Y @ phi
        worst = max(
            worst, float(np.max(np.abs(bp.reduce(Y) @ bp.of(phi) - exact) / np.max(np.abs(exact))))
        )
    assert np.linalg.matrix_rank(np.vstack(rows)) == bp.rank
    assert worst <= RECONSTRUCTION


@pytest.mark.slow
@pytest.mark.parametrize("name", SYMBOLIC)
def test_base_parameters_agree_with_the_symbolic_regressor(name):
    _symbolic_check(name)


@pytest.mark.slow
def test_base_parameters_agree_with_the_symbolic_regressor_puma():
    _symbolic_check("puma560")


def test_base_parameters_warn_on_a_combination_at_the_rounding_floor():
    """A joint axis tilted by 9e-11 rad (a URDF's π written as 3.1415926535) makes a gravity
    combination identifiable in exact arithmetic only: kept at the default threshold with a
    warning, dropped with tol=1.5e-8, which then reproduces Y φ′ to the combination's size."""
    text = """<robot name="tilted"><link name="a"/>
      <link name="b"><inertial><origin xyz="0.1 0.05 0.2"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>
      <link name="c"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/>
        <origin rpy="0 3.1415926535 0"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
        <origin xyz="0.3 0 0.1" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/></joint>
      </robot>"""
    robot = load_urdf(text)
    exact = base_parameters(robot, tol=1.5e-8)
    with pytest.warns(UserWarning, match=r"identifiable in exact arithmetic only.*tol=1.5e-8"):
        floor = base_parameters(robot)
    assert floor.rank > exact.rank and exact.gap[0] > 1e-3 and floor.gap[0] < 1.5e-8
    assert _reconstruction_error(robot, exact) <= 1e-9
    assert _reconstruction_error(robot, floor) <= RECONSTRUCTION


@pytest.mark.slow
def test_puma_base_parameters_drop_what_cannot_move():
    """Link 1 turns about a fixed axis: of its 10 inertial parameters only one combination acts."""
    bp = base_parameters(puma560())
    link1 = [name for name in bp.names if name.endswith("_1") and not name.startswith("f")]
    assert len(link1) <= 2  # one rotational inertia (+ its armature at most)
