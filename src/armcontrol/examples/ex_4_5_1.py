"""Example 4.5-1: simulation of a digital computed-torque controller (book §4.5, notes §2, §1.2).

Book set-up: the arm, reference and PD computed-torque law of ex. 4.4-1 (K_p = 100, K_v = 20),
with CTL moved into DIG(IK, T, x): the torque is computed at t = kT and held (ZOH), the arm is
integrated by RK4 with period T_R = 5 ms for all runs.
(a) sample period: T = 5 ms gives an error "very small, very similar to ex. 4.4-1"; performance
degrades as T grows; T = 0.1 s gives a limit cycle in the torque (Fig. 4.5.6c), a periodic
oscillation of e about 0 (Fig. 4.5.5d).
(b) position-only sensing: velocities from a derivative filter with pole ν = 0.1; two filters, one
on q_k (v_k, also used in N(q, v_k)) and one on e_k (ė_k); estimates zeroed at IK = 0;
performance comparable to (a) except for a **larger initial error transient**.

Lost in the translation (notes §0.1): the derivative filter "(4.5.7)" itself; the sample periods
of Fig. 4.5.5 b–c; the initial state and duration; every number.

Documented defaults: rest at q = 0; 10 s (``quick`` changes nothing: the limit cycle needs the
long run to settle, and the whole example takes about a second). The filter is the simulator's
filtered backward difference (:class:`~armcontrol.sim.sensors.Sensors`, velocity="difference"):
v_k = [(q_k − q_k−1)/T + α v_k−1]/(1 + α), unit DC gain, pole ν = α/(1 + α); the book's ν = 0.1
is therefore **α = ν/(1 − ν) = 1/9**. The filter on e_k is the sensors' ``error_filter``, which
hands the law the same filter applied to q_d (D[e] = D[q_d] − v_k since D is linear).
The (4.115) variant ė_k = q̇_dk − v_k is also run, for its own numbers.

Why T = 0.1 s oscillates [derived]: the exact-model digital loop is a ZOH double integrator per
joint with PD feedback, characteristic polynomial z² + (k_pT²/2 + k_vT − 2) z + (1 − k_vT +
k_pT²/2); at T = 0.1 s it is z² + 0.5z − 0.5 = (z − 0.5)(z + 1): a pole at z = −1, a sustained
oscillation of period 2T, i.e. deviations that alternate in sign every sample.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..sim import RigidArm, Sensors, simulate
from ..sim.metrics import max_error
from . import chapter4_setup as setup
from .result import ExampleResult, Statement

TITLE = "digital computed-torque control: sample period and position-only sensing"
RK_PERIOD = 5e-3
FILTER_POLE = 0.1


def filter_alpha(pole: float) -> float:
    """α of :class:`~armcontrol.sim.sensors.Sensors` whose filter pole ν = α/(1 + α) is ``pole``."""
    if not 0.0 <= pole < 1.0:
        raise ValueError(f"filter pole must be in [0, 1), got {pole!r}")
    return pole / (1.0 - pole)


def error_poles(period: float, kp: float = setup.KP, kv: float = setup.KV) -> np.ndarray:
    """Closed-loop z-poles of the sampled exact-model PD-CT loop (ZOH double integrator).

    [derived]; see the module docstring.
    """
    a = 0.5 * kp * period**2
    return np.roots([1.0, a + kv * period - 2.0, 1.0 - kv * period + a])


def intersample_error(result, reference) -> tuple[np.ndarray, np.ndarray]:
    """e(t) at every RK step of a run made with ``log_substeps`` (the start of each step:
    t_k + j T_R, j = 0 … substeps − 1), as app. B's TRESP shows it."""
    times = result.t_substeps[:-1]
    states = result.state_substeps[:-1]
    n = result.q.shape[1]
    desired = np.array([reference(t).q for t in times])
    return times, desired - states[:, :n]


