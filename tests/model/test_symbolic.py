"""Symbolic Lagrange–Euler derivation (book §3.2.3, §3.3) against the numeric engine and book."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import (
    Link,
    ModelError,
    Robot,
    coriolis,
    gravity,
    inertia,
    parameters,
    potential_energy,
    regressor,
    two_velocity,
)
from armcontrol.model.spatial import homogeneous, rotx, roty
from armcontrol.model.symbolic import (
    SymbolicArm,
    SymbolicLink,
    lagrange_euler,
    symbolic_arm,
)
from armcontrol.model.symbolic import cache as symbolic_cache

from arms_for_tests import random_arm


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    """Each test derives into its own cache directory (never the user's ~/.cache)."""
    monkeypatch.setenv("ARMCONTROL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("ARMCONTROL_SYMBOLIC_CACHE", raising=False)


# --- the example arms, built inline --------------------------------------------------------------


def two_link(m1=1.3, m2=0.8, a1=1.1, a2=0.7, g=9.8) -> Robot:
    """Ex. 3.2-2: DH (θ1, 0, a1, 0), (θ2, 0, a2, 0), point masses at the link ends, y up."""
    return Robot(
        links=(Link("R", a=a1, mass=m1), Link("R", a=a2, mass=m2)),
        gravity=(0.0, -g, 0.0),
        name="two-link",
    )


def polar(m1=0.9, m2=1.7, g=9.8) -> Robot:
    """Ex. 3.2-1's polar RP arm in a vertical plane, y up.

    Standard DH: link 1 (θ = q1 + π/2, α = π/2) points z1 along the radius (cos q1, sin q1, 0);
    link 2 slides r = q2 along it, its point mass m2 at the far end. The book's m1 also sits at
    radius r but without an ṙ² term, which no rigid link has; here m1 is a point mass at 0.3 m
    along link 1 with a small inertia.
    """
    return Robot(
        links=(
            Link(
                "R",
                alpha=np.pi / 2,
                theta=np.pi / 2,
                mass=m1,
                com=(0.0, 0.0, 0.3),
                inertia=np.diag([0.02, 0.02, 0.01]),
            ),
            Link("P", mass=m2),
        ),
        gravity=(0.0, -g, 0.0),
        name="polar",
    )


ARMS = {
    "two-link": lambda: two_link(),
    "polar": lambda: polar(),
    "polar-tilted-base": lambda: polar().replace(
        base=homogeneous(rotx(0.3) @ roty(-0.2), [0.1, 0.2, 0.3])
    ),
    "random-RPR-standard": lambda: random_arm(11, n=3, joints="RPR", friction=True),
    "random-PRP-modified": lambda: random_arm(
        12, n=3, joints="PRP", convention="modified", friction=True
    ),
}


def _states(robot: Robot, count: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-2, 2, size=(4, robot.n))


def _assert_matches_engine(robot, compiled, params=None, count=5, seed=0):
    for q, qd, v, a in _states(robot, count, seed):
        np.testing.assert_allclose(compiled.inertia(q, params), inertia(robot, q), atol=1e-12)
        np.testing.assert_allclose(
            compiled.coriolis(q, qd, params), coriolis(robot, q, qd), atol=1e-12
        )
        np.testing.assert_allclose(compiled.gravity(q, params), gravity(robot, q), atol=1e-11)
        np.testing.assert_allclose(
            compiled.regressor(q, qd, v, a, params), regressor(robot, q, qd, v, a), atol=1e-11
        )
        np.testing.assert_allclose(
            compiled.two_velocity(q, qd, v, a, params), two_velocity(robot, q, qd, v, a), atol=1e-11
        )
    np.testing.assert_allclose(compiled.parameters(params), parameters(robot), atol=1e-15)


# --- agreement with the numeric engine -----------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ARMS))
def test_numeric_robot_matches_engine(name):
    """M, V_m, G, Y of a fully numeric description equal the recursive algorithms."""
    robot = ARMS[name]()
    dyn = lagrange_euler(robot, cache=False)
    assert dyn.inertia.free_symbols <= set(dyn.q)
    _assert_matches_engine(robot, dyn.compile())


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ARMS))
def test_symbolic_robot_matches_engine_once_bound(name):
    """With every inertial, friction and gravity field a symbol, the same numbers come back."""
    robot = ARMS[name]()
    fields = ["mass", "com", "inertia", "armature", "viscous", "coulomb", "gravity"]
    dyn = lagrange_euler(robot, symbols=fields, cache=False)
    assert sp.Symbol("m_1", real=True) in dyn.inertia.free_symbols
    _assert_matches_engine(robot, dyn.compile(dyn.arm.values), seed=1)
    # unbound: the symbols become the params argument, in the order of parameter_symbols
    free = dyn.compile()
    params = [dyn.arm.values[s] for s in free.parameter_symbols]
    _assert_matches_engine(robot, free, params=params, count=2, seed=2)
    with pytest.raises(ValueError, match="params"):
        free.inertia(np.zeros(robot.n))


