"""Input checks of the path generators: a refusal names the field, the value and what is allowed."""

from __future__ import annotations

import math

import numpy as np


def finite_scalar(name: str, value, *, positive: bool = False) -> float:
    """A finite float (``positive``: > 0), else ValueError naming ``name`` and ``value``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if positive and not x > 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return x


def joint_vector(name: str, value, n: int | None = None) -> np.ndarray:
    """A finite (n,) vector; a scalar is one joint (or broadcast to ``n`` joints when given)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(1 if n is None else n, float(arr))
    if arr.ndim != 1 or (n is not None and arr.shape[0] != n) or arr.shape[0] == 0:
        want = "(n,)" if n is None else f"({n},) or a scalar"
        raise ValueError(f"{name} must have shape {want}, got shape {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def positive_vector(name: str, value, n: int) -> np.ndarray:
    """A finite (n,) vector of limits, every entry > 0 (a scalar applies to every joint)."""
    arr = joint_vector(name, value, n)
    bad = np.flatnonzero(~(arr > 0))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{name}[{i}] must be > 0, got {float(arr[i])!r} (a limit is a positive number)"
        )
    return arr


def increasing_times(name: str, value) -> np.ndarray:
    """A finite (N,) vector, N ≥ 2, strictly increasing."""
    t = np.asarray(value, dtype=float)
    if t.ndim != 1 or t.shape[0] < 2:
        raise ValueError(f"{name} must be a 1-D array of at least 2 times, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{name} must be finite, got {t.tolist()}")
    steps = np.diff(t)
    bad = np.flatnonzero(~(steps > 0))
    if bad.size:
        k = int(bad[0])
        raise ValueError(
            f"{name} must be strictly increasing, but {name}[{k + 1}] = {float(t[k + 1])!r} "
            f"<= {name}[{k}] = {float(t[k])!r}"
        )
    return t


def via_points(name: str, value, count: int, n: int | None = None) -> np.ndarray:
    """(count, n) finite samples; a 1-D array of length ``count`` is one joint."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] != count or (n is not None and arr.shape[1] != n):
        want = f"({count}, {'n' if n is None else n})"
        raise ValueError(
            f"{name} must have shape {want} (one row per time), got shape {np.shape(value)}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr
