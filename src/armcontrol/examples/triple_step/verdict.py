"""The triple-step paper's §4 examples as declarations: cases, measurements, metrics, claims.

Each section (:mod:`.lemniscate`, :mod:`.helix`, :mod:`.circle`, :mod:`.variants`) lists its
cases (:class:`~.setup.Case`, each under a stable key) and its claims; :func:`example` makes
them an :class:`~armcontrol.examples.declaration.Example` read by the one runner: a run per
case, every case measured alike (:func:`~.setup.measure_case`, ``m.outcomes[key]``), the same
metrics table and figures. The claim builders below are shared by the sections; nothing in
them is typed in by hand except the claims' wording and the thresholds that turn a claim into
a test (stated in the text of each claim).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ...control.triple_step import (
    PAPER_GAINS,
    analytic_error,
    error_poles,
    pid_gains,
    settling_time_estimate,
)
from ..declaration import Claim, Example, Metric, Run
from . import setup as S

#: "No clear difference" and "independent of the initial value" are read as: the steady errors
#: of the compared runs lie within this factor of each other.
SAME_FACTOR = 3.0

#: The gains every triple-step case runs with (table 1), in the order (k0, k1, k2).
GAINS = (PAPER_GAINS["k0"], PAPER_GAINS["k1"], PAPER_GAINS["k2"])

Cases = Sequence[S.Case] | Callable[[bool], Sequence[S.Case]]


def duration(quick: bool) -> float:
    """The horizon: 20 s (quick: 8 s)."""
    return S.QUICK_HORIZON if quick else S.HORIZON


def window(quick: bool) -> float:
    """The steady window, the end of the run: 5 s (quick: 3 s)."""
    return 3.0 if quick else 5.0


def _gains_text() -> str:
    return ", ".join(f"{k:g}" for k in GAINS)


def _slow_pole() -> float:
    return float(error_poles(*GAINS)[0].real)


def _poles_text() -> str:
    return ", ".join(f"{z.real:.3f}" for z in error_poles(*GAINS))


def _cases_of(cases: Cases, quick: bool) -> list[S.Case]:
    return list(cases(quick) if callable(cases) else cases)


def _run(case: S.Case) -> Run:
    return Run(case.key, lambda quick: S.simulate_case(case, duration(quick)), case.name)


def _case_metrics(case: S.Case) -> list[Metric]:
    """The metrics table rows of one case."""

    def row(quantity, value) -> Metric:
        return Metric(case.name, quantity, lambda m: value(m.outcomes[case.key]))

    return [
        row("steady max |e_i| (rad)", lambda o: S.fmt(o.steady_error)),
        *(
            row(f"settling time to {tol:g} rad (s)", lambda o, tol=tol: S.fmt(o.settling[tol]))
            for tol in S.TOLERANCES
        ),
        row("steady max tip error (m)", lambda o: f"{o.tip_error_steady:.3g}"),
        row("peak |τ_i| (N m)", lambda o: S.fmt(o.peak_torque)),
        row("control total variation (N m)", lambda o: S.fmt(o.total_variation)),
    ]


def _horizon_note(m) -> str:
    text = (
        f"horizon {duration(m.quick):g} s, steady window the last {m.window:g} s, T_s = 1 ms, "
        "RK4 h = 0.25 ms unless a case's name says otherwise"
    )
    failed = [f"{o.case.name}: {o.failed}" for o in m.outcomes.values() if o.failed]
    return text + ("; FAILED (partial runs measured): " + "; ".join(failed) if failed else "")


def example(
    id: str,
    title: str,
    cases: Cases,
    claims: Sequence[Claim] | Callable[[bool], Sequence[Claim]],
    stem: str,
    notes: Sequence[str] = (),
) -> Example:
    """§4's ``cases`` (a function of ``quick`` where the set depends on it) and ``claims`` as
    one declaration: a run per case (20 s, steady = last 5 s; quick: 8 s / last 3 s), the
    metrics table per case, the figures ``{stem}_*.png`` (:func:`.figures.figure_set`)."""

    def measure(m) -> dict:
        w = window(m.quick)
        chosen = _cases_of(cases, m.quick)
        return {
            "window": w,
            "outcomes": {c.key: S.measure_case(c, m.runs[c.key], w) for c in chosen},
        }

    def figures(m, folder):
        from .figures import figure_set

        return figure_set(list(m.outcomes.values()), folder, stem, title)

    poles = (
        f"error poles of the exact closed loop (k0, k1, k2 = {_gains_text()}): {_poles_text()} "
        f"1/s; time constant of the slow pole {-1.0 / _slow_pole():.3g} s"
    )
    return Example(
        id=id,
        title=title,
        runs=lambda quick: [_run(c) for c in _cases_of(cases, quick)],
        claims=claims,
        measure=measure,
        metrics=lambda quick: [r for c in _cases_of(cases, quick) for r in _case_metrics(c)],
        notes=(poles, _horizon_note, *notes),
        figures=figures,
    )


def steady(o) -> float:
    """The largest joint error over the steady window (rad)."""
    return float(np.max(o.steady_error))


def settle(o, tol: float = 1e-3) -> float:
    """The last joint's settling time to ``tol`` rad (s; inf: never)."""
    return float(np.max(o.settling[tol]))


