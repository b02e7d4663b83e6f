"""The packages' exports: every exported name resolves, and the book's misprinted designs are
not among them (they live beside the examples that show them failing, issue 11 item 5)."""

from __future__ import annotations

import importlib

import pytest

PACKAGES = [
    "armcontrol.control",
    "armcontrol.control.adaptive",
    "armcontrol.control.reduced_computation",
    "armcontrol.control.robust",
    "armcontrol.sim.batch",
    "armcontrol.sim.plants",
]


@pytest.mark.slow
@pytest.mark.parametrize("name", PACKAGES)
def test_every_export_resolves(name):
    package = importlib.import_module(name)
    missing = [n for n in package.__all__ if not hasattr(package, n)]
    assert not missing, f"{name} exports names it does not define: {missing}"
    assert len(set(package.__all__)) == len(package.__all__)


def test_misprints_are_not_exported():
    robust = importlib.import_module("armcontrol.control.robust")
    printed = [n for n in robust.__all__ if "printed" in n.lower()]
    assert not printed, f"control.robust exports the book's misprinted designs: {printed}"
    misprints = importlib.import_module("armcontrol.examples.chapter5_misprints")
    assert callable(misprints.printed_example_5_2_3) and callable(misprints.sugie_printed_k2)


def test_one_class_per_job_name():
    """config.Job (a checked job file) and sim.batch.BatchJob (a batch's nominal run)."""
    config, batch = (
        importlib.import_module(m) for m in ("armcontrol.config", "armcontrol.sim.batch")
    )
    assert "Job" in config.__all__ and "Job" not in batch.__all__
    assert batch.BatchJob is not config.Job
