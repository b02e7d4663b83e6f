"""Example 5.3-4: the tanh(g s) switching of the sliding-mode controllers (after thm 5.3-3).

Book set-up: contrast the boundary-layer controller of ex. 5.3-2 (K = 75I, Λ = 5I, φ = 0.001)
with its tanh(g s) modification, g = 3 (Fig. 5.3.8), and likewise ex. 5.3-3 (K = 50I) with
g = 3 (Fig. 5.3.9). Claims: tanh is continuously differentiable, approximates sgn for large |s|,
gives a uniformly ultimately bounded error and, "by tuning g, performance similar to sgn without
chattering".

Lost in the translation: the figures and every number of the runs. Defaults as
:mod:`chapter5_vss_setup` (M̂ = 6I, V̂_m = Ĝ = 0, start on the reference, tanh runs 10 s, sat 6.3 s;
``quick``: 2 s, the stiff runs 0.5 s). tanh runs use continuous RK4 (0.5 ms), sat LSODA. g = 3 is a
soft layer (slope K·g = 225 vs K/φ = 75 000 for sat): its error is about 100× larger than
sat's; an own run with g = 1/φ = 1000 shows that tuning g recovers the boundary layer's error.
"""

from __future__ import annotations

import numpy as np

from ..control.robust.sliding_mode import SlotineSlidingMode
from . import chapter5_vss_setup as setup
from .result import ExampleResult, Statement

TITLE = "tanh(g s) switching, g = 3, against the sat(s/φ) boundary layer"


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    """Simulate ex. 5.3-4, check it, and (with ``out_dir``) write its figures."""
    robot = setup.arm()
    nominal = setup.nominal()
    lam = setup.LAMBDA
    duration = 2.0 if quick else 10.0
    runs = {
        "sat K=75 phi=0.001": (
            SlotineSlidingMode.create(nominal, lam, 75.0, "saturation", width=1e-3),
            0.5 if quick else setup.DURATION,
            "stiff",
        ),
        "tanh K=75 g=3": (
            SlotineSlidingMode.create(nominal, lam, 75.0, "tanh", gain=3.0),
            duration,
            "rk4",
        ),
        "tanh K=50 g=3": (
            SlotineSlidingMode.create(nominal, lam, 50.0, "tanh", gain=3.0),
            duration,
            "rk4",
        ),
        "tanh K=75 g=1000": (
            SlotineSlidingMode.create(nominal, lam, 75.0, "tanh", gain=1000.0),
            0.5 if quick else setup.DURATION,
            "stiff",
        ),
    }
    runs["sgn K=75"] = (
        SlotineSlidingMode.create(nominal, lam, 75.0, "sign"),
        0.5 if quick else setup.DURATION,
        "digital",
    )
    results = {name: setup.run(c, d, mode, quick=quick) for name, (c, d, mode) in runs.items()}
    window = 0.5 if quick else setup.DURATION
    tv_window = {}
    for name in ("sgn K=75", "sat K=75 phi=0.001", "tanh K=75 g=3"):
        r = results[name]
        tv_window[name] = float(np.abs(np.diff(r.torque[r.t <= window], axis=0)).sum()) / window
    err = {name: setup.error_peak(r) for name, r in results.items()}
    tv = {name: setup.chattering(r) for name, r in results.items()}
    step = max(
        float(np.max(np.abs(np.diff(results[n].torque, axis=0))))
        for n in ("tanh K=75 g=3", "tanh K=50 g=3")
    )
    smooth = step < 5.0
    # notes-ch5-6.md §2 (10 s runs); the quick 2 s horizon has its own peaks
    own75, own50 = (
        ([0.0186, 0.0066], [0.0288, 0.0099]) if quick else ([0.027, 0.013], [0.044, 0.020])
    )
    statements = [
        Statement(
            "tanh(g s) is continuous: no chattering",
            "book",
            smooth and bool(np.all(tv["tanh K=75 g=3"] < 50.0)),
            "largest torque step between 1 ms samples "
            f"{step:.3g}"
            f" N·m; TV/s {setup.fmt(tv['tanh K=75 g=3'])} N·m/s (K = 75, g = 3)",
        ),
        Statement(
            "tanh(g s) gives a uniformly ultimately bounded error",
            "book",
            bool(np.all(err["tanh K=75 g=3"] < 0.05) and np.all(err["tanh K=50 g=3"] < 0.06)),
            f"max |e| = {setup.fmt(err['tanh K=75 g=3'])} (K = 75), "
            f"{setup.fmt(err['tanh K=50 g=3'])} rad (K = 50)",
        ),
        Statement(
            "by tuning g, performance similar to the sgn/sat controllers without chattering",
            "book",
            bool(np.all(err["tanh K=75 g=1000"] < 3.0 * err["sat K=75 phi=0.001"].max() + 1e-5)),
            f"g = 1000: max |e| = {setup.fmt(err['tanh K=75 g=1000'])} rad vs sat φ = 0.001 "
            f"{setup.fmt(err['sat K=75 phi=0.001'])}; g = 3 alone does not: "
            f"{setup.fmt(err['tanh K=75 g=3'])}",
        ),
        Statement(
            "on the same job (K = 75, Λ = 5) chattering is ordered sgn ≫ sat(s/0.001) ≥ tanh(3s)",
            "derived",
            bool(
                tv_window["sgn K=75"] > 1000 * tv_window["sat K=75 phi=0.001"]
                and tv_window["sat K=75 phi=0.001"] >= tv_window["tanh K=75 g=3"]
            ),
            f"control total variation per second over [0, {window:g}] s: "
            + ", ".join(f"{n} {v:.3g}" for n, v in tv_window.items())
            + " N·m/s",
        ),
        Statement(
            f"K = 75, g = 3: max |e| = {setup.fmt(own75)} rad; K = 50, g = 3: {setup.fmt(own50)}"
            f" within {duration:g} s",
            "own",
            bool(
                np.allclose(err["tanh K=75 g=3"], own75, atol=1.5e-3)
                and np.allclose(err["tanh K=50 g=3"], own50, atol=1.5e-3)
            ),
            f"{setup.fmt(err['tanh K=75 g=3'])}, {setup.fmt(err['tanh K=50 g=3'])} rad",
        ),
    ]
    metrics = setup.vss_metrics(results)
    outcome = ExampleResult(
        example="5.3-4",
        title=TITLE,
        results=results,
        metrics=metrics,
        statements=statements,
        notes=["M̂ = 6I, V̂_m = Ĝ = 0 as in ex. 5.3-2/5.3-3 (not stated in the book)"],
    )
    if out_dir is not None:
        outcome.files = setup.save_figures(results, out_dir, robot)
    return outcome