def claims_1e5_and_1s(label: str, keys: Sequence[str]) -> list[Claim]:
    """The paper's two §4 claims for the runs ``keys``: steady error within 1e-5 rad and
    settling within 1 s (judged at the looser 1e-3 rad)."""

    def accuracy(m):
        values = {m.labels[k]: steady(m.outcomes[k]) for k in keys}
        return all(v <= 1e-5 for v in values.values()), "; ".join(
            f"{k}: max |e| = {v:.3g} rad" for k, v in values.items()
        )

    def settling(m):
        holds = all(settle(m.outcomes[k]) <= 1.0 for k in keys)
        return holds, "; ".join(
            f"{m.labels[k]}: to 1e-3 rad {settle(m.outcomes[k], 1e-3):.3g} s, to 1e-5 rad "
            f"{settle(m.outcomes[k], 1e-5):.3g} s"
            for k in keys
        )

    return [
        Claim("steady_1e5", f"{label}: steady-state joint errors within 1e-5 rad", "book",
              accuracy),
        Claim("settle_1s", f"{label}: settling within 1 s (judged at the looser 1e-3 rad)",
              "book", settling),
    ]  # fmt: skip


def same(key: str, text: str, keys: Sequence[str], source: str = "book") -> Claim:
    """The runs ``keys`` reach steady errors within :data:`SAME_FACTOR` of each other."""

    def predicate(m):
        values = {m.labels[k]: steady(m.outcomes[k]) for k in keys}
        ratio = max(values.values()) / max(min(values.values()), 1e-300)
        return ratio <= SAME_FACTOR, (
            "; ".join(f"{k}: {v:.3g} rad" for k, v in values.items()) + f"; ratio {ratio:.3g}"
        )

    return Claim(key, text + f" (steady errors within a factor {SAME_FACTOR:g})", source, predicate)


def poles_explain(key: str, case: S.Case) -> Claim:
    """The exact-model run's settling equals what the error poles predict (within 0.1 s)."""

    def predicate(m):
        r = m.outcomes[case.key].result
        e0, ed0 = r.q_ref[0] - r.q[0], r.qd_ref[0] - r.qd[0]
        predicted = settling_time_estimate(*GAINS, e0, ed0, 1e-3, horizon=float(r.t[-1]))
        measured = m.outcomes[case.key].settling[1e-3]
        with np.errstate(invalid="ignore"):  # inf − inf: both unsettled, compared below
            close = np.abs(predicted - measured) <= 0.1
        holds = bool(np.all(close | (np.isinf(predicted) & np.isinf(measured))))
        return holds, (
            f"simulated {S.fmt(measured)} s, from the analytic error dynamics {S.fmt(predicted)} s"
        )

    return Claim(
        key,
        f"{case.name}: the settling time to 1e-3 rad is the one the error poles "
        f"({_poles_text()}) predict; the slow pole {_slow_pole():.3f} (integral term) sets it",
        "derived",
        predicate,
    )


def analytic_match(case: S.Case) -> Claim:
    """With the exact model the sampled loop follows the continuous error dynamics."""

    def predicate(m):
        r = m.outcomes[case.key].result
        e0, ed0 = r.q_ref[0] - r.q[0], r.qd_ref[0] - r.qd[0]
        deviation = float(np.abs(r.error - analytic_error(r.t, *GAINS, e0, ed0)).max())
        scale = float(np.abs(e0).max())
        return deviation <= 0.01 * scale, (
            f"max deviation {deviation:.3g} rad, initial error {scale:.3g} rad"
        )

    return Claim(
        "analytic_error",
        f"{case.name}: with the exact model the joint error follows the analytic solution of "
        "χ⃛ + {2:g}χ̈ + {0:g}χ̇ + {1:g}χ = 0 (to 1 % of the initial error; the rest is the 1 ms "
        "sampling)".format(*pid_gains(*GAINS)),
        "derived",
        predicate,
    )
