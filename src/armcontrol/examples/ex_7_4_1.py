"""Example 7.4-1: corrective controller of a single-link RLED arm (book §7.4, table 7.4.1).

Book set-up (7.125)–(7.126): m̄q̈ + f_d q̇ + mgL sin q = K_T I, L_a İ + RI + k_b q̇ = u_E with
m = 1 kg, L = 1 m, f_d = 3 N·m·s, J = 0.2 kg·m², K_T = 2 N·m/A, k_b = 0.3 V·s, L_a = 0.1 H,
R = 5 Ω; K_Lp = K_Lv = K_Ep = 5, q(0) = q̇(0) = I(0) = 0, q_d = sin t. Not printed, assumed (as
the notes): g = 9.8 m/s², m̄ = mL² + J = 1.2 kg·m² by (7.101), and q measured from the
hanging position (G = mgL sin q). The plant is the library's
:class:`~armcontrol.sim.plants.ElectricallyDrivenArm`: one link (point mass at 1 m, viscous
friction f_d, gravity along the base x axis) with a rotor J_M = 0.2 kg·m² and gear 1.

The printed law (7.127)–(7.129) is garbled (notes-ch7-8 T9); the corrected table 7.4.1 is
:class:`~armcontrol.control.actuator.RLEDCorrective`: u_L = m̄(q̈_d + K_Lv ė + K_Lp e) + f_d q̇ +
mgL sin q, I_d = u_L/K_T, η = I_d − I, u_E = L_a(İ_d + K_Ep η) + RI + k_b q̇, with u̇_L computed
from the model (q̈ from (7.125) and the measured current). The book's figure 7.4.3 (tracking error
and voltage) is lost; the claim "the tracking error is asymptotically stable" is checked, with
the derived facts η(t) = η(0)e^{−K_Ep t}, η(0) = m̄K_Lv q̇_d(0)/K_T, u_E(0) in closed form, u̇_L
equal to the hand-differentiated single-link (7.128), and the Lyapunov function (7.115)
non-increasing. 10 s (quick: 6 s), continuous time, RK4 0.5 ms.
"""

from __future__ import annotations

import math

import numpy as np

from ..control.actuator import RLEDCorrective
from ..control.actuator.lyapunov import link_lyapunov_matrices
from ..model import Link, Robot
from ..model.actuators import DCMotors, ThirdOrderArmWithMotors
from ..trajectory import Sinusoid
from .result import ExampleResult, Statement

TITLE = "Corrective controller of a single-link electrically driven (RLED) arm"

#: The book's numbers (7.125)–(7.126) and gains; g and m̄ = mL² + J as assumed above.
MASS, LENGTH, VISCOUS, ROTOR, GRAVITY = 1.0, 1.0, 3.0, 0.2, 9.8
TORQUE_CONSTANT, BACK_EMF, INDUCTANCE, RESISTANCE = 2.0, 0.3, 0.1, 5.0
KLP = KLV = KEP = 5.0
RUN = "corrective, K_Lp = K_Lv = K_Ep = 5"
OUTPUT_INTERVAL, SUBSTEPS = 1e-3, 2


def robot() -> Robot:
    """One link, point mass m at L, viscous f_d, rotor J at gear 1; G = mgL sin q."""
    link = Link(joint="R", a=LENGTH, mass=MASS, viscous=VISCOUS, motor_inertia=ROTOR,
                gear_ratio=1.0, name="link")  # fmt: skip
    return Robot(
        links=(link,),
        gravity=np.array([GRAVITY, 0.0, 0.0]),
        name="rled_single_link",
        source="book ex. 7.4-1 (7.125): q from the hanging position, g along base x",
    )


def model() -> ThirdOrderArmWithMotors:
    """The arm plus its dc motor with inductance (7.125)–(7.126)."""
    motors = DCMotors(torque_constant=TORQUE_CONSTANT, back_emf=BACK_EMF,
                      resistance=RESISTANCE, inductance=INDUCTANCE)  # fmt: skip
    return ThirdOrderArmWithMotors(robot(), motors)


def plant():
    from ..sim.plants import ElectricallyDrivenArm

    return ElectricallyDrivenArm(model())


