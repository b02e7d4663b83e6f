"""Shared set-up of the single-link examples of §7.4 (7.4-1 RLED, 7.4-2 RLFJ).

Book data (7.125), (7.157): m = 1 kg, L = 1 m, f_d = 3 N·m·s, J = 0.2 kg·m², q_d = sin t, from
rest. Not printed, assumed (as the notes): g = 9.8 m/s², m̄ = mL² + J = 1.2 kg·m² by (7.101),
and q measured from the hanging position (G = mgL sin q, gravity along the base x axis). Both
examples run the continuous loop by RK4 at 0.5 ms, logged every 1 ms, for 10 s (quick: 6 s),
and check the book's one claim, "the tracking error is asymptotically stable", on windows of the
error, and the corrected Lyapunov function (7.115) / (7.143) on the run.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..model import Link, Robot
from ..trajectory import Sinusoid
from .chapter7_setup import windows
from .declaration import Claim, Metric, Run

MASS, LENGTH, VISCOUS, ROTOR, GRAVITY = 1.0, 1.0, 3.0, 0.2, 9.8
MBAR = MASS * LENGTH**2 + ROTOR  # (7.101), assumed
MGL = MASS * GRAVITY * LENGTH
OUTPUT_INTERVAL, SUBSTEPS = 1e-3, 2
ASSUMED = (
    "assumed (not printed): g = 9.8 m/s², m̄ = mL² + J = 1.2 kg·m², q from the hanging position"
)


def duration(quick: bool) -> float:
    return 6.0 if quick else 10.0


def reference() -> Sinusoid:
    """q_d = sin t."""
    return Sinusoid.create([0.0], amplitude=1.0, period=2.0 * math.pi)


def robot(name: str, source: str, **link) -> Robot:
    """One link: point mass m at L, viscous f_d, rotor J at gear 1 (``link``: more of
    :class:`~armcontrol.model.Link`'s fields)."""
    arm = Link(joint="R", a=LENGTH, mass=MASS, viscous=VISCOUS, motor_inertia=ROTOR,
               gear_ratio=1.0, name="link", **link)  # fmt: skip
    return Robot(links=(arm,), gravity=np.array([GRAVITY, 0.0, 0.0]), name=name, source=source)


def simulate_from_rest(plant, controller, quick: bool):
    """The continuous loop from q = 0 over :func:`duration`."""
    from ..sim import simulate

    return simulate(plant, controller, reference(), duration(quick), q0=[0.0],
                    output_interval=OUTPUT_INTERVAL, substeps=SUBSTEPS)  # fmt: skip


def corrective_run(plant, controller, label: str) -> Run:
    """The run ``"corrective"`` of ``controller()`` on ``plant()`` (:func:`simulate_from_rest`)."""
    return Run("corrective", lambda quick: simulate_from_rest(plant(), controller(), quick), label)


def peaks_metric(label: str) -> Metric:
    """The table's row of :func:`tracking`'s windowed peaks."""
    return Metric(
        label, "max |e| per window [rad]", lambda m: ", ".join(f"{p:.3g}" for p in m.peaks)
    )


def assumed(printed: str, table: str) -> str:
    """The note of both examples: the assumptions and the printed law replaced."""
    return f"{ASSUMED}; the printed {printed} are replaced by the corrected table {table}"


def tracking(result, edges) -> dict:
    """The windowed peaks of |e| over ``edges`` and their text, for :data:`TRACKING`."""
    peaks = windows(result.t, result.error[:, 0], edges)
    spans = zip(edges[:-1], edges[1:], strict=True)
    text = ", ".join(f"[{a:g}, {b:g}] s: {p:.3g}" for (a, b), p in zip(spans, peaks, strict=True))
    return {"peaks": peaks, "peaks_text": text}


#: The book's claim of both examples, read from :func:`tracking`'s measures.
TRACKING = Claim(
    "tracking_converges",
    "the tracking error is asymptotically stable",
    "book",
    lambda m: (
        bool(np.all(np.diff(m.peaks) < 0) and m.peaks[-1] < 0.1 * m.peaks[0]),
        f"max |e| on {m.peaks_text} rad",
    ),
)


def lyapunov_claim(text: str) -> Claim:
    """V non-increasing along the run and the gain conditions ``m.cond``
    (:meth:`gain_condition`) hold; ``m.V`` is V at every sample."""

    def holds(m):
        cond, V = m.cond, m.V
        return bool(cond.holds and cond.printed and np.diff(V).max() <= 1e-12 * V[0]), (
            f"λ(Q_L) = {cond.link:g}, λ(Q_{m.actuator}) = {cond.actuator:g}, √5/(4m₁) = "
            f"{cond.coupling:.4g}; V(0) = {V[0]:.5g}, largest step increase {np.diff(V).max():.2g}"
        )

    return Claim("lyapunov", text, "derived", holds)


def figure(result, path: Path, title: str, drive: str, traces, trace_label: str,
           error, error_label: str) -> Path:  # fmt: skip
    """The book's lost figure and the actuator: e(t), the input (ylabel ``drive``), the
    ``traces`` [(values, style, label)] (ylabel ``trace_label``) and |``error``| (log scale)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 9.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots(4, 1, sharex=True)
    t = result.t
    ax[0].plot(t, result.error[:, 0])
    ax[0].set_ylabel("e = q_d − q [rad]")
    ax[1].plot(t, result.torque[:, 0])
    ax[1].set_ylabel(drive)
    for values, style, label in traces:
        ax[2].plot(t, values, style, label=label)
    ax[2].set_ylabel(trace_label)
    ax[2].legend(loc="best", fontsize="small")
    size = np.abs(error)
    ax[3].semilogy(t[size > 0], size[size > 0])
    ax[3].set_ylabel(error_label)
    ax[3].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
