"""Example 9.5-1: holonomic constraints, and the reduced-state controller on them (book §9.5).

Book set-up: the Cartesian arm held on the incline of fig. 9.2.5,
ψ = (1/√2)(q₁ − q₂) − 1/√2 = 0, or on the ellipse of fig. 9.2.6, ψ = ¼q₁² + q₂² − 1 = 0 (p = 1,
n = 2); the constrained dynamics M q̈ + N + Aᵀλ = τ (9.106), A = ∂ψ/∂q (9.107), the reduction
q = g(x) (9.111)–(9.117) and the controller (9.120) of table 9.5.1 (rebuilt). The example only
writes ψ; problems 9.5-1/9.5-2 ask for the controller on the ellipse and for the relations of
f₁ to λ and of x to v. No numbers are printed.

Derived (``notes-ch9-10-app.md`` §2, re-derived by the code): with x = q₂, the incline gives
g(x) = (1 + x, x), Σ = (1, 1), M* = m₁ + m₂, N* = m₁g; the ellipse gives g(x) = (2√(1 − x²), x),
Σ = (−2x/√(1 − x²), 1), M* = m₂ + 4m₁x²/(1 − x²), N* = −2m₁gx/√(1 − x²) + 4m₁xẋ²/(1 − x²)²;
the normal force is f₁ = |∇ψ|λ (= λ on the incline, √(1 + 3x²)λ on the ellipse) and on the incline
v = (1 + 2x)/√2.

Runs (not printed, chosen): the plant :class:`~armcontrol.sim.plants.ConstrainedArm` (the tool
held exactly on the surface, λ read by a 200 Hz first-order force sensor; no constraint
stabilisation, so the drift of ψ is the integrator's), digital control at T = 1 ms (RK4
0.2 ms), K_p = 25, K_v = 10, K_f = 0.5, x_d = x₀ + 0.2 sin(2πt/4), λ_d = 2 N rising to 4 N at
t = 2 s (cosine ramp 0.5 s); and K_f = 3 on the ellipse. The book's algebraic
(I + K_f)e_λ = 0 (9.125) needs λ measured at the same instant as the torque is applied; sampled
through the sensor with one period of hold, the force error obeys
e_{k+1} = r e_k, r = e^{−ω_cT} − (1 − e^{−ω_cT})K_f, which converges only for
K_f < (1 + e^{−ω_cT})/(1 − e^{−ω_cT}) (= 1.80 here): K_f = 3 diverges. 5 s (quick 3 s).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..control.force import ellipse, plane
from ..control.force.reduced_state import HolonomicConstraint, ReducedStatePositionForce
from ..model import coriolis_vector, gravity, inertia
from ..sim import SimulationError, simulate
from ..sim.environments.figures import series_figure
from ..sim.force_sensor import ForceSensor
from ..sim.plants.constrained_arm import ConstrainedArm
from . import chapter9_setup as setup
from .result import ExampleResult, Statement

TITLE = "Holonomic constraints and reduced-state position/force control"
KP, KV, KF, KF_UNSTABLE = 25.0, 10.0, 0.5, 3.0
BANDWIDTH, PERIOD = 200.0, 1e-3


def incline():
    return plane(point=(0.0, 1.0, 0.0), normal=(-1.0, 1.0, 0.0))


def the_ellipse():
    return ellipse((0.0, 0.0), (1.0, 2.0))


def book_psi(name: str, q):
    q1, q2 = q
    if name == "incline":
        return (q1 - q2) / setup.SQRT2 - 1.0 / setup.SQRT2
    return 0.25 * q1**2 + q2**2 - 1.0


def g_of(name: str, x: float) -> np.ndarray:
    return np.array([1.0 + x, x]) if name == "incline" else np.array([2 * math.sqrt(1 - x * x), x])


def reduced_check(name: str, surface, points) -> dict:
    """Σ, M*, N* from the code against the closed forms, and ψ against the book's."""
    arm = setup.cartesian_arm()
    con = HolonomicConstraint.create(surface, free_joints=(1,), n=2)
    m1, m2, g = 1.0, 1.0, 9.8
    worst = dict(psi=0.0, sigma=0.0, mstar=0.0, nstar=0.0)
    rng = np.random.default_rng(3)
    for x in points:
        xd = rng.uniform(-1.0, 1.0)
        q = g_of(name, x)
        ev0 = con.evaluate(arm, q)
        qd = ev0["Sigma"][:, 0] * xd
        ev = con.evaluate(arm, q, qd)
        S = ev["Sigma"]
        M = inertia(arm, q)
        N = M @ ev["sigma_dot_xdot"] + coriolis_vector(arm, q, qd) + gravity(arm, q)
        Mstar, Nstar = float((S.T @ M @ S)[0, 0]), float((S.T @ N)[0])
        if name == "incline":
            S_book, M_book, N_book = np.array([1.0, 1.0]), m1 + m2, m1 * g
        else:
            r = math.sqrt(1 - x * x)
            S_book = np.array([-2 * x / r, 1.0])
            M_book = m2 + 4 * m1 * x * x / (1 - x * x)
            N_book = -2 * m1 * g * x / r + 4 * m1 * x * xd**2 / (1 - x * x) ** 2
        qr = q + rng.uniform(-0.1, 0.1, 2)
        worst["psi"] = max(worst["psi"], abs(con.evaluate(arm, qr)["psi"][0] - book_psi(name, qr)))
        worst["sigma"] = max(worst["sigma"], float(np.abs(S[:, 0] - S_book).max()))
        worst["mstar"] = max(worst["mstar"], abs(Mstar - M_book))
        worst["nstar"] = max(worst["nstar"], abs(Nstar - N_book))
    return worst


