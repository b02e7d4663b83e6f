"""Lyapunov functions and gain conditions of the §7.4 proofs, corrected (notes-ch7-8 T9, T10).

Link subsystem (both robots). With x = [e; ė], e = q_d − q, and the computed-torque virtual
control u_L (7.108)/(7.136), the link error obeys ẋ = A_L x + B η (7.109)/(7.137) with

    A_L = [[0, I], [−K_Lp, −K_Lv]],   B = [0; M̄⁻¹(q)],

where η is the torque error (η_E = u_L − K_T I, or η_F = u_L − τ_s). The book prints the (1,1)
block of A_L as −I (7.106)/(7.110); with e = q_d − q it is 0 (ė is the derivative of e, no −e
term). With P_L = ½[[K_Lp + ½K_Lv, ½I], [½I, I]] (7.115), −(A_LᵀP_L + P_LA_L) = Q_L =
diag(½K_Lp, K_Lv − ½I) (diagonal gains), and ‖P_L B‖ = (√5/4)‖M̄⁻¹‖ ≤ √5/(4m₁), m₁ ≤
λ_min(M̄): the printed bound 1/(2√m₁) is false (it is smaller than √5/(4m₁) for m₁ < 5/4).

RLED (7.115)–(7.122): V = xᵀP_L x + η_EᵀP_E η_E with P_E = ½J (book) and η̇_E = −K_Ep η_E,
so V̇ = −xᵀQ_L x − η_EᵀQ_E η_E + 2xᵀP_L Bη_E, Q_E = 2P_E K_Ep (= K_Ep J), and
V̇ ≤ −[‖x‖ ‖η_E‖] Q [‖x‖ ‖η_E‖]ᵀ with Q = [[λ_min Q_L, −c], [−c, λ_min Q_E]], c = √5/(4m₁).
V is non-increasing (and x → 0) when Q_L > 0 and λ_min(Q_L)·λ_min(Q_E) > c²; the printed
Gerschgorin conditions (7.116), (7.121), (7.122) do not imply this (they omit the Q_L row).

RLFJ (7.143)–(7.151): the actuator error is second order (η̈_F + K_Fv η̇_F + K_Fp η_F = 0), so
the printed V, which has η_F but not η̇_F, cannot be a Lyapunov function of the closed loop
(T10). Corrected: ξ = [η_F; η̇_F], ξ̇ = A_F ξ with A_F = [[0, I], [−K_Fp, −K_Fv]], and
V = xᵀP_L x + w ξᵀP_F ξ with P_F = ½[[K_Fp + ½K_Fv, ½I], [½I, I]] (the P_L pattern, weight
w > 0), Q_F = w·diag(½K_Fp, K_Fv − ½I); V̇ ≤ −[‖x‖ ‖ξ‖] Q [‖x‖ ‖ξ‖]ᵀ as above, with
|η_F| ≤ ‖ξ‖, and V is non-increasing when λ_min(Q_L)·λ_min(Q_F) > c².
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


def _diag(value, n: int | None = None) -> np.ndarray:
    a = np.atleast_1d(np.asarray(value, dtype=float))
    if a.ndim == 2:
        a = np.diag(a)
    if n is not None and a.size == 1:
        a = np.full(n, float(a[0]))
    return a


def error_system_matrices(kp: ArrayLike, kd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, P, Q) of ẋ = Ax, A = [[0, I], [−K_p, −K_d]], P = ½[[K_p + ½K_d, ½I], [½I, I]],
    Q = −(AᵀP + PA) (= diag(½K_p, K_d − ½I)); gains diagonal (scalars or vectors)."""
    kp = _diag(kp)
    kd = _diag(kd, kp.size)
    kp = _diag(kp, kd.size)
    n = kp.size
    eye, zero = np.eye(n), np.zeros((n, n))
    A = np.block([[zero, eye], [-np.diag(kp), -np.diag(kd)]])
    P = 0.5 * np.block([[np.diag(kp + 0.5 * kd), 0.5 * eye], [0.5 * eye, eye]])
    Q = -(A.T @ P + P @ A)
    return A, P, Q


