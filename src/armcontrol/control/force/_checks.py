"""Validation shared by the force laws: gains, selection matrices, stiffnesses (ValueError naming
the field)."""

from __future__ import annotations

import numpy as np

from ..base import (
    POSITIVE_GAIN,
    SYMMETRIC_GAIN,
    GainError,
    as_gain,
    check_entries,
    check_number,
)

#: A gain that may be zero in some directions (a damping or stiffness that is off there).
SEMIDEFINITE_GAIN = "must be positive semidefinite (no negative entry)"


def positive_gain(value, n: int, name: str, *, allow_zero: bool = False) -> np.ndarray:
    """An n×n gain (scalar, n numbers or a matrix) that is symmetric positive (semi)definite;
    refused with a :class:`~armcontrol.control.base.GainError` in the words of every controller
    (:data:`~armcontrol.control.base.POSITIVE_GAIN`, :data:`~armcontrol.control.base.
    SYMMETRIC_GAIN`)."""
    K = np.array(as_gain(value, n, name))
    if not np.allclose(K, K.T, atol=1e-12 * max(1.0, float(np.abs(K).max(initial=0.0)))):
        raise GainError(name, value, SYMMETRIC_GAIN)
    eig = np.linalg.eigvalsh(0.5 * (K + K.T)) if n else np.zeros(0)
    if allow_zero and not np.all(eig >= 0.0):
        raise GainError(name, value, SEMIDEFINITE_GAIN)
    if not allow_zero and not np.all(eig > 0.0):
        raise GainError(name, value, POSITIVE_GAIN)
    K.setflags(write=False)
    return K


def nonnegative(value: float, name: str) -> float:
    """A finite number >= 0 (:func:`~armcontrol.control.base.check_number`)."""
    return check_number(value, name, ge=0)


def positive(value: float, name: str) -> float:
    """A finite number > 0 (:func:`~armcontrol.control.base.check_number`)."""
    return check_number(value, name, gt=0)


def per_direction(value, n: int, name: str, *, minimum: float | None = 0.0,
                  strict: bool = False) -> np.ndarray:  # fmt: skip
    """n finite numbers (a scalar is broadcast), each ≥ ``minimum`` (> with ``strict``)."""
    a = np.asarray(value, dtype=float)
    if a.shape not in ((), (n,)):
        raise ValueError(f"{name} must be a scalar or {n} numbers, got {value!r}")
    bounds = {} if minimum is None else ({"gt": minimum} if strict else {"ge": minimum})
    return check_entries(value, n, name, **bounds)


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
