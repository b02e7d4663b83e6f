"""The same arm and surfaces in MuJoCo, and a controller run against MuJoCo's contact.

An independent physics engine for the chapter-9 laws: :func:`mujoco_scene` writes an MJCF
scene from a :class:`~armcontrol.model.Robot` (any convention: body i is joint frame i at
q_i = 0, placed by the chain's fixed transform X_i, with a hinge or slide along its z; its
inertial from the chain's φ_i, armature, viscous friction as joint damping) plus the
environments (a plane → a MuJoCo plane, a solid sphere or elliptic cylinder → a sphere or
ellipsoid geom), with a small sphere at the tool point as the only colliding geom of the arm.
:func:`simulate_mujoco` runs any :class:`~armcontrol.control.base.Controller` (through its
Python methods, i.e. the same law kernel) digitally against it, MuJoCo integrating with its own
RK4 and the contact force taken from MuJoCo's constraint solver (:func:`mujoco.mj_contactForce`).
(The arm's bodies are :func:`armcontrol.model.mjcf.bodies`, from the compiled chain: every
convention, prismatic joints.)

MuJoCo's contact is *soft*, not a spring. For an active contact row its solver returns
f = (a_ref − a₁)/R with a_ref = −B v − K·d·r (r the signed distance, negative in penetration,
d the impedance of ``solimp``, K = −solref₀/d², B = −solref₁/d for a direct ``solref``) and
R = (1 − d)/d · diagA (diagA: the body's inverse weight at q = 0). In terms of the penetration
δ = −r that is

    f = K_s δ + B_s δ̇ + m_c δ̈,   K_s = K d/R,  B_s = B/R,  m_c = 1/R = d/((1 − d) diagA).

:func:`contact_parameters` chooses ``solref`` so that K_s = K_e and B_s = B_e of the
environment, so steady forces and penetrations agree with :class:`CompliantSurface`; what
remains is the *contact mass* m_c added to the arm's inertia along the normal while in contact
(d/(1 − d) of the body's mean inverse weight: 1 % of it for d = 0.01, 9× for MuJoCo's usual
d ≈ 0.9), friction in a soft cone (regularised by R, so a "stuck" contact creeps), contact
detection with a finite tool sphere (the surfaces are offset by its radius: exact for planes
and spheres, first order for the ellipse), and the clamp f ≥ 0 acting on the whole soft force.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...model.mjcf import COMPILER, bodies
from ...model.robot import Robot
from .contact import ImplicitSurface, ViscousMedium


def _fmt(v) -> str:
    return " ".join(f"{x:.17g}" for x in np.ravel(v))


def _environment_geom(env, j: int, radius: float) -> str:
    """The MJCF geom of one environment (its surface offset by the tool radius)."""
    if isinstance(env, ViscousMedium) or isinstance(env, ImplicitSurface):
        raise ValueError(
            f"mujoco_scene: {type(env).__name__} has no MuJoCo geom (MuJoCo's contact needs a "
            "solid: a plane, a solid sphere or a solid elliptic cylinder)"
        )
    s = env.surface
    name = f'name="env{j}" contype="1" conaffinity="1" class="contact"'
    if s.is_plane:
        n = s.b / np.linalg.norm(s.b)  # into the environment, φ = n·p + c
        p0 = -s.c * n
        pos = p0 + radius * n
        return f'<geom {name} type="plane" size="0 0 1" pos="{_fmt(pos)}" zaxis="{_fmt(-n)}"/>'
    Q = s.Q
    D = -np.diag(Q)
    if np.allclose(Q, np.diag(np.diag(Q))) and np.all(D[:2] > 0) and D[2] >= 0:
        # a solid ball or elliptic cylinder: φ = −Σ D_a (p_a − c_a)² + κ > 0 inside
        safe = np.where(D > 0, D, 1.0)
        center = np.where(D > 0, s.b / (2.0 * safe), 0.0)
        kappa = s.c + float(center @ (D * center))
        if not kappa > 0:
            raise ValueError("mujoco_scene: the quadric has no interior")
        semi = np.where(D > 0, np.sqrt(kappa / safe), 1e3)  # along z: a long cylinder
        semi = np.maximum(semi - radius, 1e-6)
        if np.allclose(semi, semi[0]):
            return f'<geom {name} type="sphere" size="{semi[0]:.17g}" pos="{_fmt(center)}"/>'
        return f'<geom {name} type="ellipsoid" size="{_fmt(semi)}" pos="{_fmt(center)}"/>'
    raise ValueError(
        "mujoco_scene: only planes and solid spheres/ellipses (environment inside) have MuJoCo "
        "geoms; a surface with free space inside (the arm in an elliptical hole) is concave"
    )


def contact_parameters(stiffness: float, damping: float, impedance: float, diag_a: float):
    """(solref, solimp) that give MuJoCo's soft contact K_s = K_e and B_s = B_e (module
    docstring): solref = (−K_e(1 − d)diagA, −B_e(1 − d)diagA), solimp = (d, d, …)."""
    d = float(impedance)
    if not 0.0001 <= d <= 0.9999:
        raise ValueError(f"impedance must be in [0.0001, 0.9999] (MuJoCo's range), got {d!r}")
    scale = (1.0 - d) * diag_a
    return (-stiffness * scale, -max(damping, 0.0) * scale), (d, d, 0.001, 0.5, 2.0)


@dataclass
class MujocoScene:
    """A compiled scene: the MJCF, the MuJoCo model and data, and the ids of the tool."""

    xml: str
    model: Any  # mujoco.MjModel, mujoco.MjData (mujoco ships no type stubs)
    data: Any
    tool_geom: int
    tool_body: int
    environment_geoms: list = field(default_factory=list)
    impedance: float = 0.01

    @property
    def contact_mass(self) -> float:
        """m_c = d/((1 − d) diagA), the inertia MuJoCo's soft contact adds along the normal."""
        diag = float(self.model.body_invweight0[self.tool_body, 0])
        return self.impedance / ((1.0 - self.impedance) * diag)


