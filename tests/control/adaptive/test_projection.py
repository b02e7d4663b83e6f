"""Box projection of an adaptation rate (Craig's resetting region, ex. 6.2-1 ranges)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.control.adaptive.projection import BoxProjection

BOX = BoxProjection.around([0.8, 2.3], [0.05, 0.1])
floats = st.floats(-5, 5, allow_nan=False)


def test_box_of_example_6_2_1():
    assert BOX.lower == pytest.approx([0.75, 2.2]) and BOX.upper == pytest.approx([0.85, 2.4])
    assert BOX.clip([1.0, 2.0]) == pytest.approx([0.85, 2.2])
    corner = BOX.clip([1.0, 2.0])
    assert BOX.project_rate(corner, [1.0, -1.0]) == pytest.approx([0.0, 0.0])
    assert BOX.project_rate(corner, [-1.0, 1.0]) == pytest.approx([-1.0, 1.0])
    assert BOX.project_rate([0.8, 2.3], [1.0, -1.0]) == pytest.approx([1.0, -1.0])
    with pytest.raises(ValueError, match="lower ≤ upper"):
        BoxProjection.create([1, 0], [0, 1])


@pytest.mark.slow
@given(st.lists(floats, min_size=2, max_size=2), st.lists(floats, min_size=2, max_size=2))
def test_projection_never_increases_the_lyapunov_derivative(theta, rate):
    """−θ̃ᵀΓ⁻¹Proj ρ ≤ −θ̃ᵀΓ⁻¹ρ for θ* in the box, Γ diagonal (Ioannou & Sun §8.5.1)."""
    theta_star = np.array([0.8, 2.3])
    gamma_inv = np.array([1 / 3, 1 / 7])
    theta = BOX.clip(theta)
    proj = BOX.project_rate(theta, rate)
    tt = theta_star - theta
    assert -(tt * gamma_inv) @ proj <= -(tt * gamma_inv) @ np.asarray(rate) + 1e-12


@pytest.mark.slow
def test_digital_slotine_li_with_projection_stays_in_the_box():
    """The digital update resets θ̂ into the box after every forward-Euler step."""
    import math

    from armcontrol.control.adaptive.parametrisation import LinearParametrisation
    from armcontrol.control.adaptive.slotine_li import ModifiedSlotineLi
    from armcontrol.model.arms.two_link import two_link_planar
    from armcontrol.sim import RigidArm, simulate
    from armcontrol.trajectory import Sinusoid

    par = LinearParametrisation.link_masses(two_link_planar("ex6.2-1-estimate"))
    c = ModifiedSlotineLi.create(par, 2.5, 10, 20, projection=BOX)
    ref = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi)
    res = simulate(RigidArm(two_link_planar("ex6.2-1")), c, ref, 4.0, q0=[0, 0], qd0=[0, 0],
                   period=2e-3, substeps=2)  # fmt: skip
    theta = res.controller_state
    assert np.all(theta >= BOX.lower) and np.all(theta <= BOX.upper)
    assert np.any(theta == BOX.upper[None, :]) or np.any(theta == BOX.lower[None, :])  # active
    e = np.abs(res.error)
    assert e[res.t >= 3].max() < 0.3 * e.max()  # the tracking error decays
