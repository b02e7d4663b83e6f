"""Parts shared by the neural-network controllers of book chapter 8.

* The NN input (8.26), augmented with a leading 1 for the thresholds (§8.2.1)::

      x̄ = [1, eᵀ, ėᵀ, q_dᵀ, q̇_dᵀ, q̈_dᵀ]ᵀ  (5n + 1 entries),  e = q_d − q (8.22)

  and the filtered tracking error r = ė + Λe (8.23).
* Activation functions σ(z) chosen by name, with their derivatives σ'(z) (the diagonal of the
  Jacobian σ̂' of (8.11)): ``"sigmoid"`` 1/(1 + e^{−z}) (8.2), σ' = σ(1 − σ); ``"tanh"`` (8.3),
  σ' = 1 − σ²; ``"gaussian"`` e^{−z²/2} (the scalar RBF (8.18) with x̄ = 0, p = 1), σ' = −zσ.
* Tuning gains F, G given as a scalar, a vector (diagonal) or a symmetric positive-definite
  matrix, stored flat as (full?, diagonal, matrix): a diagonal gain costs O(size) a sample,
  a full one O(size²).
"""

from __future__ import annotations

import math

import numpy as np

from ...jit import kernel
from ..base import SYMMETRIC_GAIN, GainError, check_entries, check_number, is_positive_gain
from ..law import pack, take_matrix, take_vector

#: Activation functions by name (their code in the flat parameters is the index).
ACTIVATIONS = ("sigmoid", "tanh", "gaussian")
#: The blocks of the NN input x (8.26), in order, each of n entries.
INPUT_SIGNALS = ("e", "ed", "q_d", "qd_d", "qdd_d")


def activation_code(name: str, field: str = "activation", allowed=ACTIVATIONS) -> int:
    """The index of ``name`` in ``allowed``, or a ValueError naming ``field`` and the choices."""
    if not isinstance(name, str) or name not in allowed:
        raise ValueError(f"{field} must be one of {tuple(allowed)}, got {name!r}")
    return allowed.index(name)


def input_size(n: int) -> int:
    """5n + 1: the length of the augmented NN input x̄ (8.26)."""
    return 5 * n + 1


def input_index(n: int, signal: str, joint: int) -> int:
    """The index in x = [e, ė, q_d, q̇_d, q̈_d] (not augmented) of ``signal`` of ``joint``
    (0-based); ``signal`` one of :data:`INPUT_SIGNALS`."""
    block = activation_code(signal, "signal", INPUT_SIGNALS)
    if not 0 <= int(joint) < n:
        raise ValueError(f"joint must be in 0 … {n - 1}, got {joint!r}")
    return block * n + int(joint)


def input_names(n: int) -> list[str]:
    """Labels of x̄: "1", then e1 … q̈_dn."""
    return ["1"] + [f"{s}{j + 1}" for s in INPUT_SIGNALS for j in range(n)]


@kernel(inline="always")
def nn_input(lam, measured, reference, x, r):
    """x ← x̄ = [1, e, ė, q_d, q̇_d, q̈_d] (8.26) and r ← ė + Λe (8.23), e = q_d − q."""
    n = r.shape[0]
    x[0] = 1.0
    for i in range(n):
        x[1 + i] = reference[0, i] - measured.q[i]
        x[1 + n + i] = reference[1, i] - measured.qd[i]
        x[1 + 2 * n + i] = reference[0, i]
        x[1 + 3 * n + i] = reference[1, i]
        x[1 + 4 * n + i] = reference[2, i]
    for i in range(n):
        s = x[1 + n + i]
        for j in range(n):
            s += lam[i, j] * x[1 + j]
        r[i] = s


@kernel(inline="always")
def activate(code, z, s, ds):
    """s ← σ(z), ds ← σ'(z) componentwise; ``code`` indexes :data:`ACTIVATIONS`."""
    for j in range(z.shape[0]):
        v = z[j]
        if code == 0:
            if v >= 0.0:
                y = 1.0 / (1.0 + math.exp(-v))
            else:
                ev = math.exp(v)
                y = ev / (1.0 + ev)
            s[j] = y
            ds[j] = y * (1.0 - y)
        elif code == 1:
            y = math.tanh(v)
            s[j] = y
            ds[j] = 1.0 - y * y
        else:
            y = math.exp(-0.5 * v * v)
            s[j] = y
            ds[j] = -v * y


