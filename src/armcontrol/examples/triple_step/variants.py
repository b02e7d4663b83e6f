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
same outcome under both and which flip (those depend on the baseline's gain choice).

The claims ask whether any alternative rescues the 1 s and 1e-5 rad claims (the slow error
pole −0.340 belongs to the gains, not to the arm or the implementation) or makes an unknown
10 kg payload harmless, and whether it matters that d enters the torques or q̈ (M(q) is of
order 1 kg m² on this arm). The verdict (``armcontrol example ts-variants``) prints the
answers and the numbers. ``quick`` leaves out the two expensive variants (10 kHz, continuous).
"""

from __future__ import annotations

from functools import partial

from ..declaration import Claim
from . import circle
from . import setup as S
from . import verdict as V
from .baseline import GAIN_CHOICES

TITLE = "Triple-step §4 under the alternatives the paper leaves open"

#: The exact-model lemniscate from Fig. 2's start: key → (label, the case's settings).
EXACT: dict[str, tuple[str, S.CaseSettings]] = {
    "p0": ("P0 (reference)", {}),
    "p2": ("P2 rigid rods", {"arm": {"variant": "P2"}}),
    "com_3l4": ("COM at 3l/4", {"arm": {"r2": 0.375, "r3": 0.375}}),
    "joint_inertia_0": ("joint inertias ~0", {"arm": {"I1": 0.02, "I2": 0.01, "I3": 0.01}}),
    "branch_2": ("start on branch θ'_2", {"branch": 1}),
    "control_10khz": ("10 kHz control", {"period": 1e-4, "substeps": 1}),
    "continuous": ("continuous control", {"period": None, "substeps": 4}),
}
UNKNOWN_PAYLOAD: dict[str, tuple[str, S.CaseSettings]] = {
    "p0_10kg_unknown": ("P0, 10 kg unknown", {}),
    "p2_10kg_unknown": ("P2, 10 kg unknown", {"arm": {"variant": "P2"}}),
}
DISTURBANCE: dict[str, tuple[str, S.CaseSettings]] = {
    "d_on_torque": ("circle, d on τ", {}),
    "d_on_qdd": ("circle, d on q̈", {"disturbance_on": "acceleration"}),
}

#: Left out of ``quick`` runs: the law at 10× and 16× as many instants.
EXPENSIVE = ("control_10khz", "continuous")

#: A gain choice of the baseline → its key in run keys and claim keys, and its label.
GAIN_KEYS = {"5.116": "k5116", "notes": "knotes"}
GAIN_LABELS = {"5.116": "K from (5.116)", "notes": "K from the notes (60 rad/s² through M̂)"}


def baseline_key(controller: str, situation: str, gains: str) -> str:
    """The run of ts-4.3's ``controller`` in ``situation`` (keys of :data:`.circle.CONTROLLERS`
    and :data:`.circle.SITUATIONS`) under the gain choice ``gains``; triple-step runs do not
    depend on the baseline's gains, and its disturbed circle is the "d on τ" run."""
    if controller == "ts":
        return "d_on_torque" if situation == circle.DISTURBED else f"circle_ts_{situation}"
    return f"circle_{controller}_{situation}_{GAIN_KEYS[gains]}"


def _baseline_cases() -> list[S.Case]:
    out = []
    for situation, (label, kw) in circle.SITUATIONS.items():
        if situation != circle.DISTURBED:
            key = baseline_key("ts", situation, "")
            out.append(S.Case(key, f"circle TS {label}", "circle", "fig5", **kw))
        for smc, name in list(circle.CONTROLLERS.items())[1:]:
            for gains in GAIN_CHOICES:
                out.append(S.Case(baseline_key(smc, situation, gains),
                                  f"circle {name} {label} [{gains}]", "circle", "fig5",
                                  controller=name, smc_gains=gains, **kw))  # fmt: skip
    return out


def _exact(quick: bool) -> dict[str, tuple[str, S.CaseSettings]]:
    return {k: v for k, v in EXACT.items() if not (quick and k in EXPENSIVE)}


