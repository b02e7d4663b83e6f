"""Triple-step paper §4.1: the lemniscate from three initial positions, payload 0 and 10 kg.

Paper (Yu et al. 2020, Figs. 2–4): tip reference x = 0.4 + 0.3 sin t, y = 0.3 + 0.2 sin 2t, z = 0;
initial end positions (0.465, 0.264, 0.107) with payload 0 and 10 kg (Fig. 2), (0.234, 0.365,
−0.134) and (0.597, 0.408, 0.109) with 10 kg (Figs. 3, 4); gains k₀ = 5, k₁ = 15, k₂ = 38.
Claims: steady joint errors within 1e-5 rad, settling within 1 s, no clear difference between
the payloads (Fig. 2), accuracy independent of the initial value (Figs. 3–4).

Set-up and every choice the paper leaves open: :mod:`.setup` (notes-triple-step §3). The
payload is run both ways: in the plant only (the controller's model has none: the robustness
reading) and known to the controller. The error poles (−0.340, −14.70, −37.96, derived from the
gains) of the exact closed loop explain the timing: the slow pole, created by the integral
term, decays as e^{−0.34 t}, so an initial error of a few tenths of a radian needs several
seconds to fall below 1e-3 rad and most of the horizon to fall below 1e-5 rad, whatever the
payload (the derived claim checks the runs against this). A payload known to the controller
leaves the loop exactly linear; unknown, its dynamics act as a time-varying disturbance the PID
loop does not remove. The verdict (``armcontrol example ts-4.1``) prints what holds and the
measured numbers.
"""

from __future__ import annotations

from . import setup as S
from . import verdict as V

TITLE = "Triple-step §4.1: lemniscate, three initial positions, payload 0 / 10 kg"

#: Key, label, start, payload known to the controller (every 10 kg payload is in the plant).
CASES = (
    S.Case("fig2_0kg", "fig2 0 kg", "lemniscate", "fig2"),
    S.Case("fig2_10kg_unknown", "fig2 10 kg (plant only)", "lemniscate", "fig2", payload=S.PAYLOAD),
    S.Case("fig2_10kg_known", "fig2 10 kg (known)", "lemniscate", "fig2", payload=S.PAYLOAD,
           payload_known=True),
    S.Case("fig3_10kg_unknown", "fig3 10 kg (plant only)", "lemniscate", "fig3", payload=S.PAYLOAD),
    S.Case("fig4_10kg_unknown", "fig4 10 kg (plant only)", "lemniscate", "fig4", payload=S.PAYLOAD),
    S.Case("fig3_10kg_known", "fig3 10 kg (known)", "lemniscate", "fig3", payload=S.PAYLOAD,
           payload_known=True),
    S.Case("fig4_10kg_known", "fig4 10 kg (known)", "lemniscate", "fig4", payload=S.PAYLOAD,
           payload_known=True),
)  # fmt: skip
_BY_KEY = {c.key: c for c in CASES}

CLAIMS = (
    *V.claims_1e5_and_1s("Fig. 2 (payload 0 and 10 kg)", ("fig2_0kg", "fig2_10kg_unknown")),
    V.same(
        "same_payload_unknown",
        "Fig. 2: no clear difference between payload 0 and 10 kg, payload unknown to the "
        "controller",
        ("fig2_0kg", "fig2_10kg_unknown"),
    ),
    V.same(
        "same_payload_known",
        "Fig. 2: no clear difference between payload 0 and 10 kg, payload known to the controller",
        ("fig2_0kg", "fig2_10kg_known"),
    ),
    V.same(
        "start_independent_unknown",
        "Figs. 3–4: accuracy independent of the initial value (10 kg, unknown)",
        ("fig2_10kg_unknown", "fig3_10kg_unknown", "fig4_10kg_unknown"),
    ),
    V.same(
        "start_independent_known",
        "Figs. 3–4: accuracy independent of the initial value (10 kg, known)",
        ("fig2_10kg_known", "fig3_10kg_known", "fig4_10kg_known"),
    ),
    V.poles_explain("poles_settling", _BY_KEY["fig2_0kg"]),
    V.analytic_match(_BY_KEY["fig2_0kg"]),
)

EXAMPLE = V.example("ts-4.1", TITLE, CASES, CLAIMS, "ts_lemniscate")
