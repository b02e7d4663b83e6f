"""The aggregated result of a batch: per-run metrics table, percentiles, worst case, CSV, text."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .run_record import RunRecord

#: Scenario fields written to the table, in order.
SCENARIO_COLUMNS = (
    "label",
    "payload_mass",
    "parameter_error",
    "parameter_seed",
    "initial_offset",
    "sensor_seed",
)


@dataclass(frozen=True, eq=False)
class BatchResult:
    """All runs of a batch, in scenario order (run i is scenarios[i], whatever finished first).

    Parameters
    ----------
    runs : tuple of RunRecord
    wall_time : float
        Wall-clock time of the whole batch [s].
    backend : str
        "serial", "processes" or "dask".
    workers : int
        Number of worker processes (1 for serial).
    """

    runs: tuple[RunRecord, ...]
    wall_time: float = 0.0
    backend: str = "serial"
    workers: int = 1

    def __len__(self) -> int:
        return len(self.runs)

    def __getitem__(self, i: int) -> RunRecord:
        return self.runs[i]

    @property
    def completed(self) -> list[RunRecord]:
        return [r for r in self.runs if r.status == "completed"]

    @property
    def failures(self) -> list[RunRecord]:
        """Runs that did not complete (status "failed" or "error")."""
        return [r for r in self.runs if r.status != "completed"]

    @property
    def throughput(self) -> float:
        """Runs per wall-clock second."""
        return len(self.runs) / self.wall_time if self.wall_time > 0 else math.inf

    @property
    def metric_names(self) -> list[str]:
        """Every metric some run has, in first-seen order."""
        names: dict[str, None] = {}
        for r in self.runs:
            names.update(dict.fromkeys(r.metrics))
        return list(names)

    @property
    def gain_names(self) -> list[str]:
        names: dict[str, None] = {}
        for r in self.runs:
            names.update(dict.fromkeys(k for k, _ in r.scenario.gains))
        return list(names)

    def metric(self, name: str, *, completed_only: bool = False) -> np.ndarray:
        """One metric over the runs (NaN where a run lacks it)."""
        if name not in self.metric_names:
            raise KeyError(f"no run has metric {name!r}; metrics: {', '.join(self.metric_names)}")
        runs = self.completed if completed_only else self.runs
        return np.array([r.metrics.get(name, math.nan) for r in runs], dtype=float)

    def table(self) -> dict[str, list]:
        """Columns → one value per run: run, status, scenario fields, gains, metrics, message."""
        cols: dict[str, list] = {"run": [r.index for r in self.runs]}
        cols["status"] = [r.status for r in self.runs]
        for name in SCENARIO_COLUMNS:
            cols[name] = [getattr(r.scenario, name) for r in self.runs]
        for g in self.gain_names:
            cols[f"gain_{g}"] = [r.scenario.gain_values.get(g) for r in self.runs]
        for name in self.metric_names:
            cols[name] = [r.metrics.get(name, math.nan) for r in self.runs]
        cols["wall_time"] = [r.wall_time for r in self.runs]
        cols["cpu_time"] = [r.cpu_time for r in self.runs]
        cols["message"] = [r.message for r in self.runs]
        return cols

    def to_csv(self, path) -> None:
        """Write :meth:`table` as CSV (vectors as space-separated numbers, floats in full)."""
        cols = self.table()
        with open(path, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(cols)
            for i in range(len(self.runs)):
                w.writerow(_cell(v[i]) for v in cols.values())

    def percentiles(
        self, q: Sequence[float] = (5, 50, 95), *, metrics: Sequence[str] | None = None
    ) -> dict[str, dict[float, float]]:
        """Percentiles of each metric over the *completed* runs (numpy's linear interpolation).

        Failed runs are left out (their partial-run metrics are not comparable); NaN where no
        run completed.
        """
        out = {}
        for name in metrics or self.metric_names:
            v = self.metric(name, completed_only=True)
            v = v[~np.isnan(v)]
            out[name] = {float(p): (float(np.percentile(v, p)) if v.size else math.nan) for p in q}
        return out

    def worst(self, metric: str = "max_error") -> RunRecord | None:
        """The completed run with the largest ``metric`` (the first one on a tie); None if none."""
        v = self.metric(metric, completed_only=True)
        ok = ~np.isnan(v)
        if not ok.any():
            return None
        runs = self.completed
        return runs[int(np.argmax(np.where(ok, v, -np.inf)))]

    def summary(
        self,
        metrics: Sequence[str] = ("rms_error", "max_error", "final_error", "peak_torque"),
        q: Sequence[float] = (5, 50, 95),
    ) -> str:
        """A readable text: counts and throughput, percentiles, worst cases, failures."""
        metrics = [m for m in metrics if m in self.metric_names]
        lines = [
            f"batch: {len(self.runs)} runs, {len(self.completed)} completed, "
            f"{len(self.failures)} not; {self.wall_time:.3g} s wall, {self.workers} worker(s) "
            f"({self.backend}), {self.throughput:.3g} runs/s"
        ]
        if metrics and self.completed:
            pct = self.percentiles(q, metrics=metrics)
            width = max(len(m) for m in metrics)
            head = "  ".join(f"{'p' + format(p, 'g'):>11}" for p in q)
            lines.append(f"{'metric':<{width}}  {head}  {'worst run':>11}")
            for m in metrics:
                vals = "  ".join(f"{pct[m][float(p)]:>11.4g}" for p in q)
                worst = self.worst(m)
                assert worst is not None  # some run completed
                lines.append(f"{m:<{width}}  {vals}  {worst.index:>11d}")
            w = self.worst("max_error" if "max_error" in metrics else metrics[0])
            assert w is not None
            lines.append(f"worst case: run {w.index} ({w.scenario.describe()})")
        for r in self.failures:
            lines.append(f"run {r.index} {r.status} ({r.scenario.describe()}): {r.message}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, tuple):
        return " ".join(str(_cell(x)) for x in v)
    return v
