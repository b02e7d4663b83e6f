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

A limit of the sampled law (not in the book, seen in longer runs than this example's): the
pointwise recursion has no filter, and the velocity error's peak, at the period boundary where
û_d jumps by k_L r(0), eventually stops falling and then grows slowly (sooner at a coarser
T_s, where it becomes a sample-to-sample oscillation), while the position error keeps falling.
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
from .declaration import Claim, Example, Metric, Run

TITLE = "Repetitive control law (RCL) on the two-link arm"
GAIN = 50.0  # k_a = k_v = k_p = k_L
PERIODS = 10
QUICK_PERIODS = 5
SAMPLES = 6283  # N, the delay line per joint


def controller(samples: int = SAMPLES) -> RepetitiveControl:
    T = setup.PERIOD
    return RepetitiveControl.create(2, T, T / samples, GAIN, GAIN, GAIN, GAIN)


def _periods(quick: bool) -> int:
    return QUICK_PERIODS if quick else PERIODS


def simulate_rcl(quick: bool):
    """The digital loop from rest over ``_periods(quick)`` periods, as the simulator logs it."""
    c = controller()
    run = simulate(setup.rigid(setup.arm()), c, setup.sine_cosine(), _periods(quick) * setup.PERIOD,
                   period=c.sample_period, substeps=2, q0=[0, 0], qd0=[0, 0])  # fmt: skip
    if not run.completed:
        raise RuntimeError(f"the run stopped at t = {run.t[-1]:.4g} s: {run.info}")
    return run


def applied(c: RepetitiveControl, run):
    """``run`` with the applied û_d(t_k) = û_d(t_k − T) + K_L r_k (7.37) as its controller
    state, in place of the logged û_d(t_k − T), û_d(t_k − T_s)."""
    r = run.error_rate + run.error @ c.lam.T
    learned = run.controller_state[:, : c.n] + r * c.kl
    return replace(run, controller_state=learned,
                   state_names=[f"u_hat{i + 1}" for i in range(c.n)])  # fmt: skip


def measure(m) -> dict:
    periods = _periods(m.quick)
    N, c, arm = SAMPLES, controller(), setup.arm()
    T, Ts = setup.PERIOD, c.sample_period
    run = m.runs["rcl"]
    u_d = repeatable_torque(arm, setup.sine_cosine(), np.arange(N) * Ts)
    V = rcl_lyapunov_history(c, arm, run, u_d)[:-1]
    res = applied(c, run)
    t, e, ed, u_hat = res.t, res.error, res.error_rate, res.controller_state
    K = V.size  # samples 0 … K−1 (the last sample has no successor)
    edges = np.arange(periods + 1) * T
    # V̇ ≤ −k_p eᵀΛe (7.51 corrected): V + ∫ k_p eᵀΛe must not increase
    energy = np.concatenate([[0.0], Ts * np.cumsum(GAIN * np.sum(e[: K - 1] ** 2, axis=1))])
    starts = np.minimum(np.arange(periods) * N, K - 1)
    k = np.arange(t.size)
    phase = (k % N) * Ts
    learn_err = []
    for j in range(periods):
        w = (k >= j * N) & (k < (j + 1) * N) & (phase >= 1.0)
        learn_err.append(float(np.abs(u_hat[w] - u_d[k[w] % N]).max()))
    return {
        "periods": periods,
        "Ts": Ts,
        "applied": res,
        "V": V,
        "peak": setup.windows(t, e, edges),
        "peak_d": setup.windows(t, ed, edges),
        "energy": energy,
        "rise": float(np.diff(V + energy).max()),
        "bound": np.sqrt(2.0 * V[starts] / GAIN),  # ‖e(t)‖ ≤ √(2V(jT)/k_p) for t ≥ jT
        "norm_peak": [
            float(np.linalg.norm(e[(t >= a - 1e-9) & (t <= a + T + 1e-9)], axis=1).max())
            for a in edges[:-1]
        ],  # fmt: skip
        "jumps": np.array([u_hat[j * N] - u_hat[j * N - 1] for j in range(1, periods)]),
        "jump_expected": GAIN * (res.error_rate[0] + res.error[0]),  # k_L r(0)
        "learn_err": learn_err,
    }


def _energy(m):
    V = m.V
    return bool(m.rise < 1e-4 * V[0] and np.all(np.isfinite(V))), (
        f"V(0) = {V[0]:.5g}, V({m.periods}T) = {V[-1]:.3g}, largest step increase {m.rise:.2g} "
        f"(only in the first samples after a period boundary); ∫k_p‖e‖² = "
        f"{m.energy[-1]:.4g} ≤ V(0)"
    )


def _bound(m):
    holds = all(p <= b for p, b in zip(m.norm_peak, m.bound, strict=True)) and np.all(
        np.diff(m.bound) < 0
    )
    return bool(holds), (
        f"max ‖e‖ per period = {setup.spread(m.norm_peak)}; bound = {setup.spread(m.bound)} rad"
    )


def _jump(m):
    jumps, expected = m.jumps, m.jump_expected
    return bool(np.all(np.abs(jumps - expected) < 0.01 * np.abs(expected))), (
        f"û_d(jT) − û_d(jT − T_s), j = 1 … {m.periods - 1}: between "
        f"{setup.fmt(jumps.min(axis=0), 4)} and {setup.fmt(jumps.max(axis=0), 4)} N·m; "
        f"k_L r(0) = {setup.fmt(expected, 4)}"
    )


CLAIMS = (
    Claim(
        "position_converges",
        "the position tracking error is asymptotically stable: its peak falls period by "
        "period, below 10% of the first period's",
        "book",
        lambda m: (
            bool(np.all(np.diff(m.peak) < 0) and m.peak[-1] < 0.1 * m.peak[0]),
            f"max |e| per period = {setup.spread(m.peak)} rad",
        ),
    ),
    Claim(
        "velocity_converges",
        "the velocity error converges too (beyond the theory): its peak falls period by period",
        "book",
        lambda m: (
            bool(np.all(np.diff(m.peak_d) < 0)),
            f"max |ė| per period = {setup.spread(m.peak_d)} rad/s",
        ),
    ),
    Claim(
        "lyapunov",
        "V̇ ≤ −k_p‖e‖² (7.51 corrected, V of (7.48) with the delay line as the integral): "
        "V + ∫k_p‖e‖² does not increase beyond sampled-data effects (< 1e-4 V(0))",
        "derived",
        _energy,
    ),
    Claim(
        "theory_bound",
        "the bound the theory gives, ‖e(t)‖ ≤ √(2V(jT)/k_p) for t ≥ jT, holds in every "
        "period and shrinks period by period",
        "derived",
        _bound,
    ),
    Claim(
        "boundary_jump",
        "the pointwise recursion keeps a jump of k_L r(0) in û_d at every period boundary "
        "(r is continuous; û_d = 0 before t = 0)",
        "derived",
        _jump,
    ),
    Claim(
        "learns_u_d",
        "away from the boundary (phase ≥ 1 s) û_d approaches u_d of (7.34) period by period",
        "own",
        lambda m: (
            bool(np.all(np.diff(m.learn_err[1:]) < 0)),
            f"max |û_d − u_d| per period = {setup.spread(m.learn_err)} N·m",
        ),
    ),
)


def figures(m, folder):
    """The run's figures with the applied û_d as its state."""
    from ..sim.figures import save_all
    from .run_figures import slug

    return save_all(m.applied, folder / slug(m.labels["rcl"]), setup.arm())


EXAMPLE = Example(
    id="7.2-2",
    title=TITLE,
    runs=(Run("rcl", simulate_rcl, "RCL"),),
    measure=measure,
    claims=CLAIMS,
    metrics=lambda quick: (
        Metric("RCL", "samples per period N, T_s [ms]", lambda m: f"{SAMPLES}, {1e3 * m.Ts:.5f}"),
        Metric("RCL", "max |e|, period 2 [rad]", lambda m: f"{m.peak[1]:.4g}"),
        Metric("RCL", f"max |e|, period {_periods(quick)} [rad]", lambda m: f"{m.peak[-1]:.4g}"),
        Metric(
            "RCL", f"max |ė|, period {_periods(quick)} [rad/s]", lambda m: f"{m.peak_d[-1]:.4g}"
        ),
        Metric("RCL", "V(0)", lambda m: f"{m.V[0]:.5g}"),
        Metric("RCL", "max |τ| [N·m]", lambda m: f"{np.abs(m.applied.torque).max():.4g}"),
    ),  # fmt: skip
    notes=(
        f"the delay line has {2 * SAMPLES} entries (a ring buffer); the run's result logs "
        "û_d(t_k − T), û_d(t_k − T_s) of it, the figures show the applied "
        "û_d(t_k) = û_d(t_k − T) + K_L r_k",
        f"the quick run simulates {QUICK_PERIODS} periods instead of {PERIODS}",
    ),
    figures=figures,
)
