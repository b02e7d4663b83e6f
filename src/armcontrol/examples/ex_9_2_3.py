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
from ..sim.environments.figures import contact_figure, series_figure
from ..sim.plants.arm_in_contact import ArmInContact
from ..trajectory import Sinusoid
from . import chapter9_setup as setup
from .result import ExampleResult, Statement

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


def run_one(u_d: float, q0, duration: float):
    return simulate(plant(), controller(), set_point(u_d), duration, q0=q0,
                    output_interval=1e-3, substeps=2)  # fmt: skip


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


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    duration = 6.0 if quick else 8.0
    on_surface = setup.q_of(setup.U_E, 0.0)  # [0.5, -0.5]
    inside = setup.q_of(setup.U_E + 0.005, 0.0)
    runs = {
        "u_d = 0.9071, q(0) on the incline": run_one(U_D, on_surface, duration),
        "u_d = 0.9071, q(0) = 0": run_one(U_D, [0.0, 0.0], duration),
        "u_d = 0.9071, q(0) 5 mm inside": run_one(U_D, inside, duration),
        "printed u_d = 0.3414": run_one(U_D_PRINTED, on_surface, duration),
    }
    p = plant()
    logs = {name: p.contact_log(r) for name, r in runs.items()}
    from ..sim.environments.mujoco_scene import simulate_mujoco

    mj = simulate_mujoco(setup.cartesian_arm(), (inclined_plane(setup.K_E),), controller(),
                         set_point(U_D), duration, q0=on_surface)  # fmt: skip
    runs["MuJoCo, u_d = 0.9071"] = mj.result
    logs["MuJoCo, u_d = 0.9071"] = mj.contact

    main = runs["u_d = 0.9071, q(0) on the incline"]
    t = main.t
    u, v = setup.u_v(main.q)
    f = logs["u_d = 0.9071, q(0) on the incline"].along(NORMAL)[0]
    ke = setup.K_E
    c = controller()
    (u_ss, v_ss), (f_ss, _) = c.steady_state([U_D, setup.V_D], [setup.U_E, 0.0], [ke, 0.0])
    v_settle = setup.settle_time(t, v, setup.V_D, 0.02 * setup.V_D)
    f_settle = setup.settle_time(t, f, f_ss, 0.02 * f_ss)
    u_an, v_an = analytic(t, setup.U_E)
    f_an = ke * (u_an - setup.U_E)
    at = {s: int(round(s / 1e-3)) for s in NOTES_V if s <= duration}
    v_at = {s: float(v[k]) for s, k in at.items()}
    zero = runs["u_d = 0.9071, q(0) = 0"]
    zlog = logs["u_d = 0.9071, q(0) = 0"]
    first = float(zero.t[np.argmax(zlog.in_contact[:, 0])]) if zlog.in_contact.any() else math.nan
    u0_end, v0_end = setup.u_v(zero.q[-1])
    ins = runs["u_d = 0.9071, q(0) 5 mm inside"]
    ilog = logs["u_d = 0.9071, q(0) 5 mm inside"]
    fi = ilog.along(NORMAL)[0]
    printed = logs["printed u_d = 0.3414"]
    up, _ = setup.u_v(runs["printed u_d = 0.3414"].q)
    fm = mj.contact.along(NORMAL)[0]
    um, vm = setup.u_v(mj.result.q)
    statements = [
        Statement(
            "the tool reaches the desired tangential position v_d = 3 m in about 4 s",
            "book",
            bool(v_settle <= 4.5 and abs(v[-1] - setup.V_D) < 1e-2),
            f"v within 2 % of 3 m after {v_settle:.2f} s; v({duration:g} s) = {v[-1]:.5f} m",
        ),
        Statement(
            "the normal force reaches about 2 N in about 4 s",
            "book",
            bool(abs(f[-1] - 2.0) < 0.05 and f_settle <= 4.0),
            f"f₁ within 2 % of its final value after {f_settle:.2f} s; f₁({duration:g} s) = "
            f"{f[-1]:.5f} N",
        ),
        Statement(
            "the printed u_d = 0.3414 is an arithmetic error: (9.50) gives u_d = 0.9071, and "
            "with 0.3414 the tool never reaches the incline",
            "derived",
            bool(abs(U_D - 0.9071) < 1e-4 and not printed.in_contact.any()),
            f"u_d = u_e + f_d1/k_p = {U_D:.4f}; with 0.3414: max f₁ = "
            f"{printed.along(NORMAL)[0].max():.3g} N, u ends at {up[-1]:.4f} < u_e = "
            f"{setup.U_E:.4f}",
        ),
        Statement(
            "the steady state is (9.43)–(9.44): u_ss = (k_p u_d + k_e u_e)/(k_p + k_e), "
            "f_ss = k_p k_e/(k_p + k_e)·(u_d − u_e) = 1.9802 N (not 2 N: (9.50) uses (9.45))",
            "derived",
            bool(abs(u[-1] - u_ss) < 1e-7 and abs(f[-1] - f_ss) < 1e-4),
            f"u({duration:g} s) = {u[-1]:.6f} m vs {u_ss:.6f}; f₁ = {f[-1]:.5f} N vs {f_ss:.5f} N",
        ),
        Statement(
            "in contact the task loop is linear and decoupled: u follows ü + 10u̇ + 1010u = "
            "k_p u_d + k_e u_e (ζ = 0.157) and v follows v̈ + 10v̇ + 10v = 30 (poles −1.127, "
            "−8.873)",
            "derived",
            bool(np.abs(f - f_an).max() < 1e-6 and np.abs(v - v_an).max() < 1e-8),
            f"max |f₁ − analytic| = {np.abs(f - f_an).max():.2g} N, "
            f"max |v − analytic| = {np.abs(v - v_an).max():.2g} m",
        ),
        Statement(
            "v(t) matches the notes' simulation at t = 1, 2, 3, 4, 5, 8 s (1.8866, 2.6393, "
            "2.8831, 2.9621, 2.9877, 2.9996)",
            "derived",
            all(abs(v_at[s] - NOTES_V[s]) < 5e-4 for s in v_at),
            ", ".join(f"v({s:g}) = {v_at[s]:.4f}" for s in v_at),
        ),
        Statement(
            "from q(0) = 0 (0.71 m off the incline) the tool first touches at t ≈ 1.46 s and "
            "ends at the same state",
            "derived",
            bool(
                abs(first - 1.46) < 0.02
                and abs(u0_end - u[-1]) < 1e-6
                and abs(v0_end - v[-1]) < 1e-3
            ),
            f"first contact at {first:.3f} s; end (u, v) = ({u0_end:.5f}, {v0_end:.4f}) vs "
            f"({u[-1]:.5f}, {v[-1]:.4f})",
        ),  # fmt: skip
        Statement(
            "started 5 mm inside the incline, the spring pushes the tool out with f₁(0) = "
            "k_e·5 mm = 5 N and the run ends at the same state",
            "own",
            bool(abs(fi[0] - 5.0) < 1e-9 and abs(setup.u_v(ins.q[-1])[0] - u[-1]) < 1e-6),
            f"f₁(0) = {fi[0]:.4f} N; u({duration:g} s) = {setup.u_v(ins.q[-1])[0]:.6f} m",
        ),
        Statement(
            "MuJoCo's soft contact (impedance 0.01, solref set for K_s = 1000 N/m) reaches the "
            "same steady force and tangential position",
            "own",
            bool(abs(fm[-1] - f_ss) < 2e-3 and abs(vm[-1] - v[-1]) < 2e-3),
            f"MuJoCo f₁({duration:g} s) = {fm[-1]:.5f} N, v = {vm[-1]:.5f} m, contact mass "
            f"{mj.scene.contact_mass:.3g} kg",
        ),
    ]
    metrics = []
    for name, r in runs.items():
        uu, vv = setup.u_v(r.q)
        ff = logs[name].along(NORMAL)[0]
        metrics += [
            (name, "v final [m]", f"{vv[-1]:.5f}"),
            (name, "u final [m]", f"{uu[-1]:.6f}"),
            (name, "f₁ final [N]", f"{ff[-1]:.5f}"),
            (name, "max f₁ [N]", f"{ff.max():.4f}"),
        ]
    metrics += [
        ("u_d = 0.9071, q(0) on the incline", "v 2 % settling [s]", f"{v_settle:.3f}"),
        ("u_d = 0.9071, q(0) = 0", "first contact [s]", f"{first:.3f}"),
    ]
    out = ExampleResult("9.2-3", TITLE, runs, metrics, statements)
    out.notes.append(
        "the force settles to 1.9802 N = (9.44); the book's 2 N is (9.45)'s approximation"
    )
    if out_dir is not None:
        out.files = _figures(runs, logs, Path(out_dir))
    return out


def _figures(runs, logs, out_dir: Path) -> list[Path]:
    files = []
    uv = {}
    ff = {}
    for name, r in runs.items():
        u, v = setup.u_v(r.q)
        uv[f"v, {name}"] = (r.t, v)
        ff[name] = (r.t, logs[name].along(NORMAL)[0])
    path = out_dir / "tangential_and_normal.png"
    series_figure([("v [m]", uv), ("f₁ (normal force) [N]", ff)], path,
                  title="Ex. 9.2-3: stiffness control on the incline")  # fmt: skip
    files.append(path)
    for name, log in logs.items():
        from .run_figures import slug

        path = out_dir / f"contact_{slug(name)}.png"
        contact_figure(log, path, directions={"u (normal)": NORMAL, "v": (1, 1, 0)}, title=name)
        files.append(path)
    return files