@pytest.mark.slow
def test_symbolic_kinematics_matches_engine():
    """Symbolic a, α, d, θ offsets (angles kept as cos/sin pairs) give the engine's numbers."""
    robot = random_arm(13, n=3, joints="RPR")
    dyn = lagrange_euler(robot, symbols=["a", "alpha", "d", "theta"], cache=False)
    assert sp.Symbol("alpha_2", real=True) in dyn.inertia.free_symbols
    _assert_matches_engine(robot, dyn.compile(dyn.arm.values), count=3, seed=3)


@pytest.mark.slow
def test_expressions_themselves_match_engine():
    """The sympy matrices (not only the compiled code), evaluated by substitution."""
    robot = ARMS["random-RPR-standard"]()
    dyn = lagrange_euler(robot, cache=False)
    q, qd, v, a = next(_states(robot, 1, 4))
    subs = dict(zip(dyn.q, q, strict=True)) | dict(zip(dyn.qd, qd, strict=True))
    subs |= dict(zip(dyn.v, v, strict=True)) | dict(zip(dyn.a, a, strict=True))

    def num(m):
        return np.array(m.xreplace(subs).evalf(), dtype=float)

    np.testing.assert_allclose(num(dyn.inertia), inertia(robot, q), atol=1e-12)
    np.testing.assert_allclose(num(dyn.coriolis), coriolis(robot, q, qd), atol=1e-12)
    np.testing.assert_allclose(num(dyn.gravity).ravel(), gravity(robot, q), atol=1e-11)
    np.testing.assert_allclose(num(dyn.regressor), regressor(robot, q, qd, v, a), atol=1e-11)
    # base at the origin, so P has no constant offset against the engine's P (3.82)
    arm = two_link()
    dyn2 = lagrange_euler(arm, cache=False)
    P = float(dyn2.potential_energy.xreplace(dict(zip(dyn2.q, q[:2], strict=True))))
    assert P == pytest.approx(potential_energy(arm, q[:2]), abs=1e-12)


@pytest.mark.slow
def test_regressor_times_parameters_is_the_dynamics_symbolically():
    """Y(q, q̇, v, a) φ − (M a + V_m v + G + F) expands to exactly 0 (3.158).

    Exact arithmetic needs an exact description: quarter-turn angles, every length and
    inertial field a symbol (numeric floats would leave round-off of 1e-17 in the residual).
    """
    robot = random_arm(14, n=3, joints="RRP", friction=True).replace(gravity=(0.0, 0.0, -9.81))
    for i, (alpha, theta) in enumerate([(np.pi / 2, 0.0), (-np.pi / 2, np.pi / 2), (0.0, 0.0)]):
        robot = robot.replace_link(i, alpha=alpha, theta=theta)
    dyn = lagrange_euler(
        robot,
        symbols=["mass", "com", "inertia", "armature", "viscous", "coulomb", "gravity", "a", "d"],
        cache=False,
    )
    residual = (sp.Matrix(dyn.regressor) * dyn.parameters - dyn.two_velocity()).applyfunc(
        lambda e: sp.expand(sp.expand_trig(e))
    )
    assert residual == sp.zeros(3, 1)
    assert dyn.regressor.free_symbols.isdisjoint(
        {sp.Symbol(n, real=True) for n in ("m_1", "cx_2", "Ixx_3", "fv_1")}
    )


# --- the book ------------------------------------------------------------------------------------


