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
long run to settle, and the example is short). The filter is the simulator's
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
from .declaration import Claim, Example, Metric, Run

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


DURATION = 10.0  # ``quick`` changes nothing: the limit cycle needs the long run to settle
LATE = DURATION - 2.0


def _alpha() -> float:
    return filter_alpha(FILTER_POLE)


def _continuous(quick: bool):
    robot = setup.arm()
    q0, qd0 = setup.initial_state()
    return simulate(RigidArm(robot), setup.controller(robot), setup.reference(), DURATION,
                    output_interval=RK_PERIOD, substeps=5, q0=q0, qd0=qd0)  # fmt: skip


def _digital(T: float, sensors: str | None = None, **kw):
    """The law at T (ZOH), RK4 with T_R = 5 ms; ``sensors``: None (q̇ measured), "two filters"
    (filters on q_k and e_k) or "4.115" (the filter on q_k only)."""

    def simulate_one(quick: bool):
        robot = setup.arm()
        q0, qd0 = setup.initial_state()
        extra = dict(kw)
        if sensors is not None:
            extra["sensors"] = Sensors(velocity="difference", filter_alpha=_alpha(),
                                       error_filter=sensors == "two filters")  # fmt: skip
        return simulate(RigidArm(robot), setup.controller(robot), setup.reference(), DURATION,
                        period=T, substeps=int(round(T / RK_PERIOD)), q0=q0, qd0=qd0,
                        **extra)  # fmt: skip

    return simulate_one


RUNS = (
    Run("continuous", _continuous),
    Run("t_5_ms", _digital(5e-3), "T = 5 ms"),
    Run("t_100_ms", _digital(0.1, log_substeps=True), "T = 0.1 s"),
    Run("position_only", _digital(5e-3, "two filters"), "position only, T = 5 ms"),
    Run("position_only_4_115", _digital(5e-3, "4.115"), "position only (4.115), T = 5 ms"),
)


def measure(m) -> dict:
    cont, fast, slow = m.runs["continuous"], m.runs["t_5_ms"], m.runs["t_100_ms"]
    pos, pos115 = m.runs["position_only"], m.runs["position_only_4_115"]
    # (a) T = 0.1 s: deviation from the T = 5 ms run at the 0.1 s instants
    every = int(round(0.1 / 5e-3))
    d_tau = slow.torque - fast.torque[::every]
    w_late = slow.t >= LATE
    w_mid = (slow.t >= LATE - 1.0) & (slow.t < LATE)
    fl = fast.t >= LATE
    t_dense, e_dense = intersample_error(slow, setup.reference())
    # e between samples minus the T = 5 ms error, averaged over each 0.1 s period
    d_e = (e_dense - fast.error[: len(t_dense)]).reshape(-1, every, 2).mean(axis=1)
    e_late = slow.t[:-1] >= LATE
    first = fast.t <= 1.0
    return {
        # (a) T = 5 ms against the continuous run (same 5 ms instants)
        "gap": float(np.max(np.abs(fast.error - cont.error))),
        "peak_c": np.max(np.abs(cont.error), axis=0),
        "peak_f": np.max(np.abs(fast.error), axis=0),
        "steady_f": max_error(fast, start=LATE),
        "alt_tau": _alternation(d_tau[w_late, 1]),
        "amp_late": float(np.max(np.abs(d_tau[w_late, 1]))),
        "amp_mid": float(np.max(np.abs(d_tau[w_mid, 1]))),
        "tau2_slow": (float(slow.torque[w_late, 1].min()), float(slow.torque[w_late, 1].max())),
        "tau2_fast": (float(fast.torque[fl, 1].min()), float(fast.torque[fl, 1].max())),
        "poles": error_poles(0.1),
        "inter": np.max(np.abs(e_dense[t_dense >= LATE]), axis=0),
        "alt_e": min(_alternation(d_e[e_late, 0]), _alternation(d_e[e_late, 1])),
        # (b) position-only: initial transient and steady error
        "tr_a": float(np.max(np.abs(fast.error[first, 0]))),
        "tr_b": float(np.max(np.abs(pos.error[first, 0]))),
        "steady_b": max_error(pos, start=LATE),
        "steady_115": max_error(pos115, start=LATE),
    }


def _limit_cycle(m):
    holds = m.alt_tau > 0.95 and m.alt_e > 0.95 and 0.7 < m.amp_late / m.amp_mid < 1.4
    return holds, (
        f"share of samples (last 2 s) where the deviation from the T = 5 ms run changes "
        f"sign (period 2T): Δτ2 {m.alt_tau:.0%}, per-period mean of inter-sample Δe "
        f"{m.alt_e:.0%}; max |Δτ2| {m.amp_mid:.3g} → {m.amp_late:.3g} N·m one second later"
    )


def _own_torque_swing(m):
    lo, hi = m.tau2_slow
    return abs(lo + 15.4) < 0.5 and abs(hi - 34.2) < 0.5, (
        f"τ2 over the last 2 s: {lo:.2f}…{hi:.2f} N·m at T = 0.1 s, "
        f"{m.tau2_fast[0]:.2f}…{m.tau2_fast[1]:.2f} N·m at T = 5 ms"
    )


