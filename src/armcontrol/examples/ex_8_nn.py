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
from .result import ExampleResult, Statement

TITLE = "Neural-network control, dynamics unknown: two-link arm and PUMA 560 (ch. 8)"
LAM, KV = 5.0, 20.0
PERIOD, SUBSTEPS = 1e-3, 5
NN_NAMES = ("FLNN (RBF)", "two-layer NN", "backprop NN")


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


def two_link_controllers(kv: float = KV) -> dict:
    """Every law of the two-link comparison at the gains (Λ, K_v) = (5, kv)."""
    grid = RBFGrid.create([input_index(2, "q_d", 0), input_index(2, "q_d", 1)], -1.2, 1.2, 9)
    estimate = LinearParametrisation.link_masses(get("two_link", parameter_set="ex6.2-1-estimate"))
    return {
        "PD": PD.create(2, kv * LAM, kv),
        "Slotine–Li": SlotineLi.create(estimate, LAM, kv, 5.0),
        "FLNN (RBF)": FunctionalLinkNN.create(2, LAM, kv, 2000.0, 0.01, grid=grid),
        "two-layer NN": two_layer(kv=kv),
        "backprop NN": TwoLayerNN.backprop(2, 10, LAM, kv, 50.0, 50.0, seed=1),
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


# ---------------------------------------------------------------------------- PUMA 560 ----
PUMA_PAYLOAD = 2.0


def puma_model():
    return get("puma560", friction=False)


def puma_reference() -> Sinusoid:
    return Sinusoid.create(nominal_configuration(), 0.5, 5.0)


def puma_controllers() -> dict:
    """PD, Slotine–Li (payload mass), FLNN and the two-layer net on the PUMA 560."""
    model = puma_model()
    qn = nominal_configuration()
    m = np.diag(inertia(model, qn))
    kv = KV * np.diag(m)
    i1, i2 = input_index(6, "q_d", 1), input_index(6, "q_d", 2)
    grid = RBFGrid.create(
        [i1, i2, input_index(6, "qd_d", 1)],
        [qn[1] - 0.6, qn[2] - 0.6, -0.7],
        [qn[1] + 0.6, qn[2] + 0.6, 0.7],
        5,
    )
    return {
        "PD": PD.create(6, kv * LAM, kv),
        "Slotine–Li": SlotineLi.create(
            LinearParametrisation.payload(model), LAM, kv, 2.0, theta0=[0.0]
        ),
        "FLNN (RBF)": FunctionalLinkNN.create(6, LAM, kv, 200.0, 0.01, grid=grid, H=m),
        "two-layer NN": TwoLayerNN.create(
            6, 10, LAM, kv, 50.0, 10.0, 0.01, 0.005 * m, 10.0, H=5 * m, seed=1
        ),
    }


def run_puma(controller, duration: float):
    plant = RigidArm(puma_model().with_payload(PUMA_PAYLOAD))
    return simulate(plant, controller, puma_reference(), duration, period=PERIOD,
                    substeps=SUBSTEPS)  # fmt: skip


# ---------------------------------------------------------------------------- measures ----
def window_max_error(result, start: float) -> float:
    """max_i |e_i| over t ≥ start."""
    return float(np.abs(result.error[result.t >= start - 1e-12]).max())


def weight_norm(result) -> np.ndarray:
    """‖Ẑ‖_F (the whole weight state) at every sample."""
    return np.linalg.norm(result.controller_state, axis=1)


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    T2 = 12.0 if quick else 20.0
    T_pe = 20.0 if quick else 40.0
    T_puma = 5.0 if quick else 10.0
    late2 = T2 - 5.0
    results: dict = {}
    for name, c in two_link_controllers().items():
        results[f"two-link, {name}"] = run_two_link(c, T2)
    for kv in (40.0, 80.0):
        results[f"two-link, PD, K_v = {kv:g}"] = run_two_link(PD.create(2, kv * LAM, kv), T2)
        results[f"two-link, two-layer NN, K_v = {kv:g}"] = run_two_link(two_layer(kv=kv), T2)
    set_point = Sinusoid.create([0.5, 0.8], 0.0, 1.0)
    no_pe = {
        "augmented": two_layer(),
        "backprop": TwoLayerNN.backprop(2, 10, LAM, KV, 50.0, 50.0, seed=1),
    }
    for name, c in no_pe.items():
        results[f"no PE, {name}"] = run_two_link(
            c, T_pe, reference=set_point, disturbance=set_point_disturbance, q0=(0.5, 0.8)
        )
    for name, c in puma_controllers().items():
        results[f"PUMA 560, {name}"] = run_puma(c, T_puma)

    def err(key, start):
        return window_max_error(results[key], start)

    def window(key, start, end):
        res = results[key]
        return float(np.abs(res.error[(res.t >= start) & (res.t <= end)]).max())

    e2 = {name: err(f"two-link, {name}", late2) for name in two_link_controllers()}
    early2 = {name: window(f"two-link, {name}", 1.0, 3.0) for name in ("PD", *NN_NAMES)}
    ep = {name: err(f"PUMA 560, {name}", T_puma / 2) for name in puma_controllers()}
    kv_nn = [e2["two-layer NN"]] + [
        err(f"two-link, two-layer NN, K_v = {kv:g}", late2) for kv in (40.0, 80.0)
    ]
    kv_pd = [e2["PD"]] + [err(f"two-link, PD, K_v = {kv:g}", late2) for kv in (40.0, 80.0)]
    z_aug = weight_norm(results["no PE, augmented"])
    z_bp = weight_norm(results["no PE, backprop"])
    z_two = {name: weight_norm(results[f"two-link, {name}"]) for name in NN_NAMES}
    z_puma = {name: weight_norm(results[f"PUMA 560, {name}"]) for name in ("FLNN (RBF)",
              "two-layer NN")}  # fmt: skip
    tau0 = {name: results[f"two-link, {name}"].torque[0] for name in ("PD", *NN_NAMES)}
    first = results["two-link, PD"]
    r0 = first.error_rate[0] + LAM * first.error[0]
    nn0 = two_link_controllers()["two-layer NN"]
    robust0 = float(nn0.kz[0]) * (np.linalg.norm(nn0.initial_state(0, None, None)) + nn0.zb)
    pd_like = {
        "PD": KV * r0,
        "FLNN (RBF)": KV * r0,
        "backprop NN": KV * r0,
        "two-layer NN": (KV + robust0) * r0,
    }
    quarters = [float(z_bp[int(f * (z_bp.size - 1))]) for f in (0.25, 0.5, 0.75, 1.0)]

    statements = [
        Statement(
            "with Ŵ(0) = 0 the nets' output is zero and each law starts as a PD loop: K_v r, "
            "the two-layer net's plus its robustifying term K_z(‖Ẑ‖_F + Z_B) r (§8.4, §8.5)",
            "book",
            bool(all(np.allclose(tau0[k], pd_like[k], rtol=0, atol=1e-9) for k in pd_like)),
            "τ(0) = "
            + ", ".join(f"{k}: {fmt(v)}" for k, v in tau0.items())
            + f" N·m; K_v r(0) = {fmt(KV * r0)}, K_z(‖Ẑ(0)‖_F + Z_B) = {robust0:.4g}",
        ),
        Statement(
            "as the nets learn f(x) the tracking improves on the PD loop they start as: each NN "
            "ends below PD at the same (Λ, K_v) on the two-link arm",
            "book",
            bool(all(e2[name] < 0.5 * e2["PD"] for name in NN_NAMES)),
            f"max |e| over the last 5 s: PD {e2['PD']:.3g}, "
            + ", ".join(f"{k} {e2[k]:.3g}" for k in NN_NAMES)
            + " rad (over 1–3 s: "
            + ", ".join(f"{k} {v:.3g}" for k, v in early2.items())
            + ")",
        ),
        Statement(
            "the tracking error can be made smaller by increasing K_v (Thms 8.4-1, 8.5-1)",
            "book",
            bool(kv_nn[0] > kv_nn[1] > kv_nn[2]),
            "two-layer NN, max |e| over the last 5 s at K_v = 20, 40, 80: "
            + ", ".join(f"{v:.3g}" for v in kv_nn)
            + " rad (PD: "
            + ", ".join(f"{v:.3g}" for v in kv_pd)
            + ")",
        ),
        Statement(
            "the NN weights stay bounded along the tracking runs (UUB, no PE needed)",
            "book",
            bool(
                all(
                    z[-1] <= 1.2 * z[: z.size // 2].max()
                    for z in (z_two["FLNN (RBF)"], z_two["two-layer NN"])
                )
            ),
            ", ".join(
                f"{k}: max ‖Ẑ‖_F {z_two[k].max():.3g}, final {z_two[k][-1]:.3g}"
                for k in ("FLNN (RBF)", "two-layer NN")
            ),
        ),
        Statement(
            "without persistent excitation (set point + bounded τ_d) the augmented tuning keeps "
            "the weights bounded while direct back-propagation drifts (§8.5.1)",
            "book",
            bool(
                all(np.diff(quarters) > 0.02 * quarters[0])
                and z_aug[z_aug.size // 2 :].max() <= 1.1 * z_aug[: z_aug.size // 2].max()
                and z_bp[-1] > 1.5 * z_aug.max()
            ),
            f"backprop ‖Ẑ‖_F at {T_pe / 4:g}, {T_pe / 2:g}, {3 * T_pe / 4:g}, {T_pe:g} s: "
            + ", ".join(f"{v:.3g}" for v in quarters)
            + f"; augmented: max {z_aug[: z_aug.size // 2].max():.3g} (first half), "
            f"{z_aug[z_aug.size // 2 :].max():.3g} (second half)",
        ),
        Statement(
            "the model-free nets track within a factor 3 of Slotine–Li, which uses the "
            "rigid-arm regressor (not the friction)",
            "own",
            bool(min(e2[n] for n in ("FLNN (RBF)", "two-layer NN")) < 3 * e2["Slotine–Li"]),
            f"max |e| over the last 5 s: Slotine–Li {e2['Slotine–Li']:.3g}, FLNN "
            f"{e2['FLNN (RBF)']:.3g}, two-layer {e2['two-layer NN']:.3g} rad",
        ),
        Statement(
            "on the PUMA 560 with an unknown 2 kg payload both nets end well below PD at the "
            "same (Λ, K_v), with bounded weights",
            "own",
            bool(
                all(ep[k] < 0.1 * ep["PD"] for k in ("FLNN (RBF)", "two-layer NN"))
                and all(np.isfinite(z).all() and z[-1] <= 1.2 * z.max() for z in z_puma.values())
            ),
            f"max |e| over the last {T_puma / 2:g} s: PD {ep['PD']:.3g}, Slotine–Li "
            f"{ep['Slotine–Li']:.3g}, FLNN {ep['FLNN (RBF)']:.3g}, two-layer "
            f"{ep['two-layer NN']:.3g} rad; final ‖Ẑ‖_F "
            + ", ".join(f"{k} {z[-1]:.3g}" for k, z in z_puma.items()),
        ),
    ]
    metrics = []
    for key, res in results.items():
        start = res.t[-1] / 2 if key.startswith(("PUMA", "no PE")) else late2
        metrics.append((key, "max |e|, late window [rad]", f"{window_max_error(res, start):.4g}"))
        metrics.append((key, "peak |τ| [N·m]", f"{np.abs(res.torque).max():.4g}"))
        if res.controller_state.shape[1] and "Slotine" not in key:
            metrics.append((key, "final ‖Ẑ‖_F", f"{weight_norm(res)[-1]:.4g}"))
    out = ExampleResult("8-nn", TITLE, results, metrics, statements)
    if out_dir is not None:
        out.files = figures(results, Path(out_dir))
    return out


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


def figures(results: dict, folder: Path) -> list[Path]:
    """errors, torques and weight norms of the two-link and PUMA runs; the no-PE weights
    (plotted at about 2000 samples per line)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for arm in ("two-link", "PUMA 560"):
        runs = {k.split(", ", 1)[1]: r for k, r in results.items()
                if k.startswith(arm + ", ") and "K_v =" not in k}  # fmt: skip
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

        fig, axes = _figure(1, 3.5)
        for name, res in runs.items():
            if name in NN_NAMES:
                k = _every(res)
                axes[0].plot(res.t[k], weight_norm(res)[k], label=name)
        axes[0].set(xlabel="t [s]", ylabel="‖Ẑ‖_F")
        axes[0].grid(True, alpha=0.3)
        axes[0].legend(fontsize="small")
        fig.suptitle(f"{arm}: NN weight norms")
        paths.append(folder / f"{slug}_weights.png")
        fig.savefig(paths[-1], dpi=120)
    fig, axes = _figure(1, 3.5)
    for key in ("no PE, augmented", "no PE, backprop"):
        res = results[key]
        k = _every(res)
        axes[0].plot(res.t[k], weight_norm(res)[k], label=key.split(", ")[1])
    axes[0].set(xlabel="t [s]", ylabel="‖Ẑ‖_F")
    axes[0].grid(True, alpha=0.3)
    axes[0].legend(fontsize="small")
    fig.suptitle("two-link, set point + bounded τ_d (no PE): weight drift")
    paths.append(folder / "no_pe_weights.png")
    fig.savefig(paths[-1], dpi=120)
    return paths
