"""Example 4.4-4: classical independent-joint control and torque saturation (book §4.4.6, notes §2).

Book set-up: the arm and reference of ex. 4.4-1 (:mod:`.chapter4_setup`), arm dynamics only (no
actuator dynamics, gear ratio 1).
(a) PD on each joint, τ = K_v ė + K_p e ((4.103) sign-corrected: the translation prints
−K_v ė − K_p e, notes §5 #18), k_p = ω_n², k_v = 2ω_n (4.104), several ω_n (Fig. 4.4.13):
k_p = 100, k_v = 20 is "very bad"; the high-gain case (c) is much better, higher gains reduce the
error further; a DC error is present in all cases (gravity is neglected), unlike ex. 4.4-3.
(b) PID, τ = K_v ė + K_p e + K_i ∫e dt ((4.105) sign-corrected), repeating Fig. 4.4.13(c) with
k_i = 1000: after a few periods the DC error goes to 0; convergence takes a while and the result
is still worse than PD-gravity (ex. 4.4-3) with the same PD gains; the torque shows wild action
near t = 0 with a maximum positive excursion of 78 N·m.
(c) saturation τ_max = 35, τ_min = −35 N·m on both joints (4.106): results "very bad"; with
saturation PD is less bad than PID (windup). Anti-windup is deferred to §4.5 (problem 4.5-4).

Lost in the translation: the ω_n of Fig. 4.4.13(b), (c) and hence the PID's PD gains, the initial
state, the duration, every number (except 78 N·m).

Documented defaults: panels (a)–(c) are ω_n = 10, 20, 50 (notes-ch4 §2); PID and saturation use
ω_n = 50 (k_p = 2500, k_v = 100; with ω_n = 10, k_i = 1000 would break the Routh bound (4.102));
rest at q = 0; PD and saturation runs 10 s (``quick``: 6 s), PID and its PD-gravity comparison
20 s (``quick``: 10 s); "steady" = the last reference period (2 s); continuous laws evaluated at
every RK stage, RK4 1 ms, saturation by :class:`~armcontrol.sim.Actuation` (torque_limit = 35).
Problem 4.5-4's anti-windup is also run, as this implementation's own numbers: the digital
:class:`~armcontrol.control.AntiWindupPID` (corrected (4.113), a₀ = 0) at T = 1 ms, against the
same digital PID without anti-windup.

From the default initial state two book statements are **not reproduced**: the 78 N·m torque
peak (here the peak is τ2(0) = k_p e2(0), set by the unstated initial state and gains) and the
"very bad" saturated runs (the steady tracking torque lies just under the limit, so saturation
acts only in the start-up transient). The verdict says so, with the measured numbers.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..control import (
    AntiWindupPID,
    ClassicalJointPD,
    ClassicalJointPID,
    PDGravity,
    natural_frequency_gains,
    routh_ki_limit,
)
from ..model import gravity, inertia
from ..sim import Actuation, RigidArm, simulate
from ..sim.result import Result
from . import chapter4_setup as setup
from .declaration import Claim, Example, Metric, Run
from .ex_4_4_3 import comparison_figure, steady_window

TITLE = "classical joint PD and PID, and the ±35 N·m torque limit"
PD_OMEGAS = (10.0, 20.0, 50.0)
HIGH_GAIN = 50.0
KI = 1000.0
TORQUE_LIMIT = 35.0
STEP = 1e-3
BOOK_PID_PEAK = 78.0

#: notes-ch4 §2 [computed here] (no book numbers): PD steady max |e| and mean e (rad).
NOTES_PD = {10.0: ((0.330, 0.112), (0.278, 0.091)), 20.0: ((0.0864, 0.0297), (0.0730, 0.0242)),
            50.0: ((0.0138, 0.0048), (0.0117, 0.0039))}  # fmt: skip


def gains(omega: float) -> tuple[float, float]:
    kp, kv = natural_frequency_gains(omega)
    return float(kp[0]), float(kv[0])


def period_means(result, period: float = setup.TRAJECTORY_PERIOD) -> np.ndarray:
    """Mean error over each full reference period, shape (periods, n)."""
    k = int(round(period / STEP))
    count = (len(result.t) - 1) // k
    return np.array([result.error[i * k : (i + 1) * k].mean(axis=0) for i in range(count)])


def _durations(quick: bool) -> tuple[float, float]:
    """(short, long): the PD and saturation runs, the PID and its PD-gravity comparison."""
    return (6.0, 10.0) if quick else (10.0, 20.0)


def _continuous(law, long: bool = False, **kw) -> Callable[[bool], Result]:
    """A continuous run of ``law(robot)`` from rest at q = 0, RK4 1 ms."""

    def simulate_one(quick: bool):
        robot = setup.arm()
        q0, qd0 = setup.initial_state()
        return simulate(RigidArm(robot), law(robot), setup.reference(),
                        _durations(quick)[1 if long else 0], q0=q0, qd0=qd0,
                        output_interval=STEP, substeps=1, **kw)  # fmt: skip

    return simulate_one


def _digital(law) -> Callable[[bool], Result]:
    """A digital run of ``law`` at T = 1 ms under the ±35 N·m limit (problem 4.5-4)."""

    def simulate_one(quick: bool):
        robot = setup.arm()
        q0, qd0 = setup.initial_state()
        return simulate(RigidArm(robot), law, setup.reference(), _durations(quick)[0], q0=q0,
                        qd0=qd0, period=STEP, substeps=5, actuation=LIMIT)  # fmt: skip

    return simulate_one


LIMIT = Actuation(torque_limit=TORQUE_LIMIT)
_KP, _KV = gains(HIGH_GAIN)
RUNS = (
    *(Run(f"pd_{w:g}", _continuous(lambda r, w=w: ClassicalJointPD.create(2, *gains(w))),
          f"PD, ω_n = {w:g}") for w in PD_OMEGAS),
    Run("pid_50", _continuous(lambda r: ClassicalJointPID.create(2, _KP, _KV, KI), long=True),
        "PID, ω_n = 50"),
    Run("pd_gravity_50", _continuous(lambda r: PDGravity.create(r, _KP, _KV), long=True),
        "PD-gravity, ω_n = 50"),
    Run("pd_50_saturated", _continuous(lambda r: ClassicalJointPD.create(2, _KP, _KV),
                                       actuation=LIMIT), "PD, ω_n = 50, |τ| ≤ 35"),
    Run("pid_50_saturated", _continuous(lambda r: ClassicalJointPID.create(2, _KP, _KV, KI),
                                        actuation=LIMIT), "PID, ω_n = 50, |τ| ≤ 35"),
    Run("digital_pid_saturated",
        _digital(AntiWindupPID.create(2, _KP, _KV, KI, TORQUE_LIMIT, anti_windup=False)),
        "digital PID, |τ| ≤ 35, T = 1 ms"),
    Run("digital_pid_anti_windup",
        _digital(AntiWindupPID.create(2, _KP, _KV, KI, TORQUE_LIMIT, observer_pole=0.0)),
        "digital PID + anti-windup, |τ| ≤ 35, T = 1 ms"),
)  # fmt: skip


def _steady(result) -> tuple[np.ndarray, np.ndarray]:
    w = steady_window(result)
    return np.abs(result.error[w]).max(axis=0), result.error[w].mean(axis=0)


def measure(m) -> dict:
    runs = m.runs
    robot = setup.arm()
    pd = {w: _steady(runs[f"pd_{w:g}"]) for w in PD_OMEGAS}
    err_pd = np.array([pd[w][0] for w in PD_OMEGAS])
    mean_pd = np.array([pd[w][1] for w in PD_OMEGAS])
    err_pdg, mean_pdg = _steady(runs["pd_gravity_50"])
    g0 = gravity(robot, np.zeros(2))
    kps = np.array([gains(w)[0] for w in PD_OMEGAS])
    pid = runs["pid_50"]
    j_max = float(max(inertia(robot, np.array([0.0, q2]))[0, 0] for q2 in (0.0, np.pi)))
    return {
        "long": _durations(m.quick)[1],
        "err_pd": err_pd,
        "mean_pd": mean_pd,
        "dc_pd": float(np.min(mean_pd / err_pd)),
        "err_pdg": err_pdg,
        "dc_pdg": float(np.max(np.abs(mean_pdg) / err_pdg)),
        "g0": g0,
        "offset_ratio": mean_pd * kps[:, None] / g0,  # ≈ 1 if mean e ≈ G(0)/k_p
        "per": period_means(pid),
        "err_pid": _steady(pid)[0],
        "pid_peak": float(pid.torque.max()),
        "j_max": j_max,
        "routh_low": float(routh_ki_limit(gains(10.0)[0], gains(10.0)[1], j_max)),
        "routh_high": float(routh_ki_limit(_KP, _KV, j_max)),
        "err_sat_pd": _steady(runs["pd_50_saturated"])[0],
        "peak": {k: float(np.abs(r.error[:, 0]).max()) for k, r in runs.items()},
    }


def per_omega(values, digits=3) -> str:
    return "; ".join(
        f"{w:g}: {setup.fmt(v, digits)}" for w, v in zip(PD_OMEGAS, values, strict=True)
    )


def _pid_dc(m):
    per, mean_pd = m.per, m.mean_pd
    holds = np.all(np.abs(per[-1]) < 0.05 * np.abs(per[0])) and np.all(
        np.abs(per[-1]) < 0.05 * mean_pd[-1]
    )
    return holds, (
        "mean e1 per 2-s period: "
        + ", ".join(f"{x:.2g}" for x in per[:, 0])
        + f" rad (PD alone: {mean_pd[-1, 0]:.3g})"
    )


def _own_pd(m):
    notes_err = np.array([NOTES_PD[w][0] for w in PD_OMEGAS])
    notes_mean = np.array([NOTES_PD[w][1] for w in PD_OMEGAS])
    holds = np.allclose(m.err_pd, notes_err, rtol=0.03) and np.allclose(
        m.mean_pd, notes_mean, rtol=0.03
    )
    return holds, f"max |e|: {per_omega(m.err_pd)}; mean e: {per_omega(m.mean_pd)}"


CLAIMS = (
    Claim(
        "pd_low_gain_very_bad",
        "(a) PD with k_p = 100, k_v = 20 is very bad",
        "book",
        lambda m: (
            m.err_pd[0, 0] > setup.AMPLITUDE,
            f"steady max |e1| = {m.err_pd[0, 0]:.3g} rad, larger than the 0.1 rad amplitude "
            "of the reference itself",
        ),
    ),
    Claim(
        "pd_high_gain_better",
        "(a) the high-gain case is much better, and higher gains reduce the error further",
        "book",
        lambda m: (
            np.all(np.diff(m.err_pd, axis=0) < 0) and np.all(m.err_pd[-1] < 0.1 * m.err_pd[0]),
            f"steady max |e| (rad) per ω_n: {per_omega(m.err_pd)}",
        ),
    ),
    Claim(
        "pd_dc_error",
        "(a) a DC error component is present in all cases (gravity is neglected), "
        "unlike PD-gravity (ex. 4.4-3)",
        "book",
        lambda m: (
            m.dc_pd > 0.5 and m.dc_pdg < 0.01,
            f"mean e / max |e| over the last period ≥ {m.dc_pd:.2f} for every PD run (mean e "
            f"per ω_n: {per_omega(m.mean_pd)}); PD-gravity ω_n = 50: |mean e| / max |e| = "
            f"{m.dc_pdg:.1e}",
        ),
    ),
    Claim(
        "pid_removes_dc",
        "(b) PID, k_i = 1000: after a few periods the DC error goes to 0 (it takes a while)",
        "book",
        _pid_dc,
    ),
    Claim(
        "pid_worse_than_pd_gravity",
        "(b) the PID result is still worse than PD-gravity with the same PD gains",
        "book",
        lambda m: (
            np.all(m.err_pid > m.err_pdg),
            f"max |e| over the last period after {m.long:g} s: PID {setup.fmt(m.err_pid)}, "
            f"PD-gravity {setup.fmt(m.err_pdg)} rad",
        ),
    ),
    Claim(
        "pid_torque_peak",
        f"(b) the PID torque's maximum positive excursion is {BOOK_PID_PEAK:g} N·m",
        "book",
        lambda m: (
            abs(m.pid_peak - BOOK_PID_PEAK) < 0.1 * BOOK_PID_PEAK,
            f"max τ = {m.pid_peak:.4g} N·m (τ2(0) = k_p e2(0) = 2500 · 0.1): the peak is set by "
            "the initial state and gains, which the translation does not give",
        ),
    ),
    Claim(
        "saturation_very_bad",
        "(c) with |τ| ≤ 35 N·m the results are very bad",
        "book",
        lambda m: (
            np.any(m.err_sat_pd > 2.0 * m.err_pd[-1]),
            f"saturated PD ω_n = 50: start-up max |e1| = {m.peak['pd_50_saturated']:.3g} rad, "
            f"but steady max |e| = {setup.fmt(m.err_sat_pd)} rad, as without the limit "
            f"({setup.fmt(m.err_pd[-1])}): the steady tracking torque (|τ1| ≈ 34.55 N·m) fits "
            "under 35 N·m",
        ),
    ),
    Claim(
        "saturation_pd_less_bad",
        "(c) with saturation PD is less bad than PID (integrator windup)",
        "book",
        lambda m: (
            m.peak["pd_50_saturated"] < m.peak["pid_50_saturated"],
            f"start-up max |e1|: PD {m.peak['pd_50_saturated']:.4g}, "
            f"PID {m.peak['pid_50_saturated']:.4g} rad (a small difference)",
        ),
    ),
    Claim(
        "dc_error_gravity_over_kp",
        "the PD DC error is ≈ G(0)/k_p, so it shrinks as 1/k_p ((4.97), within 10 %)",
        "derived",
        lambda m: (
            np.all(np.abs(m.offset_ratio - 1.0) < 0.1),
            f"mean e · k_p / G(0), G(0) = {setup.fmt(m.g0)} N·m: {per_omega(m.offset_ratio)}",
        ),
    ),
    Claim(
        "routh_bound",
        "k_i = 1000 needs high gains: the Routh bound (4.102) k_i < k_v k_p / J "
        "(J = max M11 = 5) is 400 at ω_n = 10 and 5·10⁴ at ω_n = 50",
        "derived",
        lambda m: (
            m.routh_low < KI < m.routh_high,
            f"limits {m.routh_low:g} (ω_n = 10), {m.routh_high:g} (ω_n = 50), "
            f"J = {m.j_max:g} kg·m²",
        ),
    ),
    Claim(
        "own_pd_numbers",
        "PD steady max |e| ≈ (0.330, 0.112), (0.0864, 0.0297), (0.0138, 0.0048) rad and "
        "mean e ≈ (0.278, 0.091), (0.0730, 0.0242), (0.0117, 0.0039) rad for ω_n = 10, 20, 50",
        "own",
        _own_pd,
    ),
    Claim(
        "anti_windup",
        "problem 4.5-4: the corrected (4.113) anti-windup (a₀ = 0, T = 1 ms) halves the "
        "saturated PID's start-up error",
        "own",
        lambda m: (
            m.peak["digital_pid_anti_windup"] < 0.6 * m.peak["digital_pid_saturated"],
            f"start-up max |e1|: {m.peak['digital_pid_anti_windup']:.4g} rad with anti-windup, "
            f"{m.peak['digital_pid_saturated']:.4g} rad without (continuous saturated PID: "
            f"{m.peak['pid_50_saturated']:.4g})",
        ),
    ),
)


def _metrics(run: Run) -> list[Metric]:
    def res(m):
        return m.runs[run.key]

    def steady(m):
        return res(m).error[steady_window(res(m))]

    return [
        Metric(run.label, "max |e|, last period [rad]",
               lambda m: setup.fmt(np.abs(steady(m)).max(axis=0))),
        Metric(run.label, "mean e, last period [rad]",
               lambda m: setup.fmt(steady(m).mean(axis=0), 2)),
        Metric(run.label, "max |e1|, whole run [rad]", lambda m: f"{m.peak[run.key]:.4g}"),
        Metric(run.label, "max τ, min τ [N·m]",
               lambda m: f"{setup.fmt(res(m).torque.max(axis=0))}, "
                         f"{setup.fmt(res(m).torque.min(axis=0))}"),
    ]  # fmt: skip


def figures(m, folder: Path) -> list[Path]:
    """Fig. 4.4.13–4.4.17: PD errors and torques, PID, the saturated runs."""

    def chosen(*keys):
        return {m.labels[k]: m.runs[k] for k in keys}

    pd_runs = chosen(*(f"pd_{w:g}" for w in PD_OMEGAS))
    pid_runs = chosen("pd_50", "pid_50", "pd_gravity_50")
    sat_runs = chosen("pd_50_saturated", "pid_50_saturated", "digital_pid_saturated",
                      "digital_pid_anti_windup")  # fmt: skip
    return [
        comparison_figure(pd_runs, "error", folder / "errors_pd.png",
                          "Ex. 4.4-4(a): classical PD errors (Fig. 4.4.13)", "e"),
        comparison_figure(pd_runs, "torque", folder / "torques_pd.png",
                          "Ex. 4.4-4(a): classical PD torques (Fig. 4.4.14)", "τ"),
        comparison_figure(pid_runs, "error", folder / "errors_pid.png",
                          "Ex. 4.4-4(b): PID, k_i = 1000 (Fig. 4.4.15)", "e"),
        comparison_figure(sat_runs, "error", folder / "errors_saturated.png",
                          "Ex. 4.4-4(c): |τ| ≤ 35 N·m (Fig. 4.4.16)", "e"),
        comparison_figure(sat_runs, "torque", folder / "torques_saturated.png",
                          "Ex. 4.4-4(c): |τ| ≤ 35 N·m (Fig. 4.4.17)", "τ"),
    ]  # fmt: skip


EXAMPLE = Example(
    id="4.4-4",
    title=TITLE,
    runs=RUNS,
    measure=measure,
    claims=CLAIMS,
    metrics=tuple(row for run in RUNS for row in _metrics(run)),
    notes=(
        "ω_n = 10, 20, 50 for panels (a)–(c) and ω_n = 50 for PID and saturation are "
        "documented defaults (the book gives only k_p = 100, k_v = 20 and k_i = 1000)",
        "initial state q(0) = q̇(0) = 0 and the durations are documented defaults; the "
        "78 N·m peak and the 'very bad' saturated runs depend on them and are not reproduced",
    ),
    figures=figures,
)
