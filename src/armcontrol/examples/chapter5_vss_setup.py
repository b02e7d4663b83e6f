"""The set-up shared by the variable-structure and saturation examples 5.3-2 … 5.3-6.

Common ch. 5 data (text lines 4050–4062, notes-ch5-6.md §2): the two-link planar arm of ex. 3.2-2,
m1 = m2 = 1 kg, a1 = a2 = 1 m, g = 9.8 (parameter set "ex5.2-1"); q_d = [sin t, cos t] (5.38).
The nominal model is the examples' crude estimate M̂ = 6I, V̂_m = 0, Ĝ = 0 ((5.140), (5.148);
ex. 5.3-2/5.3-3 state none, the same one is used, as the notes' computed numbers do).

The translation states no initial state, duration, step or solver. Documented defaults: start
on the reference, q(0) = q_d(0) = [0, 1], q̇(0) = q̇_d(0) = [1, 0] (e(0) = ė(0) = 0, which the
text states for ex. 5.3-1 and 5.3-5); 6.3 s (about one period 2π of q_d) unless an example says
otherwise.
Sign (discontinuous) laws run in digital mode, zero-order hold, period T = 10⁻⁴ s (``quick``:
2·10⁻⁴ s) with one RK4 step per period; sat(s/φ) with φ = 10⁻³ is stiff inside the layer
(slope K/φ), so it runs continuous with scipy's LSODA; tanh and the saturation-type laws run
with fixed-step RK4.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..control.robust.nominal_model import ConstantInertiaNominal
from ..model.arms.two_link import two_link_planar
from ..sim import RigidArm, simulate
from ..sim.metrics import control_total_variation, max_error
from ..trajectory import Sinusoid
from .chapter4_setup import fmt as fmt  # re-exported: examples call setup.fmt
from .declaration import Claim, Metric, Run
from .run_figures import slug

LAMBDA = 5.0
NOMINAL_INERTIA = 6.0
DURATION = 6.3  # s, about one period 2π of q_d (a whole number of sample periods)


def arm():
    """The ch. 5 two-link arm (m = a = 1, g = 9.8)."""
    return two_link_planar("ex5.2-1")


def reference() -> Sinusoid:
    """(5.38) q_d = [sin t, cos t]."""
    return Sinusoid.create([0.0, 0.0], 1.0, 2.0 * math.pi, phase=[0.0, 0.5 * math.pi])


def nominal() -> ConstantInertiaNominal:
    """(5.140)/(5.148): M̂ = 6I, V̂_m = 0, Ĝ = 0."""
    return ConstantInertiaNominal.create(NOMINAL_INERTIA, n=2)


def initial_state() -> tuple[np.ndarray, np.ndarray]:
    """The documented default: on the reference, q(0) = [0, 1], q̇(0) = [1, 0]."""
    return np.array([0.0, 1.0]), np.array([1.0, 0.0])


def sign_period(quick: bool) -> float:
    return 2e-4 if quick else 1e-4


def run(controller, duration: float, mode: str, *, quick: bool = False, robot=None):
    """Simulate ``controller`` on the ch. 5 arm from the default state.

    ``mode``: "digital" (T of :func:`sign_period`), "stiff" (continuous, LSODA, 1 ms logging),
    "rk4" (continuous RK4, 0.5 ms steps, 1 ms logging) or "digital-coarse" (T = 0.5 ms).
    """
    q0, qd0 = initial_state()
    plant = RigidArm(robot if robot is not None else arm())
    common: dict[str, Any] = dict(q0=q0, qd0=qd0)
    kw: dict[str, Any]
    if mode == "digital":
        kw = dict(period=sign_period(quick), substeps=1)
    elif mode == "digital-coarse":
        kw = dict(period=5e-4, substeps=1)
    elif mode == "stiff":
        kw = dict(method="LSODA", output_interval=1e-3, rtol=1e-7, atol=1e-9)
    elif mode == "rk4":
        kw = dict(output_interval=1e-3, substeps=2)
    else:
        raise ValueError(f"mode must be digital, digital-coarse, stiff or rk4, got {mode!r}")
    return simulate(plant, controller, reference(), duration, **common, **kw)


def chattering(result) -> np.ndarray:
    """Control total variation per second of run, per joint (sim.metrics)."""
    return control_total_variation(result) / float(result.t[-1] - result.t[0])


def error_peak(result, start: float = 0.0) -> np.ndarray:
    return max_error(result, start=start)


def vss_run(key: str, label: str, controller, duration, mode: str) -> Run:
    """A declared run of ``controller()`` for ``duration(quick)`` s in ``mode`` (:func:`run`)."""
    return Run(key, lambda quick: run(controller(), duration(quick), mode, quick=quick), label)


def figures(m, out_dir) -> list[Path]:
    """errors and torques figures of every run, named after the run's label."""
    from ..sim.figures import torques, tracking_errors

    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    robot = arm()
    paths = []
    for key, result in m.runs.items():
        for kind, draw in (("errors", tracking_errors), ("torques", torques)):
            path = folder / f"{slug(m.labels[key])}_{kind}.png"
            draw(result, robot, path=path)
            paths.append(path)
    return paths


