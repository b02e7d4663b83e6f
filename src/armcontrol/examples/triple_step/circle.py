"""Triple-step paper §4.3 (Figs. 6–8): the spatial circle, triple-step against sliding mode.

Paper: p = (0.3, 0.3, 0.3) + 0.2(u cos t + v sin t), u = (0.4243, 0.5657, 0.7071),
v = (−0.5778, 0.7704, −0.2696), from the end position (0.373, 0.384, 0.4987); payload 0 and
10 kg without disturbance (Figs. 6–7; they sit in §4.2 and are captioned "circular trajectory",
and the spatial circle fits them, notes-triple-step §1), and payload 0 with d = 3 sin 2t (Fig. 8).
Claims: the triple-step controller tracks faster and more accurately than sliding mode, without
its chattering, and rejects the disturbance better.

The paper prints no sliding-mode law: the baseline and its gains are in :mod:`.baseline`
(Slotine thm 5.3-2, sign and boundary-layer variants, K from the gain condition (5.116)).
Set-up: :mod:`.setup`. Every comparison line is judged against both baselines in each
situation, from the runs (the verdict, ``armcontrol example ts-4.3``, prints the numbers). Those
lines depend on the baseline's gains, a choice the paper leaves open: ``ts-variants`` reruns
them under a second documented choice (the notes' stronger switching gain) and says which
lines flip. d enters the triple-step error through s/(s³ + 53s² + 576s + 190) (derived from
the gains; ``tests/examples/test_triple_step_examples.py`` checks the runs against it).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..declaration import Claim
from . import setup as S
from . import verdict as V

TITLE = "Triple-step §4.3: spatial circle, triple-step vs sliding mode, payload, disturbance"

#: Controller key → name (:mod:`.baseline`'s variant names), triple-step first.
CONTROLLERS = {"ts": "TS", "smc_sign": "SMC-sign", "smc_bl": "SMC-BL"}
#: Situation key → (label, the case's settings).
SITUATIONS: dict[str, tuple[str, S.CaseSettings]] = {
    "0kg": ("0 kg", {}),
    "10kg": ("10 kg", {"payload": S.PAYLOAD}),
    "0kg_d": ("0 kg + d", {"disturbed": True}),
}
DISTURBED = "0kg_d"

#: The claims of Figs. 6–8 (key, claim, measure, unit), each judged against both baselines;
#: the disturbed situation has the last one only.
CLAIMS_OF = (
    ("settle", "tracks faster (settling to 1e-3 rad)", V.settle, "s"),
    ("steady", "is more accurate (steady max |e|)", V.steady, "rad"),
    ("tv", "chatters less (control total variation)", lambda o: float(o.total_variation.sum()),
     "N m"),
)  # fmt: skip
DISTURBANCE_CLAIM = ("reject", "rejects the disturbance better (steady max |e|)", V.steady, "rad")


@dataclass(frozen=True)
class Line:
    """One comparison line of the verdict: triple-step against ``baseline`` in ``situation``
    (keys of :data:`CONTROLLERS` and :data:`SITUATIONS`); smaller is better for every
    measure."""

    key: str
    text: str
    situation: str
    baseline: str
    measure: Callable
    unit: str

    def judge(self, outcome: Callable[[str, str], S.CaseOutcome]) -> tuple[bool, str]:
        """(triple-step is better, the numbers); ``outcome(controller, situation)`` gives the
        run's :class:`~.setup.CaseOutcome` (``ts-variants`` judges the line on its own runs)."""
        ts = self.measure(outcome("ts", self.situation))
        other = self.measure(outcome(self.baseline, self.situation))
        name = CONTROLLERS[self.baseline]
        return ts < other, f"TS {ts:.3g} {self.unit}, {name} {other:.3g} {self.unit}"


def lines() -> list[Line]:
    """The comparison lines of §4.3, in the verdict's order."""
    out = []
    for situation, (label, _) in SITUATIONS.items():
        claims = (DISTURBANCE_CLAIM,) if situation == DISTURBED else CLAIMS_OF
        for key, claim, measure, unit in claims:
            for smc in list(CONTROLLERS)[1:]:
                text = f"{label}: triple-step {claim} than {CONTROLLERS[smc]}"
                out.append(Line(f"{key}_{situation}_{smc}", text, situation, smc, measure, unit))
    return out


def case_key(controller: str, situation: str) -> str:
    return f"{controller}_{situation}"


CASES = tuple(
    S.Case(case_key(c, s), f"{name} {label}", "circle", "fig5", controller=name, **kw)
    for s, (label, kw) in SITUATIONS.items()
    for c, name in CONTROLLERS.items()
)


def _line_claim(line: Line):
    return Claim(
        line.key,
        line.text,
        "book",
        lambda m: line.judge(lambda c, s: m.outcomes[case_key(c, s)]),
    )


CLAIMS = (*(_line_claim(line) for line in lines()), V.analytic_match(CASES[0]))

GAIN_NOTE = (
    "the comparisons with the sliding-mode baseline depend on its law and gains, which the paper "
    "leaves open (examples/triple_step/baseline.py); ts-variants reruns them under a second "
    "documented gain choice and says which of these lines flip"
)

EXAMPLE = V.example("ts-4.3", TITLE, CASES, CLAIMS, "ts_circle", notes=(GAIN_NOTE,))
