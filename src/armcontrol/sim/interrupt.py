"""Stopping a simulation on Ctrl-C at a sample boundary, keeping every sample computed.

Inside :func:`stop_on_interrupt` the first SIGINT (Ctrl-C) only *asks* the running simulation
to stop: every loop of :func:`~armcontrol.sim.simulate` looks at :func:`stop_requested` between
samples (the compiled loops between chunks of :data:`~armcontrol.sim.digital_loop.CHUNK`
samples) and then raises :class:`SimulationInterrupted`, a
:class:`~armcontrol.sim.simulate.SimulationError` that carries the partial result, whose
``info["status"]`` is ``"interrupted at t = … s"``. A second SIGINT raises
:exc:`KeyboardInterrupt` at once (abort). Outside the context manager Ctrl-C is Python's plain
:exc:`KeyboardInterrupt`, as everywhere.

>>> from armcontrol.sim import simulate                          # doctest: +SKIP
>>> with stop_on_interrupt():                                    # doctest: +SKIP
...     try:
...         result = simulate(plant, controller, reference, 1000.0, period=1e-3)
...     except SimulationInterrupted as stop:
...         result = stop.result                                 # every sample up to Ctrl-C
"""

from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager

from .loop_parts import SimulationError

__all__ = ["SimulationInterrupted", "armed", "stop_on_interrupt", "stop_requested"]

_requested = threading.Event()
_depth = [0]


class SimulationInterrupted(SimulationError):
    """The run was stopped by a request (Ctrl-C); ``result`` holds every sample before it."""


def stop_requested() -> bool:
    """Whether a stop was asked for (a first Ctrl-C inside :func:`stop_on_interrupt`)."""
    return _requested.is_set()


def armed() -> bool:
    """Whether a stop can be asked for now (the loops then check at least every chunk)."""
    return _depth[0] > 0


def request_stop() -> None:
    """Ask the running simulation to stop at its next sample boundary (what Ctrl-C does)."""
    _requested.set()


def interrupted(info: dict, t: float, samples: int, result) -> SimulationInterrupted:
    """The exception a loop raises when it stops on request after ``samples`` samples, the
    last one at ``t``; sets ``info["status"]`` (``info`` is the result's). ``result`` is the
    partial result, or a callable ``result(samples)`` making it, called after the status is
    set (a streamed result's file is closed with the info it has then)."""
    info["status"] = f"interrupted at t = {t:.6g} s"
    return SimulationInterrupted(
        f"simulation interrupted (Ctrl-C) at t = {t:.6g} s; the result holds the {samples} "
        "samples before it",
        result(samples) if callable(result) else result,
    )


class _Notice:
    """What the first Ctrl-C says (a caller updates ``message`` as its phases change), and
    what a second one does before the process ends (``on_abort``: callables, last first)."""

    def __init__(self, message: str):
        self.message = message
        self.on_abort: list = []


#: What the first Ctrl-C says while a simulation runs.
STOPPING = (
    "Ctrl-C: stopping the simulation at the next sample and keeping what it computed "
    "(Ctrl-C again aborts)"
)


def _abort(notice: _Notice, stream) -> None:
    import os

    for cleanup in reversed(notice.on_abort):
        try:
            cleanup()
        except Exception:  # an abort must end the process whatever a clean-up does
            pass
    try:
        sys.stdout.flush()
        print("\narmcontrol: aborted (Ctrl-C); files already complete are intact", file=stream)
        stream.flush()
    except (OSError, ValueError):
        pass
    os._exit(128 + signal.SIGINT)


@contextmanager
def stop_on_interrupt(stream=None, message: str = STOPPING):
    """First Ctrl-C: print ``message`` on ``stream`` (default stderr) in one line and stop the
    simulation at its next sample boundary; second Ctrl-C: abort.

    Installs a SIGINT handler in the main thread only (elsewhere it does nothing); restores the
    previous one on exit and forgets a stop request. Yields an object whose ``message`` the
    caller may change (e.g. once the simulation is over and files are being written) and to
    whose ``on_abort`` list it may add clean-ups. A second Ctrl-C raises
    :exc:`KeyboardInterrupt`, or, when there are clean-ups, runs them and ends the process
    at once with status 130 (128 + SIGINT): an exception raised from a signal handler can land
    in a finaliser, where Python ignores it, and the run would go on.
    """
    notice = _Notice(message)
    if threading.current_thread() is not threading.main_thread():
        yield notice
        return
    stream = sys.stderr if stream is None else stream

    def handler(signum, frame):
        if _requested.is_set():
            if not notice.on_abort:
                raise KeyboardInterrupt
            _abort(notice, stream)
        _requested.set()
        try:
            print(f"\narmcontrol: {notice.message}", file=stream, flush=True)
        except (OSError, ValueError):
            pass

    previous = signal.signal(signal.SIGINT, handler)
    _depth[0] += 1
    try:
        yield notice
    finally:
        _depth[0] -= 1
        signal.signal(signal.SIGINT, previous)
        if not _depth[0]:
            _requested.clear()
