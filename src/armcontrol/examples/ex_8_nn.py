"""Chapter 8: neural-network control of arms whose dynamics the controller does not know.

Chapter 8 prints no worked example (notes-ch7-8 §2); this one is built from its theorems. Every
controller uses the same outer loop r = ė + Λe, K_v r (8.23), (8.27) and nothing of the arm;
the NN controllers learn f(x) (8.25) on line from Ŵ(0) = 0, so they start as the PD law:

* ``PD``: τ = K_v r (= K_v ė + K_v Λ e), the loop the nets start from;
* ``FLNN (RBF)``: Theorem 8.4-1, an RBF grid (8.20) and the e-modified tuning (8.40);
* ``two-layer NN``: Theorem 8.5-1, L = 10 sigmoid units, the augmented tuning (8.60)–(8.61)
  (corrected) and the robustifying term (8.58); V̂(0) ~ U(−0.5, 0.5) (seeded), Ŵ(0) = 0;
* ``backprop NN``: the same net with direct back-propagation (8.72), corrected;
* ``Slotine–Li``: the adaptive law of 表 6.2 for comparison, which *does* use the arm's
  structure (the rigid-arm regressor, link masses estimated) but not its friction.

Two-link arm (the "ex7.3-1" parameter set: m₁ = 0.8, m₂ = 2.3 kg, a₁ = a₂ = 1 m, viscous
friction 3 N·m·s/rad per joint, none of it known to the nets); q_d = (sin t, cos t) (the notes'
own ch. 8 check), from rest at q = 0; Λ = 5, K_v = 20 for every law; digital control at 1 kHz
(RK4, 5 sub-steps); 20 s (quick: 12 s), error windows the last 5 s. Gains: FLNN 9 × 9 grid on
(q_d1, q_d2) ∈ [−1.2, 1.2]² (the reference is a circle there, so q_d fixes its phase),
F = 2000, κ = 0.01; two-layer F = G = 50, κ = 0.05, K_z = 0.1, Z_B = 10; Slotine–Li Γ = 5 from
the estimates m̂ = (0.85, 2.2) of ex. 6.2-1. The K_v claim reruns the two-layer net and PD with
K_v = 40 and 80.

No persistent excitation: a set point q_d = (0.5, 0.8) and a bounded disturbance
τ_d = 10 (sin 10t + 0.7 sin 2.3t, cos 8t + 0.5 sin 1.7t) N·m, 40 s (quick: 20 s): the
augmented tuning keeps ‖Ẑ‖_F bounded, direct back-propagation lets it drift (§8.5.1: backprop
is passive only, the augmented tuning state-strictly passive).

PUMA 560 (``puma560(friction=False)``, a 2 kg payload at the tool none of the laws knows; the
model's Coulomb friction is left out as in the benchmark job: with 4·10⁻⁵ kg m² on the last
joint it makes a stick-slip problem of its own); q_d = q_n + 0.5 sin(2πt/5) per joint, 10 s
(quick: 5 s), windows the last half. Λ = 5, K_v = 20 diag M(q_n) (the only model number any
law here uses: a gain scale per joint, the joint inertias span four decades), the nets' output
gain H ∝ diag M(q_n) (:mod:`armcontrol.control.neural.two_layer`); FLNN 5³ grid on
(q_d2, q_d3, q̇_d2), F = 200, κ = 0.01, H = diag M(q_n); two-layer F = 50, G = 10, κ = 0.01,
K_z = 0.005 diag M(q_n), Z_B = 10, H = 5 diag M(q_n); Slotine–Li estimates the payload mass
(θ̂(0) = 0, Γ = 2) on the payload-free model, i.e. it knows the rest of the arm exactly.

Statements are generated from the runs; "book" marks a claim the chapter makes (§8.4, §8.5),
"own" a number of this implementation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..control.adaptive import LinearParametrisation, SlotineLi
from ..control.neural import FunctionalLinkNN, RBFGrid, TwoLayerNN, input_index
from ..control.pd import PD
from ..model import inertia
from ..model.arms import get
from ..model.arms.puma560 import nominal_configuration
from ..sim import RigidArm, simulate
from ..trajectory import Sinusoid
from .chapter4_setup import fmt
from .declaration import Claim, Example, Metric, Run

TITLE = "Neural-network control, dynamics unknown: two-link arm and PUMA 560 (ch. 8)"
LAM, KV = 5.0, 20.0
PERIOD, SUBSTEPS = 1e-3, 5
KV_STEPS = (40.0, 80.0)  # the K_v claim's reruns
NN = ("flnn", "two_layer", "backprop")  # the nets' law keys

#: law key → its label in the table, the figures and the verdict.
LABELS = {
    "pd": "PD",
    "slotine_li": "Slotine–Li",
    "flnn": "FLNN (RBF)",
    "two_layer": "two-layer NN",
    "backprop": "backprop NN",
}


def durations(quick: bool) -> tuple[float, float, float]:
    """(two-link, no PE, PUMA 560) run lengths [s]."""
    return (12.0, 20.0, 5.0) if quick else (20.0, 40.0, 10.0)


# ---------------------------------------------------------------------------- two-link ----
def two_link_arm():
    """The true two-link arm: ex. 7.3-1's parameters (m = (0.8, 2.3) kg, friction 3)."""
    return get("two_link", parameter_set="ex7.3-1")


