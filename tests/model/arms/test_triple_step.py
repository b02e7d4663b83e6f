"""The triple-step paper's 3-DOF arm: corrected eq. (1) closed form against the engine.

The engine (``model.inertia``, ``coriolis``, ``gravity``, ``fkine``) is the independent oracle:
it knows nothing of the paper's closed form. Each printed misprint of eq. (1) and (3)
(``notes-triple-step.md`` §1 rows 1–3, 5, 6) is shown to disagree with it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import ModelError, Robot, coriolis, fkine, friction, gravity, inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.triple_step import (
    TripleStepParameters,
    triple_step_arm,
    triple_step_closed_form,
    triple_step_friction,
    triple_step_parameters,
    triple_step_position,
)

angle = st.floats(-math.pi, math.pi, allow_nan=False)
rate = st.floats(-3.0, 3.0, allow_nan=False)
joint_vec = st.tuples(angle, angle, angle).map(np.array)
rate_vec = st.tuples(rate, rate, rate).map(np.array)

# table 1 plus an asymmetric arm (l2 != l3, r != l/2) so that a3 = m3 r3 l2 is tested
GENERIC = dict(m2=7.0, m3=4.0, l2=0.6, l3=0.4, r2=0.2, r3=0.3, I1=0.3, I2=0.05, I3=0.02)
CASES = {
    "P0": dict(variant="P0"),
    "P2": dict(variant="P2"),
    "P0+10kg": dict(variant="P0", payload=10.0),
    "P2+10kg": dict(variant="P2", payload=10.0),
    "P0-generic": dict(variant="P0", **GENERIC),
    "P2-generic+3kg": dict(variant="P2", payload=3.0, **GENERIC),
}
STATE = (np.array([0.4, -0.7, 1.1]), np.array([0.9, -1.3, 0.8]))  # a generic state


def _assert_engine_equals_closed_form(robot: Robot, params: TripleStepParameters, q, qd):
    M, C, G = triple_step_closed_form(q, qd, params)
    np.testing.assert_allclose(M, inertia(robot, q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(C, coriolis(robot, q, qd), rtol=0, atol=1e-12)
    np.testing.assert_allclose(G, gravity(robot, q), rtol=0, atol=1e-11)


@pytest.mark.book
@pytest.mark.parametrize("case", list(CASES))
@given(q=joint_vec, qd=rate_vec)
def test_closed_form_equals_engine(case, q, qd):
    options = CASES[case]
    _assert_engine_equals_closed_form(
        triple_step_arm(**options), triple_step_parameters(**options), q, qd
    )


@pytest.mark.book
@pytest.mark.parametrize("variant", ["P0", "P2"])
@given(q=joint_vec, qd=rate_vec)
def test_with_payload_gives_the_notes_relations(variant, q, qd):
    """Robot.with_payload(10 kg at the tip) ≡ a1 += mp l2², a2 += mp l3², a3 += mp l2 l3,
    b1 += mp l2 g, b2 += mp l3 g (notes §1), for the asymmetric arm."""
    mp, l2, l3, g = 10.0, GENERIC["l2"], GENERIC["l3"], 9.8
    robot = triple_step_arm(variant, **GENERIC).with_payload(mp)
    P = triple_step_parameters(variant, **GENERIC).as_dict()
    P["A1"] += mp * l2**2
    P["A2"] += mp * l3**2
    P["A3"] += mp * l2 * l3
    P["B1"] += mp * l2 * g
    P["B2"] += mp * l3 * g
    _assert_engine_equals_closed_form(robot, TripleStepParameters(**P), q, qd)


def test_p2_is_the_joint_level_form_with_rod_inertia_lumped():
    """Notes §1: rods ⇒ a1 + m2 l2²/12, a2 + m3 l3²/12, I2 = I3 = 0 (same I1)."""
    p0 = triple_step_parameters("P0")
    p2 = triple_step_parameters("P2")
    np.testing.assert_allclose(p2.A1 - p0.A1, 10 * 0.25 / 12)
    np.testing.assert_allclose(p2.A2 - p0.A2, 10 * 0.25 / 12)
    assert (p2.I2, p2.I3) == (0.0, 0.0)
    assert p2.I1 == p0.I1 == pytest.approx(2 * 10 * 0.25 / 12)
    assert (p0.A3, p0.B1, p0.B2) == (p2.A3, p2.B1, p2.B2)
    # table 1 with r = l/2: a1 = 3.125, a2 = 0.625, a3 = 1.25, b1 = 73.5, b2 = 24.5
    np.testing.assert_allclose(
        [p0.A1, p0.A2, p0.A3, p0.B1, p0.B2], [3.125, 0.625, 1.25, 73.5, 24.5]
    )


def _mdot(params, q, qd, h=1e-6):
    """Ṁ = dM/dt along q̇ by a central difference of the closed form (O(h²) ≈ 1e-12)."""
    return (
        triple_step_closed_form(q + h * qd, qd, params)[0]
        - triple_step_closed_form(q - h * qd, qd, params)[0]
    ) / (2 * h)


@pytest.mark.book
@pytest.mark.parametrize("case", ["P0", "P2+10kg", "P0-generic"])
@given(q=joint_vec, qd=rate_vec)
def test_mdot_minus_2c_is_skew_for_corrected_c(case, q, qd):
    params = triple_step_parameters(**CASES[case])
    N = _mdot(params, q, qd) - 2 * triple_step_closed_form(q, qd, params)[1]
    np.testing.assert_allclose(N + N.T, 0.0, atol=1e-7)


@pytest.mark.book
@given(q=joint_vec, qd=rate_vec)
def test_mdot_minus_2c_is_not_skew_with_printed_c32(q, qd):
    """Printed c32 = −a3 q̇2 sin q3: sym(Ṁ − 2C) has (2,3) entry 2 a3 q̇2 sin q3 (notes row 3)."""
    params = triple_step_parameters("P0")
    M, C, _ = triple_step_closed_form(q, qd, params)
    C[2, 1] = -params.A3 * qd[1] * math.sin(q[2])  # as printed
    N = _mdot(params, q, qd) - 2 * C
    sym = 0.5 * (N + N.T)
    expected = np.zeros((3, 3))
    expected[1, 2] = expected[2, 1] = 2 * params.A3 * qd[1] * math.sin(q[2])
    np.testing.assert_allclose(sym, expected, atol=1e-7)


@pytest.mark.book
def test_each_printed_misprint_disagrees_with_the_engine():
    """m11 (cos vs cos²), c13 (a1 vs a2), c32 (sign), a3 (m3 r3 l3 vs m3 r3 l2): each printed
    form is off the engine at a generic state; the corrected one matches (asymmetric arm)."""
    q, qd = STATE
    robot = triple_step_arm("P0", **GENERIC)
    P = triple_step_parameters("P0", **GENERIC)
    M_engine, C_engine = inertia(robot, q), coriolis(robot, q, qd)
    M, C, _ = triple_step_closed_form(q, qd, P)
    c2, c23, s3 = math.cos(q[1]), math.cos(q[1] + q[2]), math.sin(q[2])
    s23, sin2q23 = math.sin(q[1] + q[2]), math.sin(2 * q[1] + 2 * q[2])
    printed = {
        "m11": (M_engine[0, 0], P.I1 + P.A1 * c2**2 + P.A2 * c23 + 2 * P.A3 * c2 * c23, M[0, 0]),
        "c13": (C_engine[0, 2], -P.A3 * qd[0] * c2 * s23 - 0.5 * P.A1 * qd[0] * sin2q23, C[0, 2]),
        "c31": (C_engine[2, 0], P.A3 * qd[0] * c2 * s23 + 0.5 * P.A1 * qd[0] * sin2q23, C[2, 0]),
        "c32": (C_engine[2, 1], -P.A3 * qd[1] * s3, C[2, 1]),
    }
    for entry, (engine, as_printed, corrected) in printed.items():
        assert corrected == pytest.approx(engine, abs=1e-12), entry
        assert abs(as_printed - engine) > 1e-2, entry
    # a3 printed as m3 r3 l3: wrong when l2 != l3
    a3_printed = GENERIC["m3"] * GENERIC["r3"] * GENERIC["l3"]
    M_printed, _, _ = triple_step_closed_form(
        q, qd, TripleStepParameters(**{**P.as_dict(), "A3": a3_printed})
    )
    assert np.abs(M_printed - M_engine).max() > 1e-2
    np.testing.assert_allclose(M, M_engine, atol=1e-12)


@pytest.mark.book
@given(q=joint_vec)
def test_fk_eq3_corrected_equals_fkine(q):
    for options in ({}, {"l2": 0.6, "l3": 0.4}):
        robot = triple_step_arm(**options)
        np.testing.assert_allclose(
            triple_step_position(q, **options), fkine(robot, q)[:3, 3], atol=1e-14
        )


@pytest.mark.book
def test_fk_eq3_printed_bracket_disagrees():
    """Printed x = cos θ1 (l2 cos θ2) + l3 cos(θ2+θ3) (notes row 6)."""
    q = STATE[0]
    x_printed = math.cos(q[0]) * 0.5 * math.cos(q[1]) + 0.5 * math.cos(q[1] + q[2])
    x = fkine(triple_step_arm(), q)[0, 3]
    assert abs(x_printed - x) > 1e-2
    assert triple_step_position(q)[0] == pytest.approx(x, abs=1e-15)


def test_robot_has_no_friction_and_paper_friction_is_smooth_in_velocity():
    robot = triple_step_arm("P0", payload=10.0)
    qd = np.array([0.3, -0.02, 1e-3])
    np.testing.assert_array_equal(friction(robot, qd), 0.0)
    f = triple_step_friction(qd)
    np.testing.assert_allclose(
        f, [0.2 * math.atan(30), -0.25 * math.atan(2), 0.15 * math.atan(0.1)]
    )
    np.testing.assert_allclose(triple_step_friction(-qd), -f)
    assert np.all(
        np.abs(triple_step_friction(np.full(3, 1e6))) <= np.array([0.2, 0.25, 0.15]) * math.pi / 2
    )
    np.testing.assert_array_equal(triple_step_friction(np.zeros(3)), 0.0)
    with pytest.raises(ValueError, match="qd"):
        triple_step_friction([1.0, 2.0])
    with pytest.raises(ValueError, match="c must"):
        triple_step_friction(qd, c=(1.0, -1.0, 0.0))


def test_description_and_registry():
    robot = get("triple_step")
    assert robot.n == 3 and robot.joint_types == "RRR"
    np.testing.assert_allclose(robot.gravity, [0, 0, -9.8])
    np.testing.assert_allclose(
        [L.armature for L in robot.links], [0.4167, 0.2083, 0.2083], atol=1e-4
    )
    heavy = triple_step_arm(payload=10.0)
    assert heavy.links[-1].mass == pytest.approx(20.0)
    assert "10 kg" in heavy.source
    # M is positive definite even with the arm pointing straight up (m11 = I1 > 0)
    for variant in ("P0", "P2"):
        assert (
            np.linalg.eigvalsh(inertia(triple_step_arm(variant), [0.0, math.pi / 2, 0.0])).min() > 0
        )


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"variant": "P1"}, "variant"),
        ({"m2": -1.0}, "m2"),
        ({"l3": 0.0}, "l3"),
        ({"payload": float("nan")}, "payload"),
        ({"I2": -0.1}, "I2"),
    ],
)
def test_bad_options_name_the_field(options, field):
    for build in (triple_step_arm, triple_step_parameters):
        with pytest.raises(ModelError, match=field):
            build(**options)


def test_closed_form_accepts_a_mapping_and_checks_shapes():
    P = triple_step_parameters()
    q, qd = STATE
    for a, b in zip(
        triple_step_closed_form(q, qd, P.as_dict()), triple_step_closed_form(q, qd, P), strict=True
    ):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="shape"):
        triple_step_closed_form(q[:2], qd, P)


def test_closed_form_jacobians_equal_the_engine():
    from armcontrol.model import jacobian, jacobian_dot
    from armcontrol.model.arms.triple_step import triple_step_jacobian, triple_step_jacobian_dot

    robot = triple_step_arm()
    rng = np.random.default_rng(7)
    q, qd = rng.uniform(-3, 3, (2, 20, 3))
    J = triple_step_jacobian(q)
    Jd = triple_step_jacobian_dot(q, qd)
    for k in range(20):
        np.testing.assert_allclose(J[k], jacobian(robot, q[k])[:3], atol=1e-14)
        np.testing.assert_allclose(Jd[k], jacobian_dot(robot, q[k], qd[k])[:3], atol=1e-13)
