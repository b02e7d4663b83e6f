"""Triple-step paper §4.2: the cylindrical helix, payload 0 and 10 kg (Fig. 5).

Paper: x = 0.3 + 0.1 cos t, y = 0.3 + 0.1 sin t, z = 0.2 − 0.033 t from the end position
(0.373, 0.384, 0.4987). Claims: steady error within 1e-5 rad and settling within 1 s for both
payloads, also from other initial values. Set-up: :mod:`.setup`; verdict computed from the runs.

Verdict (``armcontrol example ts-4.2``, 20 s): steady error within 1e-5 rad and settling within
1 s **not reproduced** (1.2e-4 rad in the last 5 s with the exact model; settling to 1e-3 rad
after 4.8–8.9 s, as the slow error pole −0.340 predicts, the start being 0.3 m off the helix);
payload 0 and 10 kg alike **only when the controller knows the payload** (1.4e-2 rad unknown).
"""

from __future__ import annotations

from . import setup as S
from .verdict import helix_statements, run_example

TITLE = "Triple-step §4.2: cylindrical helix, payload 0 / 10 kg"
FIGURE_STEM = "ts_helix"


def cases() -> list[S.Case]:
    return [
        S.Case("helix 0 kg", "helix", "fig5"),
        S.Case("helix 10 kg (plant only)", "helix", "fig5", payload=S.PAYLOAD),
        S.Case("helix 10 kg (known)", "helix", "fig5", payload=S.PAYLOAD, payload_known=True),
    ]


def run(out_dir=None, quick: bool = False):
    """Simulate §4.2's cases, measure them, judge the paper's claims, write the figures."""
    return run_example("ts-4.2", TITLE, cases(), helix_statements, out_dir, quick, FIGURE_STEM)
