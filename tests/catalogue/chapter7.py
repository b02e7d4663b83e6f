"""The reduced-computation laws of §7.2 (DCAL, RCL) and the adaptive robust controller of §7.3.

DCAL estimates the two link masses (the plant carries a 0.3 kg payload its model lacks). The
RCL learns over a period of 0.1 s (100 samples at 1 ms) on a reference of that period, so
three trials fit in the 0.3 s job; it is digital only (``continuous=False``: its delay line has
no continuous-time form, and a continuous run is refused with "discrete by nature; give
period=T", tests/control/test_reduced_computation.py). The adaptive
robust controller runs in both forms, ‖r‖ (table 7.3.1) and per joint (7.95), the
latter with joint weights.
"""

from __future__ import annotations

from armcontrol.control.adaptive import LinearParametrisation
from armcontrol.control.reduced_computation import DesiredCompensation, RepetitiveControl
from armcontrol.control.robust.adaptive_robust import AdaptiveRobust
from armcontrol.trajectory import Sinusoid

from .example import TWO_LINK, Example

#: period 0.1 s, q_d = q_c + 0.1 sin(20πt): the RCL's trials are 100 samples long
_REPEATED = Sinusoid.create([0.4, 0.9], amplitude=0.1, period=0.1)

EXAMPLES = [
    Example(
        "DesiredCompensation (DCAL, link masses)",
        lambda: DesiredCompensation.create(
            LinearParametrisation.link_masses(TWO_LINK), 20.0, 100.0, 50.0, 5.0, lam=5.0
        ),
    ),
    Example(
        "RepetitiveControl (RCL, 100-sample delay line)",
        lambda: RepetitiveControl.create(2, 0.1, 1e-3, 20.0, 100.0, 10.0, 20.0, lam=5.0),
        reference=_REPEATED,
        continuous=False,
    ),
    Example(
        "RepetitiveControl (RCL, bounded learning, warm start)",
        lambda: RepetitiveControl.create(
            2,
            0.1,
            1e-3,
            20.0,
            100.0,
            10.0,
            [20.0, 10.0],
            lam=5.0,
            initial_line=[[20.0, 5.0]] * 100,
            learning_limit=[25.0, 8.0],
        ),  # fmt: skip
        reference=_REPEATED,
        continuous=False,
    ),
    Example(
        "AdaptiveRobust (‖r‖, table 7.3.1)",
        lambda: AdaptiveRobust.create(2, 20.0, 10.0, 0.5, 1.0, lam=5.0),
    ),
    Example(
        "AdaptiveRobust (|r_i| per joint, (7.95), joint weights)",
        lambda: AdaptiveRobust.create(
            2,
            [20.0, 10.0],
            10.0,
            0.5,
            0.5,
            lam=5.0,
            theta0=[1.0, 0.5, 0.5],
            per_joint=True,
            weights=[1.0, 0.5],
        ),
    ),
]