def mujoco_scene(
    robot: Robot, environments=(), *, tool_radius: float = 0.005, impedance: float = 0.01,
    timestep: float = 2e-4, integrator: str = "RK4", impratio: float = 10.0,
) -> MujocoScene:  # fmt: skip
    """The MuJoCo scene of ``robot`` touching ``environments`` (module docstring).

    ``impedance`` is MuJoCo's d (solimp, constant): the contact mass is d/(1 − d) of the tool
    body's inverse weight; ``solref`` is set per environment so that the static stiffness and
    the damping are the environment's K_e, B_e. ``impratio`` (elliptic cones) scales the
    friction rows' stiffness: MuJoCo's friction is a soft constraint whose force below the
    cone is ≈ impratio·B_s·v_t (a viscous regime up to the slip speed μf_n/(impratio·B_s)),
    so a surface with friction needs some contact damping B_e for Coulomb sliding.
    """
    import mujoco

    envs = (environments,) if not isinstance(environments, tuple | list) else environments
    geoms = "".join(_environment_geom(e, j, tool_radius) for j, e in enumerate(envs))
    g = _fmt(robot.gravity)
    body = bodies(robot, tool_radius=tool_radius, coulomb=False, tool_geom='class="contact"')
    xml = (
        f'<mujoco model="{robot.name}_contact">'
        f"{COMPILER}"
        f'<option gravity="{g}" timestep="{timestep:.17g}" integrator="{integrator}" '
        f'cone="elliptic" impratio="{impratio:.17g}"/>'
        '<default><default class="contact"><geom condim="1" friction="0 0 0"/></default></default>'
        f"<worldbody>{geoms}{body}</worldbody></mujoco>"
    )
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    tool = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "tool")
    tool_body = int(model.geom_bodyid[tool])
    diag = float(model.body_invweight0[tool_body, 0])
    ids = []
    for j, env in enumerate(envs):
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"env{j}")
        solref, solimp = contact_parameters(env.stiffness, env.damping, impedance, diag)
        for x in (gid, tool):
            model.geom_solref[x] = solref
            model.geom_solimp[x] = solimp
        if env.friction > 0:
            model.geom_condim[gid] = 3
            model.geom_friction[gid] = (env.friction, 0.0, 0.0)
        ids.append(gid)
    if any(env.friction > 0 for env in envs):
        model.geom_condim[tool] = 3
        model.geom_friction[tool] = (max(env.friction for env in envs), 0.0, 0.0)
    return MujocoScene(xml, model, data, tool, tool_body, ids, float(impedance))


def contact_force(scene: MujocoScene) -> tuple[np.ndarray, np.ndarray]:
    """(force on the environments (3, world), penetration per environment) from MuJoCo's solver
    at the data's current state (call :func:`mujoco.mj_forward` first)."""
    import mujoco

    m, d = scene.model, scene.data
    f = np.zeros(3)
    pen = np.zeros(len(scene.environment_geoms))
    buf = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        g1, g2 = int(c.geom[0]), int(c.geom[1])
        if scene.tool_geom not in (g1, g2):
            continue
        mujoco.mj_contactForce(m, d, i, buf)
        frame = np.asarray(c.frame).reshape(3, 3)
        on_second = frame.T @ buf[:3]  # the force on geom2 from geom1, world frame
        f += on_second if g1 == scene.tool_geom else -on_second
        other = g2 if g1 == scene.tool_geom else g1
        if other in scene.environment_geoms:
            pen[scene.environment_geoms.index(other)] = max(0.0, -float(c.dist))
    return f, pen


@dataclass
class MujocoRun:
    """A run against MuJoCo: the :class:`~armcontrol.sim.result.Result` (``info["loop"]`` =
    "mujoco") and its :class:`~armcontrol.sim.plants.arm_in_contact.ContactLog`."""

    result: object
    contact: object
    scene: MujocoScene
    cpu_seconds: float


