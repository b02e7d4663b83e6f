"""Outer-loop gain design (book §4.4.2 (4.47)–(4.49), §4.6 (4.116)–(4.132)).

* Natural frequency and damping: comparing s² + k_v s + k_p with s² + 2ζω_n s + ω_n² (4.47)
  gives K_p = ω_n², K_v = 2ζω_n (4.48); ζ = 1 is critical damping (4.49).
* LQ outer loop: for the error system ẋ = A x + B u, x = [e; ė], A = [[0, I], [0, 0]], B = [0; I]
  (4.125)–(4.129), u = −K x = −[K_p K_v] x minimises ½∫(xᵀQx + uᵀRu) dt with K = R⁻¹BᵀP (4.121)
  and P the stabilising solution of 0 = AᵀP + PA − PBR⁻¹BᵀP + Q (4.122),
  here solved by :func:`scipy.linalg.solve_continuous_are`. For Q = diag(Q_p, Q_v) with diagonal
  Q_p, Q_v, R the solution decouples per joint:

      K_p = √(Q_p / R),   K_v = √(2 K_p + Q_v / R)

  The text's (4.132) prints K_v = √(2 K_p), true only for Q_v = 0 (ζ = 1/√2); the general form
  is the correction (notes-ch4 §5 #25), checked against the Riccati solution in the tests.

LTI work is python-control's: the sampled error system (``sample_system``), the error transfer
functions (``TransferFunction``) and their H∞ norms (``control.norm``, slycot's AB13DD when
slycot is installed — a dependency — else python-control's Hamiltonian bisection). The Riccati
equation stays :func:`scipy.linalg.solve_continuous_are`, which is what python-control's own
``care`` calls without slycot (with slycot it would switch to SB02MD and change the gains'
last digits), and which avoids importing python-control (about a second) for a gain design.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import solve_continuous_are


def natural_frequency_gains(
    omega_n: ArrayLike, zeta: ArrayLike = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """(K_p, K_v) = (ω_n², 2ζω_n) per joint (4.48); ζ = 1 (default) is (4.49).

    ``omega_n`` and ``zeta``: scalars or one number per joint, ω_n > 0, ζ > 0.
    """
    w = np.atleast_1d(np.asarray(omega_n, dtype=float))
    z = np.broadcast_to(np.asarray(zeta, dtype=float), w.shape)
    if not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError(f"omega_n must be finite and > 0, got {w.tolist()}")
    if not np.all(np.isfinite(z)) or np.any(z <= 0):
        raise ValueError(f"zeta must be finite and > 0, got {np.asarray(zeta).tolist()}")
    return w**2, 2.0 * z * w


@dataclass(frozen=True, eq=False)
class LQOuterLoop:
    """The LQ design of §4.6: gains ``kp``, ``kv`` (n × n), ``riccati`` P (2n × 2n), and the
    closed-loop error matrix A − BK (``closed_loop``)."""

    kp: np.ndarray
    kv: np.ndarray
    riccati: np.ndarray
    closed_loop: np.ndarray

    @property
    def gain(self) -> np.ndarray:
        """K = [K_p K_v] = R⁻¹BᵀP (4.121)."""
        return np.hstack([self.kp, self.kv])


def _weight(value, n: int, name: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.ndim == 1:
        a = np.diag(a) if a.shape == (n,) else a
    if a.shape != (n, n) or not np.all(np.isfinite(a)):
        raise ValueError(
            f"weight {name} must be a finite scalar, {n} numbers or an {n}×{n} matrix, "
            f"got {np.asarray(value).tolist()}"
        )
    if not np.allclose(a, a.T, rtol=1e-12, atol=1e-12):
        raise ValueError(f"weight {name} must be symmetric, got {a.tolist()}")
    return 0.5 * (a + a.T)


def error_system(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the Brunovsky error system ë = u (4.34), x = [e; ė]."""
    eye, zero = np.eye(n), np.zeros((n, n))
    return np.block([[zero, eye], [zero, zero]]), np.vstack([zero, eye])


