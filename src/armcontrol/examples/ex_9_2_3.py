"""Example 9.2-3: stiffness control of the Cartesian arm on the incline (book §9.2.3, table 9.2.1).

Book set-up: the arm of fig. 9.2.5 (unit masses, surface and joint friction ignored), the
normal force f₁ = k_e(u − u_e) (9.47), k_e = 1000 N/m, u = (q₁ − q₂)/√2, u_e = 1/√2 (the incline
of ex. 9.5-1), v(0) = (q₁ + q₂)/√2 = 0 (9.48); goal v_d = 3 m and a normal force of 2 N with
τ = Jᵀ(−K_v ẋ + K_p x̃) + G (9.49), K_v = K_p = 10 I; u_d from f_d1 = k_p(u_d − u_e) (9.50). Stated
result: the tangential position and the normal force are reached in about 4 s (fig. 9.2.7, lost).

Corrected: the printed u_d = 0.3414 is an arithmetic error; (9.50) gives u_d = 0.2 + 1/√2 =
0.9071 (0.3414 = 0.2 + √2/10). With 0.3414 the tool never reaches the incline (shown). The
steady force is (9.44)'s k_p k_e/(k_p + k_e)·(u_d − u_e) = 1.9802 N, not exactly 2: (9.50) is the
approximation (9.45). Not printed, chosen: the initial q(0) = [0.5, −0.5] (u = u_e: on the
surface, at rest) and g = 9.8; also run from q(0) = 0 (off the surface: the tool travels to it
and the spring stops it), from 5 mm inside the incline (the spring pushes it out), and against
MuJoCo's contact. Continuous-time law, RK4 at 0.5 ms, logged every 1 ms (quick: 6 s instead
of 8 s; the MuJoCo run is digital, 1 ms).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..control.force import StiffnessControl
from ..sim import simulate
from ..sim.environments.contact import inclined_plane
from ..sim.environments.figures import series_figure
from ..sim.plants.arm_in_contact import ArmInContact
from ..trajectory import Sinusoid
from . import chapter9_setup as setup
from .declaration import Claim, Example, Metric, Run

TITLE = "Stiffness control of the Cartesian arm on the incline"
#: (9.50) solved: u_d = u_e + f_d1/k_p = 0.9071; the printed value.
U_D = setup.U_E + setup.F_D1 / setup.KP_923
U_D_PRINTED = 0.3414
#: v(t) at t = 1, 2, 3, 4, 5, 8 s from the notes' simulation (notes-ch9-10-app §2, Ex 9.2-3)
NOTES_V = {1.0: 1.8866, 2.0: 2.6393, 3.0: 2.8831, 4.0: 2.9621, 5.0: 2.9877, 8.0: 2.9996}
NORMAL = (-1.0, 1.0, 0.0)


def controller() -> StiffnessControl:
    return StiffnessControl.create(
        setup.cartesian_arm(), setup.incline_task(), setup.KP_923, setup.KV_923
    )


def plant() -> ArmInContact:
    return ArmInContact(setup.cartesian_arm(), (inclined_plane(setup.K_E),))


def set_point(u_d: float) -> Sinusoid:
    """The constant task set point x_d = (u_d, v_d)."""
    return Sinusoid.create([u_d, setup.V_D], 0.0, 1.0)


def _duration(quick: bool) -> float:
    return 6.0 if quick else 8.0


ON_SURFACE = setup.q_of(setup.U_E, 0.0)  # [0.5, -0.5]


def run_one(u_d: float, q0, duration: float) -> setup.ContactRun:
    r = simulate(plant(), controller(), set_point(u_d), duration, q0=q0,
                 output_interval=1e-3, substeps=2)  # fmt: skip
    return setup.contact_run(r, plant().contact_log(r))


def run_mujoco(duration: float) -> setup.ContactRun:
    """The main run (u_d = 0.9071 from the incline) against MuJoCo's contact, digital 1 ms."""
    from ..sim.environments.mujoco_scene import simulate_mujoco

    return setup.mujoco_run(simulate_mujoco(setup.cartesian_arm(), (inclined_plane(setup.K_E),),
                                            controller(), set_point(U_D), duration,
                                            q0=ON_SURFACE))  # fmt: skip


