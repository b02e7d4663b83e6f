"""Stiffness control (§9.2, table 9.2.1): the steady states (9.6)/(9.7) and (9.43)/(9.44)/(9.46),
the Lyapunov function (9.38) with the corrected sign of (9.39), and the refused inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_environments import mass_on_a_line

import armcontrol.model as am
from armcontrol.control.force import StiffnessControl, TaskFrame, plane
from armcontrol.model.arms import get
from armcontrol.sim import simulate
from armcontrol.sim.environments.contact import CompliantSurface
from armcontrol.sim.plants.arm_in_contact import ArmInContact
from armcontrol.trajectory import Sinusoid

pytestmark = pytest.mark.book


@pytest.mark.slow
@pytest.mark.parametrize(
    "m, kp, kv, ke, xd, xe",
    [(1.0, 10.0, 10.0, 1000.0, 0.2, 0.0), (2.0, 50.0, 20.0, 400.0, 0.61, 0.5)],
)
def test_one_dof_steady_state_is_9_6_and_9_7(m, kp, kv, ke, xd, xe):
    """m ẍ = τ − f (9.2), τ = −k_v ẋ + k_p(x_d − x) (9.3): x_ss, f_ss of (9.6), (9.7)."""
    robot = mass_on_a_line(m)
    env = CompliantSurface(plane((xe, 0.0, 0.0), (1.0, 0.0, 0.0)), ke)
    plant = ArmInContact(robot, (env,))
    law = StiffnessControl.create(robot, TaskFrame.create([(1.0, 0.0, 0.0)], rows=(0,)), kp, kv)
    res = simulate(plant, law, Sinusoid.create([xd], 0.0, 1.0), 6.0, q0=[xe],
                   output_interval=1e-3, substeps=2)  # fmt: skip
    f = plant.contact_log(res).force[:, 0]
    x_ss = (kp * xd + ke * xe) / (kp + ke)  # (9.6)
    f_ss = kp * ke / (kp + ke) * (xd - xe)  # (9.7)
    assert res.q[-1, 0] == pytest.approx(x_ss, abs=1e-9)
    assert f[-1] == pytest.approx(f_ss, rel=1e-7)
    # (9.8) is the k_e ≫ k_p approximation: off by the factor k_e/(k_p + k_e)
    assert kp * (xd - xe) * ke / (kp + ke) == pytest.approx(f_ss)
    assert law.steady_state([xd], [xe], [ke])[0][0] == pytest.approx(x_ss)


@pytest.mark.slow
def test_n_link_steady_state_is_9_43_9_44_and_free_directions_reach_9_46():
    """The two-link arm against a wall x = 1.2 (K_e = 2000 N/m along x, free along y)."""
    arm = get("two_link")
    ke, kp, kv = 2000.0, np.array([300.0, 150.0]), np.array([40.0, 25.0])
    wall = CompliantSurface(plane((1.2, 0.0, 0.0), (1.0, 0.0, 0.0)), ke)
    plant = ArmInContact(arm, (wall,))
    law = StiffnessControl.create(arm, TaskFrame.create(None, rows=(0, 1)), kp, kv)
    xd = np.array([1.25, 0.3])
    from armcontrol.examples.chapter9_setup import two_link_ik

    res = simulate(plant, law, Sinusoid.create(xd, 0.0, 1.0), 6.0, q0=two_link_ik(1.19, 0.0),
                   output_interval=1e-3, substeps=2)  # fmt: skip
    log = plant.contact_log(res)
    x_ss, f_ss = law.steady_state(xd, [1.2, 0.0], [ke, 0.0])
    assert x_ss[0] == pytest.approx((kp[0] * xd[0] + ke * 1.2) / (kp[0] + ke))  # (9.43)
    assert log.tool[-1, 0] == pytest.approx(x_ss[0], abs=1e-9)
    assert log.tool[-1, 1] == pytest.approx(xd[1], abs=1e-9)  # (9.46): x_iss = x_di
    assert log.force[-1, 0] == pytest.approx(f_ss[0], rel=1e-6)  # (9.44)
    assert log.force[-1, 1] == pytest.approx(0.0, abs=1e-12)


def test_the_lyapunov_function_9_38_never_increases_with_the_corrected_sign():
    """V = ½q̇ᵀMq̇ + ½x̃ᵀK_p x̃ + ½(x − x_e)ᵀK_e(x − x_e) (9.38): V̇ = −q̇ᵀJᵀK_vJq̇ ≤ 0 (9.41).

    With the printed (9.39) sign, ẋᵀK_e(x_e − x), the spring's energy would enter with the wrong
    sign: the function ½q̇ᵀMq̇ + ½x̃ᵀK_p x̃ − ½(x − x_e)ᵀK_e(x − x_e) rises along the same run.
    """
    arm = get("two_link")
    ke, kp, kv = 2000.0, 200.0, 30.0
    wall = CompliantSurface(plane((1.2, 0.0, 0.0), (1.0, 0.0, 0.0)), ke)
    plant = ArmInContact(arm, (wall,))
    law = StiffnessControl.create(arm, TaskFrame.create(None, rows=(0, 1)), kp, kv)
    from armcontrol.examples.chapter9_setup import two_link_ik

    xd = np.array([1.23, 0.2])
    res = simulate(plant, law, Sinusoid.create(xd, 0.0, 1.0), 1.5, q0=two_link_ik(1.2005, 0.0),
                   output_interval=1e-3, substeps=4)  # fmt: skip
    log = plant.contact_log(res)
    # it starts and ends pressed, and bounces off in between: the unilateral spring's energy
    # ½K_e max(0, δ)² is still a potential
    assert log.in_contact[0, 0] and log.in_contact[-1, 0] and not log.in_contact.all()
    V, W = [], []
    for q, qd, p in zip(res.q, res.qd, log.tool, strict=True):
        kin = 0.5 * qd @ am.inertia(arm, q) @ qd
        e = xd - p[:2]
        spring = 0.5 * ke * max(0.0, p[0] - 1.2) ** 2
        V.append(kin + 0.5 * kp * e @ e + spring)
        W.append(kin + 0.5 * kp * e @ e - spring)
    V, W = np.array(V), np.array(W)
    assert np.max(np.diff(V)) <= 1e-9 * V[0]
    assert V[-1] < 0.1 * V[0]
    assert np.max(np.diff(W)) > 1e-6 * abs(W[0])  # the printed sign is no Lyapunov function


def test_bad_inputs_are_refused_naming_the_field():
    arm = get("two_link")
    task = TaskFrame.create(None, rows=(0, 1))
    with pytest.raises(ValueError, match="gain kp"):
        StiffnessControl.create(arm, task, -10.0, 10.0)
    with pytest.raises(ValueError, match="gain kv"):
        StiffnessControl.create(arm, task, 10.0, [10.0, 0.0])
    with pytest.raises(ValueError, match="square"):
        StiffnessControl.create(arm, TaskFrame.create(None, rows=(0, 1, 2)), 10.0, 10.0)
    with pytest.raises(ValueError, match="TaskFrame.axes"):
        TaskFrame.create([(1.0, 0.0, 0.0), (1.0, 1.0, 0.0)])
    with pytest.raises(ValueError, match="TaskFrame.orientation"):
        TaskFrame.create(None, rows=(0, 1, 5))


def test_the_task_frame_of_ex_9_2_1():
    """h(q) = (1/√2)(q₁ − q₂, q₁ + q₂) (9.20), J (9.21) for the Cartesian arm."""
    arm = get("cartesian_pp")
    task = TaskFrame.create([(-1.0, 1.0, 0.0), (1.0, 1.0, 0.0)], rows=(0, 1))
    q = np.array([0.3, -1.1])
    s = task.state(arm, q, [0.2, 0.5], [3.0, 1.0, 0.0])
    r = 1 / math.sqrt(2)
    np.testing.assert_allclose(s["x"], r * np.array([q[0] - q[1], q[0] + q[1]]), atol=1e-15)
    np.testing.assert_allclose(s["J"], r * np.array([[1, -1], [1, 1]]), atol=1e-15)
    # task components of the world force (3, 1, 0) on the axes (−1, 1)/√2, (1, 1)/√2
    np.testing.assert_allclose(s["f_task"], [r * (-3 + 1), r * (3 + 1)], atol=1e-15)
