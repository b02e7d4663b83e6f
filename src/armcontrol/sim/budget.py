"""What a run will need before it starts: memory for its log, disk for its result file.

A run keeps every logged sample in memory (:func:`~armcontrol.sim.loop_parts.new_log`: one
float64 row of t, the plant state, nine per-joint arrays and the controller state per sample)
and writes them to one HDF5 file (:meth:`~armcontrol.sim.result.Result.save`, compressed, so
the file is at most the log's size). :func:`check_budget` refuses a run whose log would not fit
in the memory this machine has available, before anything is allocated, and says how to make
it fit. ``armcontrol validate`` runs the same check.
"""

from __future__ import annotations

import math
import os

#: Bytes of memory a run needs beyond its log, per logged byte (the metric summary's tool
#: poses, slices and copies while the result is written).
OVERHEAD = 1.0
#: Share of the available memory a run may plan to use.
SHARE = 0.8


class BudgetError(ValueError):
    """A run too large for this machine; ``key`` is the setting to change (``"duration"``)."""

    def __init__(self, message: str, key: str = "duration"):
        super().__init__(message)
        self.key = key


def log_columns(n: int, m: int, p: int) -> int:
    """Numbers logged per sample: t, the plant state (m), 9 per-joint arrays, the law state."""
    return 1 + m + 9 * n + p


def log_bytes(rows: int, n: int, m: int, p: int, trace_rows: int = 0) -> int:
    """Bytes of the log of ``rows`` samples (and ``trace_rows`` integration steps)."""
    return 8 * (rows * log_columns(n, m, p) + trace_rows * m)


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (Linux ``MemAvailable``, else the
    physical memory), None when unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None


#: More logged samples than this are refused whatever the memory (and shown as 1e+15).
MAX_SAMPLES = 10**15


def size_text(nbytes: float) -> str:
    """1536 → "1.5 KiB"."""
    nbytes = float(nbytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(nbytes) < 1024:
            return f"{nbytes:.0f} {unit}" if unit == "B" else f"{nbytes:.1f} {unit}"
        nbytes /= 1024
    return f"{nbytes:.4g} PiB"


def count_text(count: float) -> str:
    """12345 → "12,345"; beyond :data:`MAX_SAMPLES`: "1.2e+20"."""
    return f"{int(count):,}" if count < MAX_SAMPLES else f"{float(count):.3g}"


def samples(duration: float, step: float) -> int:
    """Logged samples of a run: duration / step + 1 (step = period or output interval);
    :class:`BudgetError` beyond :data:`MAX_SAMPLES`."""
    ratio = duration / step
    if not ratio < MAX_SAMPLES:  # (also NaN and inf)
        raise BudgetError(
            f"the run would log {count_text(ratio) if ratio < math.inf else 'infinitely many'} "
            f"samples ({duration:g} s in steps of {step:g} s), more than any machine holds; "
            "shorten duration or lengthen the period (or output_interval)"
        )
    return int(round(ratio)) + 1


def check_budget(
    duration: float,
    step: float,
    n: int,
    m: int,
    p: int,
    *,
    digital: bool,
    trace_rows: int = 0,
    available: int | None = None,
) -> int:
    """The memory a run needs [bytes]; :class:`BudgetError` when it exceeds
    :data:`SHARE` of ``available`` (default :func:`available_memory`).

    ``step`` is the sample period T (digital) or the output interval (continuous). The
    message gives the size, what is available and the settings that would make it fit.
    """
    rows = samples(duration, step)
    need = int(log_bytes(rows, n, m, p, trace_rows) * (1.0 + OVERHEAD))
    available = available_memory() if available is None else available
    if available is None or need <= SHARE * available:
        return need
    fit = max(2, int(SHARE * available / (need / rows)))  # samples that would fit
    shortest = duration / max(1, fit - 1)  # the shortest step that fits
    fitting = _fitting_step(duration, shortest)
    if digital:
        advice = (
            f"at most {fit:,} samples fit: shorten duration to {step * (fit - 1):.4g} s or "
            f"lengthen period to {fitting} s (a digital run logs every period)"
        )
        key = "duration"
    else:
        advice = f"set output_interval = {fitting} s or longer (at most {fit:,} samples)"
        key = "output_interval"
    raise BudgetError(
        f"the run would log {count_text(rows)} samples of {log_columns(n, m, p)} numbers, "
        f"needing about {size_text(need)} of memory, more than the {size_text(available)} "
        f"available on this machine; {advice}",
        key,
    )


def _fitting_step(duration: float, shortest: float) -> str:
    """The roundest step ≥ ``shortest`` that divides ``duration`` into whole steps (1, 2, 2.5
    or 5 times a power of ten), as text; else duration / k, the k largest that fits."""
    if not (shortest > 0 and math.isfinite(shortest)):
        return f"{shortest:g}"
    e = math.floor(math.log10(shortest))
    for power in range(e, e + 4):
        for mantissa in (1.0, 2.0, 2.5, 5.0):
            step = mantissa * 10.0**power
            k = round(duration / step)
            if step >= shortest and k >= 1 and abs(k * step - duration) <= 1e-9 * duration:
                return f"{step:g}"
    k = max(1, math.floor(duration / shortest))
    return f"{duration / k:.10g}"
