"""What a batch keeps of each run: a flat {name: float} from :mod:`armcontrol.sim.metrics`."""

from __future__ import annotations

import math

import numpy as np

from .. import metrics as _m
from ..result import Result

#: Per-joint metrics of armcontrol.sim.metrics kept for each joint i as ``name_i`` (i from 1),
#: with the aggregate over joints under ``name``.
PER_JOINT = (
    "rms_error",
    "max_error",
    "final_error",
    "steady_state_error",
    "settling_time",
    "peak_torque",
    "control_total_variation",
)


def run_metrics(result: Result) -> dict[str, float]:
    """The metrics of one run, flat: ``max_error``, ``max_error_1``, …, ``samples``, ``end_time``.

    Per joint (from :func:`armcontrol.sim.metrics.summary`, with its default steady-state
    window and settling tolerance): RMS, maximum and steady-state |e|, settling time, peak
    |τ|, torque total variation; and the final error |e_i(t_N)| (e = q_d − q, (4.29)). The
    aggregate over joints is the largest joint value, except ``rms_error`` =
    sqrt(Σ_i e_rms,i² / n), the RMS over all joints and samples, and
    ``control_total_variation``, the sum over joints. A run without samples (stopped before
    the first) gives NaN for every metric.
    """
    if len(result) == 0:
        return {"samples": 0.0, "end_time": math.nan}
    s = _m.summary(result)
    per_joint = {name: getattr(s, name) for name in PER_JOINT if name != "final_error"}
    per_joint["final_error"] = np.abs(result.error[-1])
    out: dict[str, float] = {}
    for name in PER_JOINT:
        values = np.asarray(per_joint[name], dtype=float)
        if name == "rms_error":
            out[name] = float(np.sqrt(np.mean(values**2)))
        elif name == "control_total_variation":
            out[name] = float(np.sum(values))
        else:
            out[name] = float(np.max(values))
        for i, v in enumerate(values, 1):
            out[f"{name}_{i}"] = float(v)
    out["samples"] = float(len(result))
    out["end_time"] = float(result.t[-1])
    return out
