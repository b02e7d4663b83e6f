"""Validation shared by the force laws: gains, selection matrices, stiffnesses (ValueError naming
the field)."""

from __future__ import annotations

import math

import numpy as np

from ..base import as_gain


def positive_gain(value, n: int, name: str, *, allow_zero: bool = False) -> np.ndarray:
    """An n×n gain (scalar, n numbers or a matrix) that is symmetric positive (semi)definite."""
    K = np.array(as_gain(value, n, name))
    if not np.allclose(K, K.T, atol=1e-12 * max(1.0, float(np.abs(K).max(initial=0.0)))):
        raise ValueError(f"gain {name} must be symmetric, got {K.tolist()}")
    eig = np.linalg.eigvalsh(0.5 * (K + K.T)) if n else np.zeros(0)
    ok = np.all(eig >= 0.0) if allow_zero else np.all(eig > 0.0)
    if not ok:
        kind = "positive semidefinite (no negative entry)" if allow_zero else "positive definite"
        raise ValueError(f"gain {name} must be {kind}, got {K.tolist()}")
    K.setflags(write=False)
    return K


def nonnegative(value: float, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


def positive(value: float, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def per_direction(value, n: int, name: str, *, minimum: float | None = 0.0,
                  strict: bool = False) -> np.ndarray:  # fmt: skip
    """n finite numbers (a scalar is broadcast), each ≥ ``minimum`` (> with ``strict``)."""
    a = np.array(np.broadcast_to(np.asarray(value, dtype=float), (n,)), dtype=float)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a scalar or {n} finite numbers, got {value!r}")
    if minimum is not None:
        bad = a <= minimum if strict else a < minimum
        if np.any(bad):
            rel = ">" if strict else ">="
            raise ValueError(
                f"{name} must be {rel} {minimum:g} in every direction, got {a.tolist()}"
            )
    a.setflags(write=False)
    return a


def selection_matrix(value, n: int, name: str = "selection") -> np.ndarray:
    """The n×n selection matrix S of the hybrid laws, refused unless it is a projection.

    Given as n numbers (its diagonal) or an n×n matrix. It must be an orthogonal projection
    (S = Sᵀ = S²: S selects the position-controlled directions, I − S the force-controlled ones,
    §9.3.2) and, since the task frame's axes already express any rotation of the split,
    diagonal (the book's index sets x_T, x_N).
    """
    S = np.asarray(value, dtype=float)
    if S.ndim == 1:
        if S.shape != (n,):
            raise ValueError(f"{name} must be {n} numbers or an {n}×{n} matrix, got {S.shape}")
        S = np.diag(S)
    if S.shape != (n, n) or not np.all(np.isfinite(S)):
        raise ValueError(f"{name} must be a finite {n}×{n} matrix, got {np.asarray(value)!r}")
    if not (np.allclose(S, S.T, atol=1e-9) and np.allclose(S @ S, S, atol=1e-9)):
        raise ValueError(
            f"{name} is not a projection (S must equal Sᵀ and S²; a hybrid law splits every "
            f"direction into position or force), got {S.tolist()}"
        )
    if not np.allclose(S, np.diag(np.diag(S)), atol=1e-9):
        raise ValueError(
            f"{name} must be diagonal (0/1 per task row, the book's index sets): rotate the "
            f"task frame's axes to align them with the split, got {S.tolist()}"
        )
    S = np.diag(np.round(np.diag(S)))
    S.setflags(write=False)
    return S


def block_diagonal(K: np.ndarray, S: np.ndarray, name: str) -> None:
    """Refuse a gain that couples position-controlled and force-controlled rows (KS ≠ SK)."""
    if not np.allclose(K @ S, S @ K, atol=1e-12 * max(1.0, float(np.abs(K).max(initial=0.0)))):
        raise ValueError(
            f"gain {name} couples position-controlled and force-controlled rows (it must "
            "commute with the selection matrix)"
        )