def lq_outer_loop(
    q_p: ArrayLike, q_v: ArrayLike, r: ArrayLike, n: int | None = None
) -> LQOuterLoop:
    """Solve the ARE (4.122) for Q = diag(Q_p, Q_v) (4.131) and R; K = R⁻¹BᵀP (4.121).

    Weights: scalars, per-joint vectors or matrices; Q_p > 0 (so (√Q, A) is observable,
    Theorem 4.3), Q_v ≥ 0, R > 0. ``n`` is needed only when all three are scalars (default 1).
    """
    if n is None:
        sizes = [np.atleast_1d(np.asarray(w)).shape[0] for w in (q_p, q_v, r)]
        n = max(sizes)
    Qp, Qv, R = _weight(q_p, n, "q_p"), _weight(q_v, n, "q_v"), _weight(r, n, "r")
    for name, w, strict in (("q_p", Qp, True), ("q_v", Qv, False), ("r", R, True)):
        lo = float(np.min(np.linalg.eigvalsh(w)))
        if lo < 0 or (strict and lo <= 0):
            rel = "positive definite" if strict else "positive semidefinite"
            raise ValueError(f"weight {name} must be {rel}, got {w.tolist()}")
    A, B = error_system(n)
    Q = np.block([[Qp, np.zeros((n, n))], [np.zeros((n, n)), Qv]])
    P = solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ P)
    for a in (P, K):
        a.setflags(write=False)
    return LQOuterLoop(kp=K[:, :n], kv=K[:, n:], riccati=P, closed_loop=A - B @ K)


