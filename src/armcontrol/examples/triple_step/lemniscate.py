"""Triple-step paper §4.1: the lemniscate from three initial positions, payload 0 and 10 kg.

Paper (Yu et al. 2020, Figs. 2–4): tip reference x = 0.4 + 0.3 sin t, y = 0.3 + 0.2 sin 2t, z = 0;
initial end positions (0.465, 0.264, 0.107) with payload 0 and 10 kg (Fig. 2), (0.234, 0.365,
−0.134) and (0.597, 0.408, 0.109) with 10 kg (Figs. 3, 4); gains k₀ = 5, k₁ = 15, k₂ = 38.
Claims: steady joint errors within 1e-5 rad, settling within 1 s, no clear difference between
the payloads (Fig. 2), accuracy independent of the initial value (Figs. 3–4).

Set-up and every choice the paper leaves open: :mod:`.setup` (notes-triple-step §3). The
payload is run both ways: in the plant only (the controller's model has none: the robustness
reading) and known to the controller. The verdict is computed from the runs; the error poles
(−0.340, −14.70, −37.96) of the exact closed loop explain it: the slow pole, created by the
integral term, decays as e^{−0.34 t}, so an initial error of 0.1–0.6 rad needs ~4–9 s to fall
below 1e-3 rad and ~15–22 s to fall below 1e-5 rad, whatever the payload.

Verdict (``armcontrol example ts-4.1``, 20 s; the command prints it, computed from the runs):

* steady error within 1e-5 rad: **not reproduced** — 4.3e-5 rad (0 kg) in the last 5 s, still
  decaying with the slow pole; 2.5e-2 rad with the 10 kg payload unknown to the controller;
* settling within 1 s: **not reproduced** — to 1e-3 rad after 3.1–6.2 s, to 1e-5 rad after
  19–20 s (0 kg), exactly as the error poles predict (the derived check);
* no clear difference between 0 and 10 kg: **reproduced only if the controller knows the
  payload** (then the errors are identical: the loop is exactly linear); unknown, the payload's
  dynamics act as a time-varying disturbance the PID loop does not remove (578× larger error);
* accuracy independent of the initial value: **reproduced** for the steady error (the mismatch
  dominates it), while the transients and settling times do depend on the start.
"""

from __future__ import annotations

from . import setup as S
from .verdict import lemniscate_statements, run_example

TITLE = "Triple-step §4.1: lemniscate, three initial positions, payload 0 / 10 kg"
FIGURE_STEM = "ts_lemniscate"


def cases() -> list[S.Case]:
    return [
        S.Case("fig2 0 kg", "lemniscate", "fig2"),
        S.Case("fig2 10 kg (plant only)", "lemniscate", "fig2", payload=S.PAYLOAD),
        S.Case("fig2 10 kg (known)", "lemniscate", "fig2", payload=S.PAYLOAD, payload_known=True),
        S.Case("fig3 10 kg (plant only)", "lemniscate", "fig3", payload=S.PAYLOAD),
        S.Case("fig4 10 kg (plant only)", "lemniscate", "fig4", payload=S.PAYLOAD),
        S.Case("fig3 10 kg (known)", "lemniscate", "fig3", payload=S.PAYLOAD, payload_known=True),
        S.Case("fig4 10 kg (known)", "lemniscate", "fig4", payload=S.PAYLOAD, payload_known=True),
    ]


def run(out_dir=None, quick: bool = False):
    """Simulate §4.1's cases, measure them, judge the paper's claims, write the figures."""
    return run_example("ts-4.1", TITLE, cases(), lemniscate_statements, out_dir, quick, FIGURE_STEM)
