"""Where a run's samples go: the whole run in memory, or one chunk at a time.

A run's loop writes sample k into a :class:`~.loop_parts.Log` (row k − row0, see
:func:`~.digital_loop._run_samples` and :func:`~.continuous_loop._run_continuous`; a loop
written in Python asks :meth:`SampleLog.row` for the row of each sample, in order).
:class:`SampleLog` gives it that log and keeps what the run keeps:

* ``every = 1`` and no file: a log of the whole run (N + 1 rows), as before — nothing is
  copied;
* otherwise a *chunk* log of H + chunk rows, reused for every chunk of samples, whose first
  H = max(1, delay) rows hold the torques of the H samples before the chunk (the delay and the
  rate limit read them; zeros before the run starts, as :func:`~.actuation.actuate` assumes).
  After each chunk the samples k with k mod ``every`` = 0 (output decimation:
  ``output_interval = every·T``) are kept — in memory, or appended to the result file
  (:class:`~.result.ResultWriter`, streaming) — and the run's last sample is kept too, so a
  run of N samples keeps ⌈N/every⌉ + 1 rows.

From every sample of each chunk of a decimated run it also accumulates the metrics that need
every sample (:class:`EverySample`): the largest |e|, the RMS error, the settling time at
:data:`~.metrics.DEFAULT_TOLERANCE`, the peak torque and the torque's total variation, saved in
``info["every_sample"]`` and used by :func:`~.metrics.summary` for a decimated run.
"""

from __future__ import annotations

import math

import numpy as np

from .loop_parts import Log, log_result, new_log

#: The per-sample arrays of a log (all but the substep trace).
SAMPLE_ARRAYS = tuple(name for name in Log._fields if name != "trace")


#: Why ``log_substeps`` is not combined with an ``output_interval`` of k > 1 periods (the words
#: of :func:`~armcontrol.sim.simulate` and of its docs).
SUBSTEPS_DECIMATED = (
    "log_substeps cannot be combined with an output_interval longer than the period: it keeps "
    "the plant state at every integration step, to show x(t) between two samples, and an "
    "output_interval keeps one sample in k; thinning the steps alike (one in k, every "
    "k·T/substeps) would no longer show every step and, for k >= substeps/2, would alias the "
    "ripple within a period. Log the substeps without an output_interval (with stream_to a "
    "long run's steps go to its file, not to memory)"
)


