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
  (a thinner layer chatters at 1 kHz: total variation 5e6 N m with φ = 0.05);
* ``Slotine–Li``: the adaptive law of table 6.2 estimating the link masses (θ = (m₁, m₂); the
  tip payload is a point mass where m₂ sits, so θ* = (0.8, 2.3 + payload)), Λ = 10,
  K_v = 20, Γ = 20 I, θ̂(0) the nominal masses.

Dawson's saturation-type law (thm 5.3-5) is left out: with ρ from the same worst-case bounds
(ρ ≈ 68 + 1158‖x‖ + 366‖x‖² N m) its robust term starts at ~1.6 kN m on this 3 kg arm and the
1 kHz loop diverges within 5 ms for every ε tried (0.1 to 5); ex. 5.3-6 runs it at 0.5 ms.

Statements ("own": the book poses the question but gives no such experiment) are generated from
the batch's per-run metrics.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np

from ..sim.batch import Scenario, run_batch
from .result import ExampleResult, Statement

TITLE = "Robust and adaptive vs fixed computed torque, payload unknown to every controller"
PAYLOADS = (0.0, 0.5, 1.0, 2.0)
CONTROLLERS = ("CT", "SMC-BL", "Slotine–Li")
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
    """The controller ``name`` of :data:`CONTROLLERS`, on the nominal arm (module docstring).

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
    raise ValueError(f"controller must be one of {CONTROLLERS}, got {name!r}")


def scenarios(duration: float) -> list[Scenario]:
    out = []
    for payload in PAYLOADS:
        for name in CONTROLLERS:
            out.append(
                Scenario(
                    index=len(out),
                    label=name,
                    payload_mass=payload,
                    settings={"duration": duration},
                )
            )
    return out


def run_scenario(scenario: Scenario):
    """One run of the batch: the scenario's controller on the arm with its payload."""
    from ..sim import RigidArm, simulate

    settings = dict(scenario.settings)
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


def run(out_dir=None, quick: bool = False, workers: int | None = None) -> ExampleResult:
    """Run the whole comparison as one batch and judge it."""
    duration = QUICK_DURATION if quick else DURATION
    batch = run_batch(
        run_scenario,
        scenarios(duration),
        workers=workers,
        progress=False,
        metrics=window_metrics,
        keep_results=True,
    )
    table = {}
    rows = []
    results = {}
    for record in batch.runs:
        m = record.metrics
        key = (record.scenario.label, record.scenario.payload_mass)
        table[key] = m
        run_name = f"{key[0]}, payload {key[1]:g} kg"
        results[run_name] = record.result
        if record.status != "completed":
            rows.append((run_name, "status", f"{record.status}: {record.message}"))
        rows += [
            (run_name, f"max |e| last {WINDOW:g} s (rad)", f"{m['max_error']:.3g}"),
            (run_name, "peak |τ| (N m)", f"{m['peak_torque']:.3g}"),
            (run_name, "control total variation (N m)", f"{m['control_total_variation']:.3g}"),
        ]
    statements = []
    for name in CONTROLLERS[1:]:
        ratios = [
            table[("CT", p)]["max_error"] / table[(name, p)]["max_error"] for p in PAYLOADS[1:]
        ]
        statements.append(
            Statement(
                f"{name} tracks better than fixed computed torque at every unknown payload "
                f"({', '.join(f'{p:g}' for p in PAYLOADS[1:])} kg)",
                "own",
                all(r > 1.0 for r in ratios),
                "max |e| ratio CT / " + name + ": " + ", ".join(f"{r:.3g}" for r in ratios),
            )
        )
    ct = [table[("CT", p)]["max_error"] for p in PAYLOADS]
    statements.append(
        Statement(
            "fixed computed torque degrades as the unknown payload grows",
            "own",
            bool(np.all(np.diff(ct) > 0)),
            "CT max |e|: " + ", ".join(f"{e:.3g}" for e in ct) + " rad",
        )
    )
    sl = [table[("Slotine–Li", p)]["max_error"] for p in PAYLOADS]
    statements.append(
        Statement(
            "the adaptive law's error does not grow with the payload (it learns it)",
            "own",
            max(sl) < 10 * min(sl) + 1e-6,
            "Slotine–Li max |e|: " + ", ".join(f"{e:.3g}" for e in sl) + " rad",
        )
    )
    final = {}
    for record in batch.runs:
        if record.scenario.label == "Slotine–Li" and record.result is not None:
            final[record.scenario.payload_mass] = record.result.controller_state[-1]
    errors = [abs(final[p][1] - (2.3 + p)) for p in PAYLOADS]
    statements.append(
        Statement(
            "the adaptive law's mass estimates approach the true ones, m̂₂ → 2.3 kg + payload",
            "own",
            max(errors) < 0.05 * (2.3 + max(PAYLOADS)),
            ", ".join(f"{p:g} kg: m̂ = ({final[p][0]:.3f}, {final[p][1]:.3f})" for p in PAYLOADS),
        )
    )
    files = []
    if out_dir is not None:
        files = _figure(batch, Path(out_dir))
    return ExampleResult(
        example="ch5-6-mismatch",
        title=TITLE,
        results=results,
        metrics=rows,
        statements=statements,
        files=files,
        notes=[f"one batch: {len(batch.runs)} runs on {batch.workers} {batch.backend} worker(s)"],
    )


def _figure(batch, folder: Path) -> list[Path]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    folder.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for name in CONTROLLERS:
        runs = [r for r in batch.runs if r.scenario.label == name]
        ax.semilogy(
            [r.scenario.payload_mass for r in runs],
            [r.metrics["max_error"] for r in runs],
            "o-",
            label=name,
        )
    ax.set_xlabel("payload unknown to the controller (kg)")
    ax.set_ylabel(f"max |e| over the last {WINDOW:g} s (rad)")
    ax.set_title(TITLE, fontsize=9)
    ax.legend()
    path = folder / "mismatch_comparison.png"
    fig.savefig(path, dpi=110)
    return [path]
