"""Example 5.3-4: the tanh(g s) switching of the sliding-mode controllers (after thm 5.3-3).

Book set-up: contrast the boundary-layer controller of ex. 5.3-2 (K = 75I, Λ = 5I, φ = 0.001)
with its tanh(g s) modification, g = 3 (Fig. 5.3.8), and likewise ex. 5.3-3 (K = 50I) with
g = 3 (Fig. 5.3.9). Claims: tanh is continuously differentiable, approximates sgn for large |s|,
gives a uniformly ultimately bounded error and, "by tuning g, performance similar to sgn without
chattering".

Lost in the translation: the figures and every number of the runs. Defaults as
:mod:`chapter5_vss_setup` (M̂ = 6I, V̂_m = Ĝ = 0, start on the reference, tanh runs 10 s, sat 6.3 s;
``quick``: 2 s, the stiff runs 0.5 s). tanh runs use continuous RK4 (0.5 ms), sat LSODA. g = 3 is a
soft layer (slope K·g = 225 vs K/φ = 75 000 for sat): its error is much larger than sat's
(the verdict gives both); an own run with g = 1/φ = 1000 shows that tuning g recovers the
boundary layer's error.
"""

from __future__ import annotations

import numpy as np

from ..control.robust.sliding_mode import SlotineSlidingMode
from . import chapter5_vss_setup as setup
from .declaration import Claim, Example

TITLE = "tanh(g s) switching, g = 3, against the sat(s/φ) boundary layer"


def _law(kind: str, k: float, **kw):
    return lambda: SlotineSlidingMode.create(setup.nominal(), setup.LAMBDA, k, kind, **kw)


def _short(quick: bool) -> float:
    return 0.5 if quick else setup.DURATION


def _tanh_duration(quick: bool) -> float:
    return 2.0 if quick else 10.0


def _own_errors(quick: bool):
    """notes-ch5-6.md §2 (10 s runs); the quick 2 s horizon has its own peaks."""
    return ([0.0186, 0.0066], [0.0288, 0.0099]) if quick else ([0.027, 0.013], [0.044, 0.020])


RUNS = (
    setup.vss_run("sat_k75", "sat K=75 phi=0.001", _law("saturation", 75.0, width=1e-3),
                  _short, "stiff"),
    setup.vss_run("tanh_k75_g3", "tanh K=75 g=3", _law("tanh", 75.0, gain=3.0),
                  _tanh_duration, "rk4"),
    setup.vss_run("tanh_k50_g3", "tanh K=50 g=3", _law("tanh", 50.0, gain=3.0),
                  _tanh_duration, "rk4"),
    setup.vss_run("tanh_k75_g1000", "tanh K=75 g=1000", _law("tanh", 75.0, gain=1000.0),
                  _short, "stiff"),
    setup.vss_run("sign_k75", "sgn K=75", _law("sign", 75.0), _short, "digital"),
)  # fmt: skip


def measure(m) -> dict:
    window = _short(m.quick)
    tv_window = {}
    for key in ("sign_k75", "sat_k75", "tanh_k75_g3"):
        r = m.runs[key]
        tv_window[key] = float(np.abs(np.diff(r.torque[r.t <= window], axis=0)).sum()) / window
    return {
        "window": window,
        "tv_window": tv_window,
        "err": {key: setup.error_peak(r) for key, r in m.runs.items()},
        "tv": {key: setup.chattering(r) for key, r in m.runs.items()},
        "step": max(
            float(np.max(np.abs(np.diff(m.runs[k].torque, axis=0))))
            for k in ("tanh_k75_g3", "tanh_k50_g3")
        ),
    }


def _chattering_order(m):
    tv = m.tv_window
    holds = tv["sign_k75"] > 1000 * tv["sat_k75"] and tv["sat_k75"] >= tv["tanh_k75_g3"]
    return holds, (
        f"control total variation per second over [0, {m.window:g}] s: "
        + ", ".join(f"{m.labels[k]} {v:.3g}" for k, v in tv.items())
        + " N·m/s"
    )


def _own(m):
    own75, own50 = _own_errors(m.quick)
    err = m.err
    holds = np.allclose(err["tanh_k75_g3"], own75, atol=1.5e-3) and np.allclose(
        err["tanh_k50_g3"], own50, atol=1.5e-3
    )
    return holds, f"{setup.fmt(err['tanh_k75_g3'])}, {setup.fmt(err['tanh_k50_g3'])} rad"


CLAIMS = (
    Claim(
        "tanh_no_chattering",
        "tanh(g s) is continuous: no chattering",
        "book",
        lambda m: (
            m.step < 5.0 and np.all(m.tv["tanh_k75_g3"] < 50.0),
            "largest torque step between 1 ms samples "
            f"{m.step:.3g}"
            f" N·m; TV/s {setup.fmt(m.tv['tanh_k75_g3'])} N·m/s (K = 75, g = 3)",
        ),
    ),
    Claim(
        "tanh_bounded",
        "tanh(g s) gives a uniformly ultimately bounded error",
        "book",
        lambda m: (
            np.all(m.err["tanh_k75_g3"] < 0.05) and np.all(m.err["tanh_k50_g3"] < 0.06),
            f"max |e| = {setup.fmt(m.err['tanh_k75_g3'])} (K = 75), "
            f"{setup.fmt(m.err['tanh_k50_g3'])} rad (K = 50)",
        ),
    ),
    Claim(
        "tuning_g",
        "by tuning g, performance similar to the sgn/sat controllers without chattering",
        "book",
        lambda m: (
            np.all(m.err["tanh_k75_g1000"] < 3.0 * m.err["sat_k75"].max() + 1e-5),
            f"g = 1000: max |e| = {setup.fmt(m.err['tanh_k75_g1000'])} rad vs sat φ = 0.001 "
            f"{setup.fmt(m.err['sat_k75'])}; g = 3 alone does not: "
            f"{setup.fmt(m.err['tanh_k75_g3'])}",
        ),
    ),
    Claim(
        "chattering_order",
        "on the same job (K = 75, Λ = 5) chattering is ordered sgn ≫ sat(s/0.001) ≥ tanh(3s)",
        "derived",
        _chattering_order,
    ),
    Claim(
        "own_errors",
        lambda quick: (
            f"K = 75, g = 3: max |e| = {setup.fmt(_own_errors(quick)[0])} rad; "
            f"K = 50, g = 3: {setup.fmt(_own_errors(quick)[1])} within {_tanh_duration(quick):g} s"
        ),
        "own",
        _own,
    ),
)

EXAMPLE = Example(
    id="5.3-4",
    title=TITLE,
    runs=RUNS,
    measure=measure,
    claims=CLAIMS,
    metrics=setup.vss_metrics(RUNS),
    notes=("M̂ = 6I, V̂_m = Ĝ = 0 as in ex. 5.3-2/5.3-3 (not stated in the book)",),
    figures=setup.figures,
)
