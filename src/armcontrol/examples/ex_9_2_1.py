"""Example 9.2-1: task-space formulation for the incline, Cartesian PP arm (book §9.2.2).

Book set-up: the Cartesian arm of fig. 9.2.5 (both joints prismatic), M = diag(m₁, m₂), friction
F = [q̇₁, q̇₂] (printed F(q); it is F(q̇)), G = [m₁g, 0]; task coordinates x = (u, v), u the
normal distance to the incline and v the distance along it, h(q) = (1/√2)[q₁ − q₂, q₁ + q₂]
(9.20), J = (1/√2)[[1, −1], [1, 1]] (9.21) (T = I), and the model M q̈ + G + F + Jᵀf = τ (9.22)
with f = (f₁, f₂) the normal and tangential contact forces along the task axes. The example is
a formulation: no simulation, no numbers but unit masses later (ex. 9.2-3).

Checked here: (9.20)–(9.21) against the task frame, (9.22) against the plant
:class:`~armcontrol.sim.plants.ArmInContact` (its q̈ with the incline of k_e = 1000 N/m,
damping 50 N s/m and Coulomb friction μ = 0.2, the task components of its measured force as
f), the static balance (9.13)/(9.15) τ − G = Jᵀf by a run under a constant torque
G + Jᵀ(2, 0) N, and the decomposition of f by a run under G + Jᵀ(2, 1) N that slides along the
incline (f₂ = μ f₁ against the motion, v̇ from the force balance). Not printed, chosen: unit
masses, g = 9.8, the incline u_e = 1/√2 (ex. 9.5-1); digital control at 1 ms is not needed
(constant torques, a compiled user law): continuous time, RK4 at 0.5 ms. The press runs 5 s
(quick: 3 s), the sliding run 10 s (v̇ settles with the unit friction's time constant of 1 s).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..model import gravity, inertia
from ..sim import simulate
from ..sim.environments.contact import inclined_plane
from ..sim.environments.figures import series_figure
from ..sim.plants.arm_in_contact import ArmInContact
from ..trajectory import Sinusoid
from . import chapter9_setup as setup
from .declaration import Claim, Example, Metric, Run

TITLE = "Task-space formulation for the incline (Cartesian arm)"
J_BOOK = np.array([[1.0, -1.0], [1.0, 1.0]]) / setup.SQRT2
MU, DAMPING = 0.2, 50.0
#: The sliding run's length: v̇ → 0.6 m/s with the unit viscous friction's time constant 1 s.
SLIDE = 10.0
NORMAL, TANGENT = (-1.0, 1.0, 0.0), (1.0, 1.0, 0.0)
#: The runs: (key, label, task force f = (f₁, f₂) of τ = G + Jᵀf).
PRESS = ("press", "press f = (2, 0) N", (2.0, 0.0))
SLIDE_RUN = ("slide", "press and slide f = (2, 1) N", (2.0, 1.0))


def plant() -> ArmInContact:
    env = inclined_plane(setup.K_E, damping=DAMPING, friction=MU)
    return ArmInContact(setup.cartesian_arm(friction=True), (env,))


def model_check(samples: int = 20, seed: int = 0) -> dict:
    """max |q̈_plant − q̈_(9.22)| over random states in and out of contact, and the largest
    deviations of (9.20)–(9.21) from the task frame."""
    rng = np.random.default_rng(seed)
    arm = setup.cartesian_arm(friction=True)
    task = setup.incline_task()
    p = plant()
    worst_model = worst_h = worst_J = worst_MG = 0.0
    touched = 0
    for _ in range(samples):
        u = setup.U_E + rng.uniform(-0.01, 0.01)
        v = rng.uniform(-1.0, 1.0)
        q = setup.q_of(u, v)
        qd = rng.uniform(-1.0, 1.0, 2)
        tau = rng.uniform(-20.0, 20.0, 2)
        x = p.initial_state(q, qd)
        qdd = p.derivative(0.0, x, tau)[2:4]
        st = task.state(arm, q, qd, p.contact_force(x))
        f = st["f_task"]  # (f₁, f₂) along u, v
        touched += bool(abs(f[0]) > 0)
        M = np.diag([1.0, 1.0])
        G = np.array([9.8, 0.0])
        F = qd.copy()
        qdd_book = np.linalg.solve(M, tau - G - F - J_BOOK.T @ f)
        worst_model = max(worst_model, float(np.abs(qdd - qdd_book).max()))
        worst_h = max(worst_h, float(np.abs(st["x"] - J_BOOK @ q).max()))
        worst_J = max(worst_J, float(np.abs(st["J"] - J_BOOK).max()))
        worst_MG = max(worst_MG, float(np.abs(inertia(arm, q) - M).max()),
                       float(np.abs(gravity(arm, q) - G).max()))  # fmt: skip
    return dict(model=worst_model, h=worst_h, J=worst_J, MG=worst_MG, touched=touched,
                samples=samples)  # fmt: skip


def simulate_load(f, duration: float) -> setup.ContactRun:
    """τ = G + Jᵀf from rest on the incline (u = u_e, v = 0), RK4 0.5 ms, logged every 1 ms."""
    arm = setup.cartesian_arm(friction=True)
    c = setup.constant_torque(gravity(arm, [0.0, 0.0]) + J_BOOK.T @ np.array(f))
    ref = Sinusoid.create([0.0, 0.0], 0.0, 1.0)  # not read by a constant torque
    r = simulate(plant(), c, ref, duration, q0=setup.q_of(setup.U_E, 0.0), output_interval=1e-3,
                 substeps=2)  # fmt: skip
    return setup.contact_run(r, plant().contact_log(r))


def measure(m) -> dict:
    press, slide = m.runs["press"], m.runs["slide"]
    q_test = np.random.default_rng(1).uniform(-2, 2, (10, 2))
    vdot = float(setup.u_v(slide.qd[-1])[1])
    return {
        "check": model_check(),
        "orthonormal": bool(np.allclose(J_BOOK @ J_BOOK.T, np.eye(2), atol=1e-15)),
        "orth": float(np.abs(J_BOOK @ J_BOOK.T - np.eye(2)).max()),
        "roundtrip": max(float(np.abs(J_BOOK @ (J_BOOK.T @ x) - x).max()) for x in q_test),
        "f_press": (press.contact.along(NORMAL)[0][-1], press.contact.along(TANGENT)[0][-1]),
        "u_press": float(setup.u_v(press.q[-1])[0]),
        "f_slide": (slide.contact.along(NORMAL)[0][-1], slide.contact.along(TANGENT)[0][-1]),
        "vdot": vdot,
        # force balance along v at steady sliding: 1 N = F_v (unit viscous: J F = ẋ) + μ f₁ tanh
        "vdot_expected": 1.0 - MU * 2.0 * math.tanh(vdot / 1e-3),
    }


def _frame(m):
    c = m.check
    return c["h"] < 1e-14 and c["J"] < 1e-14, (
        f"task frame vs (9.20): {c['h']:.1g} m, vs (9.21): {c['J']:.1g} ({c['samples']} random "
        "states)"
    )


def _model(m):
    c = m.check
    return c["model"] < 1e-10 and c["touched"] > 0 and c["MG"] < 1e-12, (
        f"max |q̈_plant − q̈_(9.22)| = {c['model']:.2g} m/s² over {c['samples']} states "
        f"({c['touched']} in contact); the arm's M, G vs diag(m₁, m₂), [m₁g, 0]: {c['MG']:.1g}"
    )


def _press(m):
    f1, f2 = m.f_press
    depth = m.u_press - setup.U_E
    holds = abs(f1 - 2.0) < 1e-6 and abs(f2) < 1e-6 and abs(depth - 2.0 / setup.K_E) < 1e-8
    return holds, f"f = ({f1:.6f}, {f2:.2g}) N, u − u_e = {1e3 * depth:.5f} mm"


def _slide(m):
    f1, f2 = m.f_slide
    holds = abs(m.vdot - m.vdot_expected) < 1e-4 and abs(f2 - MU * f1) < 1e-6
    return holds and abs(f1 - 2.0) < 1e-6, f"v̇ = {m.vdot:.6f} m/s, f = ({f1:.6f}, {f2:.6f}) N"


CLAIMS = (
    Claim(
        "task_frame",
        "h(q) = (1/√2)[q₁ − q₂, q₁ + q₂] (9.20) and J = (1/√2)[[1, −1], [1, 1]] (9.21)",
        "book",
        _frame,
    ),
    Claim(
        "orthonormal",
        "J is orthonormal (J Jᵀ = I), so h⁻¹(x) = Jᵀx",
        "derived",
        lambda m: (
            m.orthonormal and m.roundtrip < 1e-14,
            f"|JJᵀ − I| = {m.orth:.1g}, |h(Jᵀx) − x| ≤ {m.roundtrip:.1g}",
        ),
    ),
    Claim(
        "model",
        "the model is M q̈ + G + F + Jᵀf = τ (9.22) with f = (f₁, f₂) the normal and "
        "tangential forces along the task axes",
        "book",
        _model,
    ),
    Claim(
        "static_balance",
        "at rest the actuators balance gravity and the contact force, τ − G = Jᵀf "
        "((9.13), (9.15)): under τ = G + Jᵀ(2, 0) the arm settles with f = (2, 0) N, "
        "2 mm into the incline",
        "derived",
        _press,
    ),
    Claim(
        "slide",
        "pushed along the incline with 1 N, the arm slides at v̇ = 1 − μf₁ = 0.6 m/s (unit "
        "viscous joint friction, JF = ẋ) with f₂ = μf₁ = 0.4 N along the motion",
        "own",
        _slide,
    ),
)


def figures(m, folder: Path) -> list[Path]:
    panels = {m.labels[k]: (r.t, setup.u_v(r.q)[1]) for k, r in m.runs.items()}
    path = folder / "v.png"
    series_figure([("v [m]", panels)], path, title="Ex. 9.2-1: the incline under constant torques")
    return [path, *setup.contact_figures(m, folder, {"f₁ (u)": NORMAL, "f₂ (v)": TANGENT})]


EXAMPLE = Example(
    id="9.2-1",
    title=TITLE,
    runs=(
        Run(PRESS[0], lambda quick: simulate_load(PRESS[2], 3.0 if quick else 5.0), PRESS[1]),
        Run(SLIDE_RUN[0], lambda quick: simulate_load(SLIDE_RUN[2], SLIDE), SLIDE_RUN[1]),
    ),
    measure=measure,
    claims=CLAIMS,
    metrics=(
        Metric(PRESS[1], "f₁, f₂ final [N]", lambda m: setup.fmt(m.f_press, 6)),
        Metric(PRESS[1], "u − u_e final [mm]", lambda m: f"{1e3 * (m.u_press - setup.U_E):.5f}"),
        Metric(SLIDE_RUN[1], "f₁, f₂ final [N]", lambda m: setup.fmt(m.f_slide, 6)),
        Metric(SLIDE_RUN[1], "v̇ final [m/s]", lambda m: f"{m.vdot:.6f}"),
        Metric("model (9.22)", "max |Δq̈| [m/s²]", lambda m: f"{m.check['model']:.2g}"),
    ),
    figures=figures,
)