def _alternation(deviation: np.ndarray) -> float:
    """Share of consecutive samples whose deviation changes sign."""
    s = np.sign(deviation)
    return float(np.mean(s[1:] * s[:-1] < 0))


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    """Simulate ex. 4.5-1 (a) and (b), check them, and (with ``out_dir``) write the figures."""
    duration = 10.0
    robot = setup.arm()
    plant = RigidArm(robot)
    law = setup.controller(robot)
    ref = setup.reference()
    q0, qd0 = setup.initial_state()
    common = dict(q0=q0, qd0=qd0)
    alpha = filter_alpha(FILTER_POLE)
    sensors = Sensors(velocity="difference", filter_alpha=alpha)
    two_filters = Sensors(velocity="difference", filter_alpha=alpha, error_filter=True)

    def digital(T, reference=ref, **kw):
        substeps = int(round(T / RK_PERIOD))
        return simulate(
            plant, law, reference, duration, period=T, substeps=substeps, **common, **kw
        )

    runs = {
        "continuous": simulate(
            plant, law, ref, duration, output_interval=RK_PERIOD, substeps=5, **common
        ),
        "T = 5 ms": digital(5e-3),
        "T = 0.1 s": digital(0.1, log_substeps=True),
        "position only, T = 5 ms": digital(5e-3, sensors=two_filters),
        "position only (4.115), T = 5 ms": digital(5e-3, sensors=sensors),
    }
    cont, fast, slow = runs["continuous"], runs["T = 5 ms"], runs["T = 0.1 s"]
    pos, pos115 = runs["position only, T = 5 ms"], runs["position only (4.115), T = 5 ms"]
    late = duration - 2.0

    # (a) T = 5 ms against the continuous run (same 5 ms instants)
    gap = float(np.max(np.abs(fast.error - cont.error)))
    peak_c, peak_f = np.max(np.abs(cont.error), axis=0), np.max(np.abs(fast.error), axis=0)
    steady_f = max_error(fast, start=late)

    # (a) T = 0.1 s: deviation from the T = 5 ms run at the 0.1 s instants
    every = int(round(0.1 / 5e-3))
    d_tau = slow.torque - fast.torque[::every]
    w_late = slow.t >= late
    w_mid = (slow.t >= late - 1.0) & (slow.t < late)
    alt_tau = _alternation(d_tau[w_late, 1])
    amp_late = float(np.max(np.abs(d_tau[w_late, 1])))
    amp_mid = float(np.max(np.abs(d_tau[w_mid, 1])))
    tau2_slow = (float(slow.torque[w_late, 1].min()), float(slow.torque[w_late, 1].max()))
    fl = fast.t >= late
    tau2_fast = (float(fast.torque[fl, 1].min()), float(fast.torque[fl, 1].max()))
    poles = error_poles(0.1)
    t_dense, e_dense = intersample_error(slow, ref)
    inter = np.max(np.abs(e_dense[t_dense >= late]), axis=0)
    # e between samples minus the T = 5 ms error, averaged over each 0.1 s period
    d_e = (e_dense - fast.error[: len(t_dense)]).reshape(-1, every, 2).mean(axis=1)
    e_late = slow.t[:-1] >= late
    alt_e = min(_alternation(d_e[e_late, 0]), _alternation(d_e[e_late, 1]))

    # (b) position-only: initial transient and steady error
    first = fast.t <= 1.0
    tr_a = float(np.max(np.abs(fast.error[first, 0])))
    tr_b = float(np.max(np.abs(pos.error[first, 0])))
    steady_b = max_error(pos, start=late)
    steady_115 = max_error(pos115, start=late)

    statements = [
        Statement(
            "(a) T = 5 ms: the error is very small, very similar to the continuous ex. 4.4-1",
            "book",
            gap < 0.1 * float(np.max(peak_c)) and float(np.max(steady_f)) < 1e-3,
            f"max |e_T − e_cont| = {gap:.2e} rad (peaks {setup.fmt(peak_f)} vs "
            f"{setup.fmt(peak_c)}); last-2-s max |e| = {setup.fmt(steady_f)} rad",
        ),
        Statement(
            "(a) T = 0.1 s: a sustained oscillation (limit cycle) in the torque and in e",
            "book",
            alt_tau > 0.95 and alt_e > 0.95 and 0.7 < amp_late / amp_mid < 1.4,
            f"share of samples (last 2 s) where the deviation from the T = 5 ms run changes "
            f"sign (period 2T): Δτ2 {alt_tau:.0%}, per-period mean of inter-sample Δe "
            f"{alt_e:.0%}; max |Δτ2| {amp_mid:.3g} → {amp_late:.3g} N·m one second later",
        ),
        Statement(
            "(a) the T = 0.1 s loop has a closed-loop pole at z = −1 (poles 0.5, −1)",
            "derived",
            bool(np.allclose(np.sort(poles), [-1.0, 0.5], atol=1e-12)),
            f"roots of z² + 0.5z − 0.5: {setup.fmt(np.sort(poles))}",
        ),
        Statement(
            "(b) position-only sensing: a larger initial error transient than (a) at T = 5 ms",
            "book",
            tr_b > tr_a,
            f"first-second max |e1| = {tr_b:.4g} rad vs {tr_a:.4g} rad with measured q̇ "
            f"(filter pole ν = {FILTER_POLE} ⇒ α = {alpha:.4g})",
        ),
        Statement(
            "(b) otherwise comparable to (a): steady error as small as with measured q̇",
            "book",
            bool(np.all(steady_b < 2.0 * steady_f)),
            f"last-2-s max |e| = {setup.fmt(steady_b)} vs {setup.fmt(steady_f)} rad",
        ),
        Statement(
            "T = 0.1 s torque τ2 swings about −15.4…34.2 N·m (7.5…11.9 N·m at T = 5 ms)",
            "own",
            abs(tau2_slow[0] + 15.4) < 0.5 and abs(tau2_slow[1] - 34.2) < 0.5,
            f"τ2 over the last 2 s: {tau2_slow[0]:.2f}…{tau2_slow[1]:.2f} N·m at T = 0.1 s, "
            f"{tau2_fast[0]:.2f}…{tau2_fast[1]:.2f} N·m at T = 5 ms",
        ),
        Statement(
            "(4.115) ė_k = q̇_dk − v_k: a larger steady error than the two-filter method",
            "own",
            bool(np.all(steady_115 > 2.0 * steady_b)),
            f"last-2-s max |e| = {setup.fmt(steady_115)} vs {setup.fmt(steady_b)} rad "
            "(larger, but not a failure: the book's 'does not work' is not reproduced)",
        ),
    ]
    metrics = []
    for name, res in runs.items():
        metrics.append((name, "max |e| [rad]", setup.fmt(max_error(res))))
        metrics.append((name, "max |e|, last 2 s [rad]", setup.fmt(max_error(res, start=late))))
        metrics.append(
            (name, "max |e1|, first 1 s [rad]", f"{np.max(np.abs(res.error[res.t <= 1, 0])):.4g}")
        )
    metrics.append(("T = 0.1 s", "inter-sample max |e|, last 2 s [rad]", setup.fmt(inter)))
    metrics.append(
        ("T = 0.1 s", "τ2 range, last 2 s [N·m]", f"{tau2_slow[0]:.2f}…{tau2_slow[1]:.2f}")
    )
    outcome = ExampleResult(
        example="4.5-1",
        title=TITLE,
        results=runs,
        metrics=metrics,
        statements=statements,
        notes=[
            f"filter pole ν = {FILTER_POLE} mapped to Sensors(filter_alpha = ν/(1 − ν) = "
            f"{alpha:.4g})",
            "at T = 0.1 s the error at the sample instants is small; between samples it is "
            f"{setup.fmt(inter)} rad (logged at every T_R = 5 ms step): the oscillation is mostly "
            "inter-sample, the book's loss of observability under sampling",
            "initial state q(0) = q̇(0) = 0 and the duration are documented defaults",
        ],
    )
    if out_dir is not None:
        from ..sim.figures import save_all

        folder = Path(out_dir)
        for name, res in runs.items():
            slug = "".join(c if c.isalnum() else "_" for c in name).strip("_")
            while "__" in slug:
                slug = slug.replace("__", "_")
            outcome.files += save_all(res, folder / slug, robot)
    return outcome
