"""Triple-step paper §4: do the verdicts depend on what the paper leaves open?

The reproduction (``ts-4.1`` … ``ts-4.3``) fixes every open choice (:mod:`.setup`, notes §3).
This example reruns the lemniscate from Fig. 2's start and the disturbed circle under the
alternatives the notes list: the rigid-rod reading P2 of I1, I2, I3; the centres of mass at
3l/4; nearly no joint inertia (I2 = I3 = 0.01, I1 = 0.02 kg m²); the elbow-flipped IK branch
θ'_2 for the start; control at 10 kHz; continuous-time control (the law at every RK4 stage, χ
integrated with the plant); the disturbance added to q̈ (as eq. (19) writes it) instead of
to the torques. The controller always uses the same reading as the plant (only a payload is
ever unknown to it). Last, ts-4.3's comparisons with the sliding-mode baseline are rerun under
the baseline's two documented gain choices (:data:`.baseline.GAIN_CHOICES`: K from (5.116),
and the notes' stronger switching gain), and the verdict says which of those lines have the
same outcome under both and which flip.

Verdict (``armcontrol example ts-variants``, 20 s): no alternative rescues the 1 s and 1e-5 rad
claims — the slow error pole −0.340 belongs to the gains, not to the arm or the
implementation — and none makes an unknown 10 kg payload harmless; whether d enters the torques
or q̈ changes its error little on this arm (M(q) is of order 1 kg m²). ``quick`` leaves out
the two expensive variants (10 kHz, continuous).
"""

from __future__ import annotations

import numpy as np

from ..result import Statement
from . import circle
from . import setup as S
from .baseline import GAIN_CHOICES
from .verdict import _poles_explain, run_example

TITLE = "Triple-step §4 under the alternatives the paper leaves open"
FIGURE_STEM = "ts_variants"

EXACT = {
    "P0 (reference)": {},
    "P2 rigid rods": {"arm": {"variant": "P2"}},
    "COM at 3l/4": {"arm": {"r2": 0.375, "r3": 0.375}},
    "joint inertias ~0": {"arm": {"I1": 0.02, "I2": 0.01, "I3": 0.01}},
    "start on branch θ'_2": {"branch": 1},
    "10 kHz control": {"period": 1e-4, "substeps": 1},
    "continuous control": {"period": None, "substeps": 4},
}
UNKNOWN_PAYLOAD = {"P0, 10 kg unknown": {}, "P2, 10 kg unknown": {"arm": {"variant": "P2"}}}
DISTURBANCE = {"circle, d on τ": {}, "circle, d on q̈": {"disturbance_on": "acceleration"}}


#: Left out of ``quick`` runs: the law at 10× and 16× as many instants.
EXPENSIVE = ("10 kHz control", "continuous control")

GAIN_LABELS = {"5.116": "K from (5.116)", "notes": "K from the notes (60 rad/s² through M̂)"}


def baseline_case_name(controller: str, situation: str, gains: str) -> str:
    """The run of ts-4.3's ``controller`` in ``situation`` (triple-step runs do not depend on
    the baseline's gains; its disturbed circle is the "d on τ" run above)."""
    if controller == "TS":
        return "circle, d on τ" if situation == "0 kg + d" else f"circle TS {situation}"
    return f"circle {controller} {situation} [{gains}]"


def _baseline_cases() -> list[S.Case]:
    out = []
    for situation, kw in circle.SITUATIONS.items():
        if situation != "0 kg + d":
            out.append(S.Case(baseline_case_name("TS", situation, ""), "circle", "fig5", **kw))
        for smc in circle.CONTROLLERS[1:]:
            for gains in GAIN_CHOICES:
                name = baseline_case_name(smc, situation, gains)
                out.append(S.Case(name, "circle", "fig5", controller=smc, smc_gains=gains, **kw))
    return out


