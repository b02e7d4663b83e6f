"""What a run will need before it starts: memory for its log, disk for its result file.

A run logs one float64 row per kept sample (t, the plant state, nine per-joint arrays and the
controller state): every sample, or every k-th of a digital run with ``output_interval`` =
k·T (:mod:`~armcontrol.sim.sample_log`). It keeps them in memory and writes one HDF5 file
(:meth:`~armcontrol.sim.result.Result.save`, compressed, so the file is at most the log's
size) — or, streamed (``simulate(stream_to=…)``; ``armcontrol run`` streams a log beyond
:data:`STREAM_BYTES`, digital or continuous), writes them to the file a chunk at a time,
holding one chunk (a continuous run by a scipy method also holds its solution, the state at
every output time).
:func:`check_budget` refuses a run whose memory would not fit in what this machine has
available, before anything is allocated, and says how to make it fit (a digital run: the
``output_interval`` to set, or a shorter duration, a longer period). ``armcontrol validate``
runs the same check; the output folder's disk is checked when a run starts
(:mod:`armcontrol.config.output`).
"""

from __future__ import annotations

import math
import os

#: Bytes of memory a run needs beyond its log, per logged byte (the metric summary's tool
#: poses, slices and copies while the result is written).
OVERHEAD = 1.0
#: Share of the available memory a run may plan to use.
SHARE = 0.8
#: ``armcontrol run`` streams a run's result to its file when the log would exceed this many
#: bytes (256 MiB: a 2000 s run of a six-joint arm at T = 1 ms logs about 1.2 GiB).
STREAM_BYTES = 256 * 2**20
#: A streamed run's results are used one array at a time (a metric reads e = q_d − q: q, q_d
#: and e): it needs this many per-joint arrays of all its kept samples in memory at once.
STREAMED_ARRAYS = 4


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
    every: int = 1,
    streamed: bool = False,
    solution: int = 0,
) -> int:
    """The memory a run needs [bytes]; :class:`BudgetError` when it exceeds
    :data:`SHARE` of ``available`` (default :func:`available_memory`).

    ``step`` is the sample period T (digital) or the output interval (continuous); a digital
    run keeps every ``every``-th sample (``output_interval`` = every·T). A ``streamed`` run
    holds one chunk of its log, and later :data:`STREAMED_ARRAYS` per-joint arrays;
    ``solution`` numbers per kept sample are held besides (a scipy solver's solution of a
    continuous run: its plant and law state). The message gives the size, what is available
    and the settings that would make it fit.
    """
    rows = kept_samples(duration, step, every)
    per_row = _row_bytes(rows, n, m, p, trace_rows, streamed) + 8.0 * solution
    need = int(per_row * rows)
    available = available_memory() if available is None else available
    if available is None or need <= SHARE * available:
        return need
    fit = max(2, int(SHARE * available / per_row))  # samples that would fit
    shortest = duration / max(1, fit - 1)  # the shortest step that fits
    fitting = _fitting_step(duration, shortest)
    if digital:
        N = samples(duration, step) - 1
        k = _round_count(max(every + 1, math.ceil(N / (fit - 1))))
        advice = (
            f"at most {fit:,} samples fit: set output_interval = {_text(k * step)} s or longer "
            f"(a whole number of periods: one sample in {k:,} kept, all computed), or shorten "
            f"duration to {step * every * (fit - 1):.4g} s, or lengthen period to {fitting} s"
        )
        key = "output_interval" if every > 1 else "duration"
    else:
        advice = f"set output_interval = {fitting} s or longer (at most {fit:,} samples)"
        key = "output_interval"
    raise BudgetError(
        f"the run would log {count_text(rows)} samples of {log_columns(n, m, p)} numbers, "
        f"needing about {size_text(need)} of memory, more than the {size_text(available)} "
        f"available on this machine; {advice}",
        key,
    )


def streams(duration: float, step: float, n: int, m: int, p: int, *, every: int = 1) -> bool:
    """Whether ``armcontrol run`` streams this run's result to its file (a run, digital or
    continuous, whose log exceeds :data:`STREAM_BYTES`)."""
    return log_bytes(kept_samples(duration, step, every), n, m, p) > STREAM_BYTES


def kept_samples(duration: float, step: float, every: int = 1) -> int:
    """Rows a run logs: N + 1 (N = duration / step), or ⌈N/every⌉ + 1 when it keeps every
    ``every``-th sample (and the last)."""
    rows = samples(duration, step)
    return -(-(rows - 1) // max(1, int(every))) + 1


def _row_bytes(rows, n, m, p, trace_rows, streamed) -> float:
    """Bytes of memory per kept sample."""
    if streamed:  # one chunk of the log and its steps (fixed), then STREAMED_ARRAYS arrays
        steps = trace_rows / max(1, rows)  # integration steps kept per sample (log_substeps)
        chunk = 2000 * (log_columns(n, m, p) + steps * m)
        return 8.0 * STREAMED_ARRAYS * n + 8.0 * chunk / max(1, rows)
    return log_bytes(rows, n, m, p, trace_rows) * (1.0 + OVERHEAD) / rows


def _round_count(k: int) -> int:
    """The smallest round count (1, 2 or 5 × 10^j) ≥ k."""
    e = math.floor(math.log10(k)) if k > 1 else 0
    for power in range(e, e + 2):
        for mantissa in (1, 2, 5):
            if mantissa * 10**power >= k:
                return mantissa * 10**power
    return k


def _text(value: float) -> str:
    return f"{value:.10g}"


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
