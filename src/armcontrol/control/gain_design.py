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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_continuous_are


def natural_frequency_gains(omega_n, zeta=1.0) -> tuple[np.ndarray, np.ndarray]:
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


def lq_outer_loop(q_p, q_v, r, n: int | None = None) -> LQOuterLoop:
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


def lq_diagonal_gains(q_p, q_v, r) -> tuple[np.ndarray, np.ndarray]:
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
