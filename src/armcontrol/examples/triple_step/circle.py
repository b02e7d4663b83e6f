"""Triple-step paper §4.3 (Figs. 6–8): the spatial circle, triple-step against sliding mode.

Paper: p = (0.3, 0.3, 0.3) + 0.2(u cos t + v sin t), u = (0.4243, 0.5657, 0.7071),
v = (−0.5778, 0.7704, −0.2696), from the end position (0.373, 0.384, 0.4987); payload 0 and
10 kg without disturbance (Figs. 6–7; they sit in §4.2 and are captioned "circular trajectory",
and the spatial circle fits them, notes-triple-step §1), and payload 0 with d = 3 sin 2t (Fig. 8).
Claims: the triple-step controller tracks faster and more accurately than sliding mode, without
its chattering, and rejects the disturbance better.

The paper prints no sliding-mode law: the baseline and its gains are in :mod:`.baseline`
(Slotine thm 5.3-2, sign and boundary-layer variants, K from the gain condition (5.116)).
Set-up: :mod:`.setup`. The verdict is computed from the runs.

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


def _compare(outcomes, label, claim, measure, better, unit) -> list[Statement]:
    """One statement per baseline: TS is better than it in ``measure`` for situation ``label``."""
    out = []
    ts = measure(outcomes[f"TS {label}"])
    for smc in CONTROLLERS[1:]:
        other = measure(outcomes[f"{smc} {label}"])
        out.append(
            Statement(
                f"{label}: triple-step {claim} than {smc}",
                "book",
                bool(better(ts, other)),
                f"TS {ts:.3g} {unit}, {smc} {other:.3g} {unit}",
            )
        )
    return out


def statements(outcomes, window) -> list[Statement]:
    settle = lambda o: float(np.max(o.settling[1e-3]))  # noqa: E731
    steady = lambda o: float(np.max(o.steady_error))  # noqa: E731
    tv = lambda o: float(np.sum(o.total_variation))  # noqa: E731
    out = []
    for label in ("0 kg", "10 kg"):
        out += _compare(
            outcomes, label, "tracks faster (settling to 1e-3 rad)", settle, lambda a, b: a < b, "s"
        )
        out += _compare(
            outcomes, label, "is more accurate (steady max |e|)", steady, lambda a, b: a < b, "rad"
        )
        out += _compare(
            outcomes,
            label,
            "chatters less (control total variation)",
            tv,
            lambda a, b: a < b,
            "N m",
        )
    out += _compare(
        outcomes,
        "0 kg + d",
        "rejects the disturbance better (steady max |e|)",
        steady,
        lambda a, b: a < b,
        "rad",
    )
    out.append(analytic_match(outcomes["TS 0 kg"]))
    return out


def run(out_dir=None, quick: bool = False):
    """Simulate §4.3's cases, measure them, judge the paper's claims, write the figures."""
    return run_example("ts-4.3", TITLE, cases(), statements, out_dir, quick, FIGURE_STEM)
