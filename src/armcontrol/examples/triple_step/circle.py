"""Triple-step paper §4.3 (Figs. 6–8): the spatial circle, triple-step against sliding mode.

Paper: p = (0.3, 0.3, 0.3) + 0.2(u cos t + v sin t), u = (0.4243, 0.5657, 0.7071),
v = (−0.5778, 0.7704, −0.2696), from the end position (0.373, 0.384, 0.4987); payload 0 and
10 kg without disturbance (Figs. 6–7; they sit in §4.2 and are captioned "circular trajectory",
and the spatial circle fits them, notes-triple-step §1), and payload 0 with d = 3 sin 2t (Fig. 8).
Claims: the triple-step controller tracks faster and more accurately than sliding mode, without
its chattering, and rejects the disturbance better.

The paper prints no sliding-mode law: the baseline and its gains are in :mod:`.baseline`
(Slotine thm 5.3-2, sign and boundary-layer variants, K from the gain condition (5.116)).
Set-up: :mod:`.setup`. The verdict is computed from the runs. Its comparison lines depend on
that baseline's gains, a choice the paper leaves open: ``ts-variants`` reruns them under a
second documented choice (the notes' stronger switching gain) and says which lines flip.

Verdict (``armcontrol example ts-4.3``, 20 s), against this baseline: faster tracking **not
reproduced** (to 1e-3 rad: TS 3.8 s, both sliding modes 0.4 s: their gain inside the layer is
far higher, and TS carries the slow integral pole); more accurate **only against the sign
variant at 0 kg** (TS 2.1e-5 rad vs 7.2e-4; the boundary layer reaches 7.5e-7); with 10 kg
unknown TS is the least accurate (1.5e-2 rad vs 8.1e-4 and 3.3e-3); less chattering
**reproduced against sign switching** (total variation 7e2 vs 4e6 N m) but not against the
boundary layer (5e2); disturbance rejection **not reproduced** (7.2e-3 rad vs 7.3e-4 and
1.3e-3): d enters the TS error through s/(s³ + 53s² + 576s + 190), |·| = 1.7e-3 at 2 rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..result import Statement
from . import setup as S
from .verdict import analytic_match, run_example

TITLE = "Triple-step §4.3: spatial circle, triple-step vs sliding mode, payload, disturbance"
FIGURE_STEM = "ts_circle"
CONTROLLERS = ("TS", "SMC-sign", "SMC-BL")
SITUATIONS = {
    "0 kg": {},
    "10 kg": {"payload": S.PAYLOAD},
    "0 kg + d": {"disturbed": True},
}


def cases() -> list[S.Case]:
    return [
        S.Case(f"{c} {label}", "circle", "fig5", controller=c, **kw)
        for label, kw in SITUATIONS.items()
        for c in CONTROLLERS
    ]


#: The claims of Figs. 6–8, each judged against both baselines: (claim, measure, unit).
CLAIMS = (
    ("tracks faster (settling to 1e-3 rad)", "settle", "s"),
    ("is more accurate (steady max |e|)", "steady", "rad"),
    ("chatters less (control total variation)", "tv", "N m"),
)
DISTURBANCE_CLAIM = ("rejects the disturbance better (steady max |e|)", "steady", "rad")
MEASURES = {
    "settle": lambda o: float(np.max(o.settling[1e-3])),
    "steady": lambda o: float(np.max(o.steady_error)),
    "tv": lambda o: float(np.sum(o.total_variation)),
}


@dataclass(frozen=True)
class Comparison:
    """One line of the verdict: triple-step against a baseline in one situation (smaller is
    better for every measure)."""

    line: str
    baseline: str
    ts: float
    other: float
    unit: str

    @property
    def holds(self) -> bool:
        return self.ts < self.other

    @property
    def measured(self) -> str:
        return f"TS {self.ts:.3g} {self.unit}, {self.baseline} {self.other:.3g} {self.unit}"


def comparisons(outcome) -> list[Comparison]:
    """The comparison lines of §4.3; ``outcome(controller, situation)`` gives the run's
    :class:`~.setup.CaseOutcome` (``ts-variants`` reruns them with other baseline gains)."""
    out = []
    for label in SITUATIONS:
        claims = (DISTURBANCE_CLAIM,) if label == "0 kg + d" else CLAIMS
        for claim, measure, unit in claims:
            f = MEASURES[measure]
            ts = f(outcome("TS", label))
            for smc in CONTROLLERS[1:]:
                line = f"{label}: triple-step {claim} than {smc}"
                out.append(Comparison(line, smc, ts, f(outcome(smc, label)), unit))
    return out


def statements(outcomes, window) -> list[Statement]:
    lines = comparisons(lambda controller, label: outcomes[f"{controller} {label}"])
    out = [Statement(c.line, "book", c.holds, c.measured) for c in lines]
    out.append(analytic_match(outcomes["TS 0 kg"]))
    return out


GAIN_NOTE = (
    "the comparisons with the sliding-mode baseline depend on its law and gains, which the paper "
    "leaves open (examples/triple_step/baseline.py); ts-variants reruns them under a second "
    "documented gain choice and says which of these lines flip"
)


def run(out_dir=None, quick: bool = False):
    """Simulate §4.3's cases, measure them, judge the paper's claims, write the figures."""
    return run_example(
        "ts-4.3", TITLE, cases(), statements, out_dir, quick, FIGURE_STEM, extra_notes=[GAIN_NOTE]
    )