#: (key, label, u_d, q(0)) of the armcontrol runs; the MuJoCo run is "mujoco".
RUNS = (
    ("on_incline", "u_d = 0.9071, q(0) on the incline", U_D, ON_SURFACE),
    ("from_zero", "u_d = 0.9071, q(0) = 0", U_D, np.zeros(2)),
    ("inside", "u_d = 0.9071, q(0) 5 mm inside", U_D, setup.q_of(setup.U_E + 0.005, 0.0)),
    ("printed_u_d", "printed u_d = 0.3414", U_D_PRINTED, ON_SURFACE),
)
MUJOCO_LABEL = "MuJoCo, u_d = 0.9071"


def analytic(t, u0: float):
    """u(t), v(t) of the linear closed loop from rest at (u0, v = 0) in contact: with J
    orthonormal and unit masses the task dynamics are decoupled, ü + k_v u̇ + (k_p + k_e)u =
    k_p u_d + k_e u_e ((9.4) in u) and v̈ + k_v v̇ + k_p v = k_p v_d ((9.46))."""
    kp, kv, ke = setup.KP_923, setup.KV_923, setup.K_E
    u_ss = (kp * U_D + ke * setup.U_E) / (kp + ke)

    def step(k, x0, x_inf):
        # x'' + kv x' + k x = k x_inf, x(0) = x0, x'(0) = 0
        disc = kv * kv - 4.0 * k
        if disc < 0:
            a, w = kv / 2.0, math.sqrt(-disc) / 2.0
            return x_inf + (x0 - x_inf) * np.exp(-a * t) * (np.cos(w * t) + a / w * np.sin(w * t))
        r1, r2 = (-kv + math.sqrt(disc)) / 2.0, (-kv - math.sqrt(disc)) / 2.0
        return x_inf + (x0 - x_inf) * (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r2 - r1)

    return step(kp + ke, u0, u_ss), step(kp, 0.0, setup.V_D)


def _run(key: str, label: str, u_d: float, q0) -> Run:
    return Run(key, lambda quick: run_one(u_d, q0, _duration(quick)), label)


def measure(m) -> dict:
    duration = _duration(m.quick)
    main = m.runs["on_incline"]
    t = main.t
    u, v = setup.u_v(main.q)
    f = main.contact.along(NORMAL)[0]
    ke = setup.K_E
    (u_ss, _), (f_ss, _) = controller().steady_state([U_D, setup.V_D], [setup.U_E, 0.0],
                                                      [ke, 0.0])  # fmt: skip
    u_an, v_an = analytic(t, setup.U_E)
    zero = m.runs["from_zero"]
    zin = zero.contact.in_contact[:, 0]
    mj = m.runs["mujoco"]
    return {
        "duration": duration,
        "u": u,
        "v": v,
        "f": f,
        "u_ss": u_ss,
        "f_ss": f_ss,
        "v_settle": setup.settle_time(t, v, setup.V_D, 0.02 * setup.V_D),
        "f_settle": setup.settle_time(t, f, f_ss, 0.02 * f_ss),
        "f_dev": float(np.abs(f - ke * (u_an - setup.U_E)).max()),
        "v_dev": float(np.abs(v - v_an).max()),
        "v_at": {s: float(v[int(round(s / 1e-3))]) for s in NOTES_V if s <= duration},
        "first": float(zero.t[np.argmax(zin)]) if zin.any() else math.nan,
        "zero_end": setup.u_v(zero.q[-1]),
        "f_inside0": float(m.runs["inside"].contact.along(NORMAL)[0][0]),
        "u_inside_end": float(setup.u_v(m.runs["inside"].q[-1])[0]),
        "printed": m.runs["printed_u_d"].contact,
        "u_printed_end": float(setup.u_v(m.runs["printed_u_d"].q[-1])[0]),
        "f_mujoco_end": float(mj.contact.along(NORMAL)[0][-1]),
        "v_mujoco_end": float(setup.u_v(mj.q[-1])[1]),
        "contact_mass": mj.contact_mass,
    }


