"""Figures of an example's runs, one folder per run, named after the run."""

from __future__ import annotations

import re
from pathlib import Path


def slug(name: str) -> str:
    """A run name as a portable file name: "Slotine–Li, K = 10" → "slotine_li_k_10"."""
    return re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_").lower() or "run"


def write_run_figures(results: dict, out_dir, robot) -> list[Path]:
    """Every figure of :func:`armcontrol.sim.figures.save_all` for each run, into
    ``out_dir/<slug(run name)>/``; returns the files written."""
    from ..sim.figures import save_all

    files: list[Path] = []
    for name, result in results.items():
        files += save_all(result, Path(out_dir) / slug(name), robot)
    return files


__all__ = ["slug", "write_run_figures"]
