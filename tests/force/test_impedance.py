"""Hybrid impedance control (§9.4, table 9.4.1): the impedance classes (defs. 9.1–9.3), the
step errors (9.90), (9.93), the duality principle, and the closed loop's frequency response
against the designed target impedance."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from armcontrol.control.force import (
    HybridImpedance,
    Impedance,
    TaskFrame,
    duality,
    plane,
    step_error,
)
from armcontrol.model.arms import get
from armcontrol.sim import simulate
from armcontrol.sim.environments.contact import CompliantSurface, ViscousMedium
from armcontrol.sim.plants.arm_in_contact import ArmInContact
from armcontrol.trajectory.reference import Trajectory

pytestmark = pytest.mark.book

TWO_LINK = get("two_link")
KINDS = {
    "inertial": Impedance(mass=2.0),  # Z = hs (9.85)
    "resistive": Impedance(damping=3.0),  # Z = b (9.86)
    "capacitive": Impedance(damping=3.0, stiffness=50.0),  # Z = b + k/s (9.87)
}
MANIPULATOR = {
    "inertial": Impedance(mass=1.0),
    "resistive": Impedance(mass=1.0, damping=10.0),
    "capacitive": Impedance(mass=1.0, damping=10.0, stiffness=100.0),
}


def test_the_classes_of_definitions_9_1_to_9_3():
    assert {k: z.kind for k, z in KINDS.items()} == {k: k for k in KINDS}
    assert KINDS["inertial"].at_zero() == 0.0
    assert KINDS["resistive"].at_zero() == 3.0
    assert math.isinf(KINDS["capacitive"].at_zero())
    with pytest.raises(ValueError, match="Impedance.stiffness"):
        Impedance(mass=1.0, stiffness=-5.0)
    with pytest.raises(ValueError, match="all zero"):
        Impedance()


@pytest.mark.parametrize(
    "env, man, mode", list(itertools.product(KINDS, MANIPULATOR, ("position", "force")))
)
def test_step_errors_9_90_and_9_93_are_the_limits(env, man, mode):
    """E_ss = lim_{s→0} Z_e/(Z_e + Z_m) (position) or Z_m/(Z_e + Z_m) (force), here evaluated
    at s = 1e-9 as an independent check of the closed form."""
    ze, zm = KINDS[env], MANIPULATOR[man]
    s = 1e-9
    num = ze(s) if mode == "position" else zm(s)
    limit = float(np.real(num / (ze(s) + zm(s))))
    assert step_error(ze, zm, mode) == pytest.approx(limit, abs=1e-6)


def test_the_duality_principle():
    """Zero steady error exactly for the printed pairings; the pairing of §9.4.3's last
    sentence (Z_pm "non-capacitive", Z_fm "non-inertial") is refuted by one counterexample each:
    a resistive environment position-controlled with a resistive Z_pm, force-controlled with a
    resistive Z_fm, both leave an error."""
    for env, ze in KINDS.items():
        for mode, allowed in duality(ze):
            for man, zm in MANIPULATOR.items():
                err = step_error(ze, zm, mode)
                if man in allowed:
                    assert err == 0.0, (env, mode, man)
                else:
                    assert err > 0.0, (env, mode, man)
    assert step_error(KINDS["resistive"], MANIPULATOR["resistive"], "position") > 0.2
    assert step_error(KINDS["resistive"], MANIPULATOR["resistive"], "force") > 0.2


def wall_and_medium():
    wall = CompliantSurface(plane((1.2, 0.0, 0.0), (1.0, 0.0, 0.0)), 5000.0, damping=20.0)
    return wall, ViscousMedium.along((0.0, 1.0, 0.0), 5.0)


Z_FORCE = Impedance(mass=1.0, damping=100.0)
Z_POSITION = Impedance(mass=1.0, damping=20.0, stiffness=100.0)


class TwoTone(Trajectory):
    """Rows (f_d, y_d) = (10 + sin(ω_f t), 0.02 sin(ω_p t)), every derivative in closed form."""

    n = 2

    def __init__(self, w_force: float, w_position: float):
        self.w = (w_force, w_position)

    def derivative(self, t, k):
        wf, wp = self.w
        f = wf**k * math.sin(wf * t + 0.5 * k * math.pi) + (10.0 if k == 0 else 0.0)
        return np.array([f, 0.02 * wp**k * math.sin(wp * t + 0.5 * k * math.pi)])


def fit(t, y, w):
    X = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    a, b, _ = np.linalg.lstsq(X, y, rcond=None)[0]
    return complex(a, b)  # y ≈ Im((a + ib) e^{iωt}) + c: the phasor a + ib


@pytest.mark.slow
@pytest.mark.parametrize("w_force, w_position", [(5.0, 2.0), (40.0, 10.0), (120.0, 4.0)])
def test_the_closed_loop_is_the_target_impedance_in_frequency(w_force, w_position):
    """Normal row: f/f_d = Z_e/(Z_e + Z_fm)(jω) with the wall's Z_e = B_e + K_e/s; tangential
    row, in a fluid along y (Z_e = b): y/y_d = Z_pm/(Z_e + Z_pm)(jω). Measured from sinusoidal
    references by a least-squares fit over the last 2 s of 4 s (continuous time, RK4 0.25 ms)."""
    from armcontrol.examples.chapter9_setup import two_link_ik

    wall, medium = wall_and_medium()
    plant = ArmInContact(TWO_LINK, (wall, medium))
    law = HybridImpedance.create(TWO_LINK, TaskFrame.create(None, rows=(0, 1)), [0, 1],
                                 [Z_FORCE, Z_POSITION])  # fmt: skip
    ref = TwoTone(w_force, w_position)
    x0 = 1.2 + 10.0 / wall.stiffness
    res = simulate(plant, law, ref, 4.0, q0=two_link_ik(x0, 0.0), output_interval=1e-3,
                   substeps=4)  # fmt: skip
    log = plant.contact_log(res)
    assert log.in_contact[:, 0].all()  # the wall (the medium is everywhere)
    w = res.t >= 2.0
    t = res.t[w]
    s = 1j * w_force
    ze = wall.damping + wall.stiffness / s
    expected = ze / (ze + Z_FORCE(s))
    measured = fit(t, log.force[w, 0], w_force) / fit(t, res.q_ref[w, 0], w_force)
    assert abs(measured) == pytest.approx(abs(expected), rel=2e-3)
    assert np.angle(measured) == pytest.approx(np.angle(expected), abs=2e-3)
    s = 1j * w_position
    expected = Z_POSITION(s) / (5.0 + Z_POSITION(s))
    measured = fit(t, log.tool[w, 1], w_position) / fit(t, res.q_ref[w, 1], w_position)
    assert abs(measured) == pytest.approx(abs(expected), rel=2e-3)
    assert np.angle(measured) == pytest.approx(np.angle(expected), abs=2e-3)


def test_target_impedances_that_break_the_law_or_the_duality_are_refused():
    task = TaskFrame.create(None, rows=(0, 1))
    with pytest.raises(ValueError, match="non-capacitive"):
        HybridImpedance.create(TWO_LINK, task, [0, 1], [Impedance(1.0, 10.0, 50.0), Z_POSITION])
    with pytest.raises(ValueError, match="mass > 0"):
        HybridImpedance.create(TWO_LINK, task, [0, 1], [Z_FORCE, Impedance(0.0, 20.0, 100.0)])
    with pytest.raises(ValueError, match="not a projection"):
        HybridImpedance.create(TWO_LINK, task, [0.3, 1], [Z_FORCE, Z_POSITION])
    with pytest.raises(ValueError, match="Impedance values"):
        HybridImpedance.create(TWO_LINK, task, [0, 1], [Z_FORCE])