def reference(x0: float) -> setup.TaskProfile:
    """Rows (x_d, λ_d): x_d = x₀ + 0.2 sin(2πt/4), λ_d = 2 N + 2 N ramped in at t = 2 s."""
    return setup.TaskProfile.create([x0, 2.0], [0.2, 0.0], period=4.0,
                                    steps=[(), ((2.0, 0.5, 2.0),)])  # fmt: skip


def run_constrained(surface, q0, x0: float, duration: float, kf: float = KF):
    arm = setup.cartesian_arm()
    plant = ConstrainedArm(arm, surface, sensor=ForceSensor(bandwidth=BANDWIDTH))
    con = HolonomicConstraint.create(surface, free_joints=(1,), n=2)
    c = ReducedStatePositionForce.create(arm, con, KP, KV, kf)
    return plant, simulate(plant, c, reference(x0), duration, q0=q0, period=PERIOD)


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    duration = 3.0 if quick else 5.0
    checks = {
        "incline": reduced_check("incline", incline(), np.linspace(-0.8, 0.8, 9)),
        "ellipse": reduced_check("ellipse", the_ellipse(), np.linspace(-0.8, 0.8, 9)),
    }
    runs, plants = {}, {}
    setups = {
        "incline, K_f = 0.5": (incline(), g_of("incline", -0.4), -0.5),
        "ellipse, K_f = 0.5": (the_ellipse(), g_of("ellipse", 0.1), 0.0),
    }
    for name, (surface, q0, x0) in setups.items():
        plants[name], runs[name] = run_constrained(surface, q0, x0, duration)
    try:
        _, bad = run_constrained(the_ellipse(), g_of("ellipse", 0.1), 0.0, duration, KF_UNSTABLE)
        diverged_at = None
    except SimulationError as exc:
        bad = exc.result
        diverged_at = float(bad.t[-1])
    runs["ellipse, K_f = 3 (unstable)"] = bad

    w = 2 * math.pi * BANDWIDTH
    a = math.exp(-w * PERIOD)
    r_pred = a - (1 - a) * KF
    r_bad = a - (1 - a) * KF_UNSTABLE
    kf_limit = (1 + a) / (1 - a)
    per = {}
    for name, res in list(runs.items())[:2]:
        p = plants[name]
        psi = np.array([p.constraint(x[:2])["psi"][0] for x in res.state])
        e = res.q_ref[:, 0] - res.q[:, 1]
        lam_meas = res.state[:, 4]
        lam_true = np.array([p.multipliers(res.state[k], res.torque[k])[0]
                             for k in range(len(res))])  # fmt: skip
        e_lam = res.q_ref[:, 1] - lam_true
        late = res.t >= duration - 1.0
        es = res.q_ref[:6, 1] - lam_meas[:6]  # the sensor's error, the first samples
        ratios = es[2:5] / es[1:4]
        q = res.q
        grad = np.array([p.constraint(qq)["A"][0] for qq in q])
        f1 = np.linalg.norm(grad, axis=1) * lam_true
        per[name] = dict(psi=float(np.abs(psi).max()), e_late=float(np.abs(e[late]).max()),
                         e0=float(abs(e[0])), lam_late=float(np.abs(e_lam[late]).max()),
                         lam0=float(abs(e_lam[0])), ratios=ratios, f1_end=float(f1[-1]),
                         lam_end=float(lam_true[-1]))  # fmt: skip
    inc, ell = per["incline, K_f = 0.5"], per["ellipse, K_f = 0.5"]
    statements = [
        Statement(
            "the incline's ψ = (q₁ − q₂)/√2 − 1/√2 and the ellipse's ψ = ¼q₁² + q₂² − 1 are the "
            "tool-point constraints φ(p(q)) of the two surfaces",
            "book",
            bool(max(checks["incline"]["psi"], checks["ellipse"]["psi"]) < 1e-14),
            f"max |ψ_code − ψ_book| = {checks['incline']['psi']:.1g} (incline), "
            f"{checks['ellipse']['psi']:.1g} (ellipse)",
        ),
        Statement(
            "with x = q₂: Σ = (1, 1), M* = m₁ + m₂, N* = m₁g on the incline; Σ = "
            "(−2x/√(1 − x²), 1), M* = m₂ + 4m₁x²/(1 − x²), N* = −2m₁gx/√(1 − x²) + "
            "4m₁xẋ²/(1 − x²)² on the ellipse ((9.112)–(9.117))",
            "derived",
            bool(max(max(c["sigma"], c["mstar"], c["nstar"]) for c in checks.values()) < 1e-9),
            "max deviations (Σ, M*, N*): incline "
            + setup.fmt([checks["incline"][k] for k in ("sigma", "mstar", "nstar")], 2)
            + ", ellipse "
            + setup.fmt([checks["ellipse"][k] for k in ("sigma", "mstar", "nstar")], 2),
        ),
        Statement(
            "the constrained plant keeps ψ = 0 to the integrator's tolerance (no stabilisation)",
            "own",
            bool(inc["psi"] < 1e-12 and ell["psi"] < 1e-9),
            f"max |ψ| = {inc['psi']:.2g} (incline: a linear constraint, which RK4 preserves), "
            f"{ell['psi']:.2g} (ellipse)",
        ),
        Statement(
            "the position error decays, ë + K_v ė + K_p e = 0 (9.123)–(9.124)",
            "book",
            bool(
                inc["e_late"] < 2e-3 * inc["e0"]
                and ell["e_late"] < 2e-3 * max(ell["e0"], 0.1)
                and inc["e_late"] < 5e-4
                and ell["e_late"] < 5e-4
            ),
            f"|e(0)| = {inc['e0']:.3g}, {ell['e0']:.3g} m; max |e| over the last second "
            f"{inc['e_late']:.2g} (incline), {ell['e_late']:.2g} m (ellipse)",
        ),  # fmt: skip
        Statement(
            "the force error decays, e_λ → 0 (9.125)–(9.126)",
            "book",
            bool(inc["lam_late"] < 1e-2 and ell["lam_late"] < 1e-2),
            f"|e_λ(0)| = {inc['lam0']:.3g} N; max |λ_d − λ| over the last second "
            f"{inc['lam_late']:.2g} (incline), {ell['lam_late']:.2g} N (ellipse)",
        ),
        Statement(
            "sampled through the sensor with one period of hold, the force error shrinks by "
            f"r = e^(−ω_cT) − (1 − e^(−ω_cT))K_f = {r_pred:.4f} per sample",
            "derived",
            bool(
                np.all(np.abs(inc["ratios"] - r_pred) < 0.02)
                and np.all(np.abs(ell["ratios"] - r_pred) < 0.02)
            ),
            f"measured ratios {setup.fmt(inc['ratios'], 4)} (incline), "
            f"{setup.fmt(ell['ratios'], 4)} (ellipse)",
        ),
        Statement(
            f"K_f = 3 exceeds the sampled loop's limit K_f < {kf_limit:.2f} (r = {r_bad:.3f}): "
            "the force loop diverges",
            "derived",
            bool(diverged_at is not None or np.abs(bad.state[-1, 4]) > 1e3),
            f"the run stopped at t = {diverged_at:.3g} s"
            if diverged_at is not None
            else f"|λ_sensor| reached {abs(bad.state[-1, 4]):.3g} N",
        ),
        Statement(
            "the normal force is f₁ = |∇ψ|λ: λ on the incline, √(1 + 3x²)λ on the ellipse "
            "(problem 9.5-2)",
            "derived",
            bool(
                abs(inc["f1_end"] - inc["lam_end"]) < 1e-12
                and abs(
                    ell["f1_end"]
                    - math.sqrt(1 + 3 * runs["ellipse, K_f = 0.5"].q[-1, 1] ** 2) * ell["lam_end"]
                )
                < 1e-6
            ),
            f"incline f₁ = {inc['f1_end']:.5f}, λ = {inc['lam_end']:.5f} N; ellipse f₁ = "
            f"{ell['f1_end']:.5f}, λ = {ell['lam_end']:.5f} N",
        ),  # fmt: skip
    ]
    metrics = []
    for name, d in per.items():
        metrics += [
            (name, "max |ψ|", f"{d['psi']:.2g}"),
            (name, "max |e|, last 1 s [m]", f"{d['e_late']:.2g}"),
            (name, "max |e_λ|, last 1 s [N]", f"{d['lam_late']:.2g}"),
            (name, "λ final [N]", f"{d['lam_end']:.5f}"),
            (name, "f₁ final [N]", f"{d['f1_end']:.5f}"),
        ]
    metrics.append(("ellipse, K_f = 3 (unstable)", "stopped at [s]",
                    "no" if diverged_at is None else f"{diverged_at:.3g}"))  # fmt: skip
    out = ExampleResult("9.5-1", TITLE, runs, metrics, statements)
    if out_dir is not None:
        out.files = _figures(runs, plants, Path(out_dir))
    return out


def _figures(runs, plants, out_dir: Path) -> list[Path]:
    xs, lams, psis = {}, {}, {}
    for name, res in runs.items():
        xs[f"x = q₂, {name}"] = (res.t, res.q[:, 1])
        lams[f"λ (sensor), {name}"] = (res.t, res.state[:, 4])
        if name in plants:
            p = plants[name]
            psis[name] = (res.t, [abs(p.constraint(x[:2])["psi"][0]) + 1e-18 for x in res.state])
    first = next(iter(runs.values()))
    xs["x_d (incline)"] = (first.t, first.q_ref[:, 0], "k--")
    lams["λ_d"] = (first.t, first.q_ref[:, 1], "k--")
    path = out_dir / "reduced_state.png"
    fig = series_figure([("x [m]", xs), ("λ [N]", lams), ("|ψ|", psis)], path,
                        title="Ex. 9.5-1: reduced-state position/force control")  # fmt: skip
    ax = fig.axes[2]
    ax.set_yscale("log")
    ax = fig.axes[1]
    ax.set_ylim(-1, 8)
    fig.savefig(path, dpi=120)
    return [path]