def simulate_mujoco(
    robot: Robot, environments, controller, reference, duration: float, *, q0, qd0=None,
    period: float = 1e-3, substeps: int = 5, impedance: float = 0.01, tool_radius: float = 0.005,
    integrator: str = "RK4", impratio: float = 10.0,
) -> MujocoRun:  # fmt: skip
    """Run ``controller`` digitally (period T, torque held) against MuJoCo's contact.

    Per sample k: :func:`mujoco.mj_forward` at the state (under the torque held over the last
    period), the measurement (q, q̇ and the solver's contact force on the environments, world
    frame), the controller's torque (its Python method: the same law kernel), then ``substeps``
    :func:`mujoco.mj_step` of T/substeps with MuJoCo's own integrator.
    """
    import time

    import mujoco

    from ...control.base import Measurement
    from ...sim.result import Result
    from ..plants.arm_in_contact import ContactLog

    n = robot.n
    scene = mujoco_scene(robot, environments, tool_radius=tool_radius, impedance=impedance,
                         timestep=period / substeps, integrator=integrator,
                         impratio=impratio)  # fmt: skip
    m, d = scene.model, scene.data
    N = int(round(duration / period))
    if abs(N * period - duration) > 1e-9 * duration:
        raise ValueError(f"duration {duration} s is not a whole number of periods {period} s")
    d.qpos[:] = np.asarray(q0, dtype=float)
    d.qvel[:] = 0.0 if qd0 is None else np.asarray(qd0, dtype=float)
    order = getattr(controller, "reference_order", 0)
    rows = N + 1
    E = len(scene.environment_geoms)
    logs = {k: np.full((rows, n), np.nan) for k in ("q", "qd", "q_ref", "qd_ref", "qdd_ref", "tau")}
    force, pen, tool = np.zeros((rows, 3)), np.zeros((rows, E)), np.zeros((rows, 3))
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool")
    mujoco.mj_forward(m, d)
    meas0 = Measurement(q=d.qpos.copy(), qd=d.qvel.copy(), force=contact_force(scene)[0])
    z = np.asarray(controller.initial_state(0.0, meas0, reference(0.0)), dtype=float)
    zs = np.zeros((rows, z.size))
    cpu = time.process_time()
    for k in range(rows):
        t = k * period
        mujoco.mj_forward(m, d)
        f, p = contact_force(scene)
        q, qd = d.qpos.copy(), d.qvel.copy()
        ref = reference(t, order) if order else reference(t)
        meas = Measurement(q=q, qd=qd, force=f)
        tau = np.asarray(controller.torque(t, meas, ref, z), dtype=float)
        logs["q"][k], logs["qd"][k] = q, qd
        logs["q_ref"][k], logs["qd_ref"][k], logs["qdd_ref"][k] = ref.q, ref.qd, ref.qdd
        logs["tau"][k] = tau
        force[k], pen[k], tool[k] = f, p, d.site_xpos[site]
        zs[k] = z
        if k == N:
            break
        if z.size:
            z = np.asarray(controller.discrete_update(t, meas, ref, z, period), dtype=float)
        d.qfrc_applied[:] = tau
        for _ in range(substeps):
            mujoco.mj_step(m, d)
        if not np.all(np.isfinite(d.qpos)):
            raise RuntimeError(f"MuJoCo run diverged at t = {t + period:.6g} s")
    cpu = time.process_time() - cpu
    info = dict(
        mode="digital", plant="MuJoCo", input="torque", period=period, substeps=substeps,
        method=f"mujoco {integrator}", duration=duration, controller=type(controller).__name__,
        loop="mujoco", status="completed", impedance=impedance,
    )  # fmt: skip
    state = np.hstack([logs["q"], logs["qd"]])
    result = Result(
        t=period * np.arange(rows), state=state, q=logs["q"], qd=logs["qd"],
        q_measured=logs["q"], qd_measured=logs["qd"], q_ref=logs["q_ref"],
        qd_ref=logs["qd_ref"], qdd_ref=logs["qdd_ref"], torque=logs["tau"],
        torque_commanded=logs["tau"], controller_state=zs,
        state_names=controller.state_names(),
        plant_state_names=[f"q{i + 1}" for i in range(n)] + [f"qd{i + 1}" for i in range(n)],
        info=info,
    )  # fmt: skip
    names = [getattr(e, "name", "surface") for e in (environments if isinstance(
        environments, tuple | list) else (environments,))]  # fmt: skip
    log = ContactLog(result.t, force, force.copy(), pen, pen > 0.0, tool, names)
    return MujocoRun(result, log, scene, cpu)


__all__ = [
    "MujocoRun",
    "MujocoScene",
    "contact_force",
    "contact_parameters",
    "mujoco_scene",
    "simulate_mujoco",
]
