"""Running a :class:`~armcontrol.config.job.Job` and writing what it produced.

A run writes, in its output folder: the result file (HDF5, :meth:`Result.save`, with the checked
configuration in its ``info``), the figures chosen in ``outputs.figures`` (PNG, via
:mod:`armcontrol.sim.figures`), the metric summary (:func:`armcontrol.sim.metrics.format_summary`)
and ``config.toml`` (the configuration with every default filled in, so the run can be repeated).
A run that stops with a :class:`~armcontrol.sim.simulate.SimulationError` (it diverged) or is
interrupted by Ctrl-C (:mod:`armcontrol.sim.interrupt`: the first Ctrl-C stops it at a sample
boundary, a second aborts) writes the same files from its partial result.

The folder is checked and locked before the simulation starts, and every file is written under
a temporary name and renamed when it is complete (:mod:`.output`): a file in the folder is
complete or absent, one run's files at a time (``config.toml`` first, listing the others). A
file that cannot be written does not stop the others; :attr:`RunOutcome.write_errors` lists it.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..sim.loop_parts import state_logging
from ..sim.result import Result, StoredResult
from .job import Job
from .load import dumps
from .output import CONFIG_NAME, OutputError, OutputFolder

__all__ = ["CONFIG_NAME", "OutputError", "RunOutcome", "planned_files", "run_job"]

#: A progress bar appears only when a run lasts longer than this [s] (tqdm's ``delay``).
PROGRESS_DELAY = 1.0
#: Without a terminal, a progress line every this many seconds [s] of a long simulation
#: (``$ARMCONTROL_PROGRESS_EVERY`` sets it).
PROGRESS_EVERY = float(os.environ.get("ARMCONTROL_PROGRESS_EVERY", "10") or 10)


@dataclass
class RunOutcome:
    """What a run produced: the (possibly partial) result, whether it completed, the reason it
    stopped (empty when completed), the summary text and the files written.

    ``status`` is "completed", "stopped" (the simulation diverged or failed) or "interrupted"
    (Ctrl-C); ``write_errors`` lists the files that could not be written, with why.
    """

    result: Result
    completed: bool
    reason: str
    summary: str
    files: list[Path] = field(default_factory=list)
    status: str = "completed"
    write_errors: list[str] = field(default_factory=list)

    @property
    def interrupted(self) -> bool:
        return self.status == "interrupted"


class _Progress:
    """A tqdm bar fed by the simulator's ``progress(k, N)``, updated about 200 times a run; off
    a terminal, one line every :data:`PROGRESS_EVERY` seconds instead."""

    def __init__(self, stream, enabled: bool):
        self.stream = stream
        self.enabled = enabled
        self.bar: Any = None  # a tqdm bar, made when the loop starts
        self.every = 1
        self.lines = False
        self.t0 = time.perf_counter()
        self.next_line = self.t0 + PROGRESS_EVERY

    def __call__(self, k: int, N: int) -> None:
        if self.bar is None:
            from tqdm import tqdm

            isatty = getattr(self.stream, "isatty", lambda: False)
            self.lines = self.enabled and not isatty()
            self.bar = tqdm(
                total=N + 1,
                unit="sample",
                file=self.stream,
                delay=PROGRESS_DELAY,
                disable=None if self.enabled else True,  # None: off when not a tty
                leave=False,
            )
            self.every = max(1, (N + 1) // 200)
            self.t0 = time.perf_counter()  # the loop starts (compiling is over)
            self.next_line = self.t0 + PROGRESS_EVERY
        if k % self.every == 0 or k == N:
            self.bar.update(k + 1 - self.bar.n)
            if self.lines and k < N:
                now = time.perf_counter()
                if now >= self.next_line:
                    self.next_line = now + PROGRESS_EVERY
                    print(
                        f"armcontrol: simulating: sample {k + 1:,} of {N + 1:,} "
                        f"({100 * (k + 1) / (N + 1):.0f} %), {now - self.t0:.0f} s so far",
                        file=self.stream,
                        flush=True,
                    )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class _Phase:
    """One line on ``stream`` when a phase (writing the figures) is still running after
    ``after`` seconds, and one when it ends; nothing for a quick phase."""

    def __init__(self, what: str, stream, enabled: bool, after: float = 1.0):
        self.what, self.stream, self.enabled, self.after = what, stream, enabled, after
        self.printed = False

    def _say(self):
        self.printed = True
        print(f"armcontrol: {self.what}…", file=self.stream, flush=True)

    def __enter__(self):
        self.t0 = time.perf_counter()
        self.timer = threading.Timer(self.after, self._say)
        self.timer.daemon = True
        if self.enabled:
            self.timer.start()
        return self

    def __exit__(self, *exc):
        self.timer.cancel()
        if self.printed:
            dt = time.perf_counter() - self.t0
            print(f"armcontrol: {self.what}: done in {dt:.1f} s", file=self.stream, flush=True)
        return False


def planned_files(job: Job) -> list[str]:
    """The names a run of ``job`` writes in its folder."""
    figures = [
        f"{name}.png"
        for name in job.outputs.figures
        if not (name == "states" and job.controller.state_size() == 0)
    ]
    return [job.outputs.result, job.outputs.summary, *figures, CONFIG_NAME]


def result_bytes(job: Job) -> int:
    """An upper bound of the result file's size (the uncompressed log)."""
    from ..sim.budget import kept_samples, log_bytes

    step, every = _steps(job)
    n = job.robot.n
    return log_bytes(kept_samples(job.settings["duration"], step, every), n,
                     job.plant.state_size(), state_logging(job.controller)[0])  # fmt: skip


