"""Example 4.4-3: simulation of the PD-gravity controller (book §4.4.5, notes §2, §1.3 C5).

Book set-up: the arm, parameters and reference of ex. 4.4-1 (:mod:`.chapter4_setup`), the law
τ = K_v ė + K_p e + G(q) ((4.88) sign-corrected: the translation prints −K_v ė − K_p e, positive
feedback, notes §5 #16), equal gains on both links, k_p = ω_n², k_v = 2ω_n (4.89) for "several
ω_n" (Fig. 4.4.9). Stated outcomes: tracking improves as ω_n grows; the error is never exactly
zero but stays in a ball around 0 that shrinks with the gain; the DC value of the error is zero
(gravity, the "DC part" of computed torque, is compensated); the torques are smaller at higher
gains (Fig. 4.4.10); the two links' errors differ in size, so larger gains on the inner link are
suggested. ω_n = 50 (k_p = 2500, k_v = 100) is called "quite adequate for many applications".

Lost in the translation: the ω_n values of Fig. 4.4.9 other than 50, the initial state, the
duration, every number.

Documented defaults: ω_n ∈ {10, 20, 50, 100} (the values notes-ch4 §2 uses); rest at q = 0;
10 s (``quick``: 4 s), "steady" = the last reference period (2 s); continuous law evaluated at
every RK stage (the book's CTL inside F), RK4 with 1 ms steps. The printed sign is also run
(from the same start, ω_n = 10) to show that it diverges.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control import Controller, PDGravity, natural_frequency_gains
from ..control.base import tracking_error
from ..model import Robot, gravity
from ..sim import RigidArm, SimulationError, simulate
from . import chapter4_setup as setup
from .result import ExampleResult, Statement

TITLE = "PD-gravity control of the two-link arm for several ω_n"
OMEGAS = (10.0, 20.0, 50.0, 100.0)
STEP = 1e-3

#: notes-ch4 §2 [computed here] (no book numbers): steady max |e| (rad) and max |τ1| (N·m).
NOTES_MAX_ERROR = {10.0: (0.0702, 0.0285), 20.0: (0.0146, 0.0060), 50.0: (0.0022, 0.0009),
                   100.0: (0.0005, 0.0002)}  # fmt: skip
NOTES_MAX_TAU1 = {10.0: 37.28, 20.0: 35.28, 50.0: 34.66, 100.0: 34.58}


@dataclass(frozen=True, eq=False)
class PrintedSignPDGravity(Controller):
    """The translation's (4.78)/(4.88) as printed: τ = −K_v ė − K_p e + G(q) (positive feedback).

    Only to show that the printed sign diverges; use :class:`~armcontrol.control.PDGravity`.
    """

    model: Robot
    kp: float
    kv: float

    def torque(self, t, measurement, reference, state):
        e, ed = tracking_error(measurement, reference)
        return -self.kv * ed - self.kp * e + gravity(self.model, measurement.q)


def label(omega: float) -> str:
    return f"ω_n = {omega:g}"


def simulate_pd_gravity(robot, omega: float, duration: float, law=PDGravity.create):
    """One continuous run with k_p = ω_n², k_v = 2ω_n (4.89), RK4 1 ms, from rest at q = 0."""
    kp, kv = (float(g[0]) for g in natural_frequency_gains(omega))
    q0, qd0 = setup.initial_state()
    return simulate(RigidArm(robot), law(robot, kp, kv), setup.reference(), duration,
                    q0=q0, qd0=qd0, output_interval=STEP, substeps=1)  # fmt: skip


def steady_window(result, period: float = setup.TRAJECTORY_PERIOD) -> np.ndarray:
    """Samples of the last reference period."""
    return result.t >= result.t[-1] - period - 1e-9


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    """Simulate ex. 4.4-3 for every ω_n, check it, and (with ``out_dir``) write the figures."""
    duration = 4.0 if quick else 10.0
    robot = setup.arm()
    runs = {label(w): simulate_pd_gravity(robot, w, duration) for w in OMEGAS}
    try:
        printed = simulate_pd_gravity(
            robot, OMEGAS[0], 2.0,
            law=lambda r, kp, kv: PrintedSignPDGravity(model=r, kp=kp, kv=kv),
        )  # fmt: skip
    except SimulationError as exc:
        printed = exc.result
    runs["printed sign (4.88), ω_n = 10"] = printed

    err = np.array([np.abs(runs[label(w)].error[steady_window(runs[label(w)])]).max(axis=0)
                    for w in OMEGAS])  # fmt: skip
    mean = np.array([runs[label(w)].error[steady_window(runs[label(w)])].mean(axis=0)
                     for w in OMEGAS])  # fmt: skip
    tau = np.array([np.abs(runs[label(w)].torque[steady_window(runs[label(w)])]).max(axis=0)
                    for w in OMEGAS])  # fmt: skip
    dc_ratio = float(np.max(np.abs(mean) / err))
    diverged = printed.info.get("status", "").startswith("stopped")
    printed_peak = float(np.max(np.abs(printed.error)))
    notes_err = np.array([NOTES_MAX_ERROR[w] for w in OMEGAS])
    notes_tau = np.array([NOTES_MAX_TAU1[w] for w in OMEGAS])
    table = "; ".join(f"{w:g}: {setup.fmt(e, 3)}" for w, e in zip(OMEGAS, err, strict=True))

    statements = [
        Statement(
            "tracking improves as ω_n increases; the error stays in a ball around 0 whose "
            "radius shrinks with the gain but is never exactly zero",
            "book",
            bool(np.all(np.diff(err, axis=0) < 0) and np.all(err > 1e-5)),
            f"steady max |e| (rad) per ω_n: {table}",
        ),
        Statement(
            "the DC value of the error is zero (gravity is compensated)",
            "book",
            dc_ratio < 0.01,
            f"|mean e| over the last period ≤ {dc_ratio:.1e} × max |e| (largest over ω_n, joints)",
        ),
        Statement(
            "the torques are smaller at higher gains (Fig. 4.4.10)",
            "book",
            bool(np.all(np.diff(tau, axis=0) < 0)),
            "steady max |τ| (N·m): "
            + "; ".join(f"{w:g}: {setup.fmt(x, 5)}" for w, x in zip(OMEGAS, tau, strict=True)),
        ),
        Statement(
            "the two links' errors differ in size (the inner link's is larger: give it more gain)",
            "book",
            bool(np.all(err[:, 0] > 1.5 * err[:, 1])),
            "steady max |e1| / max |e2| = " + ", ".join(f"{r:.2f}" for r in err[:, 0] / err[:, 1]),
        ),
        Statement(
            "the law as printed, τ = −K_v ė − K_p e + G (4.88), diverges (notes §5 #16)",
            "derived",
            diverged and printed_peak > 10 * setup.AMPLITUDE,
            f"status {printed.info.get('status')!r} at t = {printed.t[-1]:.3f} s, "
            f"max |e| = {printed_peak:.3g} rad",
        ),
        Statement(
            "steady max |e| ≈ (0.0702, 0.0285), (0.0146, 0.0060), (0.0022, 0.0009), "
            "(0.0005, 0.0002) rad and max |τ1| ≈ 37.28, 35.28, 34.66, 34.58 N·m for "
            "ω_n = 10, 20, 50, 100",
            "own",
            bool(np.allclose(err, notes_err, rtol=0.05, atol=5e-5))
            and bool(np.allclose(tau[:, 0], notes_tau, atol=0.05)),
            f"max |e|: {table}; max |τ1|: " + ", ".join(f"{x:.2f}" for x in tau[:, 0]),
        ),
    ]
    metrics = []
    for w, e, m, x in zip(OMEGAS, err, mean, tau, strict=True):
        metrics += [
            (label(w), "max |e|, last period [rad]", setup.fmt(e)),
            (label(w), "mean e, last period [rad]", setup.fmt(m, 2)),
            (label(w), "max |τ|, last period [N·m]", setup.fmt(x, 5)),
        ]
    metrics.append(("printed sign, ω_n = 10", "max |e| before stop [rad]", f"{printed_peak:.3g}"))
    outcome = ExampleResult(
        example="4.4-3",
        title=TITLE,
        results=runs,
        metrics=metrics,
        statements=statements,
        notes=[
            "ω_n = 10, 20, 50, 100 are documented defaults (the book names only ω_n = 50)",
            "initial state q(0) = q̇(0) = 0 and the duration are documented defaults",
        ],
    )
    if out_dir is not None:
        folder = Path(out_dir)
        chosen = {k: runs[label(w)] for k, w in zip(map(label, OMEGAS), OMEGAS, strict=True)}
        outcome.files = [
            comparison_figure(chosen, "error", folder / "errors.png",
                              "Ex. 4.4-3: PD-gravity tracking errors (Fig. 4.4.9)", "e"),
            comparison_figure(chosen, "torque", folder / "torques.png",
                              "Ex. 4.4-3: PD-gravity torques (Fig. 4.4.10)", "τ"),
        ]  # fmt: skip
    return outcome


def comparison_figure(runs: dict, quantity: str, path: Path, title: str, symbol: str) -> Path:
    """One axes per joint, one line per run, of ``result.<quantity>`` ("error" or "torque")."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    unit = "rad" if quantity == "error" else "N·m"
    fig = Figure(figsize=(8.0, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 1, sharex=True)
    for j, ax in enumerate(axes):
        for name, res in runs.items():
            ax.plot(res.t, getattr(res, quantity)[:, j], label=name, lw=1)
        ax.set_ylabel(f"{symbol}{j + 1} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
