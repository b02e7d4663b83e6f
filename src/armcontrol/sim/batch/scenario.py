"""One run of a batch, described as a value: what differs from the nominal job in this run."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class Scenario:
    """What one run of a batch changes with respect to the nominal job.

    A scenario is a frozen, picklable value; a run is a pure function of it, so a batch gives
    the same per-run results whatever the order or the machine its runs are scheduled on.

    Parameters
    ----------
    index : int
        Position of the run in its batch (set by the generators; a label, not a seed).
    label : str
        Readable name, e.g. ``"kp=100, kv=20"`` or ``"mc 17"``.
    payload_mass : float
        Mass [kg] of a point payload at the tool the controller does not know
        (:meth:`Robot.with_payload`).
    parameter_error : float
        Relative size of the plant's parameter errors, in [0, 1)
        (:meth:`Robot.perturbed`); 0 leaves the plant's parameters nominal.
    parameter_seed : int, optional
        Seed of the parameter errors.
    initial_offset : tuple of float
        q(0) − q_d(0) per joint [rad or m]; empty: start on the reference.
    sensor_seed : int, optional
        Seed of the measurement noise (replaces the job's ``Sensors.seed``).
    gains : mapping name → number or nested sequence
        Controller gains overriding the job's (e.g. ``{"kp": 100.0, "kv": 20.0}``). Stored as
        sorted ``(name, value)`` pairs with numbers as floats and arrays as nested tuples.
    settings : mapping name → value
        Keyword arguments of :func:`~armcontrol.sim.simulate` overriding the job's (e.g.
        ``{"period": 2e-3}``), stored as sorted pairs.
    """

    index: int = 0
    label: str = ""
    payload_mass: float = 0.0
    parameter_error: float = 0.0
    parameter_seed: int | None = None
    initial_offset: tuple[float, ...] = ()
    sensor_seed: int | None = None
    gains: tuple[tuple[str, object], ...] = ()
    settings: tuple[tuple[str, object], ...] = ()

    def __post_init__(self):
        if int(self.index) != self.index or self.index < 0:
            raise ValueError(f"scenario.index must be an integer >= 0, got {self.index!r}")
        object.__setattr__(self, "index", int(self.index))
        if not isinstance(self.label, str):
            raise ValueError(f"scenario.label must be a string, got {self.label!r}")
        mass = float(self.payload_mass)
        if not (math.isfinite(mass) and mass >= 0):
            raise ValueError(f"scenario.payload_mass must be finite and >= 0, got {mass!r}")
        object.__setattr__(self, "payload_mass", mass)
        rel = float(self.parameter_error)
        if not 0.0 <= rel < 1.0:
            raise ValueError(f"scenario.parameter_error must lie in [0, 1), got {rel!r}")
        object.__setattr__(self, "parameter_error", rel)
        for name in ("parameter_seed", "sensor_seed"):
            v = getattr(self, name)
            if v is not None:
                if isinstance(v, bool) or int(v) != v or v < 0:
                    raise ValueError(f"scenario.{name} must be an integer >= 0, got {v!r}")
                object.__setattr__(self, name, int(v))
        offset = np.asarray(self.initial_offset, dtype=float)
        if offset.ndim != 1 or not np.all(np.isfinite(offset)):
            raise ValueError(
                "scenario.initial_offset must be a sequence of finite numbers, "
                f"got {self.initial_offset!r}"
            )
        object.__setattr__(self, "initial_offset", tuple(float(v) for v in offset))
        object.__setattr__(self, "gains", _pairs("gains", self.gains, _gain_value))
        object.__setattr__(self, "settings", _pairs("settings", self.settings, lambda k, v: v))

    @property
    def gain_values(self) -> dict[str, object]:
        """The gains as a dict (values as stored: floats or nested tuples)."""
        return dict(self.gains)

    @property
    def setting_values(self) -> dict[str, object]:
        return dict(self.settings)

    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def with_gains(self, **gains) -> Scenario:
        """A copy whose gains are these merged over the current ones."""
        return replace(self, gains=tuple({**self.gain_values, **gains}.items()))

    def describe(self) -> str:
        """One line naming every field that differs from the nominal job."""
        parts = []
        if self.payload_mass:
            parts.append(f"payload {self.payload_mass:.4g} kg")
        if self.parameter_error:
            parts.append(f"parameter error ±{self.parameter_error:g} (seed {self.parameter_seed})")
        if any(self.initial_offset):
            parts.append("q0 offset [" + ", ".join(f"{v:.3g}" for v in self.initial_offset) + "]")
        if self.sensor_seed is not None:
            parts.append(f"sensor seed {self.sensor_seed}")
        parts.extend(f"{k}={_format_value(v)}" for k, v in self.gains)
        parts.extend(f"{k}={_format_value(v)}" for k, v in self.settings)
        return "; ".join(parts) if parts else "nominal"


def _pairs(field: str, value, convert) -> tuple[tuple[str, object], ...]:
    """A mapping or a sequence of pairs → sorted (name, value) pairs; names are identifiers."""
    items = value.items() if isinstance(value, Mapping) else value
    try:
        pairs = [(k, v) for k, v in items]
    except (TypeError, ValueError):
        raise ValueError(
            f"scenario.{field} must be a mapping of names to values, got {value!r}"
        ) from None
    out = {}
    for k, v in pairs:
        if not (isinstance(k, str) and k.isidentifier()):
            raise ValueError(f"scenario.{field}: names must be identifiers, got {k!r}")
        if k in out:
            raise ValueError(f"scenario.{field}: {k!r} is given twice")
        out[k] = convert(k, v)
    return tuple(sorted(out.items()))


def _gain_value(name: str, value) -> object:
    """A gain as a float (scalar) or nested tuples of floats (vector, matrix)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"scenario.gains[{name!r}] must be numeric, got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"scenario.gains[{name!r}] must be finite, got {value!r}")
    return float(a) if a.ndim == 0 else _nested(a)


def _nested(a: np.ndarray):
    return tuple(_nested(r) for r in a) if a.ndim > 1 else tuple(float(v) for v in a)


def _format_value(v) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, tuple):
        return "[" + ", ".join(_format_value(x) for x in v) + "]"
    return repr(v)
