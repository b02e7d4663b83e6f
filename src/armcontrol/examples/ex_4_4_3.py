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
from .declaration import Claim, Example, Metric, Run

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


def key(omega: float) -> str:
    """The run's key: "omega_10" for ω_n = 10."""
    return f"omega_{omega:g}"


def simulate_pd_gravity(robot, omega: float, duration: float, law=PDGravity.create):
    """One continuous run with k_p = ω_n², k_v = 2ω_n (4.89), RK4 1 ms, from rest at q = 0."""
    kp, kv = (float(g[0]) for g in natural_frequency_gains(omega))
    q0, qd0 = setup.initial_state()
    return simulate(RigidArm(robot), law(robot, kp, kv), setup.reference(), duration,
                    q0=q0, qd0=qd0, output_interval=STEP, substeps=1)  # fmt: skip


def steady_window(result, period: float = setup.TRAJECTORY_PERIOD) -> np.ndarray:
    """Samples of the last reference period."""
    return result.t >= result.t[-1] - period - 1e-9


def _run(omega: float) -> Run:
    return Run(
        key(omega),
        lambda quick: simulate_pd_gravity(setup.arm(), omega, 4.0 if quick else 10.0),
        label(omega),
    )


def simulate_printed_sign(quick: bool):
    """The printed sign from the same start, ω_n = 10, 2 s (it stops when it diverges)."""
    try:
        return simulate_pd_gravity(
            setup.arm(), OMEGAS[0], 2.0,
            law=lambda r, kp, kv: PrintedSignPDGravity(model=r, kp=kp, kv=kv),
        )  # fmt: skip
    except SimulationError as exc:
        return exc.result


def measure(m) -> dict:
    steady = [m.runs[key(w)] for w in OMEGAS]
    windows = [r.error[steady_window(r)] for r in steady]
    err = np.array([np.abs(e).max(axis=0) for e in windows])
    mean = np.array([e.mean(axis=0) for e in windows])
    tau = np.array([np.abs(r.torque[steady_window(r)]).max(axis=0) for r in steady])
    printed = m.runs["printed_sign"]
    return {
        "err": err,
        "mean": mean,
        "tau": tau,
        "dc_ratio": float(np.max(np.abs(mean) / err)),
        "printed": printed,
        "diverged": printed.info.get("status", "").startswith("stopped"),
        "printed_peak": float(np.max(np.abs(printed.error))),
        "table": "; ".join(f"{w:g}: {setup.fmt(e, 3)}" for w, e in zip(OMEGAS, err, strict=True)),
    }


def _own_numbers(m):
    notes_err = np.array([NOTES_MAX_ERROR[w] for w in OMEGAS])
    notes_tau = np.array([NOTES_MAX_TAU1[w] for w in OMEGAS])
    holds = np.allclose(m.err, notes_err, rtol=0.05, atol=5e-5) and np.allclose(
        m.tau[:, 0], notes_tau, atol=0.05
    )
    return holds, f"max |e|: {m.table}; max |τ1|: " + ", ".join(f"{x:.2f}" for x in m.tau[:, 0])


def _metrics(i: int, omega: float) -> list[Metric]:
    name = label(omega)
    return [
        Metric(name, "max |e|, last period [rad]", lambda m: setup.fmt(m.err[i])),
        Metric(name, "mean e, last period [rad]", lambda m: setup.fmt(m.mean[i], 2)),
        Metric(name, "max |τ|, last period [N·m]", lambda m: setup.fmt(m.tau[i], 5)),
    ]


def figures(m, folder: Path) -> list[Path]:
    """errors.png, torques.png (Fig. 4.4.9, 4.4.10): every ω_n."""
    chosen = {label(w): m.runs[key(w)] for w in OMEGAS}
    return [
        comparison_figure(chosen, "error", folder / "errors.png",
                          "Ex. 4.4-3: PD-gravity tracking errors (Fig. 4.4.9)", "e"),
        comparison_figure(chosen, "torque", folder / "torques.png",
                          "Ex. 4.4-3: PD-gravity torques (Fig. 4.4.10)", "τ"),
    ]  # fmt: skip


EXAMPLE = Example(
    id="4.4-3",
    title=TITLE,
    runs=(
        *(_run(w) for w in OMEGAS),
        Run("printed_sign", simulate_printed_sign, "printed sign (4.88), ω_n = 10"),
    ),
    measure=measure,
    claims=(
        Claim(
            "error_shrinks_with_gain",
            "tracking improves as ω_n increases; the error stays in a ball around 0 whose "
            "radius shrinks with the gain but is never exactly zero",
            "book",
            lambda m: (
                np.all(np.diff(m.err, axis=0) < 0) and np.all(m.err > 1e-5),
                f"steady max |e| (rad) per ω_n: {m.table}",
            ),
        ),
        Claim(
            "zero_dc_error",
            "the DC value of the error is zero (gravity is compensated)",
            "book",
            lambda m: (
                m.dc_ratio < 0.01,
                f"|mean e| over the last period ≤ {m.dc_ratio:.1e} × max |e| "
                "(largest over ω_n, joints)",
            ),
        ),
        Claim(
            "smaller_torques",
            "the torques are smaller at higher gains (Fig. 4.4.10)",
            "book",
            lambda m: (
                np.all(np.diff(m.tau, axis=0) < 0),
                "steady max |τ| (N·m): "
                + "; ".join(
                    f"{w:g}: {setup.fmt(x, 5)}" for w, x in zip(OMEGAS, m.tau, strict=True)
                ),
            ),
        ),
        Claim(
            "links_differ",
            "the two links' errors differ in size (the inner link's is larger: give it more gain)",
            "book",
            lambda m: (
                np.all(m.err[:, 0] > 1.5 * m.err[:, 1]),
                "steady max |e1| / max |e2| = "
                + ", ".join(f"{r:.2f}" for r in m.err[:, 0] / m.err[:, 1]),
            ),
        ),
        Claim(
            "printed_sign_diverges",
            "the law as printed, τ = −K_v ė − K_p e + G (4.88), diverges (notes §5 #16)",
            "derived",
            lambda m: (
                m.diverged and m.printed_peak > 10 * setup.AMPLITUDE,
                f"status {m.printed.info.get('status')!r} at t = {m.printed.t[-1]:.3f} s, "
                f"max |e| = {m.printed_peak:.3g} rad",
            ),
        ),
        Claim(
            "own_numbers",
            "steady max |e| ≈ (0.0702, 0.0285), (0.0146, 0.0060), (0.0022, 0.0009), "
            "(0.0005, 0.0002) rad and max |τ1| ≈ 37.28, 35.28, 34.66, 34.58 N·m for "
            "ω_n = 10, 20, 50, 100",
            "own",
            _own_numbers,
        ),
    ),
    metrics=(
        *(row for i, w in enumerate(OMEGAS) for row in _metrics(i, w)),
        Metric(
            "printed sign, ω_n = 10", "max |e| before stop [rad]", lambda m: f"{m.printed_peak:.3g}"
        ),
    ),
    notes=(
        "ω_n = 10, 20, 50, 100 are documented defaults (the book names only ω_n = 50)",
        "initial state q(0) = q̇(0) = 0 and the duration are documented defaults",
    ),
    figures=figures,
)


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