def two_link_reference() -> Sinusoid:
    """q_d = (sin t, cos t)."""
    return Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, 0.5 * math.pi])


def two_layer(n: int = 2, kv=KV, **options) -> TwoLayerNN:
    """The two-layer net of Theorem 8.5-1 on the two-link arm (module docstring)."""
    return TwoLayerNN.create(n, 10, LAM, kv, 50.0, 50.0, 0.05, 0.1, 10.0, seed=1, **options)


def backprop(kv=KV) -> TwoLayerNN:
    """The same net with direct back-propagation (8.72), corrected."""
    return TwoLayerNN.backprop(2, 10, LAM, kv, 50.0, 50.0, seed=1)


def _flnn(kv):
    grid = RBFGrid.create([input_index(2, "q_d", 0), input_index(2, "q_d", 1)], -1.2, 1.2, 9)
    return FunctionalLinkNN.create(2, LAM, kv, 2000.0, 0.01, grid=grid)


def _slotine_li(kv):
    estimate = LinearParametrisation.link_masses(get("two_link", parameter_set="ex6.2-1-estimate"))
    return SlotineLi.create(estimate, LAM, kv, 5.0)


#: law key → the two-link controller at the gains (Λ, K_v) = (5, kv).
TWO_LINK: dict[str, Callable] = {
    "pd": lambda kv: PD.create(2, kv * LAM, kv),
    "slotine_li": _slotine_li,
    "flnn": _flnn,
    "two_layer": lambda kv: two_layer(kv=kv),
    "backprop": backprop,
}


