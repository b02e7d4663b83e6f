"""Triple-step paper §4.2: the cylindrical helix, payload 0 and 10 kg (Fig. 5).

Paper: x = 0.3 + 0.1 cos t, y = 0.3 + 0.1 sin t, z = 0.2 − 0.033 t from the end position
(0.373, 0.384, 0.4987). Claims: steady error within 1e-5 rad and settling within 1 s for both
payloads, also from other initial values. Set-up: :mod:`.setup`; the start is off the helix,
so the settling is that of the slow error pole −0.340 (derived from the gains), as on the
lemniscate. The payload is run unknown to the controller and known to it. The verdict
(``armcontrol example ts-4.2``) prints what holds and the measured numbers.
"""

from __future__ import annotations

from . import setup as S
from . import verdict as V

TITLE = "Triple-step §4.2: cylindrical helix, payload 0 / 10 kg"

CASES = (
    S.Case("helix_0kg", "helix 0 kg", "helix", "fig5"),
    S.Case("helix_10kg_unknown", "helix 10 kg (plant only)", "helix", "fig5", payload=S.PAYLOAD),
    S.Case("helix_10kg_known", "helix 10 kg (known)", "helix", "fig5", payload=S.PAYLOAD,
           payload_known=True),
)  # fmt: skip

CLAIMS = (
    *V.claims_1e5_and_1s("Fig. 5 (payload 0 and 10 kg)", ("helix_0kg", "helix_10kg_unknown")),
    V.same(
        "same_payload_unknown",
        "Fig. 5: payload 0 and 10 kg tracked alike, payload unknown to the controller",
        ("helix_0kg", "helix_10kg_unknown"),
    ),
    V.same(
        "same_payload_known",
        "Fig. 5: payload 0 and 10 kg tracked alike, payload known to the controller",
        ("helix_0kg", "helix_10kg_known"),
    ),
    V.poles_explain("poles_settling", CASES[0]),
    V.analytic_match(CASES[0]),
)

EXAMPLE = V.example("ts-4.2", TITLE, CASES, CLAIMS, "ts_helix")
