"""Small helpers shared by the corrective controllers of §7.4."""

from __future__ import annotations

import numpy as np

from ..base import check_diagonal_gain
from ..law import Measured, reference_rows


def diagonal_gain(value, n: int, name: str, *, allow_unstable: bool = False) -> np.ndarray:
    """A diagonal positive gain given as a scalar, n numbers or a diagonal n×n matrix → (n,).

    The proofs of §7.4 take K_Lp, K_Lv, K_Ep, K_Fp, K_Fv "n×n positive definite diagonal";
    refused in the words of every controller and of a job file
    (:func:`~armcontrol.control.base.check_diagonal_gain`).
    """
    return check_diagonal_gain(value, n, name, allow_unstable=allow_unstable)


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