def _printed(m):
    return abs(U_D - 0.9071) < 1e-4 and not m.printed.in_contact.any(), (
        f"u_d = u_e + f_d1/k_p = {U_D:.4f}; with 0.3414: max f₁ = "
        f"{m.printed.along(NORMAL)[0].max():.3g} N, u ends at {m.u_printed_end:.4f} < u_e = "
        f"{setup.U_E:.4f}"
    )


def _from_zero(m):
    u0, v0 = m.zero_end
    holds = abs(m.first - 1.46) < 0.02 and abs(u0 - m.u[-1]) < 1e-6 and abs(v0 - m.v[-1]) < 1e-3
    return holds, (
        f"first contact at {m.first:.3f} s; end (u, v) = ({u0:.5f}, {v0:.4f}) vs "
        f"({m.u[-1]:.5f}, {m.v[-1]:.4f})"
    )


CLAIMS = (
    Claim(
        "tangential_in_4_s",
        "the tool reaches the desired tangential position v_d = 3 m in about 4 s",
        "book",
        lambda m: (
            m.v_settle <= 4.5 and abs(m.v[-1] - setup.V_D) < 1e-2,
            f"v within 2 % of 3 m after {m.v_settle:.2f} s; v({m.duration:g} s) = {m.v[-1]:.5f} m",
        ),
    ),
    Claim(
        "force_in_4_s",
        "the normal force reaches about 2 N in about 4 s",
        "book",
        lambda m: (
            abs(m.f[-1] - 2.0) < 0.05 and m.f_settle <= 4.0,
            f"f₁ within 2 % of its final value after {m.f_settle:.2f} s; f₁({m.duration:g} s) "
            f"= {m.f[-1]:.5f} N",
        ),
    ),
    Claim(
        "printed_u_d",
        "the printed u_d = 0.3414 is an arithmetic error: (9.50) gives u_d = 0.9071, and "
        "with 0.3414 the tool never reaches the incline",
        "derived",
        _printed,
    ),
    Claim(
        "steady_state",
        "the steady state is (9.43)–(9.44): u_ss = (k_p u_d + k_e u_e)/(k_p + k_e), "
        "f_ss = k_p k_e/(k_p + k_e)·(u_d − u_e) = 1.9802 N (not 2 N: (9.50) uses (9.45))",
        "derived",
        lambda m: (
            abs(m.u[-1] - m.u_ss) < 1e-7 and abs(m.f[-1] - m.f_ss) < 1e-4,
            f"u({m.duration:g} s) = {m.u[-1]:.6f} m vs {m.u_ss:.6f}; f₁ = {m.f[-1]:.5f} N vs "
            f"{m.f_ss:.5f} N",
        ),
    ),
    Claim(
        "linear_decoupled",
        "in contact the task loop is linear and decoupled: u follows ü + 10u̇ + 1010u = "
        "k_p u_d + k_e u_e (ζ = 0.157) and v follows v̈ + 10v̇ + 10v = 30 (poles −1.127, "
        "−8.873)",
        "derived",
        lambda m: (
            m.f_dev < 1e-6 and m.v_dev < 1e-8,
            f"max |f₁ − analytic| = {m.f_dev:.2g} N, max |v − analytic| = {m.v_dev:.2g} m",
        ),
    ),
    Claim(
        "notes_simulation",
        "v(t) matches the notes' simulation at t = 1, 2, 3, 4, 5, 8 s (1.8866, 2.6393, "
        "2.8831, 2.9621, 2.9877, 2.9996)",
        "derived",
        lambda m: (
            all(abs(m.v_at[s] - NOTES_V[s]) < 5e-4 for s in m.v_at),
            ", ".join(f"v({s:g}) = {m.v_at[s]:.4f}" for s in m.v_at),
        ),
    ),
    Claim(
        "from_zero",
        "from q(0) = 0 (0.71 m off the incline) the tool first touches at t ≈ 1.46 s and "
        "ends at the same state",
        "derived",
        _from_zero,
    ),
    Claim(
        "from_inside",
        "started 5 mm inside the incline, the spring pushes the tool out with f₁(0) = "
        "k_e·5 mm = 5 N and the run ends at the same state",
        "own",
        lambda m: (
            abs(m.f_inside0 - 5.0) < 1e-9 and abs(m.u_inside_end - m.u[-1]) < 1e-6,
            f"f₁(0) = {m.f_inside0:.4f} N; u({m.duration:g} s) = {m.u_inside_end:.6f} m",
        ),
    ),
    Claim(
        "mujoco",
        "MuJoCo's soft contact (impedance 0.01, solref set for K_s = 1000 N/m) reaches the "
        "same steady force and tangential position",
        "own",
        lambda m: (
            abs(m.f_mujoco_end - m.f_ss) < 2e-3 and abs(m.v_mujoco_end - m.v[-1]) < 2e-3,
            f"MuJoCo f₁({m.duration:g} s) = {m.f_mujoco_end:.5f} N, v = {m.v_mujoco_end:.5f} m, "
            f"contact mass {m.contact_mass:.3g} kg",
        ),
    ),
)


