"""The written verdict on the triple-step paper's §4 claims, generated from the runs.

Each claim becomes a :class:`~armcontrol.examples.result.Statement` marked reproduced or not,
with the measured numbers; nothing here is typed in by hand except the claims' wording and the
thresholds that turn a claim into a test (stated in the text of each statement).
"""

from __future__ import annotations

import numpy as np

from ...control.triple_step import (
    PAPER_GAINS,
    analytic_error,
    error_poles,
    pid_gains,
    settling_time_estimate,
)
from ..result import ExampleResult, Statement
from . import setup as S

#: "No clear difference" and "independent of the initial value" are read as: the steady errors
#: of the compared runs lie within this factor of each other.
SAME_FACTOR = 3.0


#: The gains every triple-step case runs with (table 1), in the order (k0, k1, k2).
GAINS = (PAPER_GAINS["k0"], PAPER_GAINS["k1"], PAPER_GAINS["k2"])


def _gains_text() -> str:
    return ", ".join(f"{k:g}" for k in GAINS)


def _slow_pole() -> float:
    return float(error_poles(*GAINS)[0].real)


def _poles_text() -> str:
    p = error_poles(*GAINS)
    return ", ".join(f"{z.real:.3f}" for z in p)


def controller_for(case: S.Case):
    if case.controller == "TS":
        known = case.payload if case.payload_known else 0.0
        return S.triple_step(payload_known=known, arm_options=case.arm)
    from .baseline import sliding_mode

    known = case.payload if case.payload_known else 0.0
    return sliding_mode(case.controller, payload_known=known, gains=case.smc_gains)


def run_example(
    example, title, cases, statements, out_dir, quick, stem, extra_notes=()
) -> ExampleResult:
    """Run ``cases`` (20 s, steady = last 5 s; quick: 8 s / last 3 s), judge, draw."""
    duration = S.QUICK_HORIZON if quick else S.HORIZON
    window = 3.0 if quick else 5.0
    from tqdm.auto import tqdm

    outcomes = {}
    # progress on a terminal only (disable=None: off when stderr is not a TTY)
    for case in tqdm(cases, desc=example, unit="case", disable=None, leave=False):
        outcomes[case.name] = S.run_case(case, controller_for(case), duration, window)
    metrics = [row for o in outcomes.values() for row in S.metric_rows(o)]
    notes = [
        f"error poles of the exact closed loop (k0, k1, k2 = {_gains_text()}): {_poles_text()} "
        f"1/s; time constant of the slow pole {-1.0 / _slow_pole():.3g} s",
        f"horizon {duration:g} s, steady window the last {window:g} s, T_s = 1 ms, RK4 h = "
        "0.25 ms unless a case's name says otherwise",
        *extra_notes,
    ]
    files = []
    if out_dir is not None:
        from .figures import figure_set

        files = figure_set(list(outcomes.values()), out_dir, stem, title)
    return ExampleResult(
        example=example,
        title=title,
        results={name: o.result for name, o in outcomes.items()},
        metrics=metrics,
        statements=statements(outcomes, window),
        files=files,
        notes=notes,
    )


def _steady(o) -> float:
    return float(np.max(o.steady_error))


def _settle(o, tol) -> float:
    return float(np.max(o.settling[tol]))


def _claims_1e5_and_1s(label, chosen) -> list[Statement]:
    steady = {k: _steady(o) for k, o in chosen.items()}
    settle3 = {k: _settle(o, 1e-3) for k, o in chosen.items()}
    settle5 = {k: _settle(o, 1e-5) for k, o in chosen.items()}
    return [
        Statement(
            f"{label}: steady-state joint errors within 1e-5 rad",
            "book",
            all(v <= 1e-5 for v in steady.values()),
            "; ".join(f"{k}: max |e| = {v:.3g} rad" for k, v in steady.items()),
        ),
        Statement(
            f"{label}: settling within 1 s (judged at the looser 1e-3 rad)",
            "book",
            all(v <= 1.0 for v in settle3.values()),
            "; ".join(
                f"{k}: to 1e-3 rad {settle3[k]:.3g} s, to 1e-5 rad {settle5[k]:.3g} s"
                for k in chosen
            ),
        ),
    ]


def _same(label, chosen, source="book") -> Statement:
    values = {k: _steady(o) for k, o in chosen.items()}
    ratio = max(values.values()) / max(min(values.values()), 1e-300)
    return Statement(
        label + f" (steady errors within a factor {SAME_FACTOR:g})",
        source,
        ratio <= SAME_FACTOR,
        "; ".join(f"{k}: {v:.3g} rad" for k, v in values.items()) + f"; ratio {ratio:.3g}",
    )


