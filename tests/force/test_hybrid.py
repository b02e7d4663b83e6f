"""Hybrid position/force control (§9.3, table 9.3.1): the §9.3.1 scalar laws (9.56), (9.63),
the exact error dynamics (9.76), (9.83), any arm (the PUMA 560 with orientation rows), and the
refused selection matrices and gains."""

from __future__ import annotations

import math

import numpy as np
import pytest

from armcontrol.control.base import Measurement
from armcontrol.control.force import HybridPositionForce, TaskFrame, plane
from armcontrol.model import fkine
from armcontrol.model.arms import get
from armcontrol.model.arms.cartesian_pp import cartesian_pp
from armcontrol.sim import simulate
from armcontrol.sim.environments.contact import CompliantSurface
from armcontrol.sim.plants.arm_in_contact import ArmInContact
from armcontrol.trajectory import Reference, Sinusoid

pytestmark = pytest.mark.book

TWO_LINK = get("two_link")
WALL_TASK = TaskFrame.create(None, rows=(0, 1))


def hybrid(model=TWO_LINK, task=WALL_TASK, selection=(0, 1), **kw):
    g = dict(kp_position=100.0, kv_position=20.0, kp_force=400.0, kv_force=40.0,
             environment_stiffness=[5000.0, 0.0])  # fmt: skip
    g.update(kw)
    return HybridPositionForce.create(model, task, selection, **g)


def test_the_cartesian_arm_laws_are_9_56_and_9_63():
    """x = q (9.51), J = I: τ₁ = m₁g + (m₁/k_e)(f̈_d + k_Nv ė_f + k_Np e_f) + f₁ (9.63),
    ė_f = ḟ_d − k_e q̇₁ (9.66); τ₂ = m₂(q̈_d2 + k_Tv ė + k_Tp e) + f₂ (9.56)."""
    m1, m2, g, ke = 1.5, 0.7, 9.8, 3000.0
    ktp, ktv, knp, knv = 64.0, 16.0, 900.0, 60.0
    arm = cartesian_pp(m1=m1, m2=m2, g=g)
    # task rows: 0 along q₁ (world y, the normal), 1 along q₂ (world x): x = q
    task = TaskFrame.create([(0.0, 1.0, 0.0), (1.0, 0.0, 0.0)], rows=(0, 1))
    law = HybridPositionForce.create(arm, task, [0, 1], ktp, ktv, knp, knv, [ke, 0.0])
    rng = np.random.default_rng(0)
    for _ in range(10):
        q, qd = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        f1, f2 = rng.uniform(0, 20), rng.uniform(-3, 3)
        r = rng.uniform(-2, 2, (3, 2))  # (f_d, q_d2), their rates and accelerations
        meas = Measurement(q=q, qd=qd, force=np.array([f2, f1, 0.0]))
        tau = law.torque(0.0, meas, Reference(q=r[0], qd=r[1], qdd=r[2]), np.zeros(0))
        ef, efd = r[0, 0] - f1, r[1, 0] - ke * qd[0]
        tau1 = m1 * g + m1 / ke * (r[2, 0] + knv * efd + knp * ef) + f1
        e, ed = r[0, 1] - q[1], r[1, 1] - qd[1]
        tau2 = m2 * (r[2, 1] + ktv * ed + ktp * e) + f2
        np.testing.assert_allclose(tau, [tau1, tau2], rtol=1e-12, atol=1e-12)


def test_the_errors_obey_9_76_and_9_83_exactly_in_continuous_time():
    """The two-link arm pressing a frictionless, undamped wall (f = k_e(x − x_e): the model
    ḟ = k_e ẋ of (9.66) is exact): from rest with f(0) = 5 N and y(0) 5 cm from y_d, the
    critically damped errors are e(t) = e(0)(1 + ωt)e^{−ωt} (ω = 20 for the force, 10 for y)."""
    from armcontrol.examples.chapter9_setup import two_link_ik

    ke = 5000.0
    wall = CompliantSurface(plane((1.2, 0.0, 0.0), (1.0, 0.0, 0.0)), ke)
    plant = ArmInContact(TWO_LINK, (wall,))
    q0 = two_link_ik(1.2 + 5.0 / ke, 0.0)
    res = simulate(plant, hybrid(), Sinusoid.create([10.0, 0.05], 0.0, 1.0), 1.0, q0=q0,
                   output_interval=1e-3, substeps=4)  # fmt: skip
    log = plant.contact_log(res)
    t = res.t
    ef = 10.0 - log.force[:, 0]
    ey = 0.05 - log.tool[:, 1]
    np.testing.assert_allclose(ef, 5.0 * (1 + 20 * t) * np.exp(-20 * t), atol=1e-7)
    np.testing.assert_allclose(ey, 0.05 * (1 + 10 * t) * np.exp(-10 * t), atol=1e-9)