def link_lyapunov_matrices(
    klp: ArrayLike, klv: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A_L, P_L, Q_L) of the link error system (7.109), A_L corrected, P_L of (7.115)."""
    return error_system_matrices(klp, klv)


def coupling_bound(m1: float) -> float:
    """c = √5/(4m₁) ≥ ‖P_L B‖, B = [0; M̄⁻¹], λ_min(M̄) ≥ m₁ (corrects the printed 1/(2√m₁))."""
    if not m1 > 0:
        raise ValueError(f"m1 must be > 0, got {m1!r}")
    return float(np.sqrt(5.0) / (4.0 * m1))


def _quadratic(P: np.ndarray, x: np.ndarray) -> np.ndarray:
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return np.einsum("ki,ij,kj->k", x, P, x)


def rled_lyapunov(
    e: ArrayLike, ed: ArrayLike, eta_torque, klp: ArrayLike, klv: ArrayLike, p_e
) -> np.ndarray:
    """V = xᵀP_L x + η_EᵀP_E η_E (7.115) at every row of e, ė, η_E (arrays (N, n)).

    ``p_e``: the diagonal of P_E (the book's ½J: half the actuator inertias at the joints).
    """
    e = np.atleast_2d(np.asarray(e, dtype=float))
    _, P, _ = link_lyapunov_matrices(klp, klv)
    x = np.hstack([e, np.atleast_2d(ed)])
    eta = np.atleast_2d(np.asarray(eta_torque, dtype=float))
    return _quadratic(P, x) + np.einsum("ki,i,ki->k", eta, _diag(p_e, e.shape[1]), eta)


def rlfj_lyapunov(
    e: ArrayLike,
    ed: ArrayLike,
    eta,
    eta_rate,
    klp: ArrayLike,
    klv: ArrayLike,
    kfp: ArrayLike,
    kfv: ArrayLike,
    weight: float = 1.0,
) -> np.ndarray:
    """V = xᵀP_L x + w ξᵀP_F ξ, ξ = [η_F; η̇_F] (the corrected (7.143)), at every row."""
    e = np.atleast_2d(np.asarray(e, dtype=float))
    _, PL, _ = link_lyapunov_matrices(klp, klv)
    _, PF, _ = error_system_matrices(kfp, kfv)
    x = np.hstack([e, np.atleast_2d(ed)])
    xi = np.hstack([np.atleast_2d(eta), np.atleast_2d(eta_rate)])
    return _quadratic(PL, x) + weight * _quadratic(PF, xi)


@dataclass(frozen=True)
class GainCondition:
    """The corrected sufficient condition for V̇ ≤ −[‖x‖ ‖η‖] Q [‖x‖ ‖η‖]ᵀ, Q > 0.

    ``link`` = λ_min(Q_L), ``actuator`` = λ_min(Q_E) or λ_min(Q_F), ``coupling`` = √5/(4m₁);
    ``holds`` iff P_L, P_E/P_F > 0, link > 0, actuator > 0 and link·actuator > coupling².
    ``printed`` says whether the book's printed conditions hold (RLED (7.116), (7.122);
    RLFJ (7.144), (7.151)), for comparison.
    """

    link: float
    actuator: float
    coupling: float
    positive_definite: bool
    printed: bool

    @property
    def holds(self) -> bool:
        return bool(
            self.positive_definite
            and self.link > 0
            and self.actuator > 0
            and self.link * self.actuator > self.coupling**2
        )


def _min_eig(a: np.ndarray) -> float:
    return float(np.linalg.eigvalsh(0.5 * (a + a.T)).min())


def rled_gain_condition(klp: ArrayLike, klv: ArrayLike, kep, p_e, m1: float) -> GainCondition:
    """The condition of the RLED proof for diagonal gains, P_E = diag(p_e), λ_min(M̄) ≥ m₁."""
    kep = _diag(kep)
    n = max(kep.size, _diag(klp).size, _diag(klv).size, _diag(p_e).size)
    kep, p_e = _diag(kep, n), _diag(p_e, n)
    _, P, Q = link_lyapunov_matrices(_diag(klp, n), _diag(klv, n))
    qe = 2.0 * p_e * kep
    printed = bool(_diag(klv, n).min() > 1.0 and kep.min() > 1.0 / m1)
    return GainCondition(
        _min_eig(Q), float(qe.min()), coupling_bound(m1),
        bool(_min_eig(P) > 0 and p_e.min() > 0), printed,
    )  # fmt: skip


def rlfj_gain_condition(
    klp: ArrayLike, klv: ArrayLike, kfp: ArrayLike, kfv: ArrayLike, m1: float, weight: float = 1.0
) -> GainCondition:
    """The condition of the corrected RLFJ proof for diagonal gains, λ_min(M̄) ≥ m₁."""
    n = max(_diag(g).size for g in (klp, klv, kfp, kfv))
    _, PL, QL = link_lyapunov_matrices(_diag(klp, n), _diag(klv, n))
    _, PF, QF = error_system_matrices(_diag(kfp, n), _diag(kfv, n))
    kfp_min = _diag(kfp, n).min()
    printed = bool(_diag(klv, n).min() > 1.0 + 1.0 / kfp_min and kfp_min > 1.0 / m1)
    return GainCondition(
        _min_eig(QL), weight * _min_eig(QF), coupling_bound(m1),
        bool(_min_eig(PL) > 0 and _min_eig(PF) > 0 and weight > 0), printed,
    )  # fmt: skip


__all__ = [
    "GainCondition",
    "coupling_bound",
    "error_system_matrices",
    "link_lyapunov_matrices",
    "rled_gain_condition",
    "rled_lyapunov",
    "rlfj_gain_condition",
    "rlfj_lyapunov",
]
