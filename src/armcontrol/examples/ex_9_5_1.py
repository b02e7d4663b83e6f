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
from .declaration import Claim, Example, Metric, Run

TITLE = "Holonomic constraints and reduced-state position/force control"
KP, KV, KF, KF_UNSTABLE = 25.0, 10.0, 0.5, 3.0
BANDWIDTH, PERIOD = 200.0, 1e-3
W_C = 2 * math.pi * BANDWIDTH
#: The sampled force loop e_{k+1} = r e_k: r = a − (1 − a)K_f, a = e^(−ω_cT); |r| < 1 for
#: K_f < (1 + a)/(1 − a).
A_HOLD = math.exp(-W_C * PERIOD)
R_PRED = A_HOLD - (1 - A_HOLD) * KF
R_UNSTABLE = A_HOLD - (1 - A_HOLD) * KF_UNSTABLE
KF_LIMIT = (1 + A_HOLD) / (1 - A_HOLD)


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


def constrained_plant(surface) -> ConstrainedArm:
    """The arm held on ``surface``, λ read by the 200 Hz first-order sensor."""
    return ConstrainedArm(setup.cartesian_arm(), surface, sensor=ForceSensor(bandwidth=BANDWIDTH))


def run_constrained(surface, q0, x0: float, duration: float, kf: float = KF):
    """Digital T = 1 ms; a run that diverges returns what it computed (status "stopped: …")."""
    arm = setup.cartesian_arm()
    con = HolonomicConstraint.create(surface, free_joints=(1,), n=2)
    c = ReducedStatePositionForce.create(arm, con, KP, KV, kf)
    try:
        return simulate(constrained_plant(surface), c, reference(x0), duration, q0=q0,
                        period=PERIOD)  # fmt: skip
    except SimulationError as exc:
        return exc.result


def _duration(quick: bool) -> float:
    return 3.0 if quick else 5.0


#: (key, label, surface, its name for the closed forms, x₀ = q₂(0), x_d's offset)
RUNS = (
    ("incline", "incline, K_f = 0.5", incline, "incline", -0.4, -0.5),
    ("ellipse", "ellipse, K_f = 0.5", the_ellipse, "ellipse", 0.1, 0.0),
)
UNSTABLE = ("unstable", "ellipse, K_f = 3 (unstable)")


def _run(key, label, surface, name, x, x0) -> Run:
    return Run(key, lambda quick: run_constrained(surface(), g_of(name, x), x0, _duration(quick)),
               label)  # fmt: skip


def _per_run(res, surface, duration: float) -> dict:
    """ψ, the position and force errors, the first sampled force-error ratios and the normal
    force |∇ψ|λ of one constrained run."""
    p = constrained_plant(surface)
    psi = np.array([p.constraint(x[:2])["psi"][0] for x in res.state])
    e = res.q_ref[:, 0] - res.q[:, 1]
    lam_true = np.array([p.multipliers(res.state[k], res.torque[k])[0]
                         for k in range(len(res))])  # fmt: skip
    e_lam = res.q_ref[:, 1] - lam_true
    late = res.t >= duration - 1.0
    es = res.q_ref[:6, 1] - res.state[:6, 4]  # the sensor's error, the first samples
    grad = np.array([p.constraint(qq)["A"][0] for qq in res.q])
    f1 = np.linalg.norm(grad, axis=1) * lam_true
    return dict(psi=float(np.abs(psi).max()), e_late=float(np.abs(e[late]).max()),
                e0=float(abs(e[0])), lam_late=float(np.abs(e_lam[late]).max()),
                lam0=float(abs(e_lam[0])), ratios=es[2:5] / es[1:4], f1_end=float(f1[-1]),
                lam_end=float(lam_true[-1]), x_end=float(res.q[-1, 1]),
                psi_abs=np.abs(psi))  # fmt: skip