def kept_rows(count: int, every: int) -> int:
    """Rows kept of ``count`` samples logged every ``every``-th: ⌈(count − 1)/every⌉ + 1."""
    return 0 if count <= 0 else -(-(count - 1) // every) + 1


class EverySample:
    """Metrics of a run computed from every sample as the chunks pass (book (4.29): e = q_d − q).

    Per joint: max |e|, Σ e² (→ RMS), the last sample with |e| > tolerance (→ settling time),
    max |τ| and Σ |τ_{k+1} − τ_k| of the applied and of the commanded torque.
    """

    def __init__(self, n: int, tolerance: float, period: float):
        self.n, self.tolerance, self.period = n, float(tolerance), float(period)
        self.count = 0
        self.max_error = np.zeros(n)
        self.sum_sq = np.zeros(n)
        self.last_outside = np.full(n, -1)
        self.peak = {"applied": np.zeros(n), "commanded": np.zeros(n)}
        self.tv = {"applied": np.zeros(n), "commanded": np.zeros(n)}
        self.previous = {"applied": None, "commanded": None}

    def add(self, k0: int, q, q_ref, torque, commanded) -> None:
        """Samples k0 … k0 + len(q) − 1."""
        if q.shape[0] == 0:
            return
        e = q_ref - q
        abs_e = np.abs(e)
        self.max_error = np.maximum(self.max_error, np.max(abs_e, axis=0))  # NaN propagates
        self.sum_sq += np.sum(e * e, axis=0)
        outside = ~(abs_e <= self.tolerance)
        for i in range(self.n):
            hit = np.flatnonzero(outside[:, i])
            if hit.size:
                self.last_outside[i] = k0 + hit[-1]
        for key, u in (("applied", torque), ("commanded", commanded)):
            self.peak[key] = np.maximum(self.peak[key], np.max(np.abs(u), axis=0))
            prev = self.previous[key]
            joined = u if prev is None else np.vstack([prev, u])
            self.tv[key] += np.sum(np.abs(np.diff(joined, axis=0)), axis=0)
            self.previous[key] = u[-1:].copy()
        self.count += q.shape[0]

    def as_info(self) -> dict:
        """The metrics as plain values (for ``info["every_sample"]``)."""
        last = self.count - 1
        settle = [
            math.inf if j == last else (0.0 if j < 0 else j * self.period)
            for j in self.last_outside.tolist()
        ]
        rms = np.sqrt(self.sum_sq / max(1, self.count))
        return dict(
            samples=self.count,
            tolerance=self.tolerance,
            max_error=self.max_error.tolist(),
            rms_error=rms.tolist(),
            settling_time=settle,
            peak_torque=self.peak["applied"].tolist(),
            peak_torque_commanded=self.peak["commanded"].tolist(),
            control_total_variation=self.tv["applied"].tolist(),
            control_total_variation_commanded=self.tv["commanded"].tolist(),
        )


class SampleLog:
    """The log a run writes into (the module docstring); a continuous run keeps every sample
    (``every = 1``, no delay: its output grid is the log's).

    Parameters
    ----------
    samples : int
        N + 1, the samples of the whole run.
    n, m, p : int
        Joints, plant state size, law state size.
    every : int
        Keep every ``every``-th sample (and the last).
    delay : int
        The actuation delay [samples] (the history rows a chunk log carries).
    writer : ResultWriter, optional
        Append the kept rows to this file instead of keeping them in memory.
    substeps : int
        Integration steps per sample to keep the plant state of (``log_substeps``; 0: none):
        in the log of the whole run, or streamed with the samples (every sample kept, see
        :data:`SUBSTEPS_DECIMATED`).
    chunk : int
        Samples per chunk of a chunk log.
    period : float
        T (for the settling time of :class:`EverySample`).
    """

    def __init__(
        self, samples, n, m, p, *, every=1, delay=0, writer=None, substeps=0, chunk=1000,
        period=1.0,
    ):  # fmt: skip
        from .metrics import DEFAULT_TOLERANCE

        self.samples, self.every, self.writer = int(samples), int(every), writer
        self.whole = self.every == 1 and writer is None
        self.substeps = int(substeps)
        if self.every > 1 and self.substeps:
            raise ValueError(SUBSTEPS_DECIMATED)
        self.history = max(1, int(delay))
        self.chunk = max(int(chunk), self.history)
        self.stats: EverySample | None = None
        self.pending_from = 0  # the first sample not kept yet (a chunk log)
        if self.whole:
            self.log = new_log(self.samples, n, m, p, (self.samples - 1) * self.substeps)
            return
        rows = self.history + self.chunk
        self.log = new_log(rows, n, m, p, rows * self.substeps)
        self.log.torque[: self.history] = 0.0
        self.log.torque_commanded[: self.history] = 0.0
        self.stats = EverySample(n, DEFAULT_TOLERANCE, period)
        self.kept = 0  # rows kept so far (samples 0, every, 2·every, …)
        self.last: dict | None = None  # the newest sample's row (kept at the end when off the grid)
        self.last_k = -1
        if writer is None:
            rows = kept_rows(self.samples, self.every)
            self.store = {name: np.empty((rows, *getattr(self.log, name).shape[1:]))
                          for name in SAMPLE_ARRAYS}  # fmt: skip

    def chunk_size(self, one_chunk: bool) -> int:
        """Samples per compiled call: the whole run in one call when allowed and the log holds
        it, else :attr:`chunk`."""
        return self.samples if (one_chunk and self.whole) else self.chunk

    def row0(self, k0: int) -> int:
        """The row offset of a chunk starting at sample k0 (the log's row of sample k is
        k − row0)."""
        return 0 if self.whole else k0 - self.history

    def row(self, k: int) -> int:
        """The row of sample k for a loop that writes one sample at a time, in order: when the
        chunk is full, its samples are kept first (:meth:`keep`)."""
        if self.whole:
            return k
        if k - self.pending_from == self.chunk:
            self.keep(self.pending_from, k)
        return k - self.row0(self.pending_from)

    def keep(self, k0: int, done: int) -> None:
        """The loop wrote samples k0 … done − 1 (into rows k − :meth:`row0`): keep them."""
        if self.whole or done <= k0:
            return
        self.pending_from = done
        H, c = self.history, done - k0
        rows = slice(H, H + c)
        log, stats = self.log, self.stats
        assert stats is not None  # set unless whole
        if self.every > 1:  # (all samples are kept otherwise: the metrics see them)
            stats.add(k0, log.q[rows], log.q_ref[rows], log.torque[rows],
                           log.torque_commanded[rows])  # fmt: skip
        first = -(-k0 // self.every) * self.every  # the first kept sample ≥ k0
        pick = slice(H, H + c) if self.every == 1 else np.arange(first, done, self.every) - k0 + H
        # (a slice when every == 1; views of the chunk: _put copies them)
        if isinstance(pick, slice) or pick.size:
            self._put({name: getattr(log, name)[pick] for name in SAMPLE_ARRAYS})
        if self.substeps:  # (streamed: every sample is kept) the steps after each sample
            s = self.substeps
            steps = log.trace[H * s : (H + c) * s]
            self.writer.append_steps(steps if k0 else np.vstack([log.state[H : H + 1], steps]))
        self.last_k = done - 1
        self.last = {name: getattr(log, name)[H + c - 1 : H + c].copy() for name in SAMPLE_ARRAYS}
        # the torques of the last H samples become the next chunk's history
        for name in ("torque", "torque_commanded"):
            a = getattr(log, name)
            a[:H] = a[H + c - H : H + c] if c >= H else np.vstack([a[c:H], a[H : H + c]])

    def _put(self, part: dict) -> None:
        count = part["t"].shape[0]
        if self.writer is not None:
            self.writer.append(part)
        else:
            for name, value in part.items():
                self.store[name][self.kept : self.kept + count] = value
        self.kept += count

    def finish(self, count: int, info: dict) -> None:
        """The run ended after ``count`` samples: keep the samples written since the last
        :meth:`keep`, its last sample (when not on the decimation grid), and record the
        every-sample metrics and the decimation in ``info`` (a decimated run's only: a
        streamed run of every sample has the info of the same run held in memory)."""
        if self.whole:
            return
        self.keep(self.pending_from, count)
        if count > 0 and (count - 1) % self.every and self.last_k == count - 1:
            assert self.last is not None  # set with last_k
            self._put(self.last)
        if self.every == 1:
            return
        info["logged_every"] = self.every
        info["samples_run"] = count
        assert self.stats is not None  # set unless whole
        if self.stats.count:
            info["every_sample"] = self.stats.as_info()

    def result(self, count: int, state_names, info: dict, plant=None):
        """The :class:`~.result.Result` of the first ``count`` samples (call after
        :meth:`finish`): in memory, or read from the file as needed when streamed."""
        if self.whole:
            return log_result(self.log, count, state_names, info, plant)
        if self.writer is not None:
            return self.writer.close(info)
        arrays = {name: value[: self.kept] for name, value in self.store.items()}
        log = Log(**arrays, trace=np.zeros((0, self.log.state.shape[1])))
        return log_result(log, self.kept, state_names, info, plant)
