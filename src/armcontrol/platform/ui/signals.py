"""Signals the page plots, and the buffer that decouples them from whoever produces them.

A *signal* is a named group of channels over time: ``q`` (n joints), ``error`` (e = q_d − q),
``torque``, ``lateness`` … (:data:`SIGNALS` says what each is and its unit). Samples arrive in
blocks (a finished result at once, or the rows the control socket streams from the servo
loop's log ring) into a :class:`SignalBuffer`; the page's plot thread takes a
:meth:`SignalBuffer.window` snapshot a few times a second. Neither side ever waits for the
other longer than a copy of the newest block: the servo loop itself is never involved (it
writes its own ring and the control socket reads that one, on its own thread).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

#: name → (what it is, unit) of the signals the page knows; any other name is plotted as is.
SIGNALS: dict[str, tuple[str, str]] = {
    "error": ("tracking error e = q_d − q", "rad"),
    "q": ("joint positions q", "rad"),
    "q_ref": ("reference q_d", "rad"),
    "qd": ("joint velocities q̇", "rad/s"),
    "torque": ("joint torques τ", "N m"),
    "torque_commanded": ("torques the controller asked for", "N m"),
    "state": ("controller state", ""),
    "lateness": ("servo-cycle lateness", "s"),
    "tool": ("tool position p", "m"),
}


def decimate(t: np.ndarray, y: np.ndarray, max_points: int) -> tuple[np.ndarray, np.ndarray]:
    """At most ``max_points`` samples of (t (k,), y (k, m)): every s-th sample, the newest kept
    (s = ⌈k / max_points⌉), so the plotted line ends at the newest value."""
    k = t.shape[0]
    if k <= max_points:
        return t, y
    s = -(-k // max_points)
    idx = np.arange(k - 1, -1, -s)[::-1]
    return t[idx], y[idx]


@dataclass
class Window:
    """A copy of a signal's samples: ``t`` (k,), ``values`` (k, m), channel ``labels``."""

    t: np.ndarray
    values: np.ndarray
    labels: list[str]


class SignalBuffer:
    """A ring of the newest ``capacity`` samples of some signals, one writer and any readers.

    Parameters
    ----------
    widths : dict name → int
        The channels of each signal (n for a per-joint signal).
    capacity : int
        Samples kept (the plots' history).
    labels : dict name → list of str, optional
        Channel names (default ``name[1]``, ``name[2]``, …).
    """

    def __init__(self, widths: dict[str, int], capacity: int = 20000, labels=None):
        self.capacity = int(capacity)
        self.widths = dict(widths)
        self.labels = {
            name: list((labels or {}).get(name) or [f"{name}[{i + 1}]" for i in range(w)])
            for name, w in self.widths.items()
        }
        self._t = np.full(self.capacity, np.nan)
        self._data = {name: np.full((self.capacity, w), np.nan) for name, w in self.widths.items()}
        self.count = 0  # samples written, absolute
        self._lock = threading.Lock()

    def append(self, t, values: dict[str, np.ndarray]) -> None:
        """Samples at times t (k,), ``values[name]`` (k, width); missing signals are NaN."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = t.shape[0]
        if k == 0:
            return
        if k > self.capacity:
            t = t[-self.capacity :]
            values = {name: np.asarray(v)[-self.capacity :] for name, v in values.items()}
            k = self.capacity
        with self._lock:
            idx = np.arange(self.count, self.count + k) % self.capacity
            self._t[idx] = t
            for name, store in self._data.items():
                v = values.get(name)
                store[idx] = np.nan if v is None else np.asarray(v, dtype=float).reshape(k, -1)
            self.count += k

    def latest(self, name: str) -> np.ndarray | None:
        """The newest sample of one signal (width,), or None before the first."""
        with self._lock:
            if self.count == 0:
                return None
            return self._data[name][(self.count - 1) % self.capacity].copy()

    def window(self, name: str, seconds: float | None = None, max_points: int = 600) -> Window:
        """The samples of the last ``seconds`` (all kept when None), decimated to at most
        ``max_points``, oldest first."""
        with self._lock:
            k = min(self.count, self.capacity)
            idx = np.arange(self.count - k, self.count) % self.capacity
            t = self._t[idx]
            y = self._data[name][idx]
        if seconds is not None and t.size:
            keep = t >= t[-1] - seconds
            t, y = t[keep], y[keep]
        t, y = decimate(t, y, max_points)
        return Window(t, y, self.labels[name])