def test_any_arm_the_puma_presses_a_table_holding_its_orientation():
    """Six task rows: x, y position, z force (down, into a table 2 mm below the tool), and the
    three orientation rows held at the start orientation."""
    robot = get("puma560", friction=False)
    q0 = np.array([0.0, -0.6, 0.4, 0.0, 0.6, 0.0])
    T0 = fkine(robot, q0)
    p0 = T0[:3, 3]
    table = CompliantSurface(plane((0.0, 0.0, p0[2] - 0.002), (0.0, 0.0, -1.0)), 5000.0,
                             damping=20.0)  # fmt: skip
    task = TaskFrame.create([(1, 0, 0), (0, -1, 0), (0, 0, -1)], rows=(0, 1, 2, 3, 4, 5),
                            orientation=T0[:3, :3])  # fmt: skip
    law = HybridPositionForce.create(robot, task, [1, 1, 0, 1, 1, 1], 100.0, 20.0, 400.0, 40.0,
                                     [0, 0, 5000.0, 0, 0, 0])  # fmt: skip
    ref = Sinusoid.create([p0[0], -p0[1], 20.0, 0.0, 0.0, 0.0],
                          [0.02, 0.0, 0.0, 0.0, 0.0, 0.0], 1.0)  # fmt: skip
    plant = ArmInContact(robot, (table,))
    res = simulate(plant, law, ref, 1.0, q0=q0, output_interval=1e-3, substeps=2)
    log = plant.contact_log(res)
    late = res.t >= 0.5
    assert np.abs(-log.force[late, 2] - 20.0).max() < 0.05  # 20 N down on the table
    xd = p0[0] + 0.02 * np.sin(2 * math.pi * res.t)
    later = res.t >= 0.8  # the start's velocity error (ẋ_d(0) = 0.13 m/s) decays as te^{−10t}
    assert np.abs(log.tool[later, 0] - xd[later]).max() < 1e-4
    assert np.abs(log.tool[later, 1] - p0[1]).max() < 1e-4
    R_end = fkine(robot, res.q[-1])[:3, :3]
    assert np.abs(R_end - T0[:3, :3]).max() < 1e-4


def test_bad_selection_matrices_and_gains_are_refused():
    with pytest.raises(ValueError, match="not a projection"):
        hybrid(selection=[0.5, 1.0])
    with pytest.raises(ValueError, match="not a projection"):
        hybrid(selection=[[1.0, 1.0], [0.0, 0.0]])
    c, s = math.cos(0.3), math.sin(0.3)
    rotated = np.outer([c, s], [c, s])  # a projection, but not on the task axes
    with pytest.raises(ValueError, match="diagonal"):
        hybrid(selection=rotated)
    with pytest.raises(ValueError, match="gain kp_force"):
        hybrid(kp_force=-1.0)
    with pytest.raises(ValueError, match="couples"):
        hybrid(kp_position=[[100.0, 10.0], [10.0, 100.0]])
    with pytest.raises(ValueError, match="environment_stiffness"):
        hybrid(environment_stiffness=[0.0, 0.0])
    with pytest.raises(ValueError, match="environment_stiffness"):
        hybrid(environment_stiffness=[-5.0, 0.0])
    task6 = TaskFrame.create(None, rows=(0, 1, 2, 3, 4, 5), orientation=np.eye(3))
    with pytest.raises(ValueError, match="orientation rows"):
        HybridPositionForce.create(get("puma560"), task6, [1, 1, 1, 0, 1, 1], 1, 1, 1, 1, 1000.0)
