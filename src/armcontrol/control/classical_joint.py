"""Classical independent-joint PD and PID control with gear ratio (book §4.4.6, (4.90)–(4.105)).

Each joint is a SISO loop on its motor angle θ_i, with the per-joint motor model (4.93)

    J θ̈ + B θ̇ + r d = v,   J = J_m + r² m_ii   ((4.92) corrected: the text prints m_ii / r²,
                                                  notes-ch4 §5 #19; k_m/R absorbed, k = 1, #20)

where q = r θ (r < 1) and d collects gravity, coupling and τ_d. This library's
``Link.gear_ratio`` is N = θ/q = 1/r, which is what ``gear_ratio`` means here. Laws, on motor
angles e_θ = θ_d − θ = N e (e = q_d − q):

    PD   v = k_v ė_θ + k_p e_θ                       (4.94), (4.103)
    PID  v = k_v ė_θ + k_p e_θ + k_i ∫ e_θ dt         (4.99), (4.105)

The text prints τ = −K_v ė − K_p e (−K_i ∫e) in (4.91), (4.103), (4.105): positive feedback
(§5 #18); the stabilising sign is used. :meth:`torque` returns the joint torque τ = N v (an
ideal gear), so the laws drive a :class:`~armcontrol.sim.RigidArm` directly; on the joint side
they are PD/PID with gains N² k. Closed loops (corrected (4.95)–(4.96), (4.100), §5 #21–22):

    PD   Δ_c = J s² + (B + k_v) s + k_p;  set-point gravity error |e_θ| ≤ r g_b / k_p (4.97)
    PID  Δ_c = J s³ + (B + k_v) s² + k_p s + k_i;  stable iff 0 < k_i < (B + k_v) k_p / J (4.102)

so PD leaves a gravity offset that shrinks as k_p grows and PID removes it. Both are one kernel,
:func:`classical_joint_law` (the PID's integral ε = ∫ e dt is its state, ε̇ = e).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from .base import Controller
from .law import Law, pack, take_vector


@kernel
def classical_joint_law(t, period, measured, reference, state, params, work):
    """τ = N v, v = k_v ė_θ + k_p e_θ (+ k_i ∫ e_θ dt), e_θ = N e, e = q_d − q, per joint
    ((4.94), (4.99) with the stabilising sign); params (k_p, k_v, k_i, N), each (n,).

    With a state (ε = ∫ e dt, n entries: the PID) it returns ε̇ = e (``update="rate"``: a
    digital run advances ε_{k+1} = ε_k + T e_k, (4.110)); with none (the PD) k_i is unused.
    """
    n = measured.q.shape[0]
    kp, o = take_vector(params, 0, n)
    kv, o = take_vector(params, o, n)
    ki, o = take_vector(params, o, n)
    gear, o = take_vector(params, o, n)
    integral = state.shape[0] == n
    tau = work[:n]
    rate = work[n : 2 * n]
    for i in range(n):
        e = reference[0, i] - measured.q[i]
        ed = reference[1, i] - measured.qd[i]
        v = kv[i] * (gear[i] * ed) + kp[i] * (gear[i] * e)
        if integral:
            v += ki[i] * (gear[i] * state[i])
            rate[i] = e
        tau[i] = gear[i] * v
    return tau, (rate if integral else state)


def _per_joint(value, n: int, name: str, *, positive: bool = False) -> np.ndarray:
    """A scalar or n numbers → a read-only (n,) array (independent joints: no matrices)."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(
            f"{name} must be a scalar or {n} numbers (one per joint), got shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    if positive and np.any(a <= 0):
        raise ValueError(f"{name} must be > 0 on every joint, got {a.tolist()}")
    a.setflags(write=False)
    return a


def reflected_inertia(joint_inertia, gear_ratio, motor_inertia=0.0) -> np.ndarray:
    """J = J_m + m_ii / N² = J_m + r² m_ii, the motor-side inertia of (4.92) (corrected, §5 #19).

    ``joint_inertia`` is the constant part m_ii of M_ii; N = ``gear_ratio`` = θ/q = 1/r.
    Also maps a joint viscous damping to the motor side (B = B_m + b_ii / N²).
    """
    m = np.atleast_1d(np.asarray(joint_inertia, dtype=float))
    n = m.size
    N = _per_joint(gear_ratio, n, "gear_ratio", positive=True)
    return _per_joint(motor_inertia, n, "motor_inertia") + m / N**2


def pd_characteristic_polynomial(
    kp: float, kv: float, inertia: float, damping: float = 0.0
) -> np.ndarray:
    """[J, B + k_v, k_p]: Δ_c = J s² + (B + k_v) s + k_p (corrected (4.96))."""
    return np.array([inertia, damping + kv, kp], dtype=float)


def pid_characteristic_polynomial(
    kp: float, kv: float, ki: float, inertia: float, damping: float = 0.0
) -> np.ndarray:
    """[J, B + k_v, k_p, k_i]: Δ_c = J s³ + (B + k_v) s² + k_p s + k_i (4.101)."""
    return np.array([inertia, damping + kv, kp, ki], dtype=float)