def _run_metrics(key: str, label: str) -> list[Metric]:
    def uv(m):
        return setup.u_v(m.runs[key].q)

    def f1(m):
        return m.runs[key].contact.along(NORMAL)[0]

    return [
        Metric(label, "v final [m]", lambda m: f"{uv(m)[1][-1]:.5f}"),
        Metric(label, "u final [m]", lambda m: f"{uv(m)[0][-1]:.6f}"),
        Metric(label, "f₁ final [N]", lambda m: f"{f1(m)[-1]:.5f}"),
        Metric(label, "max f₁ [N]", lambda m: f"{f1(m).max():.4f}"),
    ]


METRICS = (
    *(row for key, label, *_ in RUNS for row in _run_metrics(key, label)),
    *_run_metrics("mujoco", MUJOCO_LABEL),
    Metric(RUNS[0][1], "v 2 % settling [s]", lambda m: f"{m.v_settle:.3f}"),
    Metric(RUNS[1][1], "first contact [s]", lambda m: f"{m.first:.3f}"),
)


def figures(m, folder: Path) -> list[Path]:
    uv, ff = {}, {}
    for key, r in m.runs.items():
        uv[f"v, {m.labels[key]}"] = (r.t, setup.u_v(r.q)[1])
        ff[m.labels[key]] = (r.t, r.contact.along(NORMAL)[0])
    path = folder / "tangential_and_normal.png"
    series_figure([("v [m]", uv), ("f₁ (normal force) [N]", ff)], path,
                  title="Ex. 9.2-3: stiffness control on the incline")  # fmt: skip
    return [path, *setup.contact_figures(m, folder, {"u (normal)": NORMAL, "v": (1, 1, 0)})]


EXAMPLE = Example(
    id="9.2-3",
    title=TITLE,
    runs=(
        *(_run(*spec) for spec in RUNS),
        Run("mujoco", lambda quick: run_mujoco(_duration(quick)), MUJOCO_LABEL),
    ),
    measure=measure,
    claims=CLAIMS,
    metrics=METRICS,
    notes=("the force settles to 1.9802 N = (9.44); the book's 2 N is (9.45)'s approximation",),
    figures=figures,
)