def controller() -> RLEDCorrective:
    return RLEDCorrective.create(model(), KLP, KLV, KEP)


def reference() -> Sinusoid:
    """q_d = sin t."""
    return Sinusoid.create([0.0], amplitude=1.0, period=2.0 * math.pi)


def windows(duration: float) -> list[tuple[float, float]]:
    """The windows of the decay check: [0, 1], [1, 3], [3, 6], [6, T] (quick: up to T)."""
    edges = [e for e in (0.0, 1.0, 3.0, 6.0, 10.0) if e < duration] + [duration]
    return list(zip(edges[:-1], edges[1:], strict=True))


def single_link_rate(q, qd, current, t):
    """u̇_L by hand from (7.125), (7.128) (the notes' corrected form): m̄(q⃛_d + K_Lv ë + K_Lp ė)
    + f_d q̈ + mgL cos q·q̇ with q̈ = (K_T I − f_d q̇ − mgL sin q)/m̄ and q_d = sin t."""
    mbar = MASS * LENGTH**2 + ROTOR
    mgl = MASS * GRAVITY * LENGTH
    qdd = (TORQUE_CONSTANT * current - VISCOUS * qd - mgl * np.sin(q)) / mbar
    ed = np.cos(t) - qd
    edd = -np.sin(t) - qdd
    return mbar * (-np.cos(t) + KLV * edd + KLP * ed) + VISCOUS * qdd + mgl * np.cos(q) * qd


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    from ..sim import simulate

    duration = 6.0 if quick else 10.0
    c, ref = controller(), reference()
    result = simulate(plant(), c, ref, duration, q0=[0.0], output_interval=OUTPUT_INTERVAL,
                      substeps=SUBSTEPS)  # fmt: skip
    t, e = result.t, result.error[:, 0]
    sig = c.signals(result, ref)
    eta = sig["current_error"][:, 0]
    current = result.state[:, 2]
    volts = result.torque[:, 0]
    mbar = MASS * LENGTH**2 + ROTOR  # (7.101), by hand
    # η(0) and u_E(0) by hand: q = q̇ = I = 0, q_d(0) = 0, q̇_d(0) = 1, q̈_d(0) = 0, q⃛_d(0) = −1
    eta0 = mbar * KLV * 1.0 / TORQUE_CONSTANT
    u_rate0 = mbar * (-1.0 + KLV * 0.0 + KLP * 1.0)
    volts0 = INDUCTANCE * (u_rate0 / TORQUE_CONSTANT + KEP * eta0)
    decay = np.abs(eta - eta0 * np.exp(-KEP * t)).max()
    peaks = [float(np.abs(e[(t >= a) & (t <= b)]).max()) for a, b in windows(duration)]
    window_text = ", ".join(
        f"[{a:g}, {b:g}] s: {p:.3g}" for (a, b), p in zip(windows(duration), peaks, strict=True)
    )
    V = c.lyapunov(result, ref)
    cond = c.gain_condition(mbar)
    hand = single_link_rate(result.q[:, 0], result.qd[:, 0], current, t)
    rate_error = np.abs(sig["desired_torque_rate"][:, 0] - hand).max()
    _, P, _ = link_lyapunov_matrices(KLP, KLV)
    plb = float(np.linalg.norm(P @ np.array([[0.0], [1.0 / mbar]]), 2))
    statements = [
        Statement(
            "the tracking error is asymptotically stable",
            "book",
            bool(np.all(np.diff(peaks) < 0) and peaks[-1] < 0.1 * peaks[0]),
            f"max |e| on {window_text} rad",
        ),
        Statement(
            f"the current error η = I_d − I decays as η(0)e^{{−K_Ep t}} (7.114), "
            f"η(0) = m̄K_Lv q̇_d(0)/K_T = {eta0:g} A",
            "derived",
            bool(abs(eta[0] - eta0) < 1e-12 and decay < 1e-8 * eta0),
            f"η(0) = {eta[0]:.6g} A, max |η − η(0)e^(−5t)| = {decay:.2g} A",
        ),
        Statement(
            f"u_E(0) = L_a(u̇_L(0)/K_T + K_Ep η(0)) = {volts0:.4g} V (q̈(0) = 0 by (7.125))",
            "derived",
            bool(abs(volts[0] - volts0) < 1e-12),
            f"u_E(0) = {volts[0]:.6g} V",
        ),
        Statement(
            "u̇_L of the Taylor-mode recursion is the hand-differentiated (7.128)",
            "derived",
            bool(rate_error < 1e-9 * max(1.0, np.abs(hand).max())),
            f"max difference {rate_error:.2g} N·m/s over the run",
        ),
        Statement(
            "V = xᵀP_L x + η_EᵀP_E η_E (7.115), P_E = ½J, is non-increasing: the corrected "
            "condition λ(Q_L)λ(Q_E) > (√5/4m₁)² holds, as do the printed (7.116), (7.122)",
            "derived",
            bool(cond.holds and cond.printed and np.diff(V).max() <= 1e-12 * V[0]),
            f"λ(Q_L) = {cond.link:g}, λ(Q_E) = {cond.actuator:g}, √5/(4m₁) = "
            f"{cond.coupling:.4g}; V(0) = {V[0]:.5g}, largest step increase "
            f"{np.diff(V).max():.2g}",
        ),
        Statement(
            "the printed coupling bound ‖P_L B‖ ≤ 1/(2√m₁) (7.119) fails here: ‖P_L B‖ = √5/(4m̄)",
            "derived",
            bool(abs(plb - cond.coupling) < 1e-12 and plb > 0.5 / math.sqrt(mbar)),
            f"‖P_L B‖ = {plb:.4f}, 1/(2√m̄) = {0.5 / math.sqrt(mbar):.4f} (m̄ = {mbar:g})",
        ),
        Statement(
            "voltage and current stay moderate (the book's figure of u_E is lost)",
            "own",
            bool(np.abs(volts).max() < 50 and np.abs(current).max() < 10),
            f"max |u_E| = {np.abs(volts).max():.4g} V, max |I| = {np.abs(current).max():.4g} A",
        ),
    ]
    metrics = [
        (RUN, "max |e| per window [rad]", ", ".join(f"{p:.3g}" for p in peaks)),
        (RUN, "u_E(0) [V]", f"{volts[0]:.4g}"),
        (RUN, "max |u_E| [V]", f"{np.abs(volts).max():.4g}"),
        (RUN, "max |I| [A]", f"{np.abs(current).max():.4g}"),
        (RUN, "η(0) [A]", f"{eta[0]:.4g}"),
    ]
    out = ExampleResult("7.4-1", TITLE, {RUN: result}, metrics, statements)
    out.notes.append(
        "assumed (not printed): g = 9.8 m/s², m̄ = mL² + J = 1.2 kg·m², q from the hanging "
        "position; the printed (7.127)–(7.129) are replaced by the corrected table 7.4.1"
    )
    if out_dir is not None:
        from pathlib import Path

        from .run_figures import write_run_figures

        out.files = write_run_figures(out.results, out_dir, robot())
        out.files.append(figure(result, sig, Path(out_dir) / "figure_7_4_3.png"))
    return out


def figure(result, sig, path):
    """Fig. 7.4.3 and the motor current: e(t), u_E(t), I(t) against I_d(t), |η(t)| (log)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 9.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots(4, 1, sharex=True)
    t = result.t
    ax[0].plot(t, result.error[:, 0])
    ax[0].set_ylabel("e = q_d − q [rad]")
    ax[1].plot(t, result.torque[:, 0])
    ax[1].set_ylabel("u_E [V]")
    ax[2].plot(t, result.state[:, 2], label="I (measured)")
    ax[2].plot(t, sig["desired_current"][:, 0], "--", label="I_d = u_L/K_T")
    ax[2].set_ylabel("motor current [A]")
    ax[2].legend(loc="best", fontsize="small")
    eta = np.abs(sig["current_error"][:, 0])
    ax[3].semilogy(t[eta > 0], eta[eta > 0])
    ax[3].set_ylabel("|η| = |I_d − I| [A]")
    ax[3].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle("Ex. 7.4-1: RLED corrective control (cf. fig. 7.4.3)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