def _book_two_link():
    m1, m2, a1, a2 = (sp.Symbol(n, real=True) for n in ("m_1", "m_2", "a_1", "a_2"))
    g = sp.Symbol("g", positive=True)
    t1, t2 = sp.Symbol("q_1", real=True), sp.Symbol("q_2", real=True)
    d1, d2 = sp.Symbol("qd_1", real=True), sp.Symbol("qd_2", real=True)
    c2, s2, c12 = sp.cos(t2), sp.sin(t2), sp.cos(t1 + t2)
    M = sp.Matrix(
        [
            [
                (m1 + m2) * a1**2 + m2 * a2**2 + 2 * m2 * a1 * a2 * c2,
                m2 * a2**2 + m2 * a1 * a2 * c2,
            ],
            [m2 * a2**2 + m2 * a1 * a2 * c2, m2 * a2**2],
        ]
    )  # (3.47)
    V = sp.Matrix([-m2 * a1 * a2 * (2 * d1 + d2) * d2 * s2, m2 * a1 * a2 * d1**2 * s2])  # (3.48)
    G = sp.Matrix(
        [(m1 + m2) * g * a1 * sp.cos(t1) + m2 * g * a2 * c12, m2 * g * a2 * c12]
    )  # (3.49)
    h = m2 * a1 * a2 * s2
    Vm1 = sp.Matrix([[-h * d2, -h * (d1 + d2)], [h * d1, 0]])  # (3.167)
    S = sp.Matrix([[0, h * (2 * d1 + d2)], [-h * (2 * d1 + d2), 0]])  # notes §4 item 5 (T3.9)
    return M, V, G, Vm1, S


def _zero(m) -> bool:
    return sp.Matrix(m).applyfunc(sp.simplify) == sp.zeros(*m.shape)


@pytest.mark.book
def test_two_link_matches_book_3_47_to_3_49_and_3_167():
    """Ex. 3.2-2 / 3.3-1: M (3.47), V (3.48), G (3.49) and the Christoffel V_m1 (3.167)."""
    dyn = lagrange_euler(two_link(), symbols=["a", "mass", "gravity"])
    M, V, G, Vm1, _ = _book_two_link()
    assert _zero(dyn.inertia - M)
    assert _zero(dyn.coriolis_vector() - V)
    assert _zero(dyn.gravity - G)
    assert _zero(dyn.coriolis - Vm1)
    # the book's other "factorisation" (3.168) = V_m1ᵀ is not one (notes T3.9): it must differ
    assert not _zero(dyn.coriolis_vector() - Vm1.T * dyn.qd)


@pytest.mark.book
def test_two_link_skew_symmetry_symbolic():
    """Ṁ − 2V_m is skew (table 3.1) and equals the corrected S of notes T3.9 (sign of (3.169))."""
    dyn = lagrange_euler(two_link(), symbols=["a", "mass", "gravity"])
    S = dyn.inertia_dot() - 2 * sp.Matrix(dyn.coriolis)
    assert _zero(S + S.T)
    assert _zero(S - _book_two_link()[4])


@pytest.mark.book
def test_polar_arm_matches_book_3_26():
    """Ex. 3.2-1 (3.24)–(3.26) with the mass at radius r (link-1 mass zero): DH gives
    M = diag(m r², m), V = [2m r ṙ θ̇, −m r θ̇²], G = [m g r cos θ, m g sin θ] with m = m1 + m2
    of the book, except that the book's M22 is m2 (its m1 has no ṙ² term, see ``polar``)."""
    arm = polar(m1=0.0).replace_link(0, inertia=np.zeros((3, 3)))
    dyn = lagrange_euler(arm, symbols={"mass": [2], "gravity": True})
    m = sp.Symbol("m_2", real=True)
    g = sp.Symbol("g", positive=True)
    th, r = dyn.q
    dth, dr = dyn.qd
    assert _zero(dyn.inertia - sp.diag(m * r**2, m))
    assert _zero(dyn.coriolis_vector() - sp.Matrix([2 * m * r * dr * dth, -m * r * dth**2]))
    assert _zero(dyn.gravity - sp.Matrix([m * g * r * sp.cos(th), m * g * sp.sin(th)]))


@pytest.mark.slow
@given(st.lists(st.floats(-3, 3), min_size=4, max_size=4))
def test_skew_symmetry_numeric_three_link(x):
    """xᵀ(Ṁ − 2V_m)x = 0 for the compiled 3-link matrices (Ṁ from the symbolic derivative)."""
    dyn = _three_link_dynamics()
    q = np.array([x[0], x[1], x[2]])
    qd = np.array([x[3], -x[0], x[1]])
    Mdot, Vm = _three_link_compiled()
    S = Mdot(q, qd) - 2 * Vm(q, qd)
    np.testing.assert_allclose(S + S.T, 0.0, atol=1e-10)
    assert dyn.n == 3


_MEMO: dict = {}


def _three_link_dynamics():
    if "dyn" not in _MEMO:
        _MEMO["dyn"] = lagrange_euler(random_arm(16, n=3, joints="RPR"), cache=False)
    return _MEMO["dyn"]