def set_point_disturbance(t):
    """τ_d of the no-PE runs: 10 (sin 10t + 0.7 sin 2.3t, cos 8t + 0.5 sin 1.7t) N·m."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return 10.0 * np.stack(
        [np.sin(10 * t) + 0.7 * np.sin(2.3 * t), np.cos(8 * t) + 0.5 * np.sin(1.7 * t)], axis=1
    )


def run_two_link(controller, duration: float, *, reference=None, disturbance=None, q0=(0, 0)):
    plant = RigidArm(two_link_arm(), disturbance=disturbance)
    return simulate(plant, controller, reference or two_link_reference(), duration,
                    q0=list(q0), period=PERIOD, substeps=SUBSTEPS)  # fmt: skip


def run_no_pe(controller, duration: float):
    """The set point q_d = (0.5, 0.8) from q = q_d under the bounded τ_d (no PE)."""
    set_point = Sinusoid.create([0.5, 0.8], 0.0, 1.0)
    return run_two_link(controller, duration, reference=set_point,
                        disturbance=set_point_disturbance, q0=(0.5, 0.8))  # fmt: skip


# ---------------------------------------------------------------------------- PUMA 560 ----
PUMA_PAYLOAD = 2.0
PUMA = ("pd", "slotine_li", "flnn", "two_layer")


def puma_model():
    return get("puma560", friction=False)


def puma_reference() -> Sinusoid:
    return Sinusoid.create(nominal_configuration(), 0.5, 5.0)


def puma_controller(law: str):
    """The law ``law`` of :data:`PUMA` on the PUMA 560 (module docstring)."""
    model = puma_model()
    qn = nominal_configuration()
    m = np.diag(inertia(model, qn))
    kv = KV * np.diag(m)
    if law == "pd":
        return PD.create(6, kv * LAM, kv)
    if law == "slotine_li":
        return SlotineLi.create(LinearParametrisation.payload(model), LAM, kv, 2.0, theta0=[0.0])
    if law == "flnn":
        grid = RBFGrid.create(
            [input_index(6, "q_d", 1), input_index(6, "q_d", 2), input_index(6, "qd_d", 1)],
            [qn[1] - 0.6, qn[2] - 0.6, -0.7],
            [qn[1] + 0.6, qn[2] + 0.6, 0.7],
            5,
        )
        return FunctionalLinkNN.create(6, LAM, kv, 200.0, 0.01, grid=grid, H=m)
    if law == "two_layer":
        return TwoLayerNN.create(6, 10, LAM, kv, 50.0, 10.0, 0.01, 0.005 * m, 10.0, H=5 * m, seed=1)
    raise KeyError(f"no PUMA 560 law {law!r}; laws: {PUMA}")


def run_puma(controller, duration: float):
    plant = RigidArm(puma_model().with_payload(PUMA_PAYLOAD))
    return simulate(plant, controller, puma_reference(), duration, period=PERIOD,
                    substeps=SUBSTEPS)  # fmt: skip


# ---------------------------------------------------------------------------- the runs ----
def _kv_key(law: str, kv: float) -> str:
    return f"two_link_{law}_kv{kv:g}"


def _two_link_run(law: str, kv: float = KV) -> Run:
    """The two-link tracking run of ``law`` at K_v = ``kv``."""
    key, label = f"two_link_{law}", f"two-link, {LABELS[law]}"
    if kv != KV:
        key, label = _kv_key(law, kv), f"{label}, K_v = {kv:g}"

    def simulate_one(quick: bool):
        return run_two_link(TWO_LINK[law](kv), durations(quick)[0])

    return Run(key, simulate_one, label)


def _no_pe_run(name: str, make: Callable) -> Run:
    def simulate_one(quick: bool):
        return run_no_pe(make(), durations(quick)[1])

    return Run(f"no_pe_{name}", simulate_one, f"no PE, {name}")


def _puma_run(law: str) -> Run:
    def simulate_one(quick: bool):
        return run_puma(puma_controller(law), durations(quick)[2])

    return Run(f"puma_{law}", simulate_one, f"PUMA 560, {LABELS[law]}")


def _runs() -> tuple[Run, ...]:
    return (
        *(_two_link_run(law) for law in TWO_LINK),
        *(_two_link_run(law, kv) for kv in KV_STEPS for law in ("pd", "two_layer")),
        _no_pe_run("augmented", two_layer),
        _no_pe_run("backprop", backprop),
        *(_puma_run(law) for law in PUMA),
    )


RUNS = _runs()
#: the runs whose controller state is a net's weights (a ‖Ẑ‖_F row in the table)
WEIGHTED = (
    {f"two_link_{law}" for law in NN}
    | {_kv_key("two_layer", kv) for kv in KV_STEPS}
    | {"no_pe_augmented", "no_pe_backprop"}
    | {f"puma_{law}" for law in PUMA if law in NN}
)


# ---------------------------------------------------------------------------- measures ----
def window_max_error(result, start: float) -> float:
    """max_i |e_i| over t ≥ start."""
    return float(np.abs(result.error[result.t >= start - 1e-12]).max())


def weight_norm(result) -> np.ndarray:
    """‖Ẑ‖_F (the whole weight state) at every sample."""
    return np.linalg.norm(result.controller_state, axis=1)


def _late_start(m, key: str) -> float:
    """Where a run's late window starts: the last 5 s of a two-link tracking run, the second
    half of the others."""
    if key.startswith("two_link"):
        return durations(m.quick)[0] - 5.0
    return float(m.runs[key].t[-1]) / 2


def measure(m) -> dict:
    r = m.runs
    T2, T_pe, T_puma = durations(m.quick)
    late2 = T2 - 5.0
    res = r["two_link_pd"]
    e2 = {law: window_max_error(r[f"two_link_{law}"], late2) for law in TWO_LINK}
    early = {}
    for law in ("pd", *NN):
        run = r[f"two_link_{law}"]
        early[law] = float(np.abs(run.error[(run.t >= 1.0) & (run.t <= 3.0)]).max())
    r0 = res.error_rate[0] + LAM * res.error[0]
    nn0 = two_layer()
    robust0 = float(nn0.kz[0]) * (np.linalg.norm(nn0.initial_state(0, None, None)) + nn0.zb)
    z_bp = weight_norm(r["no_pe_backprop"])
    return {
        "late2": late2,
        "T_pe": T_pe,
        "T_puma": T_puma,
        "e2": e2,
        "early2": early,
        "ep": {law: window_max_error(r[f"puma_{law}"], T_puma / 2) for law in PUMA},
        "kv_nn": [e2["two_layer"]]
        + [window_max_error(r[_kv_key("two_layer", kv)], late2) for kv in KV_STEPS],
        "kv_pd": [e2["pd"]] + [window_max_error(r[_kv_key("pd", kv)], late2) for kv in KV_STEPS],
        "z_aug": weight_norm(r["no_pe_augmented"]),
        "z_bp": z_bp,
        "z_two": {law: weight_norm(r[f"two_link_{law}"]) for law in NN},
        "z_puma": {law: weight_norm(r[f"puma_{law}"]) for law in ("flnn", "two_layer")},
        "tau0": {law: r[f"two_link_{law}"].torque[0] for law in ("pd", *NN)},
        "r0": r0,
        "robust0": robust0,
        # with Ŵ(0) = 0: K_v r(0), the two-layer net's plus K_z(‖Ẑ(0)‖_F + Z_B) r(0)
        "pd_like": {
            law: (KV + (robust0 if law == "two_layer" else 0.0)) * r0 for law in ("pd", *NN)
        },  # fmt: skip
        "quarters": [float(z_bp[int(f * (z_bp.size - 1))]) for f in (0.25, 0.5, 0.75, 1.0)],
    }


def _labelled(values: dict, digits: int = 3, sep: str = " ") -> str:
    return ", ".join(f"{LABELS[k]}{sep}{v:.{digits}g}" for k, v in values.items())


def _starts_as_pd(m):
    holds = all(np.allclose(m.tau0[k], m.pd_like[k], rtol=0, atol=1e-9) for k in m.pd_like)
    return bool(holds), (
        "τ(0) = "
        + ", ".join(f"{LABELS[k]}: {fmt(v)}" for k, v in m.tau0.items())
        + f" N·m; K_v r(0) = {fmt(KV * m.r0)}, K_z(‖Ẑ(0)‖_F + Z_B) = {m.robust0:.4g}"
    )


def _beats_pd(m):
    e2 = m.e2
    return bool(all(e2[law] < 0.5 * e2["pd"] for law in NN)), (
        f"max |e| over the last 5 s: PD {e2['pd']:.3g}, "
        + _labelled({k: e2[k] for k in NN})
        + " rad (over 1–3 s: "
        + _labelled(m.early2)
        + ")"
    )


def _weights_bounded(m):
    nets = ("flnn", "two_layer")
    holds = all(m.z_two[k][-1] <= 1.2 * m.z_two[k][: m.z_two[k].size // 2].max() for k in nets)
    return bool(holds), ", ".join(
        f"{LABELS[k]}: max ‖Ẑ‖_F {m.z_two[k].max():.3g}, final {m.z_two[k][-1]:.3g}" for k in nets
    )


def _no_pe(m):
    q, z_aug, half = m.quarters, m.z_aug, m.z_aug.size // 2
    holds = (
        all(np.diff(q) > 0.02 * q[0])
        and z_aug[half:].max() <= 1.1 * z_aug[:half].max()
        and m.z_bp[-1] > 1.5 * z_aug.max()
    )
    T = m.T_pe
    return bool(holds), (
        f"backprop ‖Ẑ‖_F at {T / 4:g}, {T / 2:g}, {3 * T / 4:g}, {T:g} s: "
        + ", ".join(f"{v:.3g}" for v in q)
        + f"; augmented: max {z_aug[:half].max():.3g} (first half), "
        f"{z_aug[half:].max():.3g} (second half)"
    )


def _puma(m):
    ep = m.ep
    holds = all(ep[k] < 0.1 * ep["pd"] for k in ("flnn", "two_layer")) and all(
        np.isfinite(z).all() and z[-1] <= 1.2 * z.max() for z in m.z_puma.values()
    )
    return bool(holds), (
        f"max |e| over the last {m.T_puma / 2:g} s: PD {ep['pd']:.3g}, Slotine–Li "
        f"{ep['slotine_li']:.3g}, FLNN {ep['flnn']:.3g}, two-layer {ep['two_layer']:.3g} rad; "
        "final ‖Ẑ‖_F " + _labelled({k: z[-1] for k, z in m.z_puma.items()})
    )


CLAIMS = (
    Claim(
        "starts_as_pd",
        "with Ŵ(0) = 0 the nets' output is zero and each law starts as a PD loop: K_v r, "
        "the two-layer net's plus its robustifying term K_z(‖Ẑ‖_F + Z_B) r (§8.4, §8.5)",
        "book",
        _starts_as_pd,
    ),
    Claim(
        "nets_beat_pd",
        "as the nets learn f(x) the tracking improves on the PD loop they start as: each NN "
        "ends below PD at the same (Λ, K_v) on the two-link arm",
        "book",
        _beats_pd,
    ),
    Claim(
        "larger_kv_smaller_error",
        "the tracking error can be made smaller by increasing K_v (Thms 8.4-1, 8.5-1)",
        "book",
        lambda m: (
            bool(m.kv_nn[0] > m.kv_nn[1] > m.kv_nn[2]),
            "two-layer NN, max |e| over the last 5 s at K_v = 20, 40, 80: "
            + ", ".join(f"{v:.3g}" for v in m.kv_nn)
            + " rad (PD: "
            + ", ".join(f"{v:.3g}" for v in m.kv_pd)
            + ")",
        ),
    ),
    Claim(
        "weights_bounded",
        "the NN weights stay bounded along the tracking runs (UUB, no PE needed)",
        "book",
        _weights_bounded,
    ),
    Claim(
        "no_pe_drift",
        "without persistent excitation (set point + bounded τ_d) the augmented tuning keeps "
        "the weights bounded while direct back-propagation drifts (§8.5.1)",
        "book",
        _no_pe,
    ),
    Claim(
        "near_slotine_li",
        "the model-free nets track within a factor 3 of Slotine–Li, which uses the "
        "rigid-arm regressor (not the friction)",
        "own",
        lambda m: (
            bool(min(m.e2["flnn"], m.e2["two_layer"]) < 3 * m.e2["slotine_li"]),
            f"max |e| over the last 5 s: Slotine–Li {m.e2['slotine_li']:.3g}, FLNN "
            f"{m.e2['flnn']:.3g}, two-layer {m.e2['two_layer']:.3g} rad",
        ),
    ),
    Claim(
        "puma_nets_beat_pd",
        "on the PUMA 560 with an unknown 2 kg payload both nets end well below PD at the "
        "same (Λ, K_v), with bounded weights",
        "own",
        _puma,
    ),
)


def _metrics(run: Run) -> list[Metric]:
    key = run.key
    rows = [
        Metric(run.label, "max |e|, late window [rad]",
               lambda m: f"{window_max_error(m.runs[key], _late_start(m, key)):.4g}"),
        Metric(run.label, "peak |τ| [N·m]", lambda m: f"{np.abs(m.runs[key].torque).max():.4g}"),
    ]  # fmt: skip
    if key in WEIGHTED:
        rows.append(
            Metric(run.label, "final ‖Ẑ‖_F", lambda m: f"{weight_norm(m.runs[key])[-1]:.4g}")
        )
    return rows


# ----------------------------------------------------------------------------- figures ----
def _figure(rows: int, height: float = 2.6):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, max(3.0, height * rows)), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, 1, squeeze=False)[:, 0]


def _every(res, points: int = 2000) -> slice:
    """A stride that keeps about ``points`` samples of a run for plotting."""
    return slice(None, None, max(1, len(res) // points))


def _weight_figure(runs: dict, title: str, path: Path) -> Path:
    """‖Ẑ‖_F of each run of ``runs`` (label → result) against t."""
    fig, axes = _figure(1, 3.5)
    for name, res in runs.items():
        k = _every(res)
        axes[0].plot(res.t[k], weight_norm(res)[k], label=name)
    axes[0].set(xlabel="t [s]", ylabel="‖Ẑ‖_F")
    axes[0].grid(True, alpha=0.3)
    axes[0].legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path, dpi=120)
    return path


def figures(m, folder: Path) -> list[Path]:
    """errors, torques and weight norms of the two-link and PUMA runs; the no-PE weights
    (plotted at about 2000 samples per line)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for arm, prefix, laws in (("two-link", "two_link", TWO_LINK), ("PUMA 560", "puma", PUMA)):
        runs = {LABELS[law]: m.runs[f"{prefix}_{law}"] for law in laws}
        slug = arm.lower().replace(" ", "").replace("-", "_")
        fig, axes = _figure(1, 4.0)
        for name, res in runs.items():
            k = _every(res)
            axes[0].semilogy(res.t[k], np.linalg.norm(res.error[k], axis=1) + 1e-12, label=name)
        axes[0].set(xlabel="t [s]", ylabel="‖e‖ [rad]")
        axes[0].grid(True, alpha=0.3)
        axes[0].legend(fontsize="small")
        fig.suptitle(f"{arm}: tracking error, dynamics unknown to the nets")
        paths.append(folder / f"{slug}_errors.png")
        fig.savefig(paths[-1], dpi=120)

        fig, axes = _figure(len(runs))
        for ax, (name, res) in zip(axes, runs.items(), strict=True):
            k = _every(res)
            ax.plot(res.t[k], res.torque[k], lw=0.8)
            ax.set_ylabel("τ [N·m]")
            ax.set_title(name, fontsize="small")
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("t [s]")
        fig.suptitle(f"{arm}: joint torques")
        paths.append(folder / f"{slug}_torques.png")
        fig.savefig(paths[-1], dpi=120)

        nets = {LABELS[law]: m.runs[f"{prefix}_{law}"] for law in laws if law in NN}
        paths.append(
            _weight_figure(nets, f"{arm}: NN weight norms", folder / f"{slug}_weights.png")
        )
    no_pe = {"augmented": m.runs["no_pe_augmented"], "backprop": m.runs["no_pe_backprop"]}
    paths.append(_weight_figure(no_pe, "two-link, set point + bounded τ_d (no PE): weight drift",
                                folder / "no_pe_weights.png"))  # fmt: skip
    return paths


EXAMPLE = Example(
    id="8-nn",
    title=TITLE,
    runs=RUNS,
    measure=measure,
    claims=CLAIMS,
    metrics=tuple(row for run in RUNS for row in _metrics(run)),
    figures=figures,
)