def _steps(job: Job) -> tuple[float, int]:
    """(step, every): the period and the samples per kept one (digital), or the output
    interval and 1 (continuous)."""
    from ..sim.simulate import logged_every

    s = job.settings
    if s["period"] is None:
        return s["output_interval"] or 1e-3, 1
    return s["period"], logged_every(s["period"], s["output_interval"])


def streamed(job: Job) -> bool:
    """Whether a run of ``job`` writes its result file as it goes (a run, digital or
    continuous, whose log exceeds :data:`~armcontrol.sim.budget.STREAM_BYTES`): one chunk of
    samples in memory."""
    from ..sim.budget import streams

    step, every = _steps(job)
    return streams(job.settings["duration"], step, job.robot.n, job.plant.state_size(),
                   state_logging(job.controller)[0], every=every)  # fmt: skip


def run_job(job: Job, folder=None, *, progress: bool = True, stream=None) -> RunOutcome:
    """Simulate ``job`` and write its outputs into ``folder`` (default ``job.outputs.folder``).

    The folder is checked and locked first (:class:`~.output.OutputError` before any work);
    Ctrl-C during the run stops it at a sample boundary and writes the partial result
    (``status`` "interrupted"); a second Ctrl-C aborts (:exc:`KeyboardInterrupt`), leaving only
    complete files.

    Parameters
    ----------
    progress : bool
        Show a progress bar on ``stream`` (default stderr) when the run lasts over
        :data:`PROGRESS_DELAY` seconds (off a terminal: a line now and then), and a line for
        every other long phase.
    """
    from ..sim.interrupt import stop_on_interrupt

    stream = sys.stderr if stream is None else stream
    folder = job.outputs.folder if folder is None else folder
    out = OutputFolder(folder, planned_files(job), result_bytes(job))
    out.open()
    try:
        with stop_on_interrupt(stream) as notice:
            bar = _Progress(stream, progress)
            return _run_and_write(job, out, bar, stream, progress, notice)
    finally:
        out.close()


def _run_and_write(job: Job, out: OutputFolder, bar, stream, progress: bool, notice):
    # the figure workers start first: they import matplotlib on the other core while the
    # simulation runs
    workers = FigureWorkers(len(job.outputs.figures))
    notice.on_abort += [out.close, workers.terminate]  # a second Ctrl-C: parts go, then exit
    try:
        return _simulate_and_write(job, out, bar, workers, stream, progress, notice)
    except BaseException:
        workers.terminate()  # an abort (second Ctrl-C) or a failure: do not wait for figures
        raise
    finally:
        workers.close()


