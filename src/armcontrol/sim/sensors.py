"""Joint sensors of a digital controller: encoders, noise, velocity estimation (book ch. 1, §4.5).

Per sample k the controller sees p_k = quantize(q(kT)) + noise and a velocity that is either
the plant's (plus noise) or the filtered backward difference of ch. 1 (§1.4.2),

    v_k = (p_k − p_{k−1})/T + α (v_{k−1} − v_k)
    ⇔   v_k = [(p_k − p_{k−1})/T + α v_{k−1}] / (1 + α),

a first-order low-pass of unit DC gain with pole α/(1+α); v_0 = 0 (ex. 4.5-1's rule: the
estimate is zeroed on the first iteration). With ``error_filter`` the same filter acts on the
tracking error (ex. 4.5-1(b)'s second derivative filter): the law is handed D[q_d] in place of
q̇_d, so its ė = q̇_d − q̇ becomes D[q_d] − D[p] = D[e] (D is linear); the result still logs
the true reference.

One kernel, :func:`sense`, does this for every loop (the compiled loop, the Python sample loop
and :meth:`SensorState.read`); the noise is drawn in Python from the seeded stream, position
then velocity, sample by sample (:func:`draw_noise`). The filters' memory is the explicit
sensor state [p_{k−1}, v_{k−1}, q_d,k−1, D[q_d]_{k−1}] (4n).
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import types

from ..jit import kernel

#: The settings :func:`sense` reads (velocity_mode 0: measured, 1: difference).
SensorArgs = namedtuple(
    "SensorArgs",
    ("step", "position_noise", "velocity_noise", "velocity_mode", "alpha", "error_filter"),
)
SENSOR_ARGS_TYPE = types.NamedTuple(
    (types.float64, types.float64, types.float64, types.int64, types.float64, types.int64),
    SensorArgs,
)


@dataclass(frozen=True)
class Sensors:
    """Sensor settings (all optional; the default is perfect measurement of q and q̇).

    Parameters
    ----------
    counts_per_revolution : int, optional
        Encoder counts per joint revolution (revolute joints): q is rounded to multiples of
        2π/counts.
    resolution : float, optional
        Quantization step in joint units (rad or m) for every joint; overrides the above.
    position_noise, velocity_noise : float
        Standard deviations of additive Gaussian noise (seeded by ``seed``).
    velocity : {"measured", "difference"}
        Use the plant's q̇ (a tachometer) or the filtered backward difference of positions.
    filter_alpha : float
        α ≥ 0 of the velocity filter (0: plain backward difference).
    error_filter : bool
        Also filter the tracking error's derivative with the same filter (ex. 4.5-1(b));
        needs ``velocity="difference"``.
    """

    counts_per_revolution: int | None = None
    resolution: float | None = None
    position_noise: float = 0.0
    velocity_noise: float = 0.0
    velocity: str = "measured"
    filter_alpha: float = 0.0
    seed: int | None = None
    error_filter: bool = False

    def __post_init__(self):
        if self.counts_per_revolution is not None and (
            int(self.counts_per_revolution) != self.counts_per_revolution
            or self.counts_per_revolution < 1
        ):
            raise ValueError(
                "sensors.counts_per_revolution must be a positive integer, "
                f"got {self.counts_per_revolution!r}"
            )
        if self.resolution is not None and not (
            math.isfinite(self.resolution) and self.resolution > 0
        ):
            raise ValueError(f"sensors.resolution must be > 0, got {self.resolution!r}")
        for name in ("position_noise", "velocity_noise", "filter_alpha"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"sensors.{name} must be >= 0, got {v!r}")
        if self.velocity not in ("measured", "difference"):
            raise ValueError(
                f"sensors.velocity must be 'measured' or 'difference', got {self.velocity!r}"
            )
        if self.error_filter and self.velocity != "difference":
            raise ValueError(
                "sensors.error_filter filters the error like the velocity: it needs "
                f"sensors.velocity = 'difference', got {self.velocity!r}"
            )

    @property
    def step(self) -> float | None:
        if self.resolution is not None:
            return self.resolution
        if self.counts_per_revolution is not None:
            return 2.0 * math.pi / self.counts_per_revolution
        return None

    @property
    def exact(self) -> bool:
        """Whether the controller sees the plant's q, q̇ unchanged."""
        return self == Sensors(seed=self.seed)

    def args(self) -> SensorArgs:
        """What :func:`sense` reads."""
        draws_velocity = self.velocity == "measured" and bool(self.velocity_noise)
        return SensorArgs(
            float(self.step or 0.0),
            float(self.position_noise),
            float(self.velocity_noise) if draws_velocity else 0.0,
            0 if self.velocity == "measured" else 1,
            float(self.filter_alpha),
            int(self.error_filter),
        )

    def draws(self) -> tuple[bool, bool]:
        """Whether position and velocity noise are drawn."""
        return bool(self.position_noise), self.velocity == "measured" and bool(self.velocity_noise)

    def start(self, n: int) -> SensorState:
        return SensorState(self, n)