CLAIMS = (
    Claim(
        "t_5_ms_like_continuous",
        "(a) T = 5 ms: the error is very small, very similar to the continuous ex. 4.4-1",
        "book",
        lambda m: (
            m.gap < 0.1 * float(np.max(m.peak_c)) and float(np.max(m.steady_f)) < 1e-3,
            f"max |e_T − e_cont| = {m.gap:.2e} rad (peaks {setup.fmt(m.peak_f)} vs "
            f"{setup.fmt(m.peak_c)}); last-2-s max |e| = {setup.fmt(m.steady_f)} rad",
        ),
    ),
    Claim(
        "t_100_ms_limit_cycle",
        "(a) T = 0.1 s: a sustained oscillation (limit cycle) in the torque and in e",
        "book",
        _limit_cycle,
    ),
    Claim(
        "t_100_ms_pole",
        "(a) the T = 0.1 s loop has a closed-loop pole at z = −1 (poles 0.5, −1)",
        "derived",
        lambda m: (
            np.allclose(np.sort(m.poles), [-1.0, 0.5], atol=1e-12),
            f"roots of z² + 0.5z − 0.5: {setup.fmt(np.sort(m.poles))}",
        ),
    ),
    Claim(
        "position_only_transient",
        "(b) position-only sensing: a larger initial error transient than (a) at T = 5 ms",
        "book",
        lambda m: (
            m.tr_b > m.tr_a,
            f"first-second max |e1| = {m.tr_b:.4g} rad vs {m.tr_a:.4g} rad with measured q̇ "
            f"(filter pole ν = {FILTER_POLE} ⇒ α = {_alpha():.4g})",
        ),
    ),
    Claim(
        "position_only_steady",
        "(b) otherwise comparable to (a): steady error as small as with measured q̇",
        "book",
        lambda m: (
            np.all(m.steady_b < 2.0 * m.steady_f),
            f"last-2-s max |e| = {setup.fmt(m.steady_b)} vs {setup.fmt(m.steady_f)} rad",
        ),
    ),
    Claim(
        "t_100_ms_torque_swing",
        "T = 0.1 s torque τ2 swings about −15.4…34.2 N·m (7.5…11.9 N·m at T = 5 ms)",
        "own",
        _own_torque_swing,
    ),
    Claim(
        "filter_4_115_larger_error",
        "(4.115) ė_k = q̇_dk − v_k: a larger steady error than the two-filter method",
        "own",
        lambda m: (
            np.all(m.steady_115 > 2.0 * m.steady_b),
            f"last-2-s max |e| = {setup.fmt(m.steady_115)} vs {setup.fmt(m.steady_b)} rad "
            "(larger, but not a failure: the book's 'does not work' is not reproduced)",
        ),
    ),
)


def _metrics(run: Run) -> list[Metric]:
    def res(m):
        return m.runs[run.key]

    return [
        Metric(run.label, "max |e| [rad]", lambda m: setup.fmt(max_error(res(m)))),
        Metric(run.label, "max |e|, last 2 s [rad]",
               lambda m: setup.fmt(max_error(res(m), start=LATE))),
        Metric(run.label, "max |e1|, first 1 s [rad]",
               lambda m: f"{np.max(np.abs(res(m).error[res(m).t <= 1, 0])):.4g}"),
    ]  # fmt: skip


def _folder(label: str) -> str:
    """The figure folder of a run: its label with every run of non-alphanumerics as one "_"."""
    slug = "".join(c if c.isalnum() else "_" for c in label).strip("_")
    while "__" in slug:
        slug = slug.replace("__", "_")
    return slug


def figures(m, folder: Path) -> list[Path]:
    from ..sim.figures import save_all

    robot = setup.arm()
    files = []
    for key, res in m.runs.items():
        files += save_all(res, folder / _folder(m.labels[key]), robot)
    return files


EXAMPLE = Example(
    id="4.5-1",
    title=TITLE,
    runs=RUNS,
    measure=measure,
    claims=CLAIMS,
    metrics=(
        *(row for run in RUNS for row in _metrics(run)),
        Metric("T = 0.1 s", "inter-sample max |e|, last 2 s [rad]", lambda m: setup.fmt(m.inter)),
        Metric(
            "T = 0.1 s",
            "τ2 range, last 2 s [N·m]",
            lambda m: f"{m.tau2_slow[0]:.2f}…{m.tau2_slow[1]:.2f}",
        ),
    ),  # fmt: skip
    notes=(
        f"filter pole ν = {FILTER_POLE} mapped to Sensors(filter_alpha = ν/(1 − ν) = "
        f"{filter_alpha(FILTER_POLE):.4g})",
        lambda m: (
            "at T = 0.1 s the error at the sample instants is small; between samples it "
            f"is {setup.fmt(m.inter)} rad (logged at every T_R = 5 ms step): the oscillation is "
            "mostly inter-sample, the book's loss of observability under sampling"
        ),
        "initial state q(0) = q̇(0) = 0 and the duration are documented defaults",
    ),
    figures=figures,
)
