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
10 s (quick: 6 s), continuous time, RK4 0.5 ms.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from ..control.actuator import RLFJCorrective
from ..model import Link, Robot
from ..model.actuators import DCMotors, FlexibleJointArm
from ..trajectory import Sinusoid
from .result import ExampleResult, Statement

TITLE = "Corrective controller of a single-link flexible-joint (RLFJ) arm"

MASS, LENGTH, VISCOUS, ROTOR, GRAVITY = 1.0, 1.0, 3.0, 0.2, 9.8
STIFFNESS, MOTOR_DAMPING = 10.0, 5.0
KLP = KLV = 5.0
KFP = KFV = 10.0
RUN = "corrective, K_Lp = K_Lv = 5, K_Fp = K_Fv = 10"
OUTPUT_INTERVAL, SUBSTEPS = 1e-3, 2


def robot() -> Robot:
    """One link: point mass m at L, armature J (M̄ = mL² + J), viscous f_d; rotor J, gear 1."""
    link = Link(joint="R", a=LENGTH, mass=MASS, viscous=VISCOUS, armature=ROTOR,
                motor_inertia=ROTOR, gear_ratio=1.0, name="link")  # fmt: skip
    return Robot(
        links=(link,),
        gravity=np.array([GRAVITY, 0.0, 0.0]),
        name="rlfj_single_link",
        source="book ex. 7.4-2 (7.157): q from the hanging position, g along base x",
    )


def model() -> FlexibleJointArm:
    """The link, the spring K and the motor J q̈_m + B q̇_m = u_F (K_M = 1 N·m/V)."""
    motors = DCMotors(torque_constant=1.0, back_emf=0.0, resistance=1.0, damping=MOTOR_DAMPING)
    return FlexibleJointArm(robot(), motors, stiffness=STIFFNESS)


def plant():
    from ..sim.plants import ElasticJointArm

    return ElasticJointArm(model())


def controller() -> RLFJCorrective:
    return RLFJCorrective.create(model(), KLP, KLV, KFP, KFV)


def reference() -> Sinusoid:
    """q_d = sin t."""
    return Sinusoid.create([0.0], amplitude=1.0, period=2.0 * math.pi)


def windows(duration: float) -> list[tuple[float, float]]:
    """Windows of 2.5 s up to the duration: [0, 2.5], [2.5, 5], …"""
    edges = list(np.arange(0.0, duration, 2.5)) + [duration]
    return [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]


