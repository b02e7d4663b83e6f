"""Example 7.2-2: the repetitive control law (RCL) on the two-link arm (表 7.2.2, rebuilt).

Book set-up (7.63)–(7.66): τ_i = û_di + k_v r_i + k_p e_i + k_a‖e‖²r_i,
û_di(t) = û_di(t − T) + k_L r_i; k_a = k_v = k_p = k_L = 50, T = 2π, q_d1 = sin t,
q_d2 = cos t, û_d = 0 on [−2π, 0); true m1 = 0.8, m2 = 2.3 kg, links 1 m. Claims (图 7.2.4,
lost): position and velocity errors are both asymptotically stable, although the theory
guarantees only the position error.

Lost in the translation: table 7.2.2 (rebuilt from (7.36), (7.37), (7.6)), the figure, q(0),
the duration and the step. The law is digital by nature
(:class:`~armcontrol.control.reduced_computation.RepetitiveControl`): the delay line holds
N = 6283 samples of T_s = 2π/6283 s (≈ 1 ms), the plant is integrated by RK4 at T_s/2, from
rest at q = 0, over 10 periods (62.8 s; quick: 5 periods), in one run: the law keeps its line
as a ring buffer advanced in place and the simulator logs only û_d(t − T) and û_d(t − T_s) of
it; V of (7.48) rebuilds the line at every sample from that log
(:func:`~armcontrol.control.reduced_computation.rcl_lyapunov_history`). Statements generated
by code.

A limit of the sampled law, measured here (not in the book): the pointwise recursion has no
filter, and the velocity error's peak, at the period boundary where û_d jumps by k_L r(0),
stops falling after ≈ 19 periods at T_s ≈ 1 ms and then grows slowly (after ≈ 6 periods at
T_s ≈ 2 ms, where it is a sample-to-sample oscillation); the position error keeps falling over
the 25 periods tried.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..control.reduced_computation.repetitive import (
    RepetitiveControl,
    rcl_lyapunov_history,
    repeatable_torque,
)
from ..sim import simulate
from . import chapter7_setup as setup
from .result import ExampleResult, Statement

TITLE = "Repetitive control law (RCL) on the two-link arm"
GAIN = 50.0  # k_a = k_v = k_p = k_L
PERIODS = 10


def controller(samples: int) -> RepetitiveControl:
    T = setup.PERIOD
    return RepetitiveControl.create(2, T, T / samples, GAIN, GAIN, GAIN, GAIN)


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    N = 6283
    periods = 5 if quick else PERIODS
    c = controller(N)
    arm = setup.arm()
    T, Ts = setup.PERIOD, c.sample_period
    u_d = repeatable_torque(arm, setup.sine_cosine(), np.arange(N) * Ts)
    run = simulate(setup.rigid(arm), c, setup.sine_cosine(), periods * T, period=Ts, substeps=2,
                   q0=[0, 0], qd0=[0, 0])  # fmt: skip
    if not run.completed:
        raise RuntimeError(f"the run stopped at t = {run.t[-1]:.4g} s: {run.info}")
    V = rcl_lyapunov_history(c, arm, run, u_d)[:-1]
    # û_d(t_k) = û_d(t_k − T) + K_L r_k, the learned torque applied at each sample (7.37)
    r = run.error_rate + run.error @ c.lam.T
    learned = run.controller_state[:, : c.n] + r * c.kl
    res = replace(run, controller_state=learned, state_names=[f"u_hat{i + 1}" for i in range(2)])
    t, e, ed, u_hat = res.t, res.error, res.error_rate, res.controller_state
    K = V.size  # samples 0 … K−1 (the last sample has no successor)
    edges = np.arange(periods + 1) * T
    peak = setup.windows(t, e, edges)
    peak_d = setup.windows(t, ed, edges)
    # V̇ ≤ −k_p eᵀΛe (7.51 corrected): V + ∫ k_p eᵀΛe must not increase
    energy = np.concatenate([[0.0], Ts * np.cumsum(GAIN * np.sum(e[: K - 1] ** 2, axis=1))])
    W = V + energy
    rise = float(np.diff(W).max())
    starts = np.minimum(np.arange(periods) * N, K - 1)
    bound = np.sqrt(2.0 * V[starts] / GAIN)  # ‖e(t)‖ ≤ √(2V(jT)/k_p) for t ≥ jT
    norm_peak = [float(np.linalg.norm(e[(t >= a - 1e-9) & (t <= a + T + 1e-9)], axis=1).max())
                 for a in edges[:-1]]  # fmt: skip
    k = np.arange(t.size)
    jumps = np.array([u_hat[j * N] - u_hat[j * N - 1] for j in range(1, periods)])
    jump_expected = GAIN * (res.error_rate[0] + res.error[0])  # k_L r(0)
    phase = (k % N) * Ts
    learn_err = []
    for j in range(periods):
        w = (k >= j * N) & (k < (j + 1) * N) & (phase >= 1.0)
        learn_err.append(float(np.abs(u_hat[w] - u_d[k[w] % N]).max()))
    statements = [
        Statement(
            "the position tracking error is asymptotically stable: its peak falls period by "
            "period, below 10% of the first period's",
            "book",
            bool(np.all(np.diff(peak) < 0) and peak[-1] < 0.1 * peak[0]),
            f"max |e| per period = {', '.join(f'{v:.3g}' for v in peak)} rad",
        ),
        Statement(
            "the velocity error converges too (beyond the theory): its peak falls period by period",
            "book",
            bool(np.all(np.diff(peak_d) < 0)),
            f"max |ė| per period = {', '.join(f'{v:.3g}' for v in peak_d)} rad/s",
        ),
        Statement(
            "V̇ ≤ −k_p‖e‖² (7.51 corrected, V of (7.48) with the delay line as the integral): "
            "V + ∫k_p‖e‖² does not increase beyond sampled-data effects (< 1e-4 V(0))",
            "derived",
            bool(rise < 1e-4 * V[0] and np.all(np.isfinite(V))),
            f"V(0) = {V[0]:.5g}, V({periods}T) = {V[-1]:.3g}, largest step increase {rise:.2g} "
            f"(only in the first samples after a period boundary); ∫k_p‖e‖² = "
            f"{energy[-1]:.4g} ≤ V(0)",
        ),
        Statement(
            "the bound the theory gives, ‖e(t)‖ ≤ √(2V(jT)/k_p) for t ≥ jT, holds in every "
            "period and shrinks period by period",
            "derived",
            bool(
                all(p <= b for p, b in zip(norm_peak, bound, strict=True))
                and np.all(np.diff(bound) < 0)
            ),
            f"max ‖e‖ per period = {', '.join(f'{v:.3g}' for v in norm_peak)}; bound = "
            f"{', '.join(f'{v:.3g}' for v in bound)} rad",
        ),
        Statement(
            "the pointwise recursion keeps a jump of k_L r(0) in û_d at every period boundary "
            "(r is continuous; û_d = 0 before t = 0)",
            "derived",
            bool(np.all(np.abs(jumps - jump_expected) < 0.01 * np.abs(jump_expected))),
            f"û_d(jT) − û_d(jT − T_s), j = 1 … {periods - 1}: between "
            f"{setup.fmt(jumps.min(axis=0), 4)} and {setup.fmt(jumps.max(axis=0), 4)} N·m; "
            f"k_L r(0) = {setup.fmt(jump_expected, 4)}",
        ),
        Statement(
            "away from the boundary (phase ≥ 1 s) û_d approaches u_d of (7.34) period by period",
            "own",
            bool(np.all(np.diff(learn_err[1:]) < 0)),
            f"max |û_d − u_d| per period = {', '.join(f'{v:.3g}' for v in learn_err)} N·m",
        ),
    ]
    metrics = [
        ("RCL", "samples per period N, T_s [ms]", f"{N}, {1e3 * Ts:.5f}"),
        ("RCL", "max |e|, period 2 [rad]", f"{peak[1]:.4g}"),
        ("RCL", f"max |e|, period {periods} [rad]", f"{peak[-1]:.4g}"),
        ("RCL", f"max |ė|, period {periods} [rad/s]", f"{peak_d[-1]:.4g}"),
        ("RCL", "V(0)", f"{V[0]:.5g}"),
        ("RCL", "max |τ| [N·m]", f"{np.abs(res.torque).max():.4g}"),
    ]
    results = {"RCL": res}
    out = ExampleResult("7.2-2", TITLE, results, metrics, statements)
    out.notes.append(
        f"the delay line has {c.samples * c.n} entries (a ring buffer); results hold the "
        "applied û_d(t_k) = û_d(t_k − T) + K_L r_k instead of the logged û_d(t_k − T), "
        "û_d(t_k − T_s)"
    )
    if quick:
        out.notes.append(f"quick: {periods} periods instead of {PERIODS}")
    if out_dir is not None:
        out.files = setup.figures(results, out_dir, arm)
    return out
