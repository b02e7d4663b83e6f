"""The rigid-link law u_L of the §7.4 corrective controllers, chosen among the library's laws.

Both corrective designs take a virtual control u_L(t, q, q̇, z) — the torque a rigid-link law
would apply — and make the actuator deliver it (backstepping): the RLED law needs u̇_L
(İ_d = K⁻¹u̇_L, table 7.4.1 corrected), the RLFJ law needs u̇_L and ü_L (table 7.4.2,
corrected: η̈ + K_Fv η̇ + K_Fp η = 0 with η = u_L − τ_s). The tables write u_L as computed
torque (:class:`~.rled.RLEDCorrective`, :class:`~.rlfj.RLFJCorrective`, exact derivatives by
Newton–Euler in Taylor arithmetic). Nothing in the proofs needs that form: with any u_L,
η → 0 as the tables say and the link error obeys the rigid closed loop of that law, perturbed by
M̄⁻¹η (7.109)/(7.137) — so the link error inherits the law's own guarantee, as long as

1. u_L is continuously differentiable along motions (RLED: C¹; RLFJ: C², since ü_L enters
   the motor acceleration), in t, q, q̇ and its internal state z;
2. its internal state has a continuous-time law ż = f(t, q, q̇, z) that does not read q̈
   (q̈ depends on the voltage being computed) and is itself C¹ for RLFJ (z̈ enters ü_L);
3. it is a law of this library whose smoothness is known (:func:`link_law_problem`).

Admissible: PD, PD + gravity, computed torque (PD and PID outer loops), Slotine–Li, DCAL, the
triple-step controller, Slotine's and Chen's sliding mode with tanh switching, the NNs with
κ = 0; for RLED only (C¹, not C²): sliding mode with the saturation sat(s/φ) (kinks at
|s| = φ), the adaptive robust law (‖r‖, ‖e‖ in θ̂̇) and the NNs with κ > 0 (κ‖r‖ in Ŵ̇). As
for the tables' own computed torque, a Coulomb friction term in a model-based u_L is constant
between velocity reversals only: its jump at a reversal is not differentiated.
Refused, with the reason: the sign switching (discontinuous), Young's set-point VSS, the
repetitive law (a delay line, no time derivative), Craig's adaptive computed torque (reads q̈),
and every law not listed.

**How the derivatives are taken.** The law is evaluated (its Python methods, so any
admissible controller works, compiled or not) along the motion predicted from the measured
state: q(s) = q + q̇s (+ q̈s²/2), q̇(s) = q̇ + q̈s (+ q⃛s²/2) with q̈, q⃛ from the controller's
actuator model and the measured currents / motor angles (the kernels of :mod:`.rled`,
:mod:`.rlfj`), the reference rows by their Taylor series, z(s) = z + żs (+ z̈s²/2); then
u̇_L = [u(h) − u(−h)]/2h and ü_L = [u(h) − 2u(0) + u(−h)]/h². Central differences are exact
to O(h²) (the odd-order remainders of the jets cancel); the default steps balance that against
roundoff (ε|u|/h, ε|u|/h²): 1e-5 s for the RLED law, 3e-5 s for the RLFJ law. With
u_L = computed torque they reproduce the exact Taylor-arithmetic laws to 1e-9 (RLED) and 1e-5
(RLFJ) relative at random states of the two-link arm (measured: ~1e-11 and ~1e-7;
``tests/control/test_link_law.py``).
The corrective law is then a Python law (the simulator's Python loop): ~3–5 evaluations of
u_L a sample.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from ...model.actuators import FlexibleJointArm, ThirdOrderArmWithMotors
from ..base import Controller, Measurement, Reference, check_diagonal_gain, check_number
from ..law import measured, reference_rows

#: The library laws that may be u_L, by class name → the derivative order they allow
#: (2: RLED and RLFJ, 1: RLED only); a callable judges by the instance.
_ORDER = {
    "PD": 2,
    "PDGravity": 2,
    "ComputedTorquePD": 2,
    "ComputedTorquePID": 2,
    "SlotineLi": 2,
    "DesiredCompensation": 2,
    "TripleStep": 2,
    "AdaptiveRobust": 1,
}
#: Why the others cannot be u_L.
_REFUSED = {
    "YoungSetPointVSS": "its sign-type switching is discontinuous: u̇_L does not exist on r = 0",
    "RepetitiveControl": "its state is a delay line of the last period, with no time "
    "derivative: u̇_L does not exist",
    "AdaptiveComputedTorque": "its adaptation reads the joint acceleration q̈, which depends on "
    "the voltage being computed",
}


def _sliding_mode_order(law) -> tuple[int, str]:
    kind = type(law.switching).__name__
    if kind == "Tanh":
        return 2, ""
    if kind == "Saturation":
        return (
            1,
            "its saturation sat(s/φ) has kinks at |s| = φ: u̇_L jumps there, ü_L does not exist",
        )
    return 0, "its switching sgn(s) is discontinuous: u̇_L does not exist on s = 0"


def _flnn_order(law) -> tuple[int, str]:
    if law.kappa > 0:
        return 1, "its e-modification κ‖r‖Ŵ is not differentiable at r = 0, so z̈ (in ü_L) is not"
    return 2, ""


def link_law_order(law) -> tuple[int, str]:
    """(how many time derivatives of u_L the law allows, why not more): 0 refuses it."""
    name = type(law).__name__
    if name in ("SlotineSlidingMode", "ChenSlidingMode"):
        return _sliding_mode_order(law)
    if name in ("FunctionalLinkNN", "TwoLayerNN"):
        return _flnn_order(law)
    if name in _REFUSED:
        return 0, _REFUSED[name]
    if name in _ORDER:
        why = "its adaptation has ‖r‖ and ‖e‖ (not differentiable at 0), so z̈ (in ü_L) is not"
        return _ORDER[name], why if _ORDER[name] < 2 else ""
    return 0, (
        "it is not one of the library laws whose smoothness is known ("
        + ", ".join(
            sorted(
                [*_ORDER, "SlotineSlidingMode", "ChenSlidingMode", "FunctionalLinkNN", "TwoLayerNN"]
            )
        )  # fmt: skip
        + ")"
    )


def link_law_problem(law, order: int) -> str | None:
    """Why ``law`` cannot be the u_L of a corrective law that needs ``order`` derivatives of it
    (RLED 1, RLFJ 2), or None."""
    if not isinstance(law, Controller):
        return f"u_L must be a Controller, got {type(law).__name__}"
    if law.needs_acceleration or not law.continuous:
        return "its state update is not a continuous-time law of q and q̇"
    have, why = link_law_order(law)
    if have >= order:
        return None
    need = "u̇_L" if order == 1 else "u̇_L and ü_L"
    return f"{type(law).__name__} cannot be u_L here (the law needs {need}): {why}"


def link_side_robot(model):
    """The rigid arm u_L must be designed on: for an RLED model the arm with the rotors'
    reflected inertia N²J_M as armature and their damping N²B_M and Coulomb friction |N|F_M as
    joint friction (the M̄, N of (7.101)); for an RLFJ model its link arm (7.130)."""
    if isinstance(model, FlexibleJointArm):
        return model.robot
    robot = model.robot
    for i, link in enumerate(robot.links):
        robot = robot.replace_link(
            i,
            armature=link.armature + float(model.reflected_inertia[i]),
            viscous=link.viscous + float(model.gear[i] ** 2 * model.motors.damping[i]),
            coulomb=link.coulomb + float(abs(model.gear[i]) * model.motors.coulomb[i]),
        )
    return robot


def _shifted(rows: np.ndarray, s: float, terms: int, keep: int) -> Reference:
    """The reference at t + s from its rows at t (Taylor to ``terms`` orders), ``keep`` rows."""
    out = np.zeros((keep, rows.shape[1]))
    for k in range(keep):
        acc = rows[k].copy()
        fact = 1.0
        for j in range(1, terms + 1):
            fact *= j
            acc = acc + rows[k + j] * s**j / fact
        out[k] = acc
    return Reference(out[0], out[1], out[2], tuple(out[3:]))


@dataclass(frozen=True, eq=False)
class _Corrective(Controller):
    """What both corrective laws share: u_L = ``link_law``, its state as the state."""

    link_law: Controller
    step: float
    order = 1

    @property
    def reference_order(self) -> int:  # type: ignore[override]  # the law's own derivatives, plus ``order`` for the jets
        return self.link_law.reference_order + self.order

    def state_size(self) -> int:
        return self.link_law.state_size()

    def state_names(self) -> list[str]:
        return self.link_law.state_names()

    def _inner(self, reference: Reference) -> Reference:
        k = self.link_law.reference_order
        return Reference(reference.q, reference.qd, reference.qdd, tuple(reference.higher)[:k])

    def initial_state(self, t0, measurement, reference) -> np.ndarray:
        return self.link_law.initial_state(t0, self._plain(measurement), self._inner(reference))

    @staticmethod
    def _plain(m: Measurement) -> Measurement:
        return Measurement(q=m.q, qd=m.qd)

    def state_rate(self, t, measurement, reference, state) -> np.ndarray:
        return self.link_law.state_rate(t, self._plain(measurement), self._inner(reference), state)

    def discrete_update(self, t, measurement, reference, state, period) -> np.ndarray:
        return self.link_law.discrete_update(
            t, self._plain(measurement), self._inner(reference), state, period
        )

    def desired_torque(self, t, q, qd, qdd, q3, reference, state) -> tuple[np.ndarray, ...]:
        """(u_L, u̇_L[, ü_L]) along the motion with q̈ (and q⃛ for ``order`` 2)."""
        law, h, m = self.link_law, self.step, self.order
        rows = reference_rows(reference, self.reference_order)
        keep = 3 + law.reference_order
        z = np.asarray(state, dtype=float)

        def u(s, z_s, second):
            qs = q + qd * s + (0.5 * qdd * s * s if second else 0.0)
            vs = qd + qdd * s + (0.5 * q3 * s * s if second else 0.0)
            ref = _shifted(rows, s, 2 if second else 1, keep)
            return law.torque(t + s, Measurement(q=qs, qd=vs), ref, z_s), (qs, vs, ref)

        u0 = law.torque(t, Measurement(q=q, qd=qd), _shifted(rows, 0.0, 0, keep), z)
        zdot = self.state_rate(t, Measurement(q=q, qd=qd), _shifted(rows, 0.0, 0, keep), z)
        if m == 1:
            up, _ = u(h, z + h * zdot, False)
            um, _ = u(-h, z - h * zdot, False)
            return u0, (up - um) / (2 * h)
        zddot = np.zeros_like(z)
        if z.size:
            rates = []
            for s in (h, -h):
                qs, vs = q + qd * s, qd + qdd * s
                ref = _shifted(rows, s, 1, keep)
                rates.append(law.state_rate(t + s, Measurement(q=qs, qd=vs), ref, z + s * zdot))
            zddot = (rates[0] - rates[1]) / (2 * h)
        up, _ = u(h, z + h * zdot + 0.5 * h * h * zddot, True)
        um, _ = u(-h, z - h * zdot + 0.5 * h * h * zddot, True)
        return u0, (up - um) / (2 * h), (up - 2 * u0 + um) / (h * h)


def _check_link_law(link_law, order: int) -> None:
    why = link_law_problem(link_law, order)
    if why:
        raise ValueError(f"link_law: {why}")


@dataclass(frozen=True, eq=False)
class RLEDLinkLaw(_Corrective):
    """The RLED corrective controller (table 7.4.1, corrected) with u_L = ``link_law``:
    I_d = K⁻¹u_L, η = I_d − I, u_E = L(K⁻¹u̇_L + K_Ep η) + R_a I + K_b'q̇ (η̇ = −K_Ep η).

    ``model`` the controller's arm-plus-motor model, ``kep`` K_Ep (diagonal); design
    ``link_law`` on :func:`link_side_robot` (``model``). Reads ``measured.current``.
    """

    model: ThirdOrderArmWithMotors
    kep: np.ndarray
    order = 1

    @classmethod
    def create(
        cls, model, link_law, kep, *, step: float = 1e-5, allow_unstable=False
    ) -> RLEDLinkLaw:
        _check_link_law(link_law, 1)
        kep = check_diagonal_gain(kep, model.robot.n, "kep", allow_unstable=allow_unstable)
        return cls(link_law, check_number(step, "step", gt=0), model, kep)

    def _acceleration(self, meas: Measurement) -> np.ndarray:
        m = self.model
        rhs = m.current_gain * meas.current - m.mechanical_load(
            meas.q, meas.qd, np.zeros(m.robot.n)
        )
        return np.linalg.solve(m.inertia(meas.q), rhs)

    def signals(self, t, measurement, reference, state) -> dict[str, np.ndarray]:
        """u_L, u̇_L, I_d, η and the voltage u_E at one instant."""
        m, cur = self.model, np.asarray(measurement.current, dtype=float)
        q, qd = np.asarray(measurement.q, dtype=float), np.asarray(measurement.qd, dtype=float)
        qdd = self._acceleration(measurement)
        u_l, u_l1 = self.desired_torque(t, q, qd, qdd, None, reference, state)
        i_d = u_l / m.current_gain
        eta = i_d - cur
        volts = (
            m.motors.inductance * (u_l1 / m.current_gain + self.kep * eta)
            + m.motors.resistance * cur
            + m.motors.back_emf * m.gear * qd
        )
        return dict(desired_torque=u_l, desired_torque_rate=u_l1, desired_current=i_d,
                    current_error=eta, voltage=volts)  # fmt: skip

    def torque(self, t, measurement, reference, state) -> np.ndarray:
        return self.signals(t, measurement, reference, state)["voltage"]


@dataclass(frozen=True, eq=False)
class RLFJLinkLaw(_Corrective):
    """The RLFJ corrective controller (table 7.4.2, corrected) with u_L = ``link_law``:
    η = u_L − τ_s, N_g⁻¹q̈_M* = K⁻¹[ü_L + Kq̈ + K_Fv η̇ + K_Fp η],
    v = K_M⁻¹[J_M q̈_M* + B_m q̇_M + F_M sgn q̇_M + N_g⁻¹τ_s] (η̈ + K_Fv η̇ + K_Fp η = 0).

    ``model`` the controller's flexible-joint model (no shaft damping), ``kfp``, ``kfv``
    diagonal; ``link_law`` designed on the link arm. Reads ``measured.extra`` = [q_M, q̇_M].
    """

    model: FlexibleJointArm
    kfp: np.ndarray
    kfv: np.ndarray
    order = 2

    @classmethod
    def create(
        cls,
        model,
        link_law,
        kfp: ArrayLike,
        kfv: ArrayLike,
        *,
        step: float = 3e-5,
        allow_unstable=False,
    ) -> RLFJLinkLaw:
        from .rlfj import RLFJCorrective

        _check_link_law(link_law, 2)
        n = model.robot.n
        ones = np.ones(n)
        RLFJCorrective.create(model, ones, ones, ones, ones)  # the model's own checks
        kfp = check_diagonal_gain(kfp, n, "kfp", allow_unstable=allow_unstable)
        kfv = check_diagonal_gain(kfv, n, "kfv", allow_unstable=allow_unstable)
        return cls(link_law, check_number(step, "step", gt=0), model, kfp, kfv)

    @cached_property
    def _model_params(self) -> np.ndarray:
        from .rlfj import RLFJCorrective

        ones = np.ones(self.model.robot.n)
        return RLFJCorrective(self.model, ones, ones, ones, ones).params()

    def _motion(self, measurement: Measurement, reference: Reference):
        """(τ_s, τ̇_s, q̈, q⃛) from the model (the kernel of :class:`~.rlfj.RLFJCorrective`)."""
        from .rlfj import rlfj_signals, rlfj_work_size

        n = self.model.robot.n
        params = self._model_params
        rows = reference_rows(reference, self.reference_order)[:5]
        meas = measured(measurement.q, measurement.qd, extra=measurement.extra)
        out = rlfj_signals(meas, np.ascontiguousarray(rows), params, np.zeros(rlfj_work_size(n)))
        m = self.model
        extra = np.asarray(measurement.extra, dtype=float)
        tau_s1 = m.stiffness * (extra[n:] / m.gear - np.asarray(measurement.qd, dtype=float))
        return np.array(out[4]), tau_s1, np.array(out[7]), np.array(out[8])

    def signals(self, t, measurement, reference, state) -> dict[str, np.ndarray]:
        """u_L, u̇_L, ü_L, τ_s, η, η̇ and the voltage v at one instant."""
        m, n = self.model, self.model.robot.n
        q, qd = np.asarray(measurement.q, dtype=float), np.asarray(measurement.qd, dtype=float)
        tau_s, tau_s1, qdd, q3 = self._motion(measurement, reference)
        u_l, u_l1, u_l2 = self.desired_torque(t, q, qd, qdd, q3, reference, state)
        eta, eta1 = u_l - tau_s, u_l1 - tau_s1
        qddm = m.gear * (u_l2 + m.stiffness * qdd + self.kfv * eta1 + self.kfp * eta) / m.stiffness
        qdm = np.asarray(measurement.extra, dtype=float)[n:]
        mot = m.motors
        volts = (
            m.motor_inertia * qddm
            + (mot.damping + mot.back_emf_damping) * qdm
            + mot.coulomb * np.sign(qdm)
            + tau_s / m.gear
        ) / mot.motor_gain
        return dict(desired_torque=u_l, desired_torque_rate=u_l1, desired_torque_second=u_l2,
                    spring_torque=tau_s, torque_error=eta, torque_error_rate=eta1,
                    voltage=volts)  # fmt: skip

    def torque(self, t, measurement, reference, state) -> np.ndarray:
        return self.signals(t, measurement, reference, state)["voltage"]


__all__ = [
    "RLEDLinkLaw",
    "RLFJLinkLaw",
    "link_law_order",
    "link_law_problem",
    "link_side_robot",
]
