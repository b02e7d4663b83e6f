"""Running a :class:`~armcontrol.config.job.Job` and writing what it produced.

A run writes, in its output folder: the result file (HDF5, :meth:`Result.save`, with the checked
configuration in its ``info``), the figures chosen in ``outputs.figures`` (PNG, via
:mod:`armcontrol.sim.figures`), the metric summary (:func:`armcontrol.sim.metrics.format_summary`)
and ``config.toml`` (the configuration with every default filled in, so the run can be repeated).
A run that stops with a :class:`~armcontrol.sim.simulate.SimulationError` writes the same files
from its partial result.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from .job import Job
from .load import dumps

#: A progress bar appears only when a run lasts longer than this [s] (tqdm's ``delay``).
PROGRESS_DELAY = 1.0
#: Name of the resolved configuration written next to the result.
CONFIG_NAME = "config.toml"


@dataclass
class RunOutcome:
    """What a run produced: the (possibly partial) result, whether it completed, the reason it
    stopped (empty when completed), the summary text and the files written."""

    result: object
    completed: bool
    reason: str
    summary: str
    files: list[Path] = field(default_factory=list)


class _Progress:
    """A tqdm bar fed by the simulator's ``progress(k, N)``, updated about 200 times a run."""

    def __init__(self, stream, enabled: bool):
        self.stream = stream
        self.enabled = enabled
        self.bar = None
        self.every = 1

    def __call__(self, k: int, N: int) -> None:
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(
                total=N + 1,
                unit="sample",
                file=self.stream,
                delay=PROGRESS_DELAY,
                disable=None if self.enabled else True,  # None: off when not a tty
                leave=False,
            )
            self.every = max(1, (N + 1) // 200)
        if k % self.every == 0 or k == N:
            self.bar.update(k + 1 - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_job(job: Job, folder=None, *, progress: bool = True, stream=None) -> RunOutcome:
    """Simulate ``job`` and write its outputs into ``folder`` (default ``job.outputs.folder``).

    Parameters
    ----------
    progress : bool
        Show a progress bar on ``stream`` (default stderr) when the run lasts over
        :data:`PROGRESS_DELAY` seconds.
    """

    stream = sys.stderr if stream is None else stream
    folder = Path(job.outputs.folder if folder is None else folder)
    folder.mkdir(parents=True, exist_ok=True)
    bar = _Progress(stream, progress)
    return _run_and_write(job, folder, bar)


def _run_and_write(job: Job, folder: Path, bar) -> RunOutcome:
    # the figure workers start first: they import matplotlib on the other core while the
    # simulation runs
    workers = FigureWorkers(len(job.outputs.figures))
    try:
        return _simulate_and_write(job, folder, bar, workers)
    finally:
        workers.close()


def _simulate_and_write(job: Job, folder: Path, bar, workers) -> RunOutcome:
    from ..sim.simulate import SimulationError, simulate

    try:
        result = simulate(job.plant, job.controller, job.reference, progress=bar, **job.settings)
        reason = ""
    except SimulationError as exc:
        result, reason = exc.result, str(exc)
    finally:
        bar.close()
    config_text = dumps(job.config)
    result.info["config"] = config_text
    result.info["robot"] = job.robot.name
    if job.title:
        result.info["title"] = job.title

    files = []
    path = folder / job.outputs.result
    result.save(path)
    files.append(path)
    path = folder / CONFIG_NAME
    path.write_text(config_text, encoding="utf-8")
    files.append(path)
    summary = _summary(job, result)
    path = folder / job.outputs.summary
    path.write_text(summary + "\n", encoding="utf-8")
    files.append(path)
    files.extend(write_figures(result, job.robot, folder, job.outputs.figures, workers))
    return RunOutcome(result, not reason, reason, summary, files)


def _summary(job: Job, result) -> str:
    from ..sim.metrics import format_summary

    head = [job.title] if job.title else []
    head.append(job.describe())
    return "\n".join(head) + "\n\n" + format_summary(result, job.robot)


def _make(name, result, robot, path):
    from ..sim import figures

    makers = {
        "tracking": lambda: figures.joint_tracking(result, robot, path=path),
        "errors": lambda: figures.tracking_errors(result, robot, log=True, path=path),
        "torques": lambda: figures.torques(result, robot, path=path),
        "states": lambda: figures.controller_states(result, path=path),
        "end_effector": lambda: figures.end_effector_path(result, robot, path=path),
    }
    makers[name]()
    return path


def _draw(task):
    name, result, robot, path = task
    return _make(name, result, robot, path)


def _import_matplotlib():
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401


class FigureWorkers:
    """Processes that draw a run's figures in parallel (each figure is ~0.5 s of matplotlib).

    The workers are forked at once and import matplotlib (~0.5 s) while this process goes on
    (the simulation); one figure or one core: nothing is started and the figures are drawn in
    this process.
    """

    def __init__(self, count: int):
        self.pool = None
        workers = min(count, os.cpu_count() or 1)
        if workers > 1 and "fork" in multiprocessing.get_all_start_methods():
            context = multiprocessing.get_context("fork")
            self.pool = ProcessPoolExecutor(
                workers, mp_context=context, initializer=_import_matplotlib
            )
            self.pool.submit(int)  # a fork-context pool starts all its workers on a first task

    def draw(self, tasks) -> list[Path]:
        if self.pool is None:
            return [_draw(task) for task in tasks]
        return list(self.pool.map(_draw, tasks))

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown()
            self.pool = None


def write_figures(result, robot, folder, names, workers: FigureWorkers | None = None):
    """The chosen figures (``outputs.figures`` names) as ``<name>.png`` in ``folder``, drawn by
    ``workers`` (default: in this process). ``states`` is skipped when the controller has no
    internal state. Returns the paths written."""
    tasks = [
        (name, result, robot, Path(folder) / f"{name}.png")
        for name in names
        if not (name == "states" and result.controller_state.shape[1] == 0)
    ]
    if workers is None:
        return [_draw(task) for task in tasks]
    return workers.draw(tasks)