def draw_noise(rng, sensors: Sensors, rows: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(position, velocity) standard-normal draws for ``rows`` samples, from one seeded stream
    in sample order (position then velocity within a sample); (1, n) zeros where none."""
    dp, dv = sensors.draws()
    none = np.zeros((1, n))
    if not (dp or dv):
        return none, none
    d = rng.standard_normal((rows, n * (dp + dv)))
    pos = np.ascontiguousarray(d[:, :n]) if dp else none
    vel = np.ascontiguousarray(d[:, n * dp :]) if dv else none
    return pos, vel


@kernel
def sense(k, T, args, q, qd, pos_noise, vel_noise, state, p, v):
    """p, v ← what the controller sees at sample k of the plant's (q, q̇) (module docstring).

    ``pos_noise``, ``vel_noise`` are this sample's standard-normal draws (ignored when the
    deviation is 0); ``state`` the sensor state, updated.
    """
    n = q.shape[0]
    for i in range(n):
        pi = q[i]
        if args.step > 0.0:
            pi = args.step * np.rint(pi / args.step)
        if args.position_noise != 0.0:
            pi = pi + args.position_noise * pos_noise[i]
        p[i] = pi
    for i in range(n):
        if args.velocity_mode == 0:
            vi = qd[i]
            if args.velocity_noise != 0.0:
                vi = vi + args.velocity_noise * vel_noise[i]
        elif k == 0:
            vi = 0.0
        else:
            vi = ((p[i] - state[i]) / T + args.alpha * state[n + i]) / (1.0 + args.alpha)
        v[i] = vi
    for i in range(n):
        state[i] = p[i]
        state[n + i] = v[i]


@kernel
def filter_reference(k, T, args, q_ref, qd_ref, state, qd_seen):
    """qd_seen ← D[q_d]_k with the error filter on, else q̇_d (``state`` as in :func:`sense`)."""
    n = q_ref.shape[0]
    if args.error_filter == 0:
        for i in range(n):
            qd_seen[i] = qd_ref[i]
        return
    for i in range(n):
        if k == 0:
            d = 0.0
        else:
            d = ((q_ref[i] - state[2 * n + i]) / T + args.alpha * state[3 * n + i]) / (
                1.0 + args.alpha
            )
        qd_seen[i] = d
        state[2 * n + i] = q_ref[i]
        state[3 * n + i] = d


class SensorState:
    """The running state of the sensors (random stream, the filters' memory) for one run."""

    def __init__(self, sensors: Sensors, n: int):
        self.sensors = sensors
        self.args = sensors.args()
        self.rng = np.random.default_rng(sensors.seed)
        self.state = np.zeros(4 * n)
        self.k = 0
        self.n = n

    def read(
        self, q: np.ndarray, qd: np.ndarray, period: float | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(p_k, v_k) for the plant's (q, q̇) at the next sample instant."""
        s = self.sensors
        if s.velocity == "difference" and period is None:
            raise ValueError(
                "sensors.velocity = 'difference' needs a digital controller (a sample period)"
            )
        n = self.n
        pos, vel = draw_noise(self.rng, s, 1, n)
        p, v = np.empty(n), np.empty(n)
        sense(
            self.k, float(period or 0.0), self.args, np.ascontiguousarray(q, dtype=float),
            np.ascontiguousarray(qd, dtype=float), pos[0], vel[0], self.state, p, v,
        )  # fmt: skip
        self.k += 1
        return p, v