def routh_ki_limit(kp: ArrayLike, kv: ArrayLike, inertia, damping=0.0) -> np.ndarray:
    """The Routh bound of (4.102): the PID loop is stable iff 0 < k_i < (B + k_v) k_p / J.

    Motor-side numbers (J, B of (4.93)); arrays broadcast per joint.
    """
    kp, kv = np.asarray(kp, dtype=float), np.asarray(kv, dtype=float)
    J, B = np.asarray(inertia, dtype=float), np.asarray(damping, dtype=float)
    if np.any(J <= 0):
        raise ValueError(f"inertia J must be > 0, got {J.tolist()}")
    if np.any(kp <= 0) or np.any(B + kv <= 0):
        raise ValueError(
            f"the PID loop needs k_p > 0 and B + k_v > 0, got kp={kp.tolist()}, "
            f"B + kv={(B + kv).tolist()}"
        )
    return (B + kv) * kp / J


def require_stable_ki(
    ki: ArrayLike, kp: ArrayLike, kv: ArrayLike, inertia, damping=0.0
) -> np.ndarray:
    """Return k_i (per joint) if 0 < k_i < (B + k_v) k_p / J (4.102) on every joint, else raise.

    The error names the joint, its k_i and the limit.
    """
    limit = np.atleast_1d(routh_ki_limit(kp, kv, inertia, damping))
    ki_ = np.broadcast_to(np.asarray(ki, dtype=float), limit.shape)
    for i, (k, lim) in enumerate(zip(ki_, limit, strict=True)):
        if not (0.0 < k < lim):
            raise ValueError(
                f"joint {i + 1}: ki = {k:g} is outside the Routh stability range "
                f"0 < ki < (B + kv) kp / J = {lim:g} (4.102); the loop would be unstable"
            )
    return np.array(ki_)


@dataclass(frozen=True, eq=False)
class ClassicalJointPD(Controller):
    """Independent-joint PD on motor angles, v = k_v ė_θ + k_p e_θ (4.94); τ = N v.

    ``kp``, ``kv`` are motor-side gains per joint, ``gear_ratio`` N = θ/q (1 = direct drive).
    """

    kp: np.ndarray
    kv: np.ndarray
    gear_ratio: np.ndarray
    n: int

    @classmethod
    def create(cls, n: int, kp: ArrayLike, kv: ArrayLike, gear_ratio=1.0) -> ClassicalJointPD:
        return cls(
            kp=_per_joint(kp, n, "kp", positive=True),
            kv=_per_joint(kv, n, "kv"),
            gear_ratio=_per_joint(gear_ratio, n, "gear_ratio", positive=True),
            n=n,
        )

    def compiled_law(self) -> Law:
        """:func:`classical_joint_law` without a state (k_i unused)."""
        params = pack(self.kp, self.kv, np.zeros(self.n), self.gear_ratio)
        return Law(classical_joint_law, params, work_size=2 * self.n, name="ClassicalJointPD")

    def gravity_offset_bound(self, gravity_bound) -> np.ndarray:
        """|e_i| ≤ g_b,i / (N_i² k_p,i) in joint units: (4.97) |e_θ| ≤ r g_b / k_p, e = r e_θ."""
        g = _per_joint(gravity_bound, self.n, "gravity_bound")
        return np.abs(g) / (self.gear_ratio**2 * self.kp)


@dataclass(frozen=True, eq=False)
class ClassicalJointPID(Controller):
    """Independent-joint PID, v = k_v ė_θ + k_p e_θ + k_i ∫ e_θ dt (4.99); τ = N v.

    State: ε = ∫ e dt on the joint side (ε̇ = e; ∫ e_θ = N ε). Given the motor-side ``inertia``
    J (and ``damping`` B) of (4.93), ``create`` refuses a k_i outside the Routh range (4.102).
    """

    kp: np.ndarray
    kv: np.ndarray
    ki: np.ndarray
    gear_ratio: np.ndarray
    n: int

    @classmethod
    def create(
        cls,
        n: int,
        kp: ArrayLike,
        kv: ArrayLike,
        ki: ArrayLike,
        gear_ratio=1.0,
        inertia=None,
        damping=0.0,
    ) -> ClassicalJointPID:
        kp_ = _per_joint(kp, n, "kp", positive=True)
        kv_ = _per_joint(kv, n, "kv")
        ki_ = _per_joint(ki, n, "ki")
        if inertia is not None:
            require_stable_ki(
                ki_, kp_, kv_, _per_joint(inertia, n, "inertia", positive=True),
                _per_joint(damping, n, "damping"),
            )  # fmt: skip
        return cls(
            kp=kp_,
            kv=kv_,
            gear_ratio=_per_joint(gear_ratio, n, "gear_ratio", positive=True),
            n=n,
            ki=ki_,
        )

    def state_size(self) -> int:
        return self.n

    def state_names(self) -> list[str]:
        return [f"integral_e{i + 1}" for i in range(self.n)]

    def compiled_law(self) -> Law:
        """:func:`classical_joint_law` with the integral state: ε̇ = e (a digital run advances
        ε_{k+1} = ε_k + T e_k)."""
        params = pack(self.kp, self.kv, self.ki, self.gear_ratio)
        return Law(
            classical_joint_law, params, self.n, "rate", 2 * self.n, name="ClassicalJointPID"
        )
