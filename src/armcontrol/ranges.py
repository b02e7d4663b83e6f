"""The words of a number's allowed range, shared by every layer that refuses one.

A job file (:mod:`armcontrol.config.fields`), a controller's constructor
(:func:`armcontrol.control.base.check_number`) and a model (``Robot.with_payload``) refuse an
out-of-range number with the same sentence, e.g. ``must be > 0`` or ``must be a finite number
>= 0``, so the Python API, the TOML layer and the command line print the same words (issue 12).
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def is_number(value) -> bool:
    """A real number (Python or NumPy scalar), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def range_text(gt=None, ge=None, lt=None, le=None) -> str:
    """``> 0 and < 1`` …: the bounds in words ("" when there are none)."""
    parts = []
    for op, bound in ((">", gt), (">=", ge), ("<", lt), ("<=", le)):
        if bound is not None:
            parts.append(f"{op} {bound:g}")
    return " and ".join(parts)


def within(x: float, gt=None, ge=None, lt=None, le=None) -> bool:
    """Whether x obeys every bound given."""
    return (
        (gt is None or x > gt)
        and (ge is None or x >= ge)
        and (lt is None or x < lt)
        and (le is None or x <= le)
    )


def number_problem(value, *, gt=None, ge=None, lt=None, le=None) -> str | None:
    """None for a finite number within the bounds; else what is allowed, in words."""
    rule = range_text(gt, ge, lt, le)
    if not is_number(value) or not math.isfinite(value):
        return "must be a finite number" + (f" {rule}" if rule else "")
    if not within(float(value), gt, ge, lt, le):
        return f"must be {rule}"
    return None


def entries_problem(values, *, gt=None, ge=None) -> str | None:
    """None when every entry of ``values`` is finite and within the bounds; else the words a job
    file prints for a list of numbers."""
    flat = np.asarray(values, dtype=float).ravel()
    if not np.all(np.isfinite(flat)):
        return "entries must be finite numbers"
    rule = range_text(gt, ge)
    if rule and not all(within(float(x), gt, ge) for x in flat):
        return f"every entry must be {rule}"
    return None


__all__ = ["entries_problem", "is_number", "number_problem", "range_text", "within"]
