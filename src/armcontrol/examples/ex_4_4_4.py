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
peak (here τ2(0) = k_p e2(0) = 250 N·m, set by the unstated initial state and gains) and the
"very bad" saturated runs (the steady tracking torque |τ1| ≈ 34.55 N·m is only 1.3 % under the
limit, so saturation acts only in the start-up transient). The verdict says so.
"""

from __future__ import annotations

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
from . import chapter4_setup as setup
from .ex_4_4_3 import comparison_figure, steady_window
from .result import ExampleResult, Statement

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


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    """Simulate ex. 4.4-4 (a)–(c), check it, and (with ``out_dir``) write the figures."""
    short, long = (6.0, 10.0) if quick else (10.0, 20.0)
    robot = setup.arm()
    plant = RigidArm(robot)
    ref = setup.reference()
    q0, qd0 = setup.initial_state()
    limit = Actuation(torque_limit=TORQUE_LIMIT)

    def continuous(law, duration, **kw):
        return simulate(plant, law, ref, duration, q0=q0, qd0=qd0,
                        output_interval=STEP, substeps=1, **kw)  # fmt: skip

    def digital(law, duration):
        return simulate(plant, law, ref, duration, q0=q0, qd0=qd0, period=STEP, substeps=5,
                        actuation=limit)  # fmt: skip

    kp, kv = gains(HIGH_GAIN)
    runs = {f"PD, ω_n = {w:g}": continuous(ClassicalJointPD.create(2, *gains(w)), short)
            for w in PD_OMEGAS}  # fmt: skip
    runs["PID, ω_n = 50"] = continuous(ClassicalJointPID.create(2, kp, kv, KI), long)
    runs["PD-gravity, ω_n = 50"] = continuous(PDGravity.create(robot, kp, kv), long)
    runs["PD, ω_n = 50, |τ| ≤ 35"] = continuous(ClassicalJointPD.create(2, kp, kv), short,
                                                actuation=limit)  # fmt: skip
    runs["PID, ω_n = 50, |τ| ≤ 35"] = continuous(ClassicalJointPID.create(2, kp, kv, KI), short,
                                                 actuation=limit)  # fmt: skip
    runs["digital PID, |τ| ≤ 35, T = 1 ms"] = digital(
        AntiWindupPID.create(2, kp, kv, KI, TORQUE_LIMIT, anti_windup=False), short
    )
    runs["digital PID + anti-windup, |τ| ≤ 35, T = 1 ms"] = digital(
        AntiWindupPID.create(2, kp, kv, KI, TORQUE_LIMIT, observer_pole=0.0), short
    )

    def steady(name):
        res = runs[name]
        w = steady_window(res)
        return np.abs(res.error[w]).max(axis=0), res.error[w].mean(axis=0)

    pd = {w: steady(f"PD, ω_n = {w:g}") for w in PD_OMEGAS}
    err_pd = np.array([pd[w][0] for w in PD_OMEGAS])
    mean_pd = np.array([pd[w][1] for w in PD_OMEGAS])
    dc_pd = float(np.min(mean_pd / err_pd))
    err_pdg, mean_pdg = steady("PD-gravity, ω_n = 50")
    dc_pdg = float(np.max(np.abs(mean_pdg) / err_pdg))
    g0 = gravity(robot, np.zeros(2))
    kps = np.array([gains(w)[0] for w in PD_OMEGAS])
    offset_ratio = mean_pd * kps[:, None] / g0  # ≈ 1 if mean e ≈ G(0)/k_p

    pid = runs["PID, ω_n = 50"]
    per = period_means(pid)
    err_pid, _ = steady("PID, ω_n = 50")
    pid_peak = float(pid.torque.max())
    j_max = float(max(inertia(robot, np.array([0.0, q2]))[0, 0] for q2 in (0.0, np.pi)))
    routh_low = float(routh_ki_limit(gains(10.0)[0], gains(10.0)[1], j_max))
    routh_high = float(routh_ki_limit(kp, kv, j_max))

    sat_pd, sat_pid = runs["PD, ω_n = 50, |τ| ≤ 35"], runs["PID, ω_n = 50, |τ| ≤ 35"]
    err_sat_pd, _ = steady("PD, ω_n = 50, |τ| ≤ 35")
    peak_sat_pd = float(np.abs(sat_pd.error[:, 0]).max())
    peak_sat_pid = float(np.abs(sat_pid.error[:, 0]).max())
    plain = runs["digital PID, |τ| ≤ 35, T = 1 ms"]
    aw = runs["digital PID + anti-windup, |τ| ≤ 35, T = 1 ms"]
    peak_plain = float(np.abs(plain.error[:, 0]).max())
    peak_aw = float(np.abs(aw.error[:, 0]).max())
    notes_err = np.array([NOTES_PD[w][0] for w in PD_OMEGAS])
    notes_mean = np.array([NOTES_PD[w][1] for w in PD_OMEGAS])

    def per_omega(values, digits=3):
        return "; ".join(f"{w:g}: {setup.fmt(v, digits)}" for w, v in zip(PD_OMEGAS, values,
                                                                         strict=True))  # fmt: skip

    statements = [
        Statement(
            "(a) PD with k_p = 100, k_v = 20 is very bad",
            "book",
            bool(err_pd[0, 0] > setup.AMPLITUDE),
            f"steady max |e1| = {err_pd[0, 0]:.3g} rad, larger than the 0.1 rad amplitude "
            "of the reference itself",
        ),
        Statement(
            "(a) the high-gain case is much better, and higher gains reduce the error further",
            "book",
            bool(np.all(np.diff(err_pd, axis=0) < 0) and np.all(err_pd[-1] < 0.1 * err_pd[0])),
            f"steady max |e| (rad) per ω_n: {per_omega(err_pd)}",
        ),
        Statement(
            "(a) a DC error component is present in all cases (gravity is neglected), "
            "unlike PD-gravity (ex. 4.4-3)",
            "book",
            dc_pd > 0.5 and dc_pdg < 0.01,
            f"mean e / max |e| over the last period ≥ {dc_pd:.2f} for every PD run (mean e per "
            f"ω_n: {per_omega(mean_pd)}); PD-gravity ω_n = 50: |mean e| / max |e| = {dc_pdg:.1e}",
        ),
        Statement(
            "(b) PID, k_i = 1000: after a few periods the DC error goes to 0 (it takes a while)",
            "book",
            bool(
                np.all(np.abs(per[-1]) < 0.05 * np.abs(per[0]))
                and np.all(np.abs(per[-1]) < 0.05 * mean_pd[-1])
            ),  # fmt: skip
            "mean e1 per 2-s period: "
            + ", ".join(f"{m:.2g}" for m in per[:, 0])
            + f" rad (PD alone: {mean_pd[-1, 0]:.3g})",
        ),
        Statement(
            "(b) the PID result is still worse than PD-gravity with the same PD gains",
            "book",
            bool(np.all(err_pid > err_pdg)),
            f"max |e| over the last period after {long:g} s: PID {setup.fmt(err_pid)}, "
            f"PD-gravity {setup.fmt(err_pdg)} rad",
        ),
        Statement(
            f"(b) the PID torque's maximum positive excursion is {BOOK_PID_PEAK:g} N·m",
            "book",
            abs(pid_peak - BOOK_PID_PEAK) < 0.1 * BOOK_PID_PEAK,
            f"max τ = {pid_peak:.4g} N·m (τ2(0) = k_p e2(0) = 2500 · 0.1): the peak is set by "
            "the initial state and gains, which the translation does not give",
        ),
        Statement(
            "(c) with |τ| ≤ 35 N·m the results are very bad",
            "book",
            bool(np.any(err_sat_pd > 2.0 * err_pd[-1])),
            f"saturated PD ω_n = 50: start-up max |e1| = {peak_sat_pd:.3g} rad, but steady max "
            f"|e| = {setup.fmt(err_sat_pd)} rad, as without the limit ({setup.fmt(err_pd[-1])}): "
            "the steady tracking torque (|τ1| ≈ 34.55 N·m) fits under 35 N·m",
        ),
        Statement(
            "(c) with saturation PD is less bad than PID (integrator windup)",
            "book",
            peak_sat_pd < peak_sat_pid,
            f"start-up max |e1|: PD {peak_sat_pd:.4g}, PID {peak_sat_pid:.4g} rad "
            "(a small difference)",
        ),
        Statement(
            "the PD DC error is ≈ G(0)/k_p, so it shrinks as 1/k_p ((4.97), within 10 %)",
            "derived",
            bool(np.all(np.abs(offset_ratio - 1.0) < 0.1)),
            f"mean e · k_p / G(0), G(0) = {setup.fmt(g0)} N·m: {per_omega(offset_ratio)}",
        ),
        Statement(
            "k_i = 1000 needs high gains: the Routh bound (4.102) k_i < k_v k_p / J "
            "(J = max M11 = 5) is 400 at ω_n = 10 and 5·10⁴ at ω_n = 50",
            "derived",
            routh_low < KI < routh_high,
            f"limits {routh_low:g} (ω_n = 10), {routh_high:g} (ω_n = 50), J = {j_max:g} kg·m²",
        ),
        Statement(
            "PD steady max |e| ≈ (0.330, 0.112), (0.0864, 0.0297), (0.0138, 0.0048) rad and "
            "mean e ≈ (0.278, 0.091), (0.0730, 0.0242), (0.0117, 0.0039) rad for ω_n = 10, 20, 50",
            "own",
            bool(np.allclose(err_pd, notes_err, rtol=0.03))
            and bool(np.allclose(mean_pd, notes_mean, rtol=0.03)),
            f"max |e|: {per_omega(err_pd)}; mean e: {per_omega(mean_pd)}",
        ),
        Statement(
            "problem 4.5-4: the corrected (4.113) anti-windup (a₀ = 0, T = 1 ms) halves the "
            "saturated PID's start-up error",
            "own",
            peak_aw < 0.6 * peak_plain,
            f"start-up max |e1|: {peak_aw:.4g} rad with anti-windup, {peak_plain:.4g} rad "
            f"without (continuous saturated PID: {peak_sat_pid:.4g})",
        ),
    ]
    metrics = []
    for name, res in runs.items():
        w = steady_window(res)
        metrics += [
            (name, "max |e|, last period [rad]", setup.fmt(np.abs(res.error[w]).max(axis=0))),
            (name, "mean e, last period [rad]", setup.fmt(res.error[w].mean(axis=0), 2)),
            (name, "max |e1|, whole run [rad]", f"{np.abs(res.error[:, 0]).max():.4g}"),
            (name, "max τ, min τ [N·m]", f"{setup.fmt(res.torque.max(axis=0))}, "
                                          f"{setup.fmt(res.torque.min(axis=0))}"),
        ]  # fmt: skip
    outcome = ExampleResult(
        example="4.4-4",
        title=TITLE,
        results=runs,
        metrics=metrics,
        statements=statements,
        notes=[
            "ω_n = 10, 20, 50 for panels (a)–(c) and ω_n = 50 for PID and saturation are "
            "documented defaults (the book gives only k_p = 100, k_v = 20 and k_i = 1000)",
            "initial state q(0) = q̇(0) = 0 and the durations are documented defaults; the "
            "78 N·m peak and the 'very bad' saturated runs depend on them and are not reproduced",
        ],
    )
    if out_dir is not None:
        folder = Path(out_dir)
        pd_runs = {k: runs[k] for k in runs if k.startswith("PD, ω_n") and "|τ|" not in k}
        pid_runs = {k: runs[k] for k in ("PD, ω_n = 50", "PID, ω_n = 50", "PD-gravity, ω_n = 50")}
        sat_runs = {k: v for k, v in runs.items() if "|τ|" in k}
        outcome.files = [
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
    return outcome
