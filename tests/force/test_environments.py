"""Surfaces, environments, the contact plant and the force sensor (ch. 9's plant side).

The contact plant's q̈ is checked against the model's own forward dynamics with τ − J_pᵀf
(an independent computation through armcontrol.model), its force against the contact law
written out here, and the physics of starting in penetration and leaving a surface against
the energy of an undamped spring.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import armcontrol.model as am
from armcontrol.control.force import ellipse, plane, sphere
from armcontrol.model import Link, Robot
from armcontrol.model.arms import get
from armcontrol.sim import simulate
from armcontrol.sim.environments.contact import (
    CompliantSurface,
    ImplicitSurface,
    ViscousMedium,
    environment_force,
    pack_environments,
)
from armcontrol.sim.force_sensor import ForceSensor
from armcontrol.sim.plants.arm_in_contact import ArmInContact
from armcontrol.trajectory import Sinusoid

from catalogue.chapter9 import WALL

TWO_LINK = get("two_link")


def mass_on_a_line(m: float = 2.0) -> Robot:
    """Fig. 9.2.1: a mass m on a horizontal line (one prismatic joint along world x, no
    gravity along it)."""
    link = Link(joint="P", theta=0.0, alpha=-math.pi / 2, mass=m)
    base = np.array([[0.0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]])  # z → x
    return Robot(links=(link,), gravity=np.array([0.0, -9.8, 0.0]), base=base, name="mass")


def test_a_plane_is_its_signed_distance_and_a_zero_normal_is_refused():
    s = plane((1.0, 0.0, 0.0), (2.0, 0.0, 0.0))
    assert s.value([1.3, 5.0, -2.0]) == pytest.approx(0.3)
    assert s.normal([0, 0, 0]) == pytest.approx([1, 0, 0])
    with pytest.raises(ValueError, match="plane.normal"):
        plane((0, 0, 0), (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="plane.normal"):
        plane((0, 0, 0), (np.nan, 1.0, 0.0))


def test_ellipse_and_sphere_sides():
    e = ellipse((0.0, 0.0), (1.0, 2.0))  # ex. 9.2-2: x = q₂, y = q₁
    assert e.value([0.0, 0.0, 0.0]) == pytest.approx(-1.0)  # free inside
    assert e.value([0.0, 2.0, 0.0]) == pytest.approx(0.0)
    assert e.value([1.1, 0.0, 0.0]) > 0
    inside = ellipse((0.0, 0.0), (1.0, 2.0), environment="inside")
    assert inside.value([0.0, 0.0, 0.0]) == pytest.approx(1.0)
    b = sphere((0, 0, 1), 0.5)
    assert b.value([0, 0, 1]) == pytest.approx(0.25) and b.value([0, 0, 2]) < 0
    with pytest.raises(ValueError, match="ellipse.semi_axes"):
        ellipse((0, 0), (1.0, -1.0))


def test_negative_or_zero_stiffness_and_other_bad_fields_are_refused():
    s = plane((0, 0, 0), (1, 0, 0))
    with pytest.raises(ValueError, match="CompliantSurface.stiffness"):
        CompliantSurface(s, -1000.0)
    with pytest.raises(ValueError, match="CompliantSurface.stiffness"):
        CompliantSurface(s, 0.0)
    with pytest.raises(ValueError, match="CompliantSurface.damping"):
        CompliantSurface(s, 1000.0, damping=-1.0)
    with pytest.raises(ValueError, match="CompliantSurface.friction"):
        CompliantSurface(s, 1000.0, friction=-0.1)
    with pytest.raises(ValueError, match="ImplicitSurface.stiffness"):
        ImplicitSurface(lambda p: p[0], lambda p: (1, 0, 0), -5.0)
    with pytest.raises(ValueError, match="ViscousMedium.damping"):
        ViscousMedium(-1.0)
    with pytest.raises(ValueError, match="ForceSensor.noise"):
        ForceSensor(noise=0.1)  # noise needs a bandwidth
    with pytest.raises(ValueError, match="ForceSensor.bandwidth"):
        ForceSensor(bandwidth=-5.0)


def contact_law(k, b, mu, vs, n, delta, p_dot):
    """The law of CompliantSurface written out: λ = max(0, kδ + bδ̇) in contact."""
    n = np.asarray(n, float)
    if delta <= 0:
        return np.zeros(3)
    dn = n @ p_dot
    lam = max(0.0, k * delta + b * dn)
    vt = p_dot - dn * n
    s = np.linalg.norm(vt)
    fric = mu * lam * math.tanh(s / vs) * vt / s if s > 0 else 0.0
    return lam * n + fric


@pytest.mark.parametrize(
    "p, pd",
    [
        ((1.203, 0.1, 0.0), (0.05, 0.3, 0.0)),  # in contact, pushing in, sliding
        ((1.203, 0.1, 0.0), (-0.9, 0.3, 0.0)),  # in contact but leaving fast: no adhesion
        ((1.19, 0.1, 0.0), (0.05, 0.3, 0.0)),  # out of contact
        ((1.2001, 0.0, 0.0), (0.0, 0.0, 0.0)),  # at rest inside
    ],
)
def test_the_compiled_contact_law(p, pd):
    f = np.zeros(3)
    environment_force(pack_environments([WALL]), np.array(p), np.array(pd), f)
    expected = contact_law(WALL.stiffness, WALL.damping, WALL.friction, WALL.slip_speed,
                           (1, 0, 0), p[0] - 1.2, np.array(pd))  # fmt: skip
    np.testing.assert_allclose(f, expected, rtol=1e-12, atol=1e-12)
    assert f[0] >= 0.0  # the surface only pushes


def test_a_viscous_medium_is_resistive():
    m = ViscousMedium.along((0, 1, 0), 3.0)
    np.testing.assert_allclose(m.force([0, 0, 0], [1.0, 2.0, 0.5]), [0.0, 6.0, 0.0])


@pytest.mark.parametrize("robot_name", ["two_link", "puma560"])
def test_the_plant_is_forward_dynamics_with_the_contact_torque(robot_name):
    robot = get(robot_name) if robot_name == "two_link" else get("puma560", friction=False)
    rng = np.random.default_rng(5)
    q = rng.uniform(-1, 1, robot.n)
    p = am.fkine(robot, q)[:3, 3]
    # a plane 3 mm behind the tool, tilted, with damping and friction, plus a medium
    normal = np.array([0.6, -0.8, 0.0]) if robot.n == 2 else np.array([0.3, -0.5, 0.8])
    surf = CompliantSurface(plane(p - 0.003 * normal / np.linalg.norm(normal), normal), 4000.0,
                            damping=15.0, friction=0.3)  # fmt: skip
    plant = ArmInContact(robot, (surf, ViscousMedium(0.7)))
    qd = rng.uniform(-1, 1, robot.n)
    tau = rng.uniform(-10, 10, robot.n)
    x = plant.initial_state(q, qd)
    qdd = plant.derivative(0.0, x, tau)[robot.n : 2 * robot.n]
    Jp = am.jacobian(robot, q)[:3]
    f = surf.force(p, Jp @ qd) + 0.7 * (Jp @ qd)
    assert f @ (normal / np.linalg.norm(normal)) > 0  # in contact
    np.testing.assert_allclose(plant.contact_force(x), f, rtol=1e-12, atol=1e-12)
    expected = am.forward_dynamics(robot, q, qd, tau - Jp.T @ f)
    np.testing.assert_allclose(qdd, expected, rtol=1e-10, atol=1e-10)
    assert plant.measure(x).force == pytest.approx(f, abs=1e-12)


@pytest.mark.slow
def test_a_python_surface_gives_the_compiled_surfaces_plant():
    wall = WALL
    n = wall.surface.b
    c = wall.surface.c
    implicit = ImplicitSurface(lambda p: float(n @ p + c), lambda p: n, wall.stiffness,
                               wall.damping, wall.friction, wall.slip_speed)  # fmt: skip
    a, b = ArmInContact(TWO_LINK, (wall,)), ArmInContact(TWO_LINK, (implicit,))
    assert a.compiled and not b.compiled
    q0 = (-0.9304165732, 1.8608331464)
    rng = np.random.default_rng(1)
    for _ in range(5):
        x = a.initial_state(np.array(q0) + rng.uniform(-0.01, 0.01, 2), rng.uniform(-1, 1, 2))
        u = rng.uniform(-5, 5, 2)
        np.testing.assert_allclose(b.derivative(0.0, x, u), a.derivative(0.0, x, u),
                                   rtol=1e-12, atol=1e-12)  # fmt: skip
    from armcontrol.control.force import HybridPositionForce, TaskFrame

    law = HybridPositionForce.create(TWO_LINK, TaskFrame.create(None, rows=(0, 1)), [0, 1], 100,
                                     20, 400, 40, [5000.0, 0])  # fmt: skip
    ref = Sinusoid.create([10.0, 0.0], [0.0, 0.2], 1.0)
    ra = simulate(a, law, ref, 0.3, q0=q0, period=1e-3)
    rb = simulate(b, law, ref, 0.3, q0=q0, period=1e-3)
    assert (ra.info["loop"], rb.info["loop"]) == ("compiled", "python")
    np.testing.assert_allclose(rb.state, ra.state, rtol=0, atol=1e-11)


def test_starting_in_penetration_the_spring_pushes_out_and_the_mass_leaves():
    """An undamped spring returns the energy: a mass m started δ₀ inside leaves the surface
    at speed δ₀√(k/m) after half a period π√(m/k), then flies free (f = 0)."""
    m, k, d0 = 2.0, 800.0, 0.01
    robot = mass_on_a_line(m)
    wall = CompliantSurface(plane((0.0, 0.0, 0.0), (1.0, 0.0, 0.0)), k)
    plant = ArmInContact(robot, (wall,))
    zero = Sinusoid.create([0.0], 0.0, 1.0)
    from armcontrol.examples.chapter9_setup import constant_torque

    ctrl = constant_torque([0.0])  # no control: τ = 0
    res = simulate(plant, ctrl, zero, 0.3, q0=[d0], output_interval=1e-4, substeps=4)
    log = plant.contact_log(res)
    assert log.force[0, 0] == pytest.approx(k * d0)  # f(0) = K_e δ₀
    t_out = math.pi / 2 * math.sqrt(m / k)  # δ reaches 0 after a quarter period
    left = res.t[np.argmax(~log.in_contact[:, 0])]
    assert left == pytest.approx(t_out, abs=2e-4)
    assert res.qd[-1, 0] == pytest.approx(-d0 * math.sqrt(k / m), rel=1e-6)
    assert np.all(log.force[res.t > t_out + 1e-3] == 0.0)


@pytest.mark.slow
def test_the_sensor_bias_saturation_bandwidth_and_noise():
    """A static press (τ = G + J_pᵀf with the arm on the wall) read through the sensor models."""
    from armcontrol.examples.chapter9_setup import constant_torque, two_link_ik

    f_push = np.array([8.0, 0.0, 0.0])
    wall = CompliantSurface(plane((1.2, 0, 0), (1, 0, 0)), 5000.0, damping=50.0)
    q_eq = two_link_ik(1.2 + 8.0 / 5000.0, 0.0)
    tau = am.gravity(TWO_LINK, q_eq) + am.jacobian(TWO_LINK, q_eq)[:3].T @ f_push
    ref = Sinusoid.create([0.0, 0.0], 0.0, 1.0)
    # bias and saturation on an ideal sensor
    ideal = ArmInContact(TWO_LINK, (wall,), sensor=ForceSensor(bias=(0.5, -0.2, 0.0),
                                                             saturation=6.0))  # fmt: skip
    assert ideal.measure(ideal.initial_state(q_eq)).force == pytest.approx([6.0, -0.2, 0.0])
    # bandwidth: the filter state started at 0 rises as 1 − exp(−ω_c t)
    fc = 20.0
    slow = ArmInContact(TWO_LINK, (wall,), sensor=ForceSensor(bandwidth=fc))
    x0 = slow.initial_state(q_eq)
    x0[4:] = 0.0
    res = simulate(slow, constant_torque(tau), ref, 0.2, x0=x0, output_interval=1e-3,
                   substeps=4)  # fmt: skip
    reading = slow.contact_log(res).reading[:, 0]
    w = 2 * math.pi * fc
    np.testing.assert_allclose(reading, 8.0 * (1 - np.exp(-w * res.t)), atol=2e-6)
    # noise: the reading's deviation at the samples is the setting (and its mean the force)
    noisy = ArmInContact(
        TWO_LINK, (wall,), sensor=ForceSensor(bandwidth=100.0, noise=0.2, noise_rate=1000.0, seed=3)
    )
    res = simulate(noisy, constant_torque(tau), ref, 4.0, q0=q_eq, period=1e-3)
    r = noisy.contact_log(res).reading[:, 0]
    assert np.std(r) == pytest.approx(0.2, rel=0.1)
    assert np.mean(r) == pytest.approx(8.0, abs=0.02)
    # the measurement the law sees is the reading
    assert noisy.measure(res.state[-1]).force[0] == pytest.approx(r[-1])
