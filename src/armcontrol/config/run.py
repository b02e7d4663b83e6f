"""Running a :class:`~armcontrol.config.job.Job` and writing what it produced.

A run writes, in its output folder: the result file (HDF5, :meth:`Result.save`, with the checked
configuration in its ``info``), the figures chosen in ``outputs.figures`` (PNG, via
:mod:`armcontrol.sim.figures`), the metric summary (:func:`armcontrol.sim.metrics.format_summary`)
and ``config.toml`` (the configuration with every default filled in, so the run can be repeated).
A run that stops with a :class:`~armcontrol.sim.simulate.SimulationError` writes the same files
from its partial result.
"""

from __future__ import annotations

import sys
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
    from ..sim.simulate import SimulationError, simulate

    stream = sys.stderr if stream is None else stream
    folder = Path(job.outputs.folder if folder is None else folder)
    folder.mkdir(parents=True, exist_ok=True)
    bar = _Progress(stream, progress)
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
    files.extend(write_figures(result, job.robot, folder, job.outputs.figures))
    return RunOutcome(result, not reason, reason, summary, files)


def _summary(job: Job, result) -> str:
    from ..sim.metrics import format_summary

    head = [job.title] if job.title else []
    head.append(job.describe())
    return "\n".join(head) + "\n\n" + format_summary(result, job.robot)


def write_figures(result, robot, folder, names) -> list[Path]:
    """The chosen figures (``outputs.figures`` names) as ``<name>.png`` in ``folder``.

    ``states`` is skipped when the controller has no internal state.
    """
    from ..sim import figures

    makers = {
        "tracking": lambda p: figures.joint_tracking(result, robot, path=p),
        "errors": lambda p: figures.tracking_errors(result, robot, log=True, path=p),
        "torques": lambda p: figures.torques(result, robot, path=p),
        "states": lambda p: figures.controller_states(result, path=p),
        "end_effector": lambda p: figures.end_effector_path(result, robot, path=p),
    }
    paths = []
    for name in names:
        if name == "states" and result.controller_state.shape[1] == 0:
            continue
        path = Path(folder) / f"{name}.png"
        makers[name](path)
        paths.append(path)
    return paths
