"""The RLFJ corrective controller: rigid links, flexible joints (book §7.4, table 7.4.2; Spong).

Plant (the model behind :class:`~armcontrol.sim.plants.ElasticJointArm`, (7.130)–(7.132) with
the library's gear N_g and a voltage input; the spring acts on both sides, notes T10):

    M̄(q)q̈ + N(q, q̇) = τ_s,   τ_s = K(N_g⁻¹q_M − q)                              (7.130)
    J_M q̈_M + B_m q̇_M + F_M sgn(q̇_M) + N_g⁻¹τ_s = K_M v                           (7.131)

(the book has N_g = 1 and the motor torque u_F = K_M v as input; B_m includes the back-emf
damping K_M K_b). M̄ is the link-side inertia of the plant's arm; the book's M̄ = M + J (7.132)
is read literally in ex. 7.4-2 by giving the link an armature J.

Design (the corrective, backstepping form; the printed first-order design (7.140)–(7.142)
cannot work, since u_F first appears in η̈_F: the actuator is second order, T10):

1. Virtual control, computed torque (7.136): u_L = M̄(q)a + N(q, q̇), a = q̈_d + K_Lv ė + K_Lp e.
2. Torque error η = u_L − τ_s (the book's (7.138) scales it by M̄⁻¹; unscaled, its dynamics have
   constant coefficients for any n). The link error obeys ẋ = A_L x + Bη (7.137), B = [0; M̄⁻¹].
3. η̈ = ü_L − K(N_g⁻¹q̈_M − q̈), and q̈_M carries v. Choosing the motor acceleration

       N_g⁻¹q̈_M* = K⁻¹[ü_L + Kq̈ + K_Fv η̇ + K_Fp η],
       v = K_M⁻¹[J_M q̈_M* + B_m q̇_M + F_M sgn(q̇_M) + N_g⁻¹τ_s]

   gives η̈ + K_Fv η̇ + K_Fp η = 0: η_F and η̇_F decay (the "elastic coordinates": the spring
   torque K(N_g⁻¹q_M − q) converges to u_L, the deflection to K⁻¹u_L). For one link with N_g = 1
   this is the notes' corrected (7.159): u_F = (J/K)[ü_L + Kq̈ + m̄(K_Fv η̇_F + K_Fp η_F)] +
   Bq̇_m + K(q_m − q) with the scaled η_F = η/m̄; the print drops Kq̈ and K(q_m − q) and lowers
   every derivative order by one ((7.159)–(7.164)).

How ü_L is computed (q̈, q⃛ are not measured, (7.153)–(7.155)): from q, q̇, q_M, q̇_M
(``measured.extra``) the model gives τ_s, τ̇_s = K(N_g⁻¹q̇_M − q̇), q̈ = M̄⁻¹(τ_s − N), and
q⃛ = M̄⁻¹(τ̇_s − [d/dt(M̄q̈ + N)]_{q⃛=0}) (the bracket by the Newton–Euler recursion in Taylor
arithmetic, :mod:`.taylor_dynamics`, on the jets q + q̇s, q̇ + q̈s, q̈ + 0s). Then u_L, u̇_L and
ü_L are the Taylor coefficients of M̄(q)a + N(q, q̇) on the jets q + q̇s + q̈s²/2,
q̇ + q̈s + q⃛s²/2, a + ȧs + äs²/2, with ȧ = q⃛_d + K_Lv ë + K_Lp ė, ä = q_d⁽⁴⁾ + K_Lv e⃛ + K_Lp ë —
exact, no differentiation of measured signals. q_d is needed up to its fourth derivative
(``reference_order = 2``). A shaft damping B_s ≠ 0 changes the relative degree (τ_s then
depends on q̇_M) and is refused; link Coulomb friction is constant between reversals only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import kernels as mk
from ...model.actuators import FlexibleJointArm
from ..base import Controller
from ..law import Law, pack, take_matrix, take_vector
from .common import diagonal_gain, signals_along
from .lyapunov import GainCondition, rlfj_gain_condition, rlfj_lyapunov
from .taylor_dynamics import rnea_taylor


def rlfj_work_size(n: int) -> int:
    return 18 * n + n * n + 2 * (4 * 2 * n) + 4 * 3 * n


@kernel
def rlfj_signals(measured, reference, params, work):
    """(v, u_L, u̇_L, ü_L, τ_s, η, η̇, q̈, q⃛) of the RLFJ corrective law at one instant.

    params (K_Lp, K_Lv, K_Fp, K_Fv (diagonals), N_g, K, J_M, K_M, B_m, F_M, link chain);
    ``measured.extra`` = [q_M, q̇_M].
    """
    q, qd, extra = measured.q, measured.qd, measured.extra
    n = q.shape[0]
    klp, o = take_vector(params, 0, n)
    klv, o = take_vector(params, o, n)
    kfp, o = take_vector(params, o, n)
    kfv, o = take_vector(params, o, n)
    gear, o = take_vector(params, o, n)
    ks, o = take_vector(params, o, n)
    jm, o = take_vector(params, o, n)
    km, o = take_vector(params, o, n)
    bm, o = take_vector(params, o, n)
    fm, o = take_vector(params, o, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    volts, w = take_vector(work, 0, n)
    u_l, w = take_vector(work, w, n)
    u_l1, w = take_vector(work, w, n)
    u_l2, w = take_vector(work, w, n)
    tau_s, w = take_vector(work, w, n)
    eta, w = take_vector(work, w, n)
    eta1, w = take_vector(work, w, n)
    qdd, w = take_vector(work, w, n)
    q3, w = take_vector(work, w, n)
    tau_s1, w = take_vector(work, w, n)
    h, w = take_vector(work, w, n)
    rhs, w = take_vector(work, w, n)
    zero, w = take_vector(work, w, n)
    w = w + 5 * n  # spare
    M, w = take_matrix(work, w, n, n)
    qj1, w = take_matrix(work, w, n, 2)
    vj1, w = take_matrix(work, w, n, 2)
    aj1, w = take_matrix(work, w, n, 2)
    out1, w = take_matrix(work, w, n, 2)
    w = w + 8 * n  # spare
    qj, w = take_matrix(work, w, n, 3)
    vj, w = take_matrix(work, w, n, 3)
    aj, w = take_matrix(work, w, n, 3)
    out, w = take_matrix(work, w, n, 3)
    for i in range(n):
        tau_s[i] = ks[i] * (extra[i] / gear[i] - q[i])
        tau_s1[i] = ks[i] * (extra[n + i] / gear[i] - qd[i])
        zero[i] = 0.0
        h[i] = 0.0
    # q̈ = M̄⁻¹(τ_s − N)
    mk.crba(chain, q, M)
    mk.rnea_two_velocity(chain, q, qd, qd, zero, 1.0, h)
    mk.friction(chain, qd, h)
    for i in range(n):
        rhs[i] = tau_s[i] - h[i]
    mk.cholesky_solve(M, rhs, qdd)
    # q⃛ = M̄⁻¹(τ̇_s − [d/dt(M̄q̈ + N)] at q⃛ = 0)
    for i in range(n):
        qj1[i, 0], qj1[i, 1] = q[i], qd[i]
        vj1[i, 0], vj1[i, 1] = qd[i], qdd[i]
        aj1[i, 0], aj1[i, 1] = qdd[i], 0.0
    rnea_taylor(chain, qj1, vj1, aj1, 1.0, True, out1)
    for i in range(n):
        rhs[i] = tau_s1[i] - out1[i, 1]
    mk.cholesky_solve(M, rhs, q3)
    # a, ȧ, ä and the jets of the motion
    for i in range(n):
        e = reference[0, i] - q[i]
        e1 = reference[1, i] - qd[i]
        e2 = reference[2, i] - qdd[i]
        e3 = reference[3, i] - q3[i]
        qj[i, 0], qj[i, 1], qj[i, 2] = q[i], qd[i], 0.5 * qdd[i]
        vj[i, 0], vj[i, 1], vj[i, 2] = qd[i], qdd[i], 0.5 * q3[i]
        aj[i, 0] = reference[2, i] + klv[i] * e1 + klp[i] * e
        aj[i, 1] = reference[3, i] + klv[i] * e2 + klp[i] * e1
        aj[i, 2] = 0.5 * (reference[4, i] + klv[i] * e3 + klp[i] * e2)
    rnea_taylor(chain, qj, vj, aj, 1.0, True, out)
    for i in range(n):
        u_l[i] = out[i, 0]
        u_l1[i] = out[i, 1]
        u_l2[i] = 2.0 * out[i, 2]
        eta[i] = u_l[i] - tau_s[i]
        eta1[i] = u_l1[i] - tau_s1[i]
        # N_g⁻¹q̈_M* = K⁻¹[ü_L + Kq̈ + K_Fv η̇ + K_Fp η]
        qddm = gear[i] * (u_l2[i] + ks[i] * qdd[i] + kfv[i] * eta1[i] + kfp[i] * eta[i]) / ks[i]
        qdm = extra[n + i]
        sgn = 1.0 if qdm > 0.0 else (-1.0 if qdm < 0.0 else 0.0)
        volts[i] = (jm[i] * qddm + bm[i] * qdm + fm[i] * sgn + tau_s[i] / gear[i]) / km[i]
    return volts, u_l, u_l1, u_l2, tau_s, eta, eta1, qdd, q3


@kernel
def rlfj_corrective_law(t, period, measured, reference, state, params, work):
    """v = K_M⁻¹[J_M q̈_M* + B_m q̇_M + F_M sgn q̇_M + N_g⁻¹τ_s] (table 7.4.2, corrected): see
    :func:`rlfj_signals`."""
    volts = rlfj_signals(measured, reference, params, work)[0]
    return volts, state


#: Names of the outputs of :func:`rlfj_signals` (:meth:`RLFJCorrective.signals`).
RLFJ_SIGNALS = (
    "voltage", "desired_torque", "desired_torque_rate", "desired_torque_second",
    "spring_torque", "torque_error", "torque_error_rate", "acceleration", "jerk",
)  # fmt: skip


@dataclass(frozen=True, eq=False)
class RLFJCorrective(Controller):
    """The RLFJ corrective controller of table 7.4.2 (corrected, second order) for n links.

    ``model`` is the controller's flexible-joint model (shaft damping 0); ``klp``, ``klv``
    (K_Lp, K_Lv) the computed-torque gains of u_L (7.136), ``kfp``, ``kfv`` (K_Fp, K_Fv) the
    gains of η̈ + K_Fv η̇ + K_Fp η = 0; all diagonal. Reads ``measured.extra`` = [q_M, q̇_M].
    """

    model: FlexibleJointArm
    klp: np.ndarray
    klv: np.ndarray
    kfp: np.ndarray
    kfv: np.ndarray
    reference_order = 2  # q⃛_d, q_d⁽⁴⁾ (ü_L)

    @classmethod
    def create(
        cls,
        model: FlexibleJointArm,
        klp: ArrayLike,
        klv: ArrayLike,
        kfp: ArrayLike,
        kfv: ArrayLike,
        *,
        allow_unstable: bool = False,
    ) -> RLFJCorrective:
        """Diagonal gains, > 0 unless ``allow_unstable``; a model with shaft damping is refused."""
        n = model.robot.n
        if np.any(model.shaft_damping != 0):
            raise ValueError(
                "RLFJCorrective: the design of table 7.4.2 assumes a pure spring (7.130); "
                f"the model has shaft damping {model.shaft_damping.tolist()}, which makes the "
                "spring torque depend on q̇_M (relative degree 3, not 4)"
            )
        return cls(
            model=model,
            klp=diagonal_gain(klp, n, "klp", allow_unstable=allow_unstable),
            klv=diagonal_gain(klv, n, "klv", allow_unstable=allow_unstable),
            kfp=diagonal_gain(kfp, n, "kfp", allow_unstable=allow_unstable),
            kfv=diagonal_gain(kfv, n, "kfv", allow_unstable=allow_unstable),
        )

    @property
    def n(self) -> int:
        return self.model.robot.n

    def params(self) -> np.ndarray:
        m = self.model
        mot = m.motors
        return pack(
            self.klp, self.klv, self.kfp, self.kfv, m.gear, m.stiffness, m.motor_inertia,
            mot.motor_gain, mot.damping + mot.back_emf_damping, mot.coulomb, m.robot.kin.chain,
        )  # fmt: skip

    def compiled_law(self) -> Law:
        return Law(
            rlfj_corrective_law, self.params(), work_size=rlfj_work_size(self.n),
            reference_order=2, name="RLFJCorrective",
        )  # fmt: skip

    def signals(self, result, reference) -> dict[str, np.ndarray]:
        """The law's signals (:data:`RLFJ_SIGNALS`) at every sample of a simulation ``result``
        of an :class:`~armcontrol.sim.plants.ElasticJointArm`, on the plant's logged state
        x = [q, q_M, q̇, q̇_M]: u_L and its derivatives, spring torque τ_s, torque error η = u_L − τ_s
        and η̇, …, each (N+1, n). The same kernel as the law."""
        n = self.n

        def measure(x):
            extra = np.concatenate([x[n : 2 * n], x[3 * n : 4 * n]])
            return x[:n], x[2 * n : 3 * n], np.zeros(0), extra

        values = signals_along(
            rlfj_signals, self.params(), rlfj_work_size(n), result, reference, 2, measure
        )
        return dict(zip(RLFJ_SIGNALS, values, strict=True))

    def lyapunov(self, result, reference, weight: float = 1.0) -> np.ndarray:
        """V(t_k) = xᵀP_L x + w ξᵀP_F ξ, ξ = [η; η̇] (the corrected (7.143)) along ``result``."""
        sig = self.signals(result, reference)
        return rlfj_lyapunov(
            result.error, result.error_rate, sig["torque_error"], sig["torque_error_rate"],
            self.klp, self.klv, self.kfp, self.kfv, weight,
        )  # fmt: skip

    def gain_condition(self, m1: float, weight: float = 1.0) -> GainCondition:
        """The corrected condition of the proof for λ_min(M̄(q)) ≥ m₁."""
        return rlfj_gain_condition(self.klp, self.klv, self.kfp, self.kfv, m1, weight)


__all__ = ["RLFJ_SIGNALS", "RLFJCorrective", "rlfj_corrective_law", "rlfj_signals"]