def _simulate_and_write(job: Job, out: OutputFolder, bar, workers, stream, progress, notice):
    from ..sim.interrupt import SimulationInterrupted
    from ..sim.simulate import SimulationError, simulate

    status = "completed"
    settings = dict(job.settings)
    if streamed(job):  # written while it runs, committed below with the others
        settings["stream_to"] = out.part(job.outputs.result)
    try:
        result = simulate(job.plant, job.controller, job.reference, progress=bar, **settings)
        reason = ""
    except SimulationInterrupted as exc:
        result, reason, status = exc.result, str(exc), "interrupted"
    except SimulationError as exc:
        result, reason, status = exc.result, str(exc), "stopped"
    finally:
        bar.close()
    notice.message = (
        "Ctrl-C: the simulation is over; finishing its files (Ctrl-C again aborts, keeping "
        "the files already complete)"
    )
    config_text = dumps(job.config)
    result.info["config"] = config_text
    result.info["robot"] = job.robot.name
    if job.title:
        result.info["title"] = job.title

    errors: list[str] = []
    files: list[Path] = []

    def attempt(name: str, write) -> Path | None:
        try:
            write(out.part(name))
            files.append(out.commit(name))
            return files[-1]
        except OSError as exc:  # no room, no permission: the other files are still written
            out.discard(name)
            errors.append(f"{name}: {exc.strerror or exc}")
            return None

    out.clear_previous()
    attempt(CONFIG_NAME, lambda p: p.write_text(config_text, encoding="utf-8"))  # lists the rest
    names = [n[: -len(".png")] for n in planned_files(job) if n.endswith(".png")]
    positions = _tool_positions(result, job.robot) if "end_effector" in names else None
    tasks = [(name, result, job.robot, out.part(f"{name}.png"), positions) for name in names]
    from_file = hasattr(result, "moved")  # a streamed result: its arrays are in its file
    if not from_file:  # the workers draw while this process writes the result and summary
        workers.submit(tasks)
    with _Phase("writing the result file", stream, progress):
        saved = attempt(job.outputs.result, result.save)  # (streamed: its info, then renamed)
    if from_file:  # the workers read the file once it is complete under its own name
        if saved is not None:
            assert isinstance(result, StoredResult)  # (what has ``moved``)
            result.moved(saved)
        workers.submit(tasks)
    summary = _summary(job, result)
    attempt(job.outputs.summary, lambda p: p.write_text(summary + "\n", encoding="utf-8"))
    if names:
        with _Phase(f"drawing {len(names)} figure{'s' if len(names) > 1 else ''}", stream,
                    progress):  # fmt: skip
            for name, problem in zip(names, workers.results(), strict=True):
                if problem:
                    out.discard(f"{name}.png")
                    errors.append(f"{name}.png: {problem}")
                else:
                    files.append(out.commit(f"{name}.png"))
    return RunOutcome(result, not reason, reason, summary, files, status, errors)


def _summary(job: Job, result) -> str:
    from ..sim.metrics import format_summary

    head = [job.title] if job.title else []
    head.append(job.describe())
    return "\n".join(head) + "\n\n" + format_summary(result, job.robot)


def _tool_positions(result, robot):
    """The tool positions fkine(q)[:3, 3] and fkine(q_d)[:3, 3] of the end-effector figure,
    computed here, where the kinematics kernel is loaded already (a figure worker would load
    numba's compiler context for it, ~0.5 s); None if they cannot be computed (the figure
    then says why)."""
    try:
        return (
            result.end_effector(robot)[:, :3, 3],
            result.end_effector_reference(robot)[:, :3, 3],
        )
    except Exception:
        return None


def _make(name, result, robot, path, positions=None):
    from ..sim import figures

    makers = {
        "tracking": lambda: figures.joint_tracking(result, robot, path=path),
        "errors": lambda: figures.tracking_errors(result, robot, log=True, path=path),
        "torques": lambda: figures.torques(result, robot, path=path),
        "states": lambda: figures.controller_states(result, path=path),
        "end_effector": lambda: figures.end_effector_path(
            result, robot, path=path, positions=positions
        ),
    }
    makers[name]()
    return path


def _draw(task) -> str:
    """Draw one figure; "" when written, else why not (the other figures go on)."""
    name, result, robot, path, *positions = task
    try:
        _make(name, result, robot, path, *positions)
    except OSError as exc:
        return str(exc.strerror or exc)
    except Exception as exc:  # a figure must not cost the others (or the run's exit)
        return f"could not be drawn: {type(exc).__name__}: {exc}"
    return ""


#: Relative drawing cost of each figure (6 axes: 3; one axes: 2; the 3-D path: 1.5), to share
#: the figures evenly between the drawing processes.
_COST = {"tracking": 3.0, "torques": 3.0, "errors": 2.0, "states": 2.0, "end_effector": 1.5}


def _shares(tasks, count: int) -> list[list[int]]:
    """The task indices split into ``count`` shares of about equal drawing cost (largest first,
    each to the lightest share)."""
    shares: list[list[int]] = [[] for _ in range(max(1, min(count, len(tasks))))]
    load = [0.0] * len(shares)
    for i in sorted(range(len(tasks)), key=lambda i: -_COST.get(tasks[i][0], 2.0)):
        j = load.index(min(load))
        shares[j].append(i)
        load[j] += _COST.get(tasks[i][0], 2.0)
    return shares


def _import_matplotlib() -> None:
    try:
        import matplotlib.backends.backend_agg  # noqa: F401
        import matplotlib.figure  # noqa: F401

        from ..sim import figures  # noqa: F401
    except Exception:  # drawing reports it, figure by figure
        pass