def lq_diagonal_gains(
    q_p: ArrayLike, q_v: ArrayLike, r: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Closed form per joint for diagonal weights: K_p = √(q_p/r), K_v = √(2K_p + q_v/r).

    Corrected (4.132) (the text drops q_v/r). Returns per-joint vectors.
    """
    qp, qv, rr = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(x, dtype=float)) for x in (q_p, q_v, r))
    )
    if np.any(qp <= 0) or np.any(qv < 0) or np.any(rr <= 0):
        raise ValueError(
            f"need q_p > 0, q_v ≥ 0, r > 0; got q_p={qp.tolist()}, q_v={qv.tolist()}, "
            f"r={rr.tolist()}"
        )
    kp = np.sqrt(qp / rr)
    return kp, np.sqrt(2.0 * kp + qv / rr)


# --- Sampling-period bound (notes-ch4 §1.4 [derived]; absent from the translation) -------------


def _per_joint_gains(kp, kv) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint (k_p, k_v) from scalars or vectors (the diagonal gains of (4.45)), all > 0."""
    kp_, kv_ = np.broadcast_arrays(*(np.atleast_1d(np.asarray(x, dtype=float)) for x in (kp, kv)))
    if kp_.ndim != 1:
        raise ValueError(
            f"kp, kv must be scalars or one number per joint, got shapes "
            f"{np.shape(kp)}, {np.shape(kv)}"
        )
    for name, k in (("kp", kp_), ("kv", kv_)):
        if not np.all(np.isfinite(k)) or np.any(k <= 0):
            raise ValueError(f"gain {name} must be finite and > 0, got {k.tolist()}")
    return kp_.astype(float), kv_.astype(float)


def discrete_error_system(kp: ArrayLike, kv: ArrayLike, period: float) -> np.ndarray:
    """Φ_cl = Φ − Γ[K_p K_v]: the sampled PD computed-torque error system x_{k+1} = Φ_cl x_k.

    The exact inner loop leaves ë = u (4.37); the outer loop u_k = −K_p e_k − K_v ė_k is held
    by a zero-order hold, so each joint is the ZOH-discretised double integrator
    Φ = [[1, T], [0, 1]], Γ = [T²/2; T] (computed here by python-control's ``sample_system``)
    under state feedback. ``kp``, ``kv``: scalars or per-joint vectors; returns the (2n × 2n)
    matrix in the order x = [e; ė] (as :func:`error_system`).
    """
    import control

    kp_, kv_ = _per_joint_gains(kp, kv)
    if not (np.isfinite(period) and period > 0):
        raise ValueError(f"sampling period must be > 0 s, got {period!r}")
    n = kp_.shape[0]
    A, B = error_system(n)
    sampled = control.sample_system(
        control.ss(A, B, np.eye(2 * n), np.zeros((2 * n, n))), float(period), method="zoh"
    )
    return sampled.A - sampled.B @ np.hstack([np.diag(kp_), np.diag(kv_)])


def sampling_period_bound(kp: ArrayLike, kv: ArrayLike) -> float:
    """The largest sampling period T* with the digital PD computed-torque loop stable for all
    0 < T < T* (notes-ch4 §1.4/§1.5 [derived]; the translation has no such bound, §0.1).

    Each joint's sampled error system (:func:`discrete_error_system`) has the characteristic
    polynomial z² + a₁z + a₀, a₁ = k_pT²/2 + k_vT − 2, a₀ = 1 − k_vT + k_pT²/2. The Jury
    conditions for a quadratic are

        1 + a₁ + a₀ = k_pT² > 0              (always)
        1 − a₁ + a₀ = 4 − 2k_vT > 0          ⇔ T < 2/k_v           (a real pole through z = −1)
        a₀ < 1                               ⇔ T < 2k_v/k_p        (a complex pair through |z| = 1)
        a₀ > −1                              ⇔ k_pT²/2 − k_vT + 2 > 0

    The last holds for all T < 2/k_v (its smaller root, (k_v − √(k_v² − 4k_p))/k_p when real, is
    ≥ 2/k_v), so T* = min_i min(2/k_vi, 2k_vi/k_pi). With k_p = ω_n², k_v = 2ζω_n:
    T* = 1/(ζω_n) for ζ ≥ ½ (critical damping: ω_n T < 1) and 4ζ/ω_n for ζ < ½. Ex. 4.5-1
    (k_p = 100, k_v = 20, T = 0.1 s) sits exactly on the bound: poles z = 0.5 and z = −1, the
    sustained period-2T oscillation the book reports as a limit cycle.
    """
    kp_, kv_ = _per_joint_gains(kp, kv)
    return float(np.min(np.minimum(2.0 / kv_, 2.0 * kv_ / kp_)))


# --- Error-system transfer functions and H∞ norms (§4.4.2, (4.51)–(4.60)) ----------------------


def error_transfer_functions(kp: ArrayLike, kv: ArrayLike) -> list[tuple[Any, Any]]:
    """Per joint, (H, sH) with H(s) = 1/(s² + k_v s + k_p): the transfer functions from the
    disturbance w = M⁻¹τ_d (4.33) to e and to ė of the PD computed-torque loop
    ë + K_v ė + K_p e = w (4.42), (4.51)–(4.56). Returns python-control ``TransferFunction``
    pairs; diagonal gains (4.45) make the error system n decoupled SISO loops.
    """
    import control

    kp_, kv_ = _per_joint_gains(kp, kv)
    return [
        (control.tf([1.0], [1.0, v, p]), control.tf([1.0, 0.0], [1.0, v, p]))
        for p, v in zip(kp_, kv_, strict=True)
    ]


def _as_control(system):
    """A python-control LTI system from one, a :class:`scipy.signal.lti` or (num, den)."""
    import control

    if isinstance(system, control.LTI):
        return system
    from scipy.signal import lti

    if isinstance(system, lti):
        tf = system.to_tf()
        return control.tf(np.atleast_1d(np.squeeze(tf.num)), np.atleast_1d(tf.den))
    num, den = system
    return control.tf(num, den)


def hinf_norm(system) -> float:
    """‖G‖∞ = sup_ω σ̄(G(jω)) of a stable, proper continuous system: a python-control
    ``StateSpace`` or ``TransferFunction``, a :class:`scipy.signal.lti` or (num, den).

    Computed by ``control.norm(G, "inf")`` (slycot's AB13DD: the peak of the largest singular
    value over frequency, found by the Hamiltonian-eigenvalue iteration of Bruinsma and
    Steinbuch, not by a frequency grid; relative tolerance 1e-12). Refuses unstable or
    improper systems (the norm is infinite).
    """
    import control

    g = _as_control(system)
    if isinstance(g, control.TransferFunction):
        pairs = zip(g.num_array.ravel(), g.den_array.ravel(), strict=True)
        if any(len(np.trim_zeros(n, "f")) > len(np.trim_zeros(d, "f")) for n, d in pairs):
            raise ValueError("hinf_norm needs a proper system (numerator degree ≤ denominator's)")
    if not g.isctime():
        raise ValueError(f"hinf_norm needs a continuous-time system, got dt={g.dt!r}")
    poles = g.poles()
    if np.any(poles.real >= 0):
        raise ValueError(f"hinf_norm needs a stable system, got poles {poles.tolist()}")
    return float(control.norm(g, "inf", tol=1e-12, print_warning=False))


def error_system_hinf_norms(kp: ArrayLike, kv: ArrayLike) -> tuple[float, float]:
    """(‖H‖∞, ‖sH‖∞), the worst joint's, for the bounds ‖e‖ ≤ ‖H‖∞ d, ‖ė‖ ≤ ‖sH‖∞ d (4.55)–(4.56).

    Closed forms (k_p = ω_n², k_v = 2ζω_n), which the tests check this numerical value against:
    ‖H‖∞ = 1/(2ζ√(1−ζ²) ω_n²) for ζ < 1/√2 and 1/ω_n² otherwise; ‖sH‖∞ = 1/(2ζω_n), reached at
    ω = ω_n. The text's (4.58) ‖H‖ = 1/(2ζω_n²) is only |H(jω_n)| (notes-ch4 §5 #9); (4.59) is
    right; (4.60)'s ė bound d/ω_n is conservative by 2 at ζ = 1 (§5 #10).
    """
    pairs = error_transfer_functions(kp, kv)
    return (
        max(hinf_norm(h) for h, _ in pairs),
        max(hinf_norm(sh) for _, sh in pairs),
    )
