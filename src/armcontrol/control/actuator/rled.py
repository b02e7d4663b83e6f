"""The RLED corrective controller: rigid links, electrically driven (book §7.4, table 7.4.1).

Plant (the model behind :class:`~armcontrol.sim.plants.ElectricallyDrivenArm`; the printed
(7.99)–(7.100) are error equations, not the model, notes T9):

    M̄(q)q̈ + N(q, q̇) = K I,       L İ + R_a I + K_b' q̇ = u_E                  (7.101)

with M̄ = M + N_g²J_M (link plus reflected rotor inertia), N = V_m q̇ + G + F(q̇) + rotor
friction, K = N_g K_T (joint torque per ampere), K_b' = K_b N_g (N_g the gear ratios).

Design (backstepping, the "corrective" controller of Kokotovic et al.):

1. Virtual control, computed torque (7.108): u_L = M̄(q)a + N(q, q̇), a = q̈_d + K_Lv ė + K_Lp e.
   With K I = u_L the link error would obey ë + K_Lv ė + K_Lp e = 0.
2. Desired current I_d = K⁻¹u_L; current error η = I_d − I. Then
   ë + K_Lv ė + K_Lp e = M̄⁻¹K η = M̄⁻¹η_E, i.e. ẋ = A_L x + Bη_E (7.109), η_E = u_L − K I = Kη.
3. Voltage law (corrected (7.113)/(7.124)):

       u_E = L(İ_d + K_Ep η) + R_a I + K_b' q̇,     İ_d = K⁻¹u̇_L,

   which gives η̇ = −K_Ep η exactly (so η_E(t) = η_E(0)e^{−K_Ep t}, (7.114)). The book's
   u_E = L_aK_T⁻¹J(ü_L + K_Ep η_E) + K_T⁻¹JR + u_L carries a spurious J, ü_L for u̇_L and an
   extra u_L; its (7.110) η_E = M̄⁻¹(u_L − K_T I) double-counts M̄⁻¹ with B (notes T9).

How u̇_L is computed (the currents are measured, q̈ is not): q̈ = M̄⁻¹(K I − N) from the model
(7.123), then u̇_L = d/dt[M̄(q)a + N(q, q̇)] with ȧ = q⃛_d + K_Lv(q̈_d − q̈) + K_Lp ė is evaluated
exactly by the Newton–Euler recursion in Taylor arithmetic (:mod:`.taylor_dynamics`) on the jets
q + q̇s, q̇ + q̈s, a + ȧs; it contains dM̄/dt a and Ṅ (the printed (7.123) has Ṁ for dM̄/dt and
q̈_d for q⃛_d). So the law reads q, q̇ and the motor currents I (``measured.current``), and needs
q_d up to its third derivative (``reference_order = 1``). A Coulomb friction term is constant
between velocity reversals; its jump at a reversal is not compensated (η jumps there).

The controller's model (``model``) may differ from the plant's (robustness studies); with an
exact model η decays exactly as above and the Lyapunov function of :mod:`.lyapunov` is
non-increasing under its gain condition.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import kernels as mk
from ...model.actuators import ThirdOrderArmWithMotors
from ..base import Controller
from ..law import Law, pack, take_matrix, take_vector
from .common import diagonal_gain, signals_along
from .lyapunov import GainCondition, rled_gain_condition, rled_lyapunov
from .taylor_dynamics import rnea_taylor


def motor_chain(model: ThirdOrderArmWithMotors) -> np.ndarray:
    """The model chain of M̄ q̈ + N = K I: the arm's, with the rotors' reflected inertia N_g²J_M
    as armature and their damping N_g²B_M and Coulomb friction |N_g|F_M as joint friction."""
    chain = np.array(model.robot.kin.chain, dtype=float)
    n = model.robot.n
    chain[:n, mk.ARMATURE] += model.reflected_inertia
    chain[:n, mk.VISCOUS] += model.gear**2 * model.motors.damping
    chain[:n, mk.COULOMB] += np.abs(model.gear) * model.motors.coulomb
    return chain


def rled_work_size(n: int) -> int:
    return 12 * n + n * n + 8 * n


@kernel
def rled_signals(measured, reference, params, work):
    """(u_E, I_d, İ_d, η, u_L, u̇_L, q̈) of the RLED corrective law at one instant.

    params (K_Lp, K_Lv, K_Ep (diagonals), K = N_gK_T, L, R_a, K_b' = K_bN_g, model chain).
    """
    q, qd, current = measured.q, measured.qd, measured.current
    n = q.shape[0]
    klp, o = take_vector(params, 0, n)
    klv, o = take_vector(params, o, n)
    kep, o = take_vector(params, o, n)
    kt, o = take_vector(params, o, n)
    ind, o = take_vector(params, o, n)
    res, o = take_vector(params, o, n)
    kb, o = take_vector(params, o, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    volts, w = take_vector(work, 0, n)
    i_d, w = take_vector(work, w, n)
    i_d_rate, w = take_vector(work, w, n)
    eta, w = take_vector(work, w, n)
    u_l, w = take_vector(work, w, n)
    u_l_rate, w = take_vector(work, w, n)
    qdd, w = take_vector(work, w, n)
    acc, w = take_vector(work, w, n)
    h, w = take_vector(work, w, n)
    rhs, w = take_vector(work, w, n)
    zero, w = take_vector(work, w, n)
    spare, w = take_vector(work, w, n)
    M, w = take_matrix(work, w, n, n)
    qj, w = take_matrix(work, w, n, 2)
    vj, w = take_matrix(work, w, n, 2)
    aj, w = take_matrix(work, w, n, 2)
    out, w = take_matrix(work, w, n, 2)
    for i in range(n):
        zero[i] = 0.0
        h[i] = 0.0
    # q̈ = M̄⁻¹(K I − N) from the model and the measured currents
    mk.crba(chain, q, M)
    mk.rnea_two_velocity(chain, q, qd, qd, zero, 1.0, h)
    mk.friction(chain, qd, h)
    for i in range(n):
        rhs[i] = kt[i] * current[i] - h[i]
    mk.cholesky_solve(M, rhs, qdd)
    for i in range(n):
        e = reference[0, i] - q[i]
        ed = reference[1, i] - qd[i]
        acc[i] = reference[2, i] + klv[i] * ed + klp[i] * e
        qj[i, 0], qj[i, 1] = q[i], qd[i]
        vj[i, 0], vj[i, 1] = qd[i], qdd[i]
        aj[i, 0] = acc[i]
        aj[i, 1] = reference[3, i] + klv[i] * (reference[2, i] - qdd[i]) + klp[i] * ed
    # [u_L, u̇_L] = the Taylor coefficients of M̄(q)a + N(q, q̇) along the motion
    rnea_taylor(chain, qj, vj, aj, 1.0, True, out)
    for i in range(n):
        u_l[i] = out[i, 0]
        u_l_rate[i] = out[i, 1]
        i_d[i] = u_l[i] / kt[i]
        i_d_rate[i] = u_l_rate[i] / kt[i]
        eta[i] = i_d[i] - current[i]
        volts[i] = ind[i] * (i_d_rate[i] + kep[i] * eta[i]) + res[i] * current[i] + kb[i] * qd[i]
    return volts, i_d, i_d_rate, eta, u_l, u_l_rate, qdd


@kernel
def rled_corrective_law(t, period, measured, reference, state, params, work):
    """u_E = L(İ_d + K_Ep η) + R_a I + K_b'q̇, η = I_d − I, I_d = K⁻¹u_L (table 7.4.1,
    corrected): see :func:`rled_signals`."""
    volts = rled_signals(measured, reference, params, work)[0]
    return volts, state


#: Names of the outputs of :func:`rled_signals` (:meth:`RLEDCorrective.signals`).
RLED_SIGNALS = ("voltage", "desired_current", "desired_current_rate", "current_error",
                "desired_torque", "desired_torque_rate", "acceleration")  # fmt: skip


@dataclass(frozen=True, eq=False)
class RLEDCorrective(Controller):
    """The RLED corrective controller of table 7.4.1 (corrected) for an n-link arm.

    ``model`` is the controller's arm-plus-motor model; ``klp``, ``klv`` (K_Lp, K_Lv) the
    computed-torque gains of u_L (7.108), ``kep`` (K_Ep) the current-loop gain (7.113); all
    diagonal. The law outputs motor voltages and reads ``measured.current``.
    """

    model: ThirdOrderArmWithMotors
    klp: np.ndarray
    klv: np.ndarray
    kep: np.ndarray
    reference_order = 1  # q⃛_d (u̇_L)

    @classmethod
    def create(
        cls,
        model: ThirdOrderArmWithMotors,
        klp: ArrayLike,
        klv: ArrayLike,
        kep,
        *,
        allow_unstable: bool = False,
    ) -> RLEDCorrective:
        """Diagonal gains, > 0 unless ``allow_unstable``."""
        n = model.robot.n
        return cls(
            model=model,
            klp=diagonal_gain(klp, n, "klp", allow_unstable=allow_unstable),
            klv=diagonal_gain(klv, n, "klv", allow_unstable=allow_unstable),
            kep=diagonal_gain(kep, n, "kep", allow_unstable=allow_unstable),
        )

    @property
    def n(self) -> int:
        return self.model.robot.n

    def params(self) -> np.ndarray:
        m = self.model
        return pack(
            self.klp, self.klv, self.kep, m.current_gain, m.motors.inductance,
            m.motors.resistance, m.motors.back_emf * m.gear, motor_chain(m),
        )  # fmt: skip

    def compiled_law(self) -> Law:
        return Law(
            rled_corrective_law, self.params(), work_size=rled_work_size(self.n),
            reference_order=1, name="RLEDCorrective",
        )  # fmt: skip

    def signals(self, result, reference) -> dict[str, np.ndarray]:
        """The law's signals (:data:`RLED_SIGNALS`) at every sample of a simulation ``result``
        of an :class:`~armcontrol.sim.plants.ElectricallyDrivenArm`, on the plant's logged
        state x = [q, q̇, I] (not the sensors' readings): desired current I_d, current error
        η = I_d − I, desired torque u_L, …, each (N+1, n). The same kernel as the law."""
        n = self.n

        def measure(x):
            return x[:n], x[n : 2 * n], x[2 * n : 3 * n], np.zeros(0)

        values = signals_along(
            rled_signals, self.params(), rled_work_size(n), result, reference, 1, measure
        )
        return dict(zip(RLED_SIGNALS, values, strict=True))

    def actuator_inertia(self) -> np.ndarray:
        """J: the rotor inertias at the joints, N_g²J_M (the J of M̄ = M + J (7.101))."""
        return np.array(self.model.reflected_inertia, dtype=float)

    def lyapunov(self, result, reference, p_e=None) -> np.ndarray:
        """V(t_k) = xᵀP_L x + η_EᵀP_E η_E (7.115) along ``result``; η_E = u_L − K I = Kη,
        P_E = diag(p_e) (default the book's ½J)."""
        sig = self.signals(result, reference)
        eta_torque = sig["current_error"] * self.model.current_gain
        p_e = 0.5 * self.actuator_inertia() if p_e is None else p_e
        return rled_lyapunov(result.error, result.error_rate, eta_torque, self.klp, self.klv, p_e)

    def gain_condition(self, m1: float, p_e=None) -> GainCondition:
        """The corrected condition of the proof for λ_min(M̄(q)) ≥ m₁ (P_E default ½J)."""
        p_e = 0.5 * self.actuator_inertia() if p_e is None else p_e
        return rled_gain_condition(self.klp, self.klv, self.kep, p_e, m1)


__all__ = ["RLED_SIGNALS", "RLEDCorrective", "motor_chain", "rled_corrective_law", "rled_signals"]
