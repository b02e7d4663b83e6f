"""Checking the physical parameters a named arm's constructor takes."""

from __future__ import annotations

import math

from ..link import ModelError


def check_parameter(arm: str, name: str, value, *, positive: bool) -> float:
    """``value`` as a float, refused unless finite and > 0 (``positive``) or ≥ 0, naming the
    arm and the parameter: ``scara: m1 must be a finite number > 0, got -1``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if not math.isfinite(v) or v < 0.0 or (positive and v == 0.0):
        bound = "> 0" if positive else ">= 0"
        raise ModelError(f"{arm}: {name} must be a finite number {bound}, got {value!r}")
    return v