def measure(m) -> dict:
    duration = _duration(m.quick)
    points = np.linspace(-0.8, 0.8, 9)
    bad = m.runs["unstable"]
    stopped = bad.info.get("status", "").startswith("stopped")
    return {
        "checks": {
            name: reduced_check(name, surface(), points) for _, _, surface, name, *_ in RUNS
        },
        **{key: _per_run(m.runs[key], surface(), duration) for key, _, surface, *_ in RUNS},
        "diverged_at": float(bad.t[-1]) if stopped else None,
        "lam_bad_end": float(abs(bad.state[-1, 4])),
    }


def _position(m):
    inc, ell = m.incline, m.ellipse
    holds = (
        inc["e_late"] < 2e-3 * inc["e0"]
        and ell["e_late"] < 2e-3 * max(ell["e0"], 0.1)
        and inc["e_late"] < 5e-4
        and ell["e_late"] < 5e-4
    )
    return holds, (
        f"|e(0)| = {inc['e0']:.3g}, {ell['e0']:.3g} m; max |e| over the last second "
        f"{inc['e_late']:.2g} (incline), {ell['e_late']:.2g} m (ellipse)"
    )


def _reduced(m):
    c = m.checks
    worst = max(max(d["sigma"], d["mstar"], d["nstar"]) for d in c.values())
    keys = ("sigma", "mstar", "nstar")
    return worst < 1e-9, (
        f"max deviations (Σ, M*, N*): incline {setup.fmt([c['incline'][k] for k in keys], 2)}, "
        f"ellipse {setup.fmt([c['ellipse'][k] for k in keys], 2)}"
    )


def _normal_force(m):
    inc, ell = m.incline, m.ellipse
    holds = (
        abs(inc["f1_end"] - inc["lam_end"]) < 1e-12
        and abs(ell["f1_end"] - math.sqrt(1 + 3 * ell["x_end"] ** 2) * ell["lam_end"]) < 1e-6
    )
    return holds, (
        f"incline f₁ = {inc['f1_end']:.5f}, λ = {inc['lam_end']:.5f} N; ellipse f₁ = "
        f"{ell['f1_end']:.5f}, λ = {ell['lam_end']:.5f} N"
    )


def _diverges(m):
    if m.diverged_at is not None:
        return True, f"the run stopped at t = {m.diverged_at:.3g} s"
    return m.lam_bad_end > 1e3, f"|λ_sensor| reached {m.lam_bad_end:.3g} N"


CLAIMS = (
    Claim(
        "constraints",
        "the incline's ψ = (q₁ − q₂)/√2 − 1/√2 and the ellipse's ψ = ¼q₁² + q₂² − 1 are the "
        "tool-point constraints φ(p(q)) of the two surfaces",
        "book",
        lambda m: (
            max(m.checks["incline"]["psi"], m.checks["ellipse"]["psi"]) < 1e-14,
            f"max |ψ_code − ψ_book| = {m.checks['incline']['psi']:.1g} (incline), "
            f"{m.checks['ellipse']['psi']:.1g} (ellipse)",
        ),
    ),
    Claim(
        "reduced_model",
        "with x = q₂: Σ = (1, 1), M* = m₁ + m₂, N* = m₁g on the incline; Σ = "
        "(−2x/√(1 − x²), 1), M* = m₂ + 4m₁x²/(1 − x²), N* = −2m₁gx/√(1 − x²) + "
        "4m₁xẋ²/(1 − x²)² on the ellipse ((9.112)–(9.117))",
        "derived",
        _reduced,
    ),
    Claim(
        "psi_kept",
        "the constrained plant keeps ψ = 0 to the integrator's tolerance (no stabilisation)",
        "own",
        lambda m: (
            m.incline["psi"] < 1e-12 and m.ellipse["psi"] < 1e-9,
            f"max |ψ| = {m.incline['psi']:.2g} (incline: a linear constraint, which RK4 "
            f"preserves), {m.ellipse['psi']:.2g} (ellipse)",
        ),
    ),
    Claim(
        "position_error",
        "the position error decays, ë + K_v ė + K_p e = 0 (9.123)–(9.124)",
        "book",
        _position,
    ),
    Claim(
        "force_error",
        "the force error decays, e_λ → 0 (9.125)–(9.126)",
        "book",
        lambda m: (
            m.incline["lam_late"] < 1e-2 and m.ellipse["lam_late"] < 1e-2,
            f"|e_λ(0)| = {m.incline['lam0']:.3g} N; max |λ_d − λ| over the last second "
            f"{m.incline['lam_late']:.2g} (incline), {m.ellipse['lam_late']:.2g} N (ellipse)",
        ),
    ),
    Claim(
        "sampled_ratio",
        "sampled through the sensor with one period of hold, the force error shrinks by "
        f"r = e^(−ω_cT) − (1 − e^(−ω_cT))K_f = {R_PRED:.4f} per sample",
        "derived",
        lambda m: (
            all(np.all(np.abs(d["ratios"] - R_PRED) < 0.02) for d in (m.incline, m.ellipse)),
            f"measured ratios {setup.fmt(m.incline['ratios'], 4)} (incline), "
            f"{setup.fmt(m.ellipse['ratios'], 4)} (ellipse)",
        ),
    ),
    Claim(
        "kf_limit",
        f"K_f = 3 exceeds the sampled loop's limit K_f < {KF_LIMIT:.2f} (r = {R_UNSTABLE:.3f}): "
        "the force loop diverges",
        "derived",
        _diverges,
    ),
    Claim(
        "normal_force",
        "the normal force is f₁ = |∇ψ|λ: λ on the incline, √(1 + 3x²)λ on the ellipse "
        "(problem 9.5-2)",
        "derived",
        _normal_force,
    ),
)


