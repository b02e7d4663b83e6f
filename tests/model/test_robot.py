"""Robot description: validation (every refusal names link and field), copies, payload."""

import math
import warnings

import numpy as np
import pytest

from armcontrol.model import Link, ModelError, Robot, gravity, inertia, jacobian, parameters
from armcontrol.model.arms import puma560

from arms_for_tests import random_arm

BAD_LINKS = [
    ({"mass": -1.0}, "mass must be >= 0"),
    ({"mass": math.nan}, "mass must be finite"),
    ({"mass": math.inf}, "mass must be finite"),
    ({"mass": "heavy"}, "mass must be a number"),
    ({"joint": "X"}, "joint must be 'R'"),
    ({"com": [0.0, 0.0]}, "com must have shape (3,)"),
    ({"com": [0.0, math.nan, 0.0]}, "com must be finite"),
    ({"inertia": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]}, "inertia must be symmetric"),
    ({"inertia": [1.0, -0.2, 1.0]}, "positive semi-definite"),
    ({"inertia": [1.0, 1.0, 3.0]}, "triangle inequality"),
    ({"inertia": np.eye(2)}, "inertia must have shape (3, 3)"),
    ({"qlim": (1.0, -1.0)}, "qlim must satisfy lower < upper"),
    ({"qlim": 3.0}, "qlim must be a pair"),
    ({"gear_ratio": 0.0}, "gear_ratio must be nonzero"),
    ({"viscous": -0.1}, "viscous must be >= 0"),
    ({"armature": -0.1}, "armature must be >= 0"),
    ({"taulim": 0.0}, "taulim must be > 0"),
    ({"axis": [0.0, 0.0, 0.0]}, "axis must be a nonzero vector"),
]


@pytest.mark.parametrize("fields, message", BAD_LINKS)
def test_bad_link_is_refused_naming_link_and_field(fields, message):
    rows = [{"a": 1.0}, {"a": 0.5}, dict(fields)]
    with pytest.raises(ModelError) as err:
        Robot.from_dicts(rows)
    assert str(err.value).startswith("link 3:"), str(err.value)
    assert message in str(err.value)


def test_named_link_appears_in_error():
    with pytest.raises(ModelError, match=r"link \(forearm\): mass"):
        Link(mass=-2.0, name="forearm")


def test_unknown_link_field_is_refused():
    with pytest.raises(ModelError, match="link 1: unknown field"):
        Robot.from_dicts([{"mas": 1.0}])


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"links": ()}, "at least one Link"),
        ({"convention": "craig"}, "convention must be one of"),
        ({"gravity": [0, 0]}, "gravity must be a finite array of shape (3,)"),
        ({"base": np.eye(3)}, "base must be a finite array of shape (4, 4)"),
    ],
)
def test_bad_robot_fields_are_refused(fields, message):
    kwargs = {"links": (Link(),)} | fields
    with pytest.raises(ModelError, match=message.replace("(", r"\(").replace(")", r"\)")):
        Robot(**kwargs)


def test_state_of_wrong_length_is_refused():
    r = puma560()
    with pytest.raises(ValueError, match=r"q must have shape \(6,\)"):
        gravity(r, np.zeros(5))


def test_values_are_immutable():
    link = Link(mass=1.0, com=[0.1, 0, 0])
    with pytest.raises(ValueError):
        link.com[0] = 3.0
    with pytest.raises(AttributeError):
        link.mass = 2.0


def test_tabulated_puma_inertias_warn_and_consistent_ones_pass():
    with pytest.warns(UserWarning, match="triangle inequality"):
        puma560("tabulated")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        puma560("consistent")


def test_consistent_puma_variant_changes_no_joint_one_dynamics():
    # Link 1 turns about joint 1's axis, its frame's y (α1 = π/2): only Iyy = 0.35 matters.
    with pytest.warns(UserWarning):
        tab = puma560("tabulated")
    con = puma560("consistent")
    q = np.array([0.3, -0.4, 0.5, 0.1, 0.2, 0.3])
    tab_link3_fixed = tab.replace_link(2, inertia=con.links[2].inertia)
    np.testing.assert_allclose(inertia(tab_link3_fixed, q), inertia(con, q), rtol=1e-14)
    assert not np.allclose(inertia(tab, q), inertia(con, q))


def test_payload_gravity_is_virtual_work_of_its_weight():
    """G_payload − G = −J_pᵀ m_p g for a point payload at the tool (τ = JᵀF, (A.3.10))."""
    r = random_arm(11, n=6).replace(
        tool=np.array([[1, 0, 0, 0.1], [0, 0, -1, 0.05], [0, 1, 0, 0.2], [0, 0, 0, 1.0]])
    )
    q = np.linspace(-1, 1, r.n)
    mp = 2.5
    loaded = r.with_payload(mp)
    expected = gravity(r, q) - jacobian(r, q)[:3].T @ (mp * r.gravity)
    np.testing.assert_allclose(gravity(loaded, q), expected, rtol=1e-12, atol=1e-12)


def test_payload_with_offset_com_and_inertia_adds_its_parameters():
    r = random_arm(12, n=4)
    loaded = r.with_payload(1.5, com=[0.1, 0.0, 0.2], inertia=np.diag([0.01, 0.02, 0.02]))
    diff = parameters(loaded) - parameters(r)
    assert np.all(diff[:-13] == 0.0)
    assert diff[-13] == pytest.approx(1.5)


def test_perturbed_copy_is_seeded_bounded_and_valid():
    r = puma560()
    a, b = r.perturbed(0.2, seed=3), r.perturbed(0.2, seed=3)
    np.testing.assert_array_equal(parameters(a), parameters(b))
    c = r.perturbed(0.2, seed=4)
    assert not np.array_equal(parameters(a), parameters(c))
    for L0, L1 in zip(r.links, a.links, strict=True):
        if L0.mass:
            assert 0.8 <= L1.mass / L0.mass <= 1.2
    with pytest.raises(ModelError, match="relative must lie in"):
        r.perturbed(1.5)


def test_describe_lists_every_joint():
    text = puma560().describe()
    assert text.count("\n") >= 7 and "RRRRRR" in text
