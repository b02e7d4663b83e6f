"""Figures like the paper's Figs. 2–8: several cases of §4 overlaid.

(a) the tip path in 3-D against the reference, (b) joint torques, (c) joint errors (log scale,
so the paper's 1e-5 rad claims can be read off), (d) the tip position error. Plain matplotlib
``Figure`` objects on the Agg canvas (no pyplot state), written as PNG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .setup import CaseOutcome, tip_path


def _figure(rows: int, cols: int = 1, *, projection=None, width=8.0, height=2.4):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, max(3.2, height * rows)), layout="constrained")
    FigureCanvasAgg(fig)
    kw = {"subplot_kw": {"projection": projection}} if projection else {"sharex": True}
    return fig, fig.subplots(rows, cols, squeeze=False, **kw)


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=110)
    return path


def figure_set(outcomes: list[CaseOutcome], folder, stem: str, title: str) -> list[Path]:
    """Write ``{stem}_path.png``, ``_torques``, ``_joint_errors``, ``_tip_error`` to ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = []

    fig, ax = _figure(1, projection="3d", height=5.0, width=7.0)
    a = ax[0, 0]
    for k, o in enumerate(outcomes):
        actual, reference = tip_path(o.result)
        if k == 0:
            a.plot(*reference.T, "k--", lw=1.0, label="reference")
        a.plot(*actual.T, lw=1.0, label=o.case.name)
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_zlabel("z (m)")
    a.legend(fontsize=7)
    a.set_title(f"{title}: tip path", fontsize=8)
    files.append(_save(fig, folder / f"{stem}_path.png"))

    for kind in ("torques", "joint_errors"):
        fig, ax = _figure(3)
        for i in range(3):
            for o in outcomes:
                r = o.result
                if kind == "torques":
                    ax[i, 0].plot(r.t, r.torque[:, i], lw=0.8, label=o.case.name)
                    ax[i, 0].set_ylabel(f"τ{i + 1} (N m)")
                else:
                    ax[i, 0].semilogy(r.t, np.abs(r.error[:, i]) + 1e-12, lw=0.8, label=o.case.name)
                    ax[i, 0].set_ylabel(f"|e{i + 1}| (rad)")
            if kind == "joint_errors":
                for tol in (1e-3, 1e-5):
                    ax[i, 0].axhline(tol, color="gray", lw=0.6, ls=":")
        ax[0, 0].legend(fontsize=7)
        ax[0, 0].set_title(f"{title}: {kind.replace('_', ' ')}")
        ax[-1, 0].set_xlabel("t (s)")
        files.append(_save(fig, folder / f"{stem}_{kind}.png"))

    fig, ax = _figure(1)
    for o in outcomes:
        actual, reference = tip_path(o.result)
        err = np.linalg.norm(actual - reference, axis=1)
        ax[0, 0].semilogy(o.result.t, err + 1e-12, lw=0.8, label=o.case.name)
    ax[0, 0].set_ylabel("tip error (m)")
    ax[0, 0].set_xlabel("t (s)")
    ax[0, 0].legend(fontsize=7)
    ax[0, 0].set_title(f"{title}: tip position error")
    files.append(_save(fig, folder / f"{stem}_tip_error.png"))
    return files
