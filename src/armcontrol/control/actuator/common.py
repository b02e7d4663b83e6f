"""Small helpers shared by the corrective controllers of §7.4."""

from __future__ import annotations

import numpy as np

from ..law import Measured, reference_rows


def diagonal_gain(value, n: int, name: str) -> np.ndarray:
    """A diagonal positive gain given as a scalar, n numbers or a diagonal n×n matrix → (n,).

    The proofs of §7.4 take K_Lp, K_Lv, K_Ep, K_Fp, K_Fv "n×n positive definite diagonal".
    """
    a = np.asarray(value, dtype=float)
    if a.ndim == 2:
        if a.shape != (n, n) or np.any(a - np.diag(np.diag(a))):
            raise ValueError(f"gain {name} must be diagonal ({n}×{n}), got {a.tolist()}")
        a = np.diag(a)
    a = np.broadcast_to(a, (n,)) if a.ndim == 0 else a
    if a.shape != (n,):
        raise ValueError(f"gain {name} must be a scalar or {n} numbers, got shape {a.shape}")
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"gain {name} must be finite and > 0, got {np.asarray(a).tolist()}")
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


def signals_along(kernel, params, work_size: int, result, reference, order: int, measure):
    """Evaluate a signals kernel ``kernel(measured, reference_rows, params, work)`` at every
    sample of ``result`` on the plant's true state; ``measure(x)`` → (q, q̇, current, extra).

    Returns a list (one per output of the kernel) of arrays (N+1, n).
    """
    rows = []
    work = np.zeros(work_size)
    empty = np.zeros(0)
    for k, t in enumerate(result.t):
        q, qd, current, extra = measure(result.state[k])
        meas = Measured(
            np.ascontiguousarray(q), np.ascontiguousarray(qd), np.full(q.shape[0], np.nan),
            empty, np.ascontiguousarray(current), np.ascontiguousarray(extra),
        )  # fmt: skip
        ref = reference_rows(reference(float(t), order), order)
        rows.append([np.array(s) for s in kernel(meas, ref, params, work)])
    return [np.array([r[j] for r in rows]) for j in range(len(rows[0]))]