def cases(quick: bool = False) -> list[S.Case]:
    exact = {k: v for k, v in EXACT.items() if not (quick and k in EXPENSIVE)}
    out = [S.Case(name, "lemniscate", "fig2", **kw) for name, kw in exact.items()]
    out += [
        S.Case(name, "lemniscate", "fig2", payload=S.PAYLOAD, **kw)
        for name, kw in UNKNOWN_PAYLOAD.items()
    ]
    out += [
        S.Case(name, "circle", "fig5", disturbed=True, **kw) for name, kw in DISTURBANCE.items()
    ]
    return out + _baseline_cases()


def gain_choice_statements(outcomes) -> list[Statement]:
    """One statement per comparison line of ts-4.3: its outcome is the same under both of the
    baseline's gain choices (not reproduced: the line depends on the choice)."""
    lines = {
        gains: circle.comparisons(
            lambda controller, situation, g=gains: outcomes[
                baseline_case_name(controller, situation, g)
            ]
        )
        for gains in GAIN_CHOICES
    }
    out = []
    for per_choice in zip(*lines.values(), strict=True):
        verdicts = {c.holds for c in per_choice}
        measured = "; ".join(
            f"{GAIN_LABELS[g]}: {c.measured} ({'holds' if c.holds else 'fails'})"
            for g, c in zip(GAIN_CHOICES, per_choice, strict=True)
        )
        out.append(
            Statement(
                f'ts-4.3 "{per_choice[0].line}" has the same outcome under both gain choices '
                "of the baseline",
                "own",
                len(verdicts) == 1,
                measured,
            )
        )
    return out


def statements(outcomes, window) -> list[Statement]:
    exact = {k: outcomes[k] for k in EXACT if k in outcomes}
    settle = {k: float(np.max(o.settling[1e-3])) for k, o in exact.items()}
    steady = {k: float(np.max(o.steady_error)) for k, o in exact.items()}
    payload = {k: float(np.max(outcomes[k].steady_error)) for k in UNKNOWN_PAYLOAD}
    dist = {k: float(np.max(outcomes[k].steady_error)) for k in DISTURBANCE}
    out = [
        Statement(
            "settling within 1 s (to 1e-3 rad) holds under one of the alternatives",
            "book",
            any(v <= 1.0 for v in settle.values()),
            "; ".join(f"{k}: {v:.3g} s" for k, v in settle.items()),
        ),
        Statement(
            f"steady joint error within 1e-5 rad (last {window:g} s) under one of the alternatives",
            "book",
            any(v <= 1e-5 for v in steady.values()),
            "; ".join(f"{k}: {v:.3g} rad" for k, v in steady.items()),
        ),
        Statement(
            "a 10 kg payload unknown to the controller leaves the accuracy of 0 kg (within 3×) "
            "under one of the readings",
            "book",
            any(v <= 3 * steady["P0 (reference)"] for v in payload.values()),
            "; ".join(f"{k}: {v:.3g} rad" for k, v in payload.items())
            + f"; 0 kg: {steady['P0 (reference)']:.3g} rad",
        ),
    ]
    out += [_poles_explain(exact[k]) for k in ("P2 rigid rods", *EXPENSIVE) if k in exact]
    ratio = dist["circle, d on q̈"] / dist["circle, d on τ"]
    out.append(
        Statement(
            "where d enters (the torques, or q̈ as eq. (19) writes it) changes its error by less "
            "than 3× on this arm, whose M(q) is of order 1 kg m²",
            "own",
            1 / 3 < ratio < 3,
            "; ".join(f"{k}: steady max |e| {v:.3g} rad" for k, v in dist.items())
            + f"; ratio {ratio:.3g}",
        )
    )
    return out + gain_choice_statements(outcomes)


def run(out_dir=None, quick: bool = False):
    """Simulate the alternatives, judge the paper's claims under each, write the figures."""
    return run_example("ts-variants", TITLE, cases(quick), statements, out_dir, quick, FIGURE_STEM)