def last_periods(result) -> tuple[np.ndarray, np.ndarray]:
    """max |e| over the last-but-one and the last period 2π of q_d (the error is periodic
    once the transient is over)."""
    end, period = float(result.t[-1]), 2.0 * np.pi
    e, t = np.abs(result.error), result.t
    previous = e[(t >= end - 2 * period) & (t < end - period)].max(axis=0)
    return previous, e[t >= end - period].max(axis=0)


#: The saturation-type examples' runs: without the robust term, ε = 1, ε = 0.1.
SATURATION_KEYS = {"no_vr": "no v_r", "eps_1": "eps=1", "eps_0_1": "eps=0.1"}


def ultimate_bound_claims(layer: str) -> tuple[Claim, Claim]:
    """The saturation-type examples' two checks on the runs of :data:`SATURATION_KEYS`: the
    error is ultimately bounded (the last period no worse than the one before, book), and
    the bound shrinks as ε decreases (derived; ``layer`` names the robust term's layer). They
    read ``m.halves`` (:func:`last_periods` per run key)."""

    def bounded(m):
        holds = all(np.all(h[1] <= 1.02 * h[0] + 1e-4) for h in m.halves.values())
        return holds, "; ".join(
            f"{m.labels[k]}: max |e| previous period {fmt(h[0])}, last period {fmt(h[1])} rad"
            for k, h in m.halves.items()
        )

    def ordered(m):
        late = {k: h[1] for k, h in m.halves.items()}
        holds = np.all(late["no_vr"] > late["eps_1"]) and np.all(late["eps_1"] > late["eps_0_1"])
        return holds, "max |e| over the last period: " + ", ".join(
            f"{m.labels[k]} {fmt(v)}" for k, v in late.items()
        )

    return (
        Claim(
            "ultimately_bounded",
            "the errors are ultimately bounded (long runs): the last period is no worse than "
            "the one before",
            "book",
            bounded,
        ),
        Claim(
            "bound_shrinks_with_eps",
            f"the ultimate bound shrinks as ε decreases ({layer})",
            "derived",
            ordered,
        ),
    )


def saturation_metrics() -> tuple[Metric, ...]:
    """max |e|, max |e| over the last period and max |τ| of every saturation-type run."""
    return tuple(row for k, label in SATURATION_KEYS.items() for row in _saturation_rows(k, label))


def _saturation_rows(k: str, label: str) -> tuple[Metric, ...]:
    return (
        Metric(label, "max |e| [rad]", lambda m: fmt(error_peak(m.runs[k]))),
        Metric(label, "max |e|, last period [rad]", lambda m: fmt(m.halves[k][1])),
        Metric(label, "max |τ| [N·m]", lambda m: fmt(np.abs(m.runs[k].torque).max(axis=0))),
    )


def vss_metrics(runs) -> tuple[Metric, ...]:
    """The variable-structure examples' table: max |e|, max |τ| and TV(τ)/s of every run."""
    return tuple(row for r in runs for row in _vss_rows(r.key, r.label))


def _vss_rows(k: str, label: str) -> tuple[Metric, ...]:
    return (
        Metric(label, "max |e| [rad]", lambda m: fmt(error_peak(m.runs[k]))),
        Metric(label, "max |τ| [N·m]", lambda m: fmt(np.abs(m.runs[k].torque).max(axis=0))),
        Metric(label, "TV(τ)/s [N·m/s]", lambda m: fmt(chattering(m.runs[k]))),
    )
