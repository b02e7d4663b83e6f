"""Robust and adaptive control against fixed computed torque on one mismatched arm (ch. 4–6).

The question chapters 5 and 6 answer: what to do when the model is wrong. One batch run
(:func:`armcontrol.sim.batch.run_batch`, local worker processes) simulates every controller on
every plant; the plants are the chapter-6 two-link arm (l₁ = l₂ = 1 m, m₁ = 0.8, m₂ = 2.3 kg)
carrying a point payload at the tip of 0, 0.5, 1 or 2 kg that **no controller knows**; the
reference is ch. 6's q_d1 = q_d2 = sin t (6.16); each run starts at rest at q = 0, digital
control at 1 kHz, RK4 with 5 sub-steps, 12 s, metrics on the last 4 s.

Controllers, all built on the payload-free nominal arm, with error bandwidths alike (poles at
about −10 1/s):

* ``CT``: computed torque with a PD loop, K_p = 100, K_v = 20 (4.34) — the fixed-model baseline;
* ``SMC-BL``: Slotine's sliding mode (thm 5.3-2), Λ = 10, K from the gain condition (5.116)
  with the element-wise bounds (5.118) of the 2 kg plant against the nominal arm over joint
  space (:func:`~armcontrol.control.robust.sliding_mode.design_switching_gain`, |e| ≤ 0.2,
  |ė| ≤ 1), sat(s/φ) with φ from the sampled boundary layer's stability, K T/(φ μ_min) = 0.6
  (a thinner layer chatters at 1 kHz);
* ``Slotine–Li``: the adaptive law of table 6.2 estimating the link masses (θ = (m₁, m₂); the
  tip payload is a point mass where m₂ sits, so θ* = (0.8, 2.3 + payload)), Λ = 10,
  K_v = 20, Γ = 20 I, θ̂(0) the nominal masses.

Dawson's saturation-type law (thm 5.3-5) is left out: with ρ from the same worst-case bounds
its robust term starts in the kN m range on this 3 kg arm and the 1 kHz loop diverges within a
few milliseconds for every ε tried (0.1 to 5); ex. 5.3-6 runs it at 0.5 ms.

The claims ("own": the book poses the question but gives no such experiment) are judged from
the runs' metrics over the last 4 s; the verdict (``armcontrol example ch5-6-mismatch``) prints
the numbers. :func:`example` declares it, the twelve runs made as one batch.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache, partial
from pathlib import Path
from typing import Any

import numpy as np

from ..sim.batch import Scenario, run_batch
from .declaration import Claim, Example, Metric, Run

TITLE = "Robust and adaptive vs fixed computed torque, payload unknown to every controller"
#: Payload (kg) → its key in run keys.
PAYLOADS = {0.0: "0kg", 0.5: "0_5kg", 1.0: "1kg", 2.0: "2kg"}
#: Controller key → name.
CONTROLLERS = {"ct": "CT", "smc_bl": "SMC-BL", "slotine_li": "Slotine–Li"}
DURATION, QUICK_DURATION, WINDOW = 12.0, 8.0, 4.0
PERIOD = 1e-3


def nominal_arm():
    from ..model.arms.two_link import two_link_planar

    return two_link_planar("ex6.2-1")


def reference():
    from ..trajectory import Sinusoid

    return Sinusoid.create([0.0, 0.0], amplitude=1.0, period=2 * np.pi)


@cache
def controller(name: str):
    """The controller ``name`` (a name of :data:`CONTROLLERS`), on the nominal arm (module
    docstring).

    Built once per process (controllers are immutable values): the sliding mode's gain comes
    from element-wise bounds sampled over joint space, which every run would otherwise redo."""
    model = nominal_arm()
    worst = model.with_payload(max(PAYLOADS))
    if name == "CT":
        from ..control import ComputedTorquePD

        return ComputedTorquePD.create(model, kp=100.0, kv=20.0)
    if name == "SMC-BL":
        from ..control.robust import (
            ReferenceBounds,
            SlotineSlidingMode,
            design_switching_gain,
            elementwise_bounds,
            inertia_eigenvalue_bounds,
        )

        bounds = elementwise_bounds(worst, model)
        k = design_switching_gain(
            bounds,
            ReferenceBounds.create(1.0, 1.0, 2),
            10.0,
            1.0,
            error_bound=0.2,
            rate_bound=1.0,
        )
        mu_min, _ = inertia_eigenvalue_bounds(worst)
        width = float(k.max()) * PERIOD / (0.6 * mu_min)  # K T / (φ μ_min) = 0.6 < 2
        return SlotineSlidingMode.create(model, 10.0, k, "saturation", width=width)
    if name == "Slotine–Li":
        from ..control.adaptive import LinearParametrisation, SlotineLi

        return SlotineLi.create(LinearParametrisation.link_masses(model), 10.0, 20.0, 20.0)
    raise ValueError(f"controller must be one of {tuple(CONTROLLERS.values())}, got {name!r}")


def _duration(quick: bool) -> float:
    return QUICK_DURATION if quick else DURATION


def run_key(controller: str, payload: float) -> str:
    """The key of the run of ``controller`` (a key of :data:`CONTROLLERS`) at ``payload`` kg."""
    return f"{controller}_{PAYLOADS[payload]}"


#: Run key → (controller name, payload), in the batch's order (payload by payload).
PLAN = {
    run_key(c, p): (name, p) for p in PAYLOADS for c, name in CONTROLLERS.items()
}  # fmt: skip


def scenario(key: str, quick: bool) -> Scenario:
    """The batch scenario of run ``key``."""
    name, payload = PLAN[key]
    return Scenario(index=list(PLAN).index(key), label=name, payload_mass=payload,
                    settings=(("duration", _duration(quick)),))  # fmt: skip


def run_scenario(scenario: Scenario):
    """One run of the batch: the scenario's controller on the arm with its payload."""
    from ..sim import RigidArm, simulate

    settings: dict[str, Any] = dict(scenario.settings)  # Scenario types its values as object
    plant = RigidArm(nominal_arm().with_payload(scenario.payload_mass))
    return simulate(
        plant,
        controller(scenario.label),
        reference(),
        settings["duration"],
        q0=np.zeros(2),
        period=PERIOD,
        substeps=5,
    )