def _poles_explain(o) -> Statement:
    """The exact-model run's settling equals what the error poles predict."""
    ref0 = o.result
    e0 = ref0.q_ref[0] - ref0.q[0]
    ed0 = ref0.qd_ref[0] - ref0.qd[0]
    predicted = settling_time_estimate(*GAINS, e0, ed0, 1e-3, horizon=float(ref0.t[-1]))
    measured = o.settling[1e-3]
    with np.errstate(invalid="ignore"):  # inf − inf: both unsettled, compared below
        close = np.abs(predicted - measured) <= 0.1
    ok = bool(np.all(close | (np.isinf(predicted) & np.isinf(measured))))
    return Statement(
        f"{o.case.name}: the settling time to 1e-3 rad is the one the error poles "
        f"({_poles_text()}) predict; the slow pole {_slow_pole():.3f} (integral term) sets it",
        "derived",
        ok,
        f"simulated {S.fmt(measured)} s, from the analytic error dynamics {S.fmt(predicted)} s",
    )


def analytic_match(o) -> Statement:
    """With the exact model the sampled loop follows the continuous error dynamics."""
    r = o.result
    e0, ed0 = r.q_ref[0] - r.q[0], r.qd_ref[0] - r.qd[0]
    deviation = float(np.abs(r.error - analytic_error(r.t, *GAINS, e0, ed0)).max())
    scale = float(np.abs(e0).max())
    return Statement(
        f"{o.case.name}: with the exact model the joint error follows the analytic solution of "
        "χ⃛ + {2:g}χ̈ + {0:g}χ̇ + {1:g}χ = 0 (to 1 % of the initial error; the rest is the 1 ms "
        "sampling)".format(*pid_gains(*GAINS)),
        "derived",
        deviation <= 0.01 * scale,
        f"max deviation {deviation:.3g} rad, initial error {scale:.3g} rad",
    )


def lemniscate_statements(outcomes, window) -> list[Statement]:
    o = outcomes
    out = _claims_1e5_and_1s(
        "Fig. 2 (payload 0 and 10 kg)", {k: o[k] for k in ("fig2 0 kg", "fig2 10 kg (plant only)")}
    )
    out.append(
        _same(
            "Fig. 2: no clear difference between payload 0 and 10 kg, payload unknown to the "
            "controller",
            {k: o[k] for k in ("fig2 0 kg", "fig2 10 kg (plant only)")},
        )
    )
    out.append(
        _same(
            "Fig. 2: no clear difference between payload 0 and 10 kg, payload known to the "
            "controller",
            {k: o[k] for k in ("fig2 0 kg", "fig2 10 kg (known)")},
        )
    )
    out.append(
        _same(
            "Figs. 3–4: accuracy independent of the initial value (10 kg, unknown)",
            {
                k: o[k]
                for k in (
                    "fig2 10 kg (plant only)",
                    "fig3 10 kg (plant only)",
                    "fig4 10 kg (plant only)",
                )
            },
        )
    )
    out.append(
        _same(
            "Figs. 3–4: accuracy independent of the initial value (10 kg, known)",
            {k: o[k] for k in ("fig2 10 kg (known)", "fig3 10 kg (known)", "fig4 10 kg (known)")},
        )
    )
    out.append(_poles_explain(o["fig2 0 kg"]))
    out.append(analytic_match(o["fig2 0 kg"]))
    return out


def helix_statements(outcomes, window) -> list[Statement]:
    o = outcomes
    out = _claims_1e5_and_1s(
        "Fig. 5 (payload 0 and 10 kg)",
        {k: o[k] for k in ("helix 0 kg", "helix 10 kg (plant only)")},
    )
    out.append(
        _same(
            "Fig. 5: payload 0 and 10 kg tracked alike, payload unknown to the controller",
            {k: o[k] for k in ("helix 0 kg", "helix 10 kg (plant only)")},
        )
    )
    out.append(
        _same(
            "Fig. 5: payload 0 and 10 kg tracked alike, payload known to the controller",
            {k: o[k] for k in ("helix 0 kg", "helix 10 kg (known)")},
        )
    )
    out.append(_poles_explain(o["helix 0 kg"]))
    out.append(analytic_match(o["helix 0 kg"]))
    return out
