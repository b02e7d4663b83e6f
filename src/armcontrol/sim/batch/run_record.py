"""One finished run of a batch, and the function a worker executes to produce it."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from ..result import Result
from ..simulate import SimulationError
from .scenario import Scenario

#: Status of a run: it completed; simulate() stopped it (SimulationError, partial metrics);
#: or building or running it raised another exception (no metrics).
STATUSES = ("completed", "failed", "error")


@dataclass(frozen=True, eq=False)
class RunRecord:
    """What a batch keeps of one run.

    ``metrics`` are those of the full result, or of the partial result a
    :class:`~armcontrol.sim.SimulationError` carried (status "failed"); ``message`` is the
    error's text ("" when completed); ``wall_time`` and ``cpu_time`` [s] are the run's own
    (its process's CPU time, so a loaded machine shows as wall_time > cpu_time); ``result`` is
    kept only when the batch asked for it.
    """

    index: int
    scenario: Scenario
    status: str
    message: str = ""
    metrics: dict = field(default_factory=dict)
    wall_time: float = 0.0
    cpu_time: float = 0.0
    result: Result | None = None

    @property
    def completed(self) -> bool:
        return self.status == "completed"


def execute_run(
    make_run: Callable[[Scenario], Result],
    index: int,
    scenario: Scenario,
    metrics: Callable[[Result], dict],
    keep_result: bool,
) -> RunRecord:
    """Run one scenario, never raising: a failure becomes the record's status and message."""
    start, cpu_start = time.perf_counter(), time.process_time()
    result = None
    try:
        result = make_run(scenario)
        status, message = "completed", ""
    except SimulationError as exc:
        result = exc.result
        status, message = "failed", str(exc)
    except Exception as exc:  # a bad scenario must not end the other runs
        status, message = "error", f"{type(exc).__name__}: {exc}"
    values = {}
    if result is not None:
        try:
            values = dict(metrics(result))
        except Exception as exc:
            if status == "completed":
                status = "error"
            message = (message + "; " if message else "") + (
                f"metrics failed: {type(exc).__name__}: {exc}"
            )
    return RunRecord(
        index=index,
        scenario=scenario,
        status=status,
        message=message,
        metrics=values,
        wall_time=time.perf_counter() - start,
        cpu_time=time.process_time() - cpu_start,
        result=result if keep_result else None,
    )
