"""The MuJoCo scene built from a Robot and its surfaces: the same dynamics as armcontrol's,
MuJoCo's soft contact made to the environment's K_e, B_e, and the laws run against it."""

from __future__ import annotations

import numpy as np
import pytest

import armcontrol.model as am
from armcontrol.control.force import HybridPositionForce, TaskFrame, ellipse, plane, sphere
from armcontrol.model.arms import get
from armcontrol.sim.environments.contact import CompliantSurface, ViscousMedium
from armcontrol.sim.environments.mujoco_scene import contact_force, mujoco_scene, simulate_mujoco
from armcontrol.trajectory import Sinusoid

mujoco = pytest.importorskip("mujoco")
pytestmark = pytest.mark.oracle


@pytest.mark.parametrize("name", ["cartesian_pp", "two_link", "puma560", "stanford"])
def test_the_scene_has_armcontrols_dynamics_and_tool_point(name):
    robot = get(name) if name != "puma560" else get("puma560", friction=False)
    scene = mujoco_scene(robot, ())
    m, d = scene.model, scene.data
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd, qdd = (rng.uniform(-1, 1, robot.n) for _ in range(3))
        d.qpos[:], d.qvel[:], d.qacc[:] = q, qd, qdd
        mujoco.mj_inverse(m, d)
        tau = am.inverse_dynamics(robot, q, qd, qdd)
        # boundmass/boundinertia 1e-9 for the massless or point-mass bodies
        assert np.abs(d.qfrc_inverse - tau).max() <= 1e-8 * max(1.0, np.abs(tau).max())
        mujoco.mj_forward(m, d)
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool")
        np.testing.assert_allclose(d.site_xpos[site], am.fkine(robot, q)[:3, 3], atol=1e-12)


@pytest.mark.parametrize("friction", [0.0, 0.3])
def test_the_soft_contact_is_made_to_the_environments_stiffness_and_damping(friction):
    """K_s = K·d/R and B_s = B/R of the solver's row (efc_KBIP, efc_R) are K_e and B_e."""
    arm = get("two_link")
    wall = CompliantSurface(plane((1.2, 0, 0), (1, 0, 0)), 5000.0, damping=20.0,
                            friction=friction)  # fmt: skip
    for d_imp in (0.01, 0.5, 0.9):
        scene = mujoco_scene(arm, (wall,), impedance=d_imp)
        m, d = scene.model, scene.data
        from armcontrol.examples.chapter9_setup import two_link_ik

        d.qpos[:] = two_link_ik(1.2 + 0.002, 0.0)
        mujoco.mj_forward(m, d)
        K, B, imp = d.efc_KBIP[0, :3]
        R = d.efc_R[0]
        assert K * imp / R == pytest.approx(5000.0, rel=1e-9)
        assert B / R == pytest.approx(20.0, rel=1e-9)
        assert 1.0 / R == pytest.approx(scene.contact_mass, rel=1e-9)
        f, pen = contact_force(scene)
        assert pen[0] == pytest.approx(0.002, abs=1e-9)
        assert f[0] > 0  # the force on the wall points into it


@pytest.mark.slow
def test_a_static_press_reaches_the_springs_penetration_in_mujoco():
    """τ = G + J_pᵀ(8, 0, 0) at the spring's equilibrium δ = 8 N/K_e: MuJoCo's soft contact
    holds it there (the y direction is neutral: a wrong stiffness would set the tool moving)."""
    from armcontrol.examples.chapter9_setup import constant_torque, two_link_ik

    arm = get("two_link")
    wall = CompliantSurface(plane((1.2, 0, 0), (1, 0, 0)), 5000.0, damping=50.0)
    q0 = two_link_ik(1.2 + 8.0 / 5000.0, 0.0)
    tau = am.gravity(arm, q0) + am.jacobian(arm, q0)[:3].T @ np.array([8.0, 0.0, 0.0])
    run = simulate_mujoco(arm, (wall,), constant_torque(tau), Sinusoid.create([0, 0], 0.0, 1.0),
                          2.0, q0=q0)  # fmt: skip
    # sample 0 is read before any torque was applied: MuJoCo's soft force depends on the load
    # (its contact mass m_c δ̈ under gravity alone), so it is not yet 8 N
    assert abs(run.contact.force[0, 0] - 8.0) > 1e-2
    assert np.abs(run.contact.force[1:, 0] - 8.0).max() < 1e-6
    assert np.abs(run.contact.penetration[:, 0] - 8.0 / 5000.0).max() < 1e-6
    assert np.abs(run.result.q - q0).max() < 1e-5


def test_surfaces_without_a_convex_solid_are_refused():
    arm = get("two_link")
    with pytest.raises(ValueError, match="ViscousMedium"):
        mujoco_scene(arm, (ViscousMedium(1.0),))
    hole = CompliantSurface(ellipse((0, 0), (1, 2)), 1000.0)  # the arm inside: concave
    with pytest.raises(ValueError, match="concave"):
        mujoco_scene(arm, (hole,))
    ball = CompliantSurface(sphere((2.0, 0, 0), 0.5), 1000.0)
    assert "sphere" in mujoco_scene(arm, (ball,)).xml


@pytest.mark.slow
def test_hybrid_control_against_mujoco_tracks_force_and_position():
    """The same law object on the other engine (through its Python method)."""
    from armcontrol.examples.chapter9_setup import two_link_ik

    arm = get("two_link")
    wall = CompliantSurface(plane((1.2, 0, 0), (1, 0, 0)), 5000.0, damping=20.0)
    law = HybridPositionForce.create(arm, TaskFrame.create(None, rows=(0, 1)), [0, 1], 100.0,
                                     20.0, 400.0, 40.0, [5000.0, 0.0])  # fmt: skip
    run = simulate_mujoco(arm, (wall,), law, Sinusoid.create([10.0, 0.0], [0.0, 0.2], 2.0), 2.0,
                          q0=two_link_ik(1.199, 0.0))  # fmt: skip
    late = run.result.t >= 1.0
    assert np.abs(run.contact.force[late, 0] - 10.0).max() < 0.05
    y_d = 0.2 * np.sin(np.pi * run.result.t)
    assert np.abs(run.contact.tool[late, 1] - y_d[late]).max() < 1e-4
    assert run.result.info["loop"] == "mujoco"
