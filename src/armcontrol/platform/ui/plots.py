"""Live plots: a viser uPlot chart per signal, fed from a :class:`~.signals.Window`."""

from __future__ import annotations

import numpy as np

from .signals import SIGNALS, Window

#: Series colours (one per channel, cycled).
PALETTE = ("#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")  # fmt: skip


def _series(labels):
    out: list[dict[str, object]] = [{"label": "t [s]"}]
    for i, label in enumerate(labels):
        out.append({"label": label, "stroke": PALETTE[i % len(PALETTE)], "width": 1.5})
    return tuple(out)


def _empty(m: int):
    return tuple(np.zeros(2) for _ in range(m + 1))


class SignalPlot:
    """One chart in a GUI container (``server.gui`` or a client's ``client.gui``).

    The chart's channels are fixed at creation (a signal's labels); :meth:`show` replaces its
    data with a window of samples (NaN samples are gaps).
    """

    def __init__(self, gui, name: str, labels: list[str], *, height: int = 220):
        what, unit = SIGNALS.get(name, (name, ""))
        self.name = name
        self.labels = list(labels)
        self.title = f"{what} [{unit}]" if unit else what
        self.handle = gui.add_uplot(
            data=_empty(len(self.labels)),
            series=_series(self.labels),
            title=self.title,
            scales={"x": {"time": False, "auto": True}, "y": {"auto": True}},
            legend={"show": True, "live": False},
            height=height,
        )
        self.points = 0  # samples in the data last sent

    def show(self, window: Window) -> None:
        t = np.asarray(window.t, dtype=float)
        y = np.asarray(window.values, dtype=float).reshape(t.shape[0], -1)
        m = len(self.labels)
        if t.shape[0] < 2:  # nothing to draw yet: an empty chart
            t0 = float(t[0]) if t.shape[0] else 0.0
            self.handle.data = (np.array([t0, t0 + 1e-9]),
                                *(np.full(2, np.nan) for _ in range(m)))  # fmt: skip
            self.points = int(t.shape[0])
            return
        cols = [y[:, i] if i < y.shape[1] else np.full(t.shape[0], np.nan) for i in range(m)]
        self.handle.data = (t, *cols)
        self.points = int(t.shape[0])

    def remove(self) -> None:
        self.handle.remove()