def _serve(conn, drawers: int) -> None:
    """The figure process: import matplotlib while the run goes on, receive the tasks, draw
    them in ``drawers`` processes (this one and forks of it, which inherit matplotlib and the
    tasks), send back per task "" or why not. Ignores Ctrl-C; SIGTERM stops it and its forks."""
    import pickle
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    helpers: list[int] = []

    def stop(signum, frame):
        for pid in helpers:
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)  # gone before the parent removes the unfinished files
            except OSError:
                pass
        os._exit(1)

    signal.signal(signal.SIGTERM, stop)
    _import_matplotlib()
    try:
        tasks = conn.recv()
    except (EOFError, OSError):
        return
    if not tasks:
        return
    shares = _shares(tasks, drawers)
    problems: list[str] = [""] * len(tasks)
    pipes = []
    for share in shares[1:]:
        r, w = os.pipe()
        # SIGTERM (the parent's abort) waits until the helper is listed, to be stopped too
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM})
        pid = os.fork()
        if pid == 0:  # a helper: draw its share, write the outcomes, exit at once
            code = 1
            try:
                signal.signal(signal.SIGTERM, signal.SIG_DFL)
                signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM})
                os.close(r)
                data = pickle.dumps([_draw(tasks[i]) for i in share])
                with os.fdopen(w, "wb") as fh:
                    fh.write(data)
                code = 0
            finally:
                os._exit(code)
        helpers.append(pid)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM})
        os.close(w)
        pipes.append((share, r, pid))
    for i in shares[0]:
        problems[i] = _draw(tasks[i])
    for share, r, pid in pipes:
        with os.fdopen(r, "rb") as fr:
            data = fr.read()
        os.waitpid(pid, 0)
        try:
            outcomes = pickle.loads(data)
        except Exception:
            outcomes = ["could not be drawn: the drawing process ended early"] * len(share)
        for i, outcome in zip(share, outcomes, strict=True):
            problems[i] = outcome
    conn.send(problems)


class FigureWorkers:
    """Processes that draw a run's figures in parallel (each figure is ~0.5 s of matplotlib).

    One process is forked at once and imports matplotlib (~0.5 s) on another core while this
    process goes on (the simulation): one import, not one per worker, so that on two cores the
    simulation keeps a core to itself. Given the figures (:meth:`submit`), it forks one helper
    per further core (the fork inherits matplotlib and the figures' data) and each draws its
    share while this process writes the other files; :meth:`results` waits for them. One core
    (or no ``fork``): nothing is started and the figures are drawn in this process. The
    workers ignore Ctrl-C; :meth:`terminate` stops them at once (an abort).
    """

    def __init__(self, count: int):
        # the worker and its end of the pipe, while it runs
        self.process: Any = None
        self.conn: Any = None
        self.pending: list = []
        cpus = os.cpu_count() or 1
        if count >= 1 and cpus > 1 and "fork" in multiprocessing.get_all_start_methods():
            context = multiprocessing.get_context("fork")
            self.conn, child = context.Pipe()
            self.process = context.Process(
                target=_serve, args=(child, min(count, cpus)), daemon=True
            )
            self.process.start()
            child.close()

    def submit(self, tasks) -> None:
        """Start drawing ``tasks`` (name, result, robot, path[, tool positions])."""
        self.pending = list(tasks)
        if self.process is not None and self.pending:
            try:
                self.conn.send(self.pending)
            except (OSError, ValueError):  # the worker is gone: draw in this process
                self._stop()

    def results(self) -> list[str]:
        """Wait for the submitted figures; per task "" (written) or why not."""
        tasks, self.pending = self.pending, []
        problems = None
        if self.process is not None and tasks:
            try:
                problems = self.conn.recv()
            except (EOFError, OSError):
                problems = None
            self.close()
        return problems if problems is not None else [_draw(task) for task in tasks]

    def draw(self, tasks) -> list[str]:
        """Draw ``tasks`` and wait for them; per task "" or why it failed."""
        self.submit(tasks)
        return self.results()

    def _stop(self) -> None:
        if self.process is not None:
            self.process.terminate()
            self.process.join()
            self.conn.close()
            self.process = self.conn = None

    def terminate(self) -> None:
        """Stop the workers at once (an abort): their figures are not written."""
        self._stop()

    def close(self) -> None:
        """Let the workers end (after :meth:`results`, or without figures) and wait for them."""
        if self.process is not None:
            try:
                self.conn.send(None)  # still waiting for tasks: nothing to draw
            except (OSError, ValueError):
                pass
            self.process.join(timeout=10)
            if self.process.is_alive():
                self.process.terminate()
                self.process.join()
            self.conn.close()
            self.process = self.conn = None


def write_figures(result, robot, folder, names, workers: FigureWorkers | None = None):
    """The chosen figures (``outputs.figures`` names) as ``<name>.png`` in ``folder``, drawn by
    ``workers`` (default: in this process). ``states`` is skipped when the controller has no
    internal state. Returns the paths written."""
    tasks = [
        (name, result, robot, Path(folder) / f"{name}.png")
        for name in names
        if not (name == "states" and result.controller_state.shape[1] == 0)
    ]
    problems = [_draw(t) for t in tasks] if workers is None else workers.draw(tasks)
    return [task[3] for task, problem in zip(tasks, problems, strict=True) if not problem]
