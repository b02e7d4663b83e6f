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
non-increasing. 10 s (quick: 6 s), continuous time, RK4 0.5 ms
(:mod:`~armcontrol.examples.chapter7_single_link`, shared with ex. 7.4-2).
"""

from __future__ import annotations

import math

import numpy as np

from ..control.actuator import RLEDCorrective
from ..control.actuator.lyapunov import link_lyapunov_matrices
from ..model import Robot
from ..model.actuators import DCMotors, ThirdOrderArmWithMotors
from . import chapter7_single_link as setup
from .chapter7_single_link import GRAVITY, LENGTH, MASS, MBAR, MGL, ROTOR, VISCOUS, reference
from .declaration import Claim, Example, Metric, run_figures

__all__ = ["GRAVITY", "LENGTH", "MASS", "ROTOR", "VISCOUS", "reference"]

TITLE = "Corrective controller of a single-link electrically driven (RLED) arm"

#: The book's numbers (7.125)–(7.126) and gains (the link's in :mod:`.chapter7_single_link`).
TORQUE_CONSTANT, BACK_EMF, INDUCTANCE, RESISTANCE = 2.0, 0.3, 0.1, 5.0
KLP = KLV = KEP = 5.0
RUN = "corrective, K_Lp = K_Lv = K_Ep = 5"

# By hand at t = 0: q = q̇ = I = 0, q_d(0) = 0, q̇_d(0) = 1, q̈_d(0) = 0, q⃛_d(0) = −1, so q̈(0) = 0
ETA0 = MBAR * KLV * 1.0 / TORQUE_CONSTANT  # η(0) = I_d(0) = u_L(0)/K_T
U_RATE0 = MBAR * (-1.0 + KLV * 0.0 + KLP * 1.0)  # u̇_L(0)
VOLTS0 = INDUCTANCE * (U_RATE0 / TORQUE_CONSTANT + KEP * ETA0)  # u_E(0)


def robot() -> Robot:
    """One link, point mass m at L, viscous f_d, rotor J at gear 1; G = mgL sin q."""
    return setup.robot(
        "rled_single_link", "book ex. 7.4-1 (7.125): q from the hanging position, g along base x"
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


def edges(duration: float) -> list[float]:
    """The windows of the decay check: [0, 1], [1, 3], [3, 6], [6, T] (quick: up to T)."""
    return [e for e in (0.0, 1.0, 3.0, 6.0, 10.0) if e < duration] + [duration]


def single_link_rate(q, qd, current, t):
    """u̇_L by hand from (7.125), (7.128) (the notes' corrected form): m̄(q⃛_d + K_Lv ë + K_Lp ė)
    + f_d q̈ + mgL cos q·q̇ with q̈ = (K_T I − f_d q̇ − mgL sin q)/m̄ and q_d = sin t."""
    qdd = (TORQUE_CONSTANT * current - VISCOUS * qd - MGL * np.sin(q)) / MBAR
    ed = np.cos(t) - qd
    edd = -np.sin(t) - qdd
    return MBAR * (-np.cos(t) + KLV * edd + KLP * ed) + VISCOUS * qdd + MGL * np.cos(q) * qd


def measure(m) -> dict:
    result = m.runs["corrective"]
    c = controller()
    sig = c.signals(result, reference())
    t = result.t
    eta = sig["current_error"][:, 0]
    current = result.state[:, 2]
    hand = single_link_rate(result.q[:, 0], result.qd[:, 0], current, t)
    _, P, _ = link_lyapunov_matrices(KLP, KLV)
    return {
        **setup.tracking(result, edges(setup.duration(m.quick))),
        "result": result,
        "sig": sig,
        "eta": eta,
        "decay": float(np.abs(eta - ETA0 * np.exp(-KEP * t)).max()),
        "current": current,
        "volts": result.torque[:, 0],
        "V": c.lyapunov(result, reference()),
        "cond": c.gain_condition(MBAR),
        "actuator": "E",
        "hand": hand,
        "rate_error": float(np.abs(sig["desired_torque_rate"][:, 0] - hand).max()),
        "plb": float(np.linalg.norm(P @ np.array([[0.0], [1.0 / MBAR]]), 2)),
    }


def _coupling(m):
    bound = 0.5 / math.sqrt(MBAR)
    return bool(abs(m.plb - m.cond.coupling) < 1e-12 and m.plb > bound), (
        f"‖P_L B‖ = {m.plb:.4f}, 1/(2√m̄) = {bound:.4f} (m̄ = {MBAR:g})"
    )


CLAIMS = (
    setup.TRACKING,
    Claim(
        "current_error_decay",
        f"the current error η = I_d − I decays as η(0)e^{{−K_Ep t}} (7.114), "
        f"η(0) = m̄K_Lv q̇_d(0)/K_T = {ETA0:g} A",
        "derived",
        lambda m: (
            bool(abs(m.eta[0] - ETA0) < 1e-12 and m.decay < 1e-8 * ETA0),
            f"η(0) = {m.eta[0]:.6g} A, max |η − η(0)e^(−5t)| = {m.decay:.2g} A",
        ),
    ),
    Claim(
        "voltage_at_start",
        f"u_E(0) = L_a(u̇_L(0)/K_T + K_Ep η(0)) = {VOLTS0:.4g} V (q̈(0) = 0 by (7.125))",
        "derived",
        lambda m: (bool(abs(m.volts[0] - VOLTS0) < 1e-12), f"u_E(0) = {m.volts[0]:.6g} V"),
    ),
    Claim(
        "torque_rate",
        "u̇_L of the Taylor-mode recursion is the hand-differentiated (7.128)",
        "derived",
        lambda m: (
            bool(m.rate_error < 1e-9 * max(1.0, np.abs(m.hand).max())),
            f"max difference {m.rate_error:.2g} N·m/s over the run",
        ),
    ),
    setup.lyapunov_claim(
        "V = xᵀP_L x + η_EᵀP_E η_E (7.115), P_E = ½J, is non-increasing: the corrected "
        "condition λ(Q_L)λ(Q_E) > (√5/4m₁)² holds, as do the printed (7.116), (7.122)"
    ),
    Claim(
        "printed_coupling_bound",
        "the printed coupling bound ‖P_L B‖ ≤ 1/(2√m₁) (7.119) fails here: ‖P_L B‖ = √5/(4m̄)",
        "derived",
        _coupling,
    ),
    Claim(
        "moderate_drive",
        "voltage and current stay moderate (the book's figure of u_E is lost)",
        "own",
        lambda m: (
            bool(np.abs(m.volts).max() < 50 and np.abs(m.current).max() < 10),
            f"max |u_E| = {np.abs(m.volts).max():.4g} V, max |I| = {np.abs(m.current).max():.4g} A",
        ),
    ),
)


def figures(m, folder):
    """The run's figures and fig. 7.4.3 with the motor current: e, u_E, I against I_d, |η|."""
    files = run_figures(m, folder, robot())
    traces = [(m.current, "-", "I (measured)"),
              (m.sig["desired_current"][:, 0], "--", "I_d = u_L/K_T")]  # fmt: skip
    files.append(
        setup.figure(
            m.result,
            folder / "figure_7_4_3.png",
            "Ex. 7.4-1: RLED corrective control (cf. fig. 7.4.3)",
            "u_E [V]",
            traces,
            "motor current [A]",
            m.eta,
            "|η| = |I_d − I| [A]",
        )
    )
    return files


EXAMPLE = Example(
    id="7.4-1",
    title=TITLE,
    runs=(setup.corrective_run(plant, controller, RUN),),
    measure=measure,
    claims=CLAIMS,
    metrics=(
        setup.peaks_metric(RUN),
        Metric(RUN, "u_E(0) [V]", lambda m: f"{m.volts[0]:.4g}"),
        Metric(RUN, "max |u_E| [V]", lambda m: f"{np.abs(m.volts).max():.4g}"),
        Metric(RUN, "max |I| [A]", lambda m: f"{np.abs(m.current).max():.4g}"),
        Metric(RUN, "η(0) [A]", lambda m: f"{m.eta[0]:.4g}"),
    ),
    notes=(setup.assumed("(7.127)–(7.129)", "7.4.1"),),
    figures=figures,
)
