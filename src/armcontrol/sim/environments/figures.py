"""Figures of contact runs: the force on the environment, the sensor's reading, the penetration.

Each function returns a :class:`matplotlib.figure.Figure` (Agg canvas, no pyplot state) and,
given ``path``, writes it; matplotlib is imported inside, as in :mod:`armcontrol.sim.figures`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _figure(rows: int, *, height: float = 2.4, width: float = 8.0):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, max(3.0, height * rows)), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, list(fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0])


def _save(fig, path, dpi: int):
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=dpi)
    return fig


def contact_figure(log, path=None, *, directions=None, title: str = "", dpi: int = 120):
    """Forces along ``directions`` ({label: world direction}, default x, y, z) — the true force
    on the environment (solid) and the sensor's reading (dashed) — and each environment's
    penetration δ [mm] with the contact intervals shaded."""
    directions = directions or {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
    fig, (ax_f, ax_p) = _figure(2)
    for label, d in directions.items():
        true, read = log.along(d)
        (line,) = ax_f.plot(log.t, true, label=f"f·{label} (true)")
        if not np.allclose(true, read):
            ax_f.plot(log.t, read, "--", color=line.get_color(), lw=0.9,
                      label=f"f·{label} (sensor)")  # fmt: skip
    ax_f.set_ylabel("force on environment [N]")
    ax_f.legend(loc="best", fontsize=8)
    ax_f.grid(True, alpha=0.3)
    for j, name in enumerate(log.names):
        ax_p.plot(log.t, 1e3 * log.penetration[:, j], label=f"δ {name}")
        inside = log.in_contact[:, j]
        if inside.any() and not inside.all():
            ax_p.fill_between(log.t, 0, 1, where=inside, transform=ax_p.get_xaxis_transform(),
                              alpha=0.1, step="mid")  # fmt: skip
    ax_p.axhline(0.0, color="k", lw=0.6)
    ax_p.set_ylabel("penetration [mm]")
    ax_p.set_xlabel("t [s]")
    ax_p.legend(loc="best", fontsize=8)
    ax_p.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return _save(fig, path, dpi)


def series_figure(panels, path=None, *, title: str = "", dpi: int = 120):
    """One axes per panel: ``panels`` is a list of (ylabel, {label: (t, y)}) (or with a style:
    (t, y, fmt)); for comparisons across runs and environments."""
    fig, axes = _figure(len(panels))
    for ax, (ylabel, series) in zip(axes, panels, strict=True):
        for label, data in series.items():
            t, y, *fmt = data
            ax.plot(t, y, *(fmt or ["-"]), label=label, lw=1.0)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    if title:
        fig.suptitle(title)
    return _save(fig, path, dpi)


def path_figure(paths, surfaces=(), path=None, *, title: str = "", limits=None, dpi: int = 120):
    """Tool paths in the x–y plane ({label: (N, 3) points}) with the surfaces' traces
    ({label: (M, 2) points})."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.5, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for label, pts in dict(surfaces).items():
        ax.plot(pts[:, 0], pts[:, 1], "k-", lw=2.0, alpha=0.5, label=label)
    for label, pts in paths.items():
        ax.plot(pts[:, 0], pts[:, 1], lw=1.0, label=label)
        ax.plot(pts[0, 0], pts[0, 1], "o", ms=4)
    if limits is not None:
        ax.set_xlim(limits[0])
        ax.set_ylim(limits[1])
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if title:
        ax.set_title(title)
    return _save(fig, path, dpi)


__all__ = ["contact_figure", "path_figure", "series_figure"]