def cases(quick: bool = False) -> list[S.Case]:
    out = [
        S.Case(key, name, "lemniscate", "fig2", **kw) for key, (name, kw) in _exact(quick).items()
    ]
    out += [
        S.Case(key, name, "lemniscate", "fig2", payload=S.PAYLOAD, **kw)
        for key, (name, kw) in UNKNOWN_PAYLOAD.items()
    ]
    out += [
        S.Case(key, name, "circle", "fig5", disturbed=True, **kw)
        for key, (name, kw) in DISTURBANCE.items()
    ]
    return out + _baseline_cases()


def _gain_choice_claim(line: circle.Line) -> Claim:
    """ts-4.3's ``line`` has the same outcome under both of the baseline's gain choices (not
    reproduced: the line depends on the choice)."""

    def predicate(m):
        judged = {
            g: line.judge(partial(lambda g, c, s: m.outcomes[baseline_key(c, s, g)], g))
            for g in GAIN_CHOICES
        }
        measured = "; ".join(
            f"{GAIN_LABELS[g]}: {text} ({'holds' if holds else 'fails'})"
            for g, (holds, text) in judged.items()
        )
        return len({holds for holds, _ in judged.values()}) == 1, measured

    return Claim(
        f"gains_{line.key}",
        f'ts-4.3 "{line.text}" has the same outcome under both gain choices of the baseline',
        "own",
        predicate,
    )


def _any_settles(m):
    values = {m.labels[k]: V.settle(m.outcomes[k]) for k in _exact(m.quick)}
    return any(v <= 1.0 for v in values.values()), "; ".join(
        f"{k}: {v:.3g} s" for k, v in values.items()
    )


def _any_accurate(m):
    values = {m.labels[k]: V.steady(m.outcomes[k]) for k in _exact(m.quick)}
    return any(v <= 1e-5 for v in values.values()), "; ".join(
        f"{k}: {v:.3g} rad" for k, v in values.items()
    )


def _payload_harmless(m):
    reference = V.steady(m.outcomes["p0"])
    values = {m.labels[k]: V.steady(m.outcomes[k]) for k in UNKNOWN_PAYLOAD}
    return any(v <= 3 * reference for v in values.values()), (
        "; ".join(f"{k}: {v:.3g} rad" for k, v in values.items()) + f"; 0 kg: {reference:.3g} rad"
    )


def _disturbance_entry(m):
    values = {m.labels[k]: V.steady(m.outcomes[k]) for k in DISTURBANCE}
    ratio = V.steady(m.outcomes["d_on_qdd"]) / V.steady(m.outcomes["d_on_torque"])
    return 1 / 3 < ratio < 3, (
        "; ".join(f"{k}: steady max |e| {v:.3g} rad" for k, v in values.items())
        + f"; ratio {ratio:.3g}"
    )


def claims(quick: bool) -> list[Claim]:
    """The paper's claims under the alternatives, the pole checks of the runs that change the
    loop (the arm reading, and the control period when the expensive variants run), the
    disturbance's entry, and ts-4.3's comparison lines under both gain choices."""
    cases_by_key = {c.key: c for c in cases(quick)}
    out = [
        Claim(
            "settle_1s_any",
            "settling within 1 s (to 1e-3 rad) holds under one of the alternatives",
            "book",
            _any_settles,
        ),
        Claim(
            "steady_1e5_any",
            lambda quick: (
                "steady joint error within 1e-5 rad (last "
                f"{V.window(quick):g} s) under one of the alternatives"
            ),
            "book",
            _any_accurate,
        ),
        Claim(
            "payload_harmless_any",
            "a 10 kg payload unknown to the controller leaves the accuracy of 0 kg (within 3×) "
            "under one of the readings",
            "book",
            _payload_harmless,
        ),
    ]
    out += [
        V.poles_explain(f"poles_settling_{k}", cases_by_key[k])
        for k in ("p2", *EXPENSIVE)
        if k in cases_by_key
    ]
    out.append(
        Claim(
            "disturbance_entry",
            "where d enters (the torques, or q̈ as eq. (19) writes it) changes its error by less "
            "than 3× on this arm, whose M(q) is of order 1 kg m²",
            "own",
            _disturbance_entry,
        )
    )
    return out + [_gain_choice_claim(line) for line in circle.lines()]


EXAMPLE = V.example("ts-variants", TITLE, cases, claims, "ts_variants")