def _run(key: str) -> Run:
    name, payload = PLAN[key]
    label = f"{name}, payload {payload:g} kg"
    return Run(key, lambda quick: run_scenario(scenario(key, quick)), label)


def batch(runs: Sequence[Run], quick: bool, workers: int | None = None) -> dict:
    """Every run as one batch (:func:`~armcontrol.sim.batch.run_batch`, ``workers`` local
    processes, default every core); each result's ``info["batch"]`` says how it ran, a run the
    batch did not complete its status in ``info["batch_status"]``."""
    done = run_batch(run_scenario, [scenario(r.key, quick) for r in runs], workers=workers,
                     progress=False, metrics=window_metrics, keep_results=True)  # fmt: skip
    how = f"{len(done.runs)} runs on {done.workers} {done.backend} worker(s)"
    out = {}
    for run, record in zip(runs, done.runs, strict=True):
        if record.result is None:
            raise RuntimeError(f"{run.label}: {record.status}: {record.message}")
        record.result.info["batch"] = how
        if record.status != "completed":
            record.result.info["batch_status"] = f"{record.status}: {record.message}"
        out[run.key] = record.result
    return out


def window_metrics(result) -> dict[str, float]:
    """Max and RMS |e| over the last :data:`WINDOW` s, peak |τ|, torque total variation."""
    t = result.t
    late = t >= t[-1] - WINDOW
    e = np.abs(result.error[late])
    return {
        "max_error": float(e.max()),
        "rms_error": float(np.sqrt(np.mean(e**2))),
        "peak_torque": float(np.abs(result.torque).max()),
        "control_total_variation": float(np.abs(np.diff(result.torque, axis=0)).sum()),
    }


def measure(m) -> dict:
    """Each run's :func:`window_metrics` (``m.table[key]``) and the largest error by controller
    and payload (``m.error[controller][payload]``)."""
    table = {key: window_metrics(result) for key, result in m.runs.items()}
    error = {c: {p: table[run_key(c, p)]["max_error"] for p in PAYLOADS} for c in CONTROLLERS}
    return {"table": table, "error": error}