def _metrics(key: str, label: str) -> list[Metric]:
    return [
        Metric(label, "max |ψ|", lambda m: f"{getattr(m, key)['psi']:.2g}"),
        Metric(label, "max |e|, last 1 s [m]", lambda m: f"{getattr(m, key)['e_late']:.2g}"),
        Metric(label, "max |e_λ|, last 1 s [N]", lambda m: f"{getattr(m, key)['lam_late']:.2g}"),
        Metric(label, "λ final [N]", lambda m: f"{getattr(m, key)['lam_end']:.5f}"),
        Metric(label, "f₁ final [N]", lambda m: f"{getattr(m, key)['f1_end']:.5f}"),
    ]


def figures(m, folder: Path) -> list[Path]:
    # series_figure's panels: label → (t, y) or (t, y, line style)
    xs: dict[str, tuple] = {}
    lams: dict[str, tuple] = {}
    psis: dict[str, tuple] = {}
    for key, res in m.runs.items():
        name = m.labels[key]
        xs[f"x = q₂, {name}"] = (res.t, res.q[:, 1])
        lams[f"λ (sensor), {name}"] = (res.t, res.state[:, 4])
        if key != "unstable":
            psis[name] = (res.t, getattr(m, key)["psi_abs"] + 1e-18)
    first = m.runs["incline"]
    xs["x_d (incline)"] = (first.t, first.q_ref[:, 0], "k--")
    lams["λ_d"] = (first.t, first.q_ref[:, 1], "k--")
    path = folder / "reduced_state.png"
    fig = series_figure([("x [m]", xs), ("λ [N]", lams), ("|ψ|", psis)], path,
                        title="Ex. 9.5-1: reduced-state position/force control")  # fmt: skip
    fig.axes[2].set_yscale("log")
    fig.axes[1].set_ylim(-1, 8)
    fig.savefig(path, dpi=120)
    return [path]


EXAMPLE = Example(
    id="9.5-1",
    title=TITLE,
    runs=(
        *(_run(*spec) for spec in RUNS),
        Run(
            UNSTABLE[0],
            lambda quick: run_constrained(
                the_ellipse(), g_of("ellipse", 0.1), 0.0, _duration(quick), KF_UNSTABLE
            ),
            UNSTABLE[1],
        ),
    ),  # fmt: skip
    measure=measure,
    claims=CLAIMS,
    metrics=(
        *(row for key, label, *_ in RUNS for row in _metrics(key, label)),
        Metric(
            UNSTABLE[1],
            "stopped at [s]",
            lambda m: "no" if m.diverged_at is None else f"{m.diverged_at:.3g}",
        ),
    ),  # fmt: skip
    figures=figures,
)
