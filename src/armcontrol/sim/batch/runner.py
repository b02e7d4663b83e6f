"""Run many scenarios at once: serially, on every local core, or on a Dask cluster.

Every run is the pure function ``make_run(scenario)`` of its scenario, executed by
:func:`~armcontrol.sim.batch.run_record.execute_run` wherever a scheduler puts it, and the
records are put back in scenario order, so a batch's per-run results are the same (bit for bit)
serially, in a local process pool and on a cluster.
"""

from __future__ import annotations

import math
import os
import pickle
import time
import uuid
from collections.abc import Callable, Iterable
from typing import cast

from ..result import Result
from .batch_result import BatchResult
from .per_run_metrics import run_metrics
from .run_record import RunRecord, execute_run
from .scenario import Scenario


def run_batch(
    make_run: Callable[[Scenario], Result],
    scenarios: Iterable[Scenario],
    *,
    workers: int | None = None,
    client=None,
    progress: bool = True,
    metrics: Callable[[Result], dict] = run_metrics,
    keep_results: bool = False,
) -> BatchResult:
    """Run ``make_run(s)`` for every scenario s and aggregate the runs' metrics.

    Parameters
    ----------
    make_run : callable Scenario → Result
        A :class:`~armcontrol.sim.batch.job.BatchJob` or a function defined at module level (it is
        pickled into the workers). A run that raises :class:`~armcontrol.sim.SimulationError`
        is recorded as "failed" with the message and the partial result's metrics; any other
        exception as "error" with its message. Neither stops the batch.
    scenarios : iterable of Scenario
        e.g. from :func:`monte_carlo` or :func:`gain_sweep`.
    workers : int, optional
        Local worker processes (default: every core this process may use; 1 runs serially in
        this process). Ignored with ``client``.
    client : distributed.Client or str, optional
        A Dask client, or a scheduler address (``"tcp://host:8786"``) to connect to for this
        batch: the runs are submitted to that cluster instead of local processes. armcontrol
        must be importable on its workers.
    progress : bool
        Show a tqdm progress bar (on stderr).
    metrics : callable Result → dict[str, float]
        What to keep of each run (default :func:`run_metrics`); module level, as ``make_run``.
    keep_results : bool
        Also return every run's full :class:`Result` (memory: one Result per run).

    Returns
    -------
    BatchResult
        Runs in scenario order, with per-run metrics, percentiles and worst cases.

    Notes
    -----
    Local workers are started with the "spawn" method (no state is inherited, numba kernels
    are loaded from their on-disk cache), so a script that calls this must guard its entry
    point with ``if __name__ == "__main__":``.
    """
    scenarios = list(scenarios)
    for i, s in enumerate(scenarios):
        if not isinstance(s, Scenario):
            raise ValueError(f"scenarios[{i}] must be a Scenario, got {type(s).__name__}")
    if not callable(make_run):
        raise ValueError(f"make_run must be callable Scenario -> Result, got {make_run!r}")
    if not callable(metrics):
        raise ValueError(f"metrics must be callable Result -> dict, got {metrics!r}")
    bar = _progress_bar(len(scenarios), progress)
    start = time.perf_counter()
    try:
        if client is not None:
            records, count = _on_dask(make_run, scenarios, client, metrics, keep_results, bar)
            backend = "dask"
        else:
            count = _worker_count(workers, len(scenarios))
            if count <= 1:
                records = _serially(make_run, scenarios, metrics, keep_results, bar)
                backend, count = "serial", 1
            else:
                records = _in_processes(make_run, scenarios, count, metrics, keep_results, bar)
                backend = "processes"
    finally:
        bar.close()
    return BatchResult(
        runs=tuple(records),
        wall_time=time.perf_counter() - start,
        backend=backend,
        workers=count,
    )