UNKNOWN = tuple(p for p in PAYLOADS if p > 0)


def _beats_ct(controller: str) -> Claim:
    name = CONTROLLERS[controller]

    def predicate(m):
        ratios = [m.error["ct"][p] / m.error[controller][p] for p in UNKNOWN]
        return all(r > 1.0 for r in ratios), (
            f"max |e| ratio CT / {name}: " + ", ".join(f"{r:.3g}" for r in ratios)
        )

    return Claim(
        f"{controller}_beats_ct",
        f"{name} tracks better than fixed computed torque at every unknown payload "
        f"({', '.join(f'{p:g}' for p in UNKNOWN)} kg)",
        "own",
        predicate,
    )


def _ct_degrades(m):
    ct = list(m.error["ct"].values())
    return bool(np.all(np.diff(ct) > 0)), (
        "CT max |e|: " + ", ".join(f"{e:.3g}" for e in ct) + " rad"
    )


def _adaptive_flat(m):
    sl = list(m.error["slotine_li"].values())
    return max(sl) < 10 * min(sl) + 1e-6, (
        "Slotine–Li max |e|: " + ", ".join(f"{e:.3g}" for e in sl) + " rad"
    )


def _mass_estimates(m):
    final = {p: m.runs[run_key("slotine_li", p)].controller_state[-1] for p in PAYLOADS}
    errors = [abs(final[p][1] - (2.3 + p)) for p in PAYLOADS]
    return max(errors) < 0.05 * (2.3 + max(PAYLOADS)), ", ".join(
        f"{p:g} kg: m̂ = ({final[p][0]:.3f}, {final[p][1]:.3f})" for p in PAYLOADS
    )


CLAIMS = (
    _beats_ct("smc_bl"),
    _beats_ct("slotine_li"),
    Claim(
        "ct_degrades", "fixed computed torque degrades as the unknown payload grows", "own",
        _ct_degrades,
    ),
    Claim(
        "adaptive_error_flat",
        "the adaptive law's error does not grow with the payload (it learns it): its largest "
        "within 10× of its smallest",
        "own",
        _adaptive_flat,
    ),
    Claim(
        "mass_estimates",
        "the adaptive law's mass estimates approach the true ones, m̂₂ → 2.3 kg + payload",
        "own",
        _mass_estimates,
    ),
)  # fmt: skip


def _metrics() -> list[Metric]:
    def row(key, quantity, name):
        return Metric(_run(key).label, quantity, lambda m: f"{m.table[key][name]:.3g}")

    return [
        r
        for key in PLAN
        for r in (
            row(key, f"max |e| last {WINDOW:g} s (rad)", "max_error"),
            row(key, "peak |τ| (N m)", "peak_torque"),
            row(key, "control total variation (N m)", "control_total_variation"),
        )
    ]


def _batch_note(m) -> str:
    (how,) = {r.info["batch"] for r in m.runs.values()}
    unfinished = [f"{m.labels[k]}: {r.info['batch_status']}" for k, r in m.runs.items()
                  if "batch_status" in r.info]  # fmt: skip
    return f"one batch: {how}" + ("; not completed: " + "; ".join(unfinished) if unfinished else "")


def _figure(m, folder: Path) -> list[Path]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    folder.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for c, name in CONTROLLERS.items():
        ax.semilogy(list(PAYLOADS), list(m.error[c].values()), "o-", label=name)
    ax.set_xlabel("payload unknown to the controller (kg)")
    ax.set_ylabel(f"max |e| over the last {WINDOW:g} s (rad)")
    ax.set_title(TITLE, fontsize=9)
    ax.legend()
    path = folder / "mismatch_comparison.png"
    fig.savefig(path, dpi=110)
    return [path]


def example(workers: int | None = None) -> Example:
    """The comparison as a declaration, its runs made as one batch on ``workers`` processes
    (default every core)."""
    return Example(
        id="ch5-6-mismatch",
        title=TITLE,
        runs=tuple(_run(key) for key in PLAN),
        claims=CLAIMS,
        measure=measure,
        metrics=_metrics(),
        notes=(_batch_note,),
        figures=_figure,
        batch=partial(batch, workers=workers),
    )


EXAMPLE = example()
