"""Example 7.4-2: corrective controller of a single-link RLFJ arm (book §7.4, table 7.4.2).

Book set-up (7.157)–(7.158): m̄q̈ + f_d q̇ + mgL sin q = K(q_m − q), Jq̈_m + Bq̇_m + K(q_m − q) = u_F
with m = 1 kg, L = 1 m, f_d = 3 N·m·s, K = 10 N·m/rad (printed "N"), B = 5 N·m·s, J = 0.2 kg·m²;
K_Lp = K_Lv = 5, K_Fp = K_Fv = 10, q(0) = q̇(0) = q_m(0) = q̇_m(0) = 0, q_d = sin t. Not printed,
assumed (as the notes): g = 9.8 m/s², m̄ = mL² + J = 1.2 kg·m² (the book's M̄ = M + J (7.132)
read literally: the link carries an armature J besides the rotor J), q from the hanging
position. The plant is :class:`~armcontrol.sim.plants.ElasticJointArm` with a motor whose
torque is its input (K_M = 1 N·m/V, no back emf, B_M = B), so its "voltage" is u_F.

The printed law (7.159)–(7.164) lowers every derivative order by one and drops the Kq̈ and
K(q_m − q) terms (notes-ch7-8 T10); the corrected table 7.4.2 is
:class:`~armcontrol.control.actuator.RLFJCorrective`, which gives η̈ + K_Fv η̇ + K_Fp η = 0 for
the torque error η = u_L − K(q_m − q) (= m̄ × the book's η_F). The book's figure 7.4.6 (tracking
error and torque) is lost; the claim "the tracking error is asymptotically stable" is checked,
with the derived facts: η follows the closed-form solution from η(0) = m̄K_Lv q̇_d(0),
η̇(0) = m̄(K_Lp − 1)q̇_d(0); u_F(0) in closed form; ü_L equal to the hand-differentiated
single-link (7.164), corrected; the corrected Lyapunov function (with η̇) non-increasing.
10 s (quick: 6 s), continuous time, RK4 0.5 ms (:mod:`~armcontrol.examples.chapter7_single_link`,
shared with ex. 7.4-1).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from ..control.actuator import RLFJCorrective
from ..model import Robot
from ..model.actuators import DCMotors, FlexibleJointArm
from . import chapter7_single_link as setup
from .chapter7_single_link import GRAVITY, LENGTH, MASS, MBAR, MGL, ROTOR, VISCOUS, reference
from .declaration import Claim, Example, Metric, run_figures

__all__ = ["GRAVITY", "LENGTH", "MASS", "ROTOR", "VISCOUS", "reference"]

TITLE = "Corrective controller of a single-link flexible-joint (RLFJ) arm"

STIFFNESS, MOTOR_DAMPING = 10.0, 5.0
KLP = KLV = 5.0
KFP = KFV = 10.0
RUN = "corrective, K_Lp = K_Lv = 5, K_Fp = K_Fv = 10"

# By hand at t = 0 (q = q̇ = q_m = q̇_m = 0, q_d(0) = 0, q̇_d(0) = 1, q̈_d(0) = 0, q⃛_d(0) = −1):
# q̈(0) = q⃛(0) = 0, u_L(0) = m̄K_Lv, u̇_L(0) = m̄(−1 + K_Lp), ü_L(0) = m̄(−K_Lv)
ETA0, ETA_RATE0 = MBAR * KLV, MBAR * (KLP - 1.0)
TORQUE0 = ROTOR / STIFFNESS * (-MBAR * KLV + KFV * ETA_RATE0 + KFP * ETA0)  # u_F(0)


def robot() -> Robot:
    """One link: point mass m at L, armature J (M̄ = mL² + J), viscous f_d; rotor J, gear 1."""
    return setup.robot("rlfj_single_link",
                       "book ex. 7.4-2 (7.157): q from the hanging position, g along base x",
                       armature=ROTOR)  # fmt: skip


def model() -> FlexibleJointArm:
    """The link, the spring K and the motor J q̈_m + B q̇_m = u_F (K_M = 1 N·m/V)."""
    motors = DCMotors(torque_constant=1.0, back_emf=0.0, resistance=1.0, damping=MOTOR_DAMPING)
    return FlexibleJointArm(robot(), motors, stiffness=STIFFNESS)


def plant():
    from ..sim.plants import ElasticJointArm

    return ElasticJointArm(model())


def controller() -> RLFJCorrective:
    return RLFJCorrective.create(model(), KLP, KLV, KFP, KFV)


def edges(duration: float) -> list[float]:
    """Windows of 2.5 s up to the duration: [0, 2.5], [2.5, 5], …"""
    return [float(a) for a in np.arange(0.0, duration, 2.5)] + [duration]


def single_link_second_rate(q, qm, qd, qdm, t):
    """ü_L by hand, (7.164) corrected: m̄(q_d⁽⁴⁾ + K_Lv e⃛ + K_Lp ë) + f_d q⃛ + mgL(cos q·q̈ −
    sin q·q̇²), q̈ by (7.162), q⃛ = [K(q̇_m − q̇) − f_d q̈ − mgL cos q·q̇]/m̄, q_d = sin t."""
    qdd = (STIFFNESS * (qm - q) - VISCOUS * qd - MGL * np.sin(q)) / MBAR
    q3 = (STIFFNESS * (qdm - qd) - VISCOUS * qdd - MGL * np.cos(q) * qd) / MBAR
    e2, e3 = -np.sin(t) - qdd, -np.cos(t) - q3
    return (
        MBAR * (np.sin(t) + KLV * e3 + KLP * e2)
        + VISCOUS * q3
        + MGL * (np.cos(q) * qdd - np.sin(q) * qd**2)
    )


def measure(m) -> dict:
    result = m.runs["corrective"]
    c = controller()
    t, x = result.t, result.state
    q, qm, qd, qdm = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
    sig = c.signals(result, reference())
    eta = sig["torque_error"][:, 0]
    A = np.array([[0.0, 1.0], [-KFP, -KFV]])  # η̈ + K_Fv η̇ + K_Fp η = 0
    closed = np.array([(expm(A * tk) @ np.array([ETA0, ETA_RATE0]))[0] for tk in t])
    hand = single_link_second_rate(q, qm, qd, qdm, t)
    return {
        **setup.tracking(result, edges(setup.duration(m.quick))),
        "result": result,
        "sig": sig,
        "eta": eta,
        "eta_rate": sig["torque_error_rate"][:, 0],
        "decay": float(np.abs(eta - closed).max()),
        "torque": result.torque[:, 0],
        "deflection": qm - q,
        "V": c.lyapunov(result, reference()),
        "cond": c.gain_condition(MBAR),
        "actuator": "F",
        "hand": hand,
        "rate_error": float(np.abs(sig["desired_torque_second"][:, 0] - hand).max()),
    }


def _torque_error(m):
    eta0, eta1 = m.eta[0], m.eta_rate[0]
    holds = max(abs(eta0 - ETA0), abs(eta1 - ETA_RATE0)) < 1e-12 and m.decay < 1e-8 * ETA0
    return bool(holds), (
        f"η(0) = {eta0:.6g}, η̇(0) = {eta1:.6g}; max |η − closed form| = {m.decay:.2g} N·m "
        f"(the book's scaled η_F = η/m̄: {eta0 / MBAR:.4g}, {eta1 / MBAR:.4g})"
    )


CLAIMS = (
    setup.TRACKING,
    Claim(
        "torque_error_decay",
        "the torque error η = u_L − K(q_m − q) obeys η̈ + K_Fv η̇ + K_Fp η = 0 (second order, "
        f"not the printed (7.142)) from η(0) = m̄K_Lv = {ETA0:g}, η̇(0) = m̄(K_Lp − 1) = "
        f"{ETA_RATE0:g} N·m/s; so the deflection q_m − q tends to u_L/K, not to 0",
        "derived",
        _torque_error,
    ),
    Claim(
        "torque_at_start",
        f"u_F(0) = (J/K)[ü_L(0) + K_Fv η̇(0) + K_Fp η(0)] = {TORQUE0:.4g} N·m",
        "derived",
        lambda m: (bool(abs(m.torque[0] - TORQUE0) < 1e-12), f"u_F(0) = {m.torque[0]:.6g} N·m"),
    ),
    Claim(
        "torque_second_rate",
        "ü_L of the Taylor-mode recursion is the hand-differentiated (7.164), corrected",
        "derived",
        lambda m: (
            bool(m.rate_error < 1e-9 * max(1.0, np.abs(m.hand).max())),
            f"max difference {m.rate_error:.2g} N·m/s² over the run",
        ),
    ),
    setup.lyapunov_claim(
        "V = xᵀP_L x + ξᵀP_F ξ, ξ = [η; η̇] (corrected (7.143)) is non-increasing: "
        "λ(Q_L)λ(Q_F) > (√5/4m₁)² holds, as do the printed (7.144), (7.151)"
    ),
    Claim(
        "moderate_drive",
        "the motor torque stays moderate (the book's figure of u_F is lost)",
        "own",
        lambda m: (
            bool(np.abs(m.torque).max() < 50),
            f"max |u_F| = {np.abs(m.torque).max():.4g} N·m, max |q_m − q| = "
            f"{np.abs(m.deflection).max():.3g} rad",
        ),
    ),
)


def figures(m, folder):
    """The run's figures and fig. 7.4.6 with the motor: e, u_F, q_m against q and q_d, |η|."""
    res = m.result
    files = run_figures(m, folder, robot())
    traces = [(res.state[:, 1], "-", "q_m (motor)"), (res.state[:, 0], "--", "q (link)"),
              (res.q_ref[:, 0], ":", "q_d")]  # fmt: skip
    files.append(setup.figure(res, folder / "figure_7_4_6.png",
                              "Ex. 7.4-2: RLFJ corrective control (cf. fig. 7.4.6)", "u_F [N·m]",
                              traces, "position [rad]", m.eta,
                              "|η| = |u_L − K(q_m − q)| [N·m]"))  # fmt: skip
    return files


EXAMPLE = Example(
    id="7.4-2",
    title=TITLE,
    runs=(setup.corrective_run(plant, controller, RUN),),
    measure=measure,
    claims=CLAIMS,
    metrics=(
        setup.peaks_metric(RUN),
        Metric(RUN, "u_F(0) [N·m]", lambda m: f"{m.torque[0]:.4g}"),
        Metric(RUN, "max |u_F| [N·m]", lambda m: f"{np.abs(m.torque).max():.4g}"),
        Metric(RUN, "η(0), η̇(0)", lambda m: f"{m.eta[0]:.4g}, {m.eta_rate[0]:.4g}"),
    ),
    notes=(setup.assumed("(7.159)–(7.164)", "7.4.2"),),
    figures=figures,
)