def activation(name: str, z) -> tuple[np.ndarray, np.ndarray]:
    """(σ(z), σ'(z)) of the activation ``name`` (the same kernel the laws run)."""
    code = activation_code(name)
    z = np.ascontiguousarray(np.atleast_1d(np.asarray(z, dtype=float)))
    s, ds = np.empty_like(z), np.empty_like(z)
    activate(code, z, s, ds)
    return s, ds


# --- tuning gains ---------------------------------------------------------------------------
def tuning_gain(value, size: int, name: str) -> np.ndarray:
    """A gain F (size × size) from a scalar, a vector (diagonal) or a matrix, refused unless
    symmetric positive definite; returned as a read-only matrix."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(size, check_number(value, name, gt=0))
    elif a.ndim == 1:
        a = np.diag(check_entries(value, size, name, gt=0))
    if a.ndim == 1:
        if a.shape != (size,):
            raise ValueError(
                f"gain {name} must be a scalar, {size} numbers or a {size}×{size} matrix; got "
                f"{a.shape[0]} numbers"
            )
        a = np.diag(a)
    if a.shape != (size, size):
        raise ValueError(
            f"gain {name} must be a scalar, {size} numbers or a {size}×{size} matrix; got "
            f"shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise GainError(name, value, "entries must be finite numbers")
    if not np.allclose(a, a.T) or not is_positive_gain(a):
        raise GainError(name, value, SYMMETRIC_GAIN)
    a = a.copy()
    a.setflags(write=False)
    return a


def gain_params(matrix: np.ndarray) -> np.ndarray:
    """(full?, diagonal, matrix if full) flat, as :func:`unpack_gain` reads them."""
    m = np.asarray(matrix, dtype=float)
    full = not np.array_equal(m, np.diag(np.diag(m)))
    return pack(float(full), np.diag(m), m if full else np.zeros(0))


@kernel(inline="always")
def unpack_gain(params, o, size):
    """(full?, diagonal, matrix (size × size, or 0 × 0 when diagonal), next offset)."""
    full = params[o] != 0.0
    diag, o = take_vector(params, o + 1, size)
    rows = size if full else 0
    mat, o = take_matrix(params, o, rows, rows)
    return full, diag, mat, o


@kernel(inline="always")
def apply_gain(full, diag, mat, A, out):
    """out ← F A for a gain F of :func:`unpack_gain` and A (size × cols)."""
    rows, cols = A.shape
    if full:
        for i in range(rows):
            for j in range(cols):
                s = 0.0
                for k in range(rows):
                    s += mat[i, k] * A[k, j]
                out[i, j] = s
    else:
        for i in range(rows):
            d = diag[i]
            for j in range(cols):
                out[i, j] = d * A[i, j]


@kernel(inline="always")
def apply_gains(ffull, fdiag, fmat, hfull, hdiag, hmat, A, tmp, out):
    """out ← F A H for gains F (rows × rows) and H (cols × cols) of :func:`unpack_gain`;
    ``tmp`` is scratch of A's shape."""
    apply_gain(ffull, fdiag, fmat, A, tmp)
    rows, cols = A.shape
    if hfull:
        for i in range(rows):
            for j in range(cols):
                s = 0.0
                for k in range(cols):
                    s += tmp[i, k] * hmat[k, j]
                out[i, j] = s
    else:
        for i in range(rows):
            for j in range(cols):
                out[i, j] = tmp[i, j] * hdiag[j]


def check_scalar(value, name: str, *, positive: bool = False) -> float:
    """A finite number ≥ 0 (> 0 with ``positive``), or a
    :class:`~armcontrol.control.base.GainError` naming ``name`` in the words of a job file."""
    return check_number(value, name, gt=0) if positive else check_number(value, name, ge=0)


__all__ = [
    "ACTIVATIONS",
    "INPUT_SIGNALS",
    "activation",
    "activation_code",
    "input_index",
    "input_names",
    "input_size",
    "tuning_gain",
]