def single_link_second_rate(q, qm, qd, qdm, t):
    """ü_L by hand, (7.164) corrected: m̄(q_d⁽⁴⁾ + K_Lv e⃛ + K_Lp ë) + f_d q⃛ + mgL(cos q·q̈ −
    sin q·q̇²), q̈ by (7.162), q⃛ = [K(q̇_m − q̇) − f_d q̈ − mgL cos q·q̇]/m̄, q_d = sin t."""
    mbar = MASS * LENGTH**2 + ROTOR
    mgl = MASS * GRAVITY * LENGTH
    qdd = (STIFFNESS * (qm - q) - VISCOUS * qd - mgl * np.sin(q)) / mbar
    q3 = (STIFFNESS * (qdm - qd) - VISCOUS * qdd - mgl * np.cos(q) * qd) / mbar
    e2, e3 = -np.sin(t) - qdd, -np.cos(t) - q3
    return (
        mbar * (np.sin(t) + KLV * e3 + KLP * e2)
        + VISCOUS * q3
        + mgl * (np.cos(q) * qdd - np.sin(q) * qd**2)
    )


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    from ..sim import simulate

    duration = 6.0 if quick else 10.0
    c, ref = controller(), reference()
    result = simulate(plant(), c, ref, duration, q0=[0.0], output_interval=OUTPUT_INTERVAL,
                      substeps=SUBSTEPS)  # fmt: skip
    t, e = result.t, result.error[:, 0]
    x = result.state
    q, qm, qd, qdm = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
    sig = c.signals(result, ref)
    eta, eta1 = sig["torque_error"][:, 0], sig["torque_error_rate"][:, 0]
    torque = result.torque[:, 0]
    mbar = MASS * LENGTH**2 + ROTOR
    # by hand at t = 0 (q = q̇ = q_m = q̇_m = 0, q_d(0) = 0, q̇_d(0) = 1, q̈_d(0) = 0, q⃛_d(0) = −1):
    # q̈(0) = q⃛(0) = 0, u_L(0) = m̄K_Lv, u̇_L(0) = m̄(−1 + K_Lp), ü_L(0) = m̄(−K_Lv)
    eta0, eta10 = mbar * KLV, mbar * (KLP - 1.0)
    torque0 = ROTOR / STIFFNESS * (-mbar * KLV + KFV * eta10 + KFP * eta0)
    A = np.array([[0.0, 1.0], [-KFP, -KFV]])
    closed = np.array([(expm(A * tk) @ np.array([eta0, eta10]))[0] for tk in t])
    decay = np.abs(eta - closed).max()
    peaks = [float(np.abs(e[(t >= a) & (t <= b)]).max()) for a, b in windows(duration)]
    window_text = ", ".join(
        f"[{a:g}, {b:g}] s: {p:.3g}" for (a, b), p in zip(windows(duration), peaks, strict=True)
    )
    V = c.lyapunov(result, ref)
    cond = c.gain_condition(mbar)
    hand = single_link_second_rate(q, qm, qd, qdm, t)
    rate_error = np.abs(sig["desired_torque_second"][:, 0] - hand).max()
    statements = [
        Statement(
            "the tracking error is asymptotically stable",
            "book",
            bool(np.all(np.diff(peaks) < 0) and peaks[-1] < 0.1 * peaks[0]),
            f"max |e| on {window_text} rad",
        ),
        Statement(
            "the torque error η = u_L − K(q_m − q) obeys η̈ + K_Fv η̇ + K_Fp η = 0 (second order, "
            f"not the printed (7.142)) from η(0) = m̄K_Lv = {eta0:g}, η̇(0) = m̄(K_Lp − 1) = "
            f"{eta10:g} N·m/s; so the deflection q_m − q tends to u_L/K, not to 0",
            "derived",
            bool(max(abs(eta[0] - eta0), abs(eta1[0] - eta10)) < 1e-12 and decay < 1e-8 * eta0),
            f"η(0) = {eta[0]:.6g}, η̇(0) = {eta1[0]:.6g}; max |η − closed form| = {decay:.2g} N·m "
            f"(the book's scaled η_F = η/m̄: {eta[0] / mbar:.4g}, {eta1[0] / mbar:.4g})",
        ),
        Statement(
            f"u_F(0) = (J/K)[ü_L(0) + K_Fv η̇(0) + K_Fp η(0)] = {torque0:.4g} N·m",
            "derived",
            bool(abs(torque[0] - torque0) < 1e-12),
            f"u_F(0) = {torque[0]:.6g} N·m",
        ),
        Statement(
            "ü_L of the Taylor-mode recursion is the hand-differentiated (7.164), corrected",
            "derived",
            bool(rate_error < 1e-9 * max(1.0, np.abs(hand).max())),
            f"max difference {rate_error:.2g} N·m/s² over the run",
        ),
        Statement(
            "V = xᵀP_L x + ξᵀP_F ξ, ξ = [η; η̇] (corrected (7.143)) is non-increasing: "
            "λ(Q_L)λ(Q_F) > (√5/4m₁)² holds, as do the printed (7.144), (7.151)",
            "derived",
            bool(cond.holds and cond.printed and np.diff(V).max() <= 1e-12 * V[0]),
            f"λ(Q_L) = {cond.link:g}, λ(Q_F) = {cond.actuator:g}, √5/(4m₁) = "
            f"{cond.coupling:.4g}; V(0) = {V[0]:.5g}, largest step increase "
            f"{np.diff(V).max():.2g}",
        ),
        Statement(
            "the motor torque stays moderate (the book's figure of u_F is lost)",
            "own",
            bool(np.abs(torque).max() < 50),
            f"max |u_F| = {np.abs(torque).max():.4g} N·m, max |q_m − q| = "
            f"{np.abs(qm - q).max():.3g} rad",
        ),
    ]
    metrics = [
        (RUN, "max |e| per window [rad]", ", ".join(f"{p:.3g}" for p in peaks)),
        (RUN, "u_F(0) [N·m]", f"{torque[0]:.4g}"),
        (RUN, "max |u_F| [N·m]", f"{np.abs(torque).max():.4g}"),
        (RUN, "η(0), η̇(0)", f"{eta[0]:.4g}, {eta1[0]:.4g}"),
    ]
    out = ExampleResult("7.4-2", TITLE, {RUN: result}, metrics, statements)
    out.notes.append(
        "assumed (not printed): g = 9.8 m/s², m̄ = mL² + J = 1.2 kg·m², q from the hanging "
        "position; the printed (7.159)–(7.164) are replaced by the corrected table 7.4.2"
    )
    if out_dir is not None:
        from pathlib import Path

        from .run_figures import write_run_figures

        out.files = write_run_figures(out.results, out_dir, robot())
        out.files.append(figure(result, sig, Path(out_dir) / "figure_7_4_6.png"))
    return out


def figure(result, sig, path):
    """Fig. 7.4.6 and the motor: e(t), u_F(t), q_m(t) against q(t), |η(t)| (log)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 9.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots(4, 1, sharex=True)
    t = result.t
    ax[0].plot(t, result.error[:, 0])
    ax[0].set_ylabel("e = q_d − q [rad]")
    ax[1].plot(t, result.torque[:, 0])
    ax[1].set_ylabel("u_F [N·m]")
    ax[2].plot(t, result.state[:, 1], label="q_m (motor)")
    ax[2].plot(t, result.state[:, 0], "--", label="q (link)")
    ax[2].plot(t, result.q_ref[:, 0], ":", label="q_d")
    ax[2].set_ylabel("position [rad]")
    ax[2].legend(loc="best", fontsize="small")
    eta = np.abs(sig["torque_error"][:, 0])
    ax[3].semilogy(t[eta > 0], eta[eta > 0])
    ax[3].set_ylabel("|η| = |u_L − K(q_m − q)| [N·m]")
    ax[3].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle("Ex. 7.4-2: RLFJ corrective control (cf. fig. 7.4.6)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
