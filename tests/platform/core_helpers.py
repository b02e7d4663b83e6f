"""Helpers of the platform-core tests: configurations, bounded waits, a controller that fails."""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass

import numpy as np

from armcontrol.control.base import Controller

#: Tolerances that keep a loaded test machine from faulting a run by itself (no timing is
#: asserted; the faults a test wants are injected).
RELAXED = {
    "deadline_tolerance": 2.0,
    "max_dropped": 200,
    "watchdog": 0.5,
    "late_tolerance": 0.5,
}


def two_link(**arm) -> dict:
    """A platform configuration: a simulated two-link arm, computed torque, relaxed timing."""
    table = {
        "class": "TwoLink",
        "q0": [0.1, 0.2],
        "controller": {"type": "computed_torque", "kp": 100.0, "kv": 20.0},
        "safety": dict(RELAXED),
    }
    for key, value in arm.items():
        if key == "safety":
            table["safety"] = {**table["safety"], **value}
        else:
            table[key] = value
    return {"arm": table}


def with_log(data: dict, path) -> dict:
    out = copy.deepcopy(data)
    out.setdefault("platform", {})["log"] = str(path)
    return out


def wait_for(predicate, timeout: float = 30.0, step: float = 0.005) -> bool:
    """Poll ``predicate`` until true (True) or ``timeout`` seconds (False)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return bool(predicate())


def servo_time(arm) -> float:
    loop = arm.loop
    return 0.0 if loop is None else loop.cycle_index * loop.T


@dataclass(frozen=True, eq=False)
class Failing(Controller):
    """Wraps a controller; from servo time ``at`` on it raises (``mode="raise"``), sleeps
    ``sleep`` seconds once (``"sleep"``: a slow cycle) or returns NaN (``"nan"``)."""

    inner: Controller
    at: float
    mode: str = "raise"
    sleep: float = 0.1

    def torque(self, t, measurement, reference, state):
        if t >= self.at:
            if self.mode == "raise":
                raise RuntimeError("the controller broke on purpose")
            if self.mode == "sleep" and not getattr(self, "_slept", False):
                object.__setattr__(self, "_slept", True)
                time.sleep(self.sleep)
            if self.mode == "nan":
                return np.full(np.shape(measurement.q), np.nan)
        return self.inner.torque(t, measurement, reference, state)

    def state_size(self) -> int:
        return self.inner.state_size()

    def initial_state(self, t0, measurement, reference):
        return self.inner.initial_state(t0, measurement, reference)


def fifo(pid: int, priority: int = 20) -> None:
    """SCHED_FIFO for a robot server a test started (where permitted), as the platform asks for
    the robot processes it starts itself."""
    import os

    try:
        os.sched_setscheduler(pid, os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError):
        pass