def local_core_count() -> int:
    """Cores this process may run on (its CPU affinity where the OS reports it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _worker_count(workers, runs: int) -> int:
    if workers is None:
        workers = local_core_count()
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ValueError(f"workers must be a positive integer or None, got {workers!r}")
    return max(1, min(int(workers), runs))


def _progress_bar(total: int, show: bool):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="batch", unit="run", disable=not show, smoothing=0.1)


def _serially(make_run, scenarios, metrics, keep, bar) -> list[RunRecord]:
    records = []
    for i, s in enumerate(scenarios):
        records.append(execute_run(make_run, i, s, metrics, keep))
        bar.update(1)
    return records


def _check_picklable(what: str, obj) -> None:
    try:
        pickle.dumps(obj)
    except Exception as exc:
        raise ValueError(
            f"{what} must be picklable to run in worker processes (define it at module level "
            f"or use a BatchJob); pickling {obj!r} failed: {type(exc).__name__}: {exc}"
        ) from None


def _execute_chunk(make_run, chunk, metrics, keep) -> list[RunRecord]:
    """Several runs in one worker task: ``make_run`` and ``metrics`` are unpickled once."""
    return [execute_run(make_run, i, s, metrics, keep) for i, s in chunk]


def _chunks(scenarios, count: int) -> list[list[tuple[int, Scenario]]]:
    """Consecutive runs in tasks of ≈ N/(16·workers): few enough that shipping the job to the
    workers does not cost more than the runs, many enough to balance the load at the end."""
    items = list(enumerate(scenarios))
    size = max(1, len(items) // (16 * count))
    return [items[k : k + size] for k in range(0, len(items), size)]


def _in_processes(make_run, scenarios, count, metrics, keep, bar) -> list[RunRecord]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    _check_picklable("make_run", make_run)
    _check_picklable("metrics", metrics)
    records: list[RunRecord | None] = [None] * len(scenarios)
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=count, mp_context=context) as pool:
        futures = {
            pool.submit(_execute_chunk, make_run, chunk, metrics, keep): chunk
            for chunk in _chunks(scenarios, count)
        }
        try:
            for future in as_completed(futures):
                chunk = futures[future]
                try:
                    done = future.result()
                except Exception as exc:  # the worker died or a record did not pickle
                    done = [_lost(i, s, exc) for i, s in chunk]
                for record in done:
                    records[record.index] = record
                bar.update(len(chunk))
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return cast("list[RunRecord]", records)  # every index filled


def _on_dask(make_run, scenarios, client, metrics, keep, bar) -> tuple[list[RunRecord], int]:
    from distributed import Client, as_completed

    own = isinstance(client, str)
    c = Client(client) if own else client
    try:
        if not isinstance(c, Client):
            raise ValueError(
                f"client must be a distributed.Client or a scheduler address, got {client!r}"
            )
        info = c.scheduler_info()
        count = sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()) or 1
        tag = uuid.uuid4().hex[:8]
        futures = [
            c.submit(
                execute_run,
                make_run,
                i,
                s,
                metrics,
                keep,
                pure=False,
                key=f"armcontrol-run-{tag}-{i}",
            )
            for i, s in enumerate(scenarios)
        ]
        index = {f.key: i for i, f in enumerate(futures)}
        records: list[RunRecord | None] = [None] * len(scenarios)
        try:
            for future in as_completed(futures):
                i = index[future.key]
                records[i] = _collect(future, i, scenarios[i])
                bar.update(1)
        except BaseException:
            c.cancel(futures)
            raise
        return cast("list[RunRecord]", records), count  # every index filled
    finally:
        if own:
            c.close()


def _collect(future, i: int, scenario: Scenario) -> RunRecord:
    """The record of a finished future; a lost worker or process becomes an "error" record."""
    try:
        return future.result()
    except Exception as exc:
        return _lost(i, scenario, exc)


def _lost(i: int, scenario: Scenario, exc: BaseException) -> RunRecord:
    return RunRecord(
        index=i,
        scenario=scenario,
        status="error",
        message=f"the worker running it failed: {type(exc).__name__}: {exc}",
        wall_time=math.nan,
        cpu_time=math.nan,
    )
