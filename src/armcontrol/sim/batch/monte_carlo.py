"""Monte Carlo scenarios: payloads, parameter errors, initial conditions and noise seeds.

One master seed gives every run its own independent random streams through numpy's
``SeedSequence`` (``SeedSequence(seed).spawn(n)``, then four sub-streams per run: payload,
parameter errors, initial offset, sensor noise). Run i's draws depend only on (seed, i): not on
n, not on which options are switched on, not on the order or the process the runs are
scheduled in.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .scenario import Scenario

#: The per-run sub-streams, in spawn order.
STREAMS = ("payload", "parameters", "initial_offset", "sensors")


def run_seed_sequences(seed: int, n: int) -> list[np.random.SeedSequence]:
    """The n per-run children of ``SeedSequence(seed)`` (child i is the same for every n ≥ i+1)."""
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if int(n) != n or n < 0:
        raise ValueError(f"n must be an integer >= 0, got {n!r}")
    return np.random.SeedSequence(int(seed)).spawn(int(n))


def integer_seed(sequence: np.random.SeedSequence) -> int:
    """A 63-bit integer seed drawn from ``sequence`` (for APIs that take an int seed)."""
    return int(sequence.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def monte_carlo(
    n: int,
    seed: int,
    *,
    base: Scenario | None = None,
    payload_mass: float | tuple[float, float] = 0.0,
    parameter_error: float = 0.0,
    initial_offset: float | Sequence[float] = 0.0,
    joints: int | None = None,
    sensor_noise: bool = False,
) -> list[Scenario]:
    """n scenarios drawn from one master seed.

    Parameters
    ----------
    n : int
        Number of runs.
    seed : int
        Master seed; run i's draws are a function of (seed, i) only.
    base : Scenario, optional
        Fields every run shares (gains, settings, …); the drawn fields replace its own.
    payload_mass : float or (low, high)
        A fixed payload [kg], or the bounds of a uniform draw per run.
    parameter_error : float
        Relative size of the plant's parameter errors (:meth:`Robot.perturbed`); each run gets
        its own integer ``parameter_seed``. 0 keeps the parameters nominal.
    initial_offset : float or sequence of float
        Half-widths a_i of a uniform draw q_i(0) − q_d,i(0) ∈ [−a_i, a_i]; a scalar needs
        ``joints``. 0 starts every run on the reference.
    joints : int, optional
        Number of joints, for a scalar ``initial_offset``.
    sensor_noise : bool
        Give each run its own ``sensor_seed`` (the job's Sensors must have noise for it to
        matter).
    """
    base = Scenario() if base is None else base
    low, high = _bounds(payload_mass)
    half_widths = _half_widths(initial_offset, joints)
    out = []
    for i, child in enumerate(run_seed_sequences(seed, n)):
        streams = dict(zip(STREAMS, child.spawn(len(STREAMS)), strict=True))
        changes: dict = {"index": i, "label": f"mc {i}"}
        if high > low:
            changes["payload_mass"] = float(
                np.random.default_rng(streams["payload"]).uniform(low, high)
            )
        elif low:
            changes["payload_mass"] = low
        if parameter_error:
            changes["parameter_error"] = parameter_error
            changes["parameter_seed"] = integer_seed(streams["parameters"])
        if half_widths is not None:
            rng = np.random.default_rng(streams["initial_offset"])
            changes["initial_offset"] = tuple(rng.uniform(-half_widths, half_widths))
        if sensor_noise:
            changes["sensor_seed"] = integer_seed(streams["sensors"])
        out.append(base.replace(**changes))
    return out


def _bounds(payload_mass) -> tuple[float, float]:
    if np.ndim(payload_mass) == 0:
        low = high = float(payload_mass)
    else:
        if len(payload_mass) != 2:
            raise ValueError(f"payload_mass must be a number or (low, high), got {payload_mass!r}")
        low, high = (float(v) for v in payload_mass)
    if not (math.isfinite(low) and math.isfinite(high) and 0 <= low <= high):
        raise ValueError(f"payload_mass must satisfy 0 <= low <= high, got {payload_mass!r}")
    return low, high


def _half_widths(initial_offset, joints) -> np.ndarray | None:
    a = np.asarray(initial_offset, dtype=float)
    if a.ndim == 0:
        if a == 0:
            return None
        if joints is None or int(joints) != joints or joints < 1:
            raise ValueError(
                f"a scalar initial_offset ({float(a)!r}) needs joints = the number of joints, "
                f"got joints={joints!r}"
            )
        a = np.full(int(joints), float(a))
    if a.ndim != 1 or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(
            f"initial_offset must be half-widths >= 0 (a number or one per joint), "
            f"got {initial_offset!r}"
        )
    return a if np.any(a) else None