def _three_link_compiled():
    if "f" not in _MEMO:
        dyn = _three_link_dynamics()
        args = [list(dyn.q), list(dyn.qd)]
        _MEMO["f"] = (
            sp.lambdify(args, dyn.inertia_dot(), "numpy"),
            sp.lambdify(args, dyn.coriolis, "numpy"),
        )
    return _MEMO["f"]


# --- cache, printing, errors ---------------------------------------------------------------------


@pytest.mark.slow
def test_cache_is_used_on_the_second_call(tmp_path):
    robot = random_arm(17, n=2, joints="RP")
    first = lagrange_euler(robot, cache_dir=tmp_path)
    second = lagrange_euler(robot, cache_dir=tmp_path)
    assert not first.from_cache and second.from_cache
    assert second.seconds < first.seconds
    assert second.inertia == first.inertia and second.regressor == first.regressor
    assert len(list(tmp_path.glob("*.pickle"))) == 1
    # a different description is a different entry; cache=False neither reads nor writes
    other = lagrange_euler(robot.replace_link(0, a=robot.links[0].a + 0.1), cache_dir=tmp_path)
    assert not other.from_cache
    assert not lagrange_euler(robot, cache_dir=tmp_path, cache=False).from_cache
    assert len(list(tmp_path.glob("*.pickle"))) == 2


def test_cache_disabled_by_environment_and_survives_corruption(tmp_path, monkeypatch):
    robot = two_link()
    monkeypatch.setenv("ARMCONTROL_SYMBOLIC_CACHE", "0")
    assert not lagrange_euler(robot, cache_dir=tmp_path).from_cache
    assert not lagrange_euler(robot, cache_dir=tmp_path).from_cache
    assert not list(tmp_path.glob("*.pickle"))
    monkeypatch.setenv("ARMCONTROL_SYMBOLIC_CACHE", "1")
    lagrange_euler(robot, cache_dir=tmp_path)
    (entry,) = tmp_path.glob("*.pickle")
    entry.write_bytes(b"not a pickle")
    again = lagrange_euler(robot, cache_dir=tmp_path)
    assert not again.from_cache
    assert lagrange_euler(robot, cache_dir=tmp_path).from_cache


def test_default_cache_directory_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.delenv("ARMCONTROL_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert symbolic_cache.directory() == tmp_path / "armcontrol" / "symbolic"


def test_latex_contains_the_expected_symbols():
    dyn = lagrange_euler(two_link(), symbols=["a", "mass", "gravity"])
    text = dyn.latex()
    assert text.startswith("M(q) = ")
    for piece in (
        r"V_m(q, \dot{q}) = ",
        "G(q) = ",
        r"\cos{\left(q_{2} \right)}",
        r"\dot{q}_{1}",
        "m_{2}",
        "a_{1}",
        r"\cos{\left(q_{1} + q_{2} \right)}",
    ):
        assert piece in text, piece
    assert r"\ddot{q}_{r,1}" in dyn.latex(["regressor"])
    with pytest.raises(ValueError, match="unknown field"):
        dyn.latex(["torque"])


def test_symbolic_link_spec_directly():
    """A light spec with sympy symbols gives the same M as symbolic_arm of a Robot."""
    a1, a2, m1, m2 = sp.symbols("a_1 a_2 m_1 m_2", real=True)
    g = sp.Symbol("g", positive=True)
    arm = SymbolicArm(
        links=(SymbolicLink("R", a=a1, mass=m1), SymbolicLink("R", a=a2, mass=m2)),
        gravity=(0, -g, 0),
    )
    from_spec = lagrange_euler(arm)
    from_robot = lagrange_euler(symbolic_arm(two_link(), ["a", "mass", "gravity"]))
    assert _zero(from_spec.inertia - from_robot.inertia)
    assert _zero(from_spec.gravity - from_robot.gravity)


def test_bad_descriptions_name_the_field():
    with pytest.raises(ModelError, match="unknown field 'mas'"):
        symbolic_arm(two_link(), ["mas"])
    with pytest.raises(ModelError, match="link number must lie in 1..2"):
        symbolic_arm(two_link(), {"a": [3]})
    with pytest.raises(ModelError, match="convention"):
        symbolic_arm(two_link().replace(convention="urdf"))
    with pytest.raises(ModelError, match="joint must be 'R'"):
        SymbolicLink("X")
    with pytest.raises(ModelError, match="inertia must be symmetric"):
        SymbolicLink("R", inertia=sp.Matrix([[1, sp.Symbol("x"), 0], [0, 1, 0], [0, 0, 1]]))
    with pytest.raises(ModelError, match="symbols applies only"):
        lagrange_euler(symbolic_arm(two_link()), symbols=["a"])
