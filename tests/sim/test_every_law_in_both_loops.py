"""Every built-in controller runs compiled, and the compiled loop gives the Python loop's run.

The registry is ``tests/catalogue`` (one module per family); this test walks every subclass of
Controller defined in ``armcontrol.control`` and requires an example for each, so no controller
can be forgotten. Each example runs digitally with sensors (quantization, seeded noise), a
sample of delay, saturation and a disturbance, through both loops, and — for laws with a
continuous form — in continuous time through both; every logged array must agree to 1e-12 of
its scale. A controller that truly cannot be compiled is listed with its reason
(``NOT_COMPILED``), and the README says which and why.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import numpy as np
import pytest

import armcontrol.control
from armcontrol.control.base import Controller
from armcontrol.sim import Actuation, simulate
from armcontrol.sim.result import ARRAYS

from catalogue import all_examples

EXAMPLES, NOT_COMPILED = all_examples()


def builtin_controllers() -> set[type]:
    """Every concrete Controller subclass defined in armcontrol.control (all modules imported)."""
    for info in pkgutil.walk_packages(armcontrol.control.__path__, "armcontrol.control."):
        importlib.import_module(info.name)
    found, todo = set(), [Controller]
    while todo:
        cls = todo.pop()
        for sub in cls.__subclasses__():
            todo.append(sub)
            if sub.__module__.startswith("armcontrol.control.") and not inspect.isabstract(sub):
                found.add(sub)
    return found


def test_every_builtin_controller_has_an_example_or_a_reason():
    covered = {type(example.build()) for example in EXAMPLES}
    missing = builtin_controllers() - covered - set(NOT_COMPILED)
    names = sorted(f"{c.__module__}.{c.__name__}" for c in missing)
    assert not missing, f"controllers with no example in tests/catalogue: {names}"


def assert_same(a, b, tol=1e-12):
    assert len(a) == len(b)
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        if x.size:
            scale = max(1.0, float(np.nanmax(np.abs(x), initial=0.0)))
            np.testing.assert_allclose(x, y, rtol=0, atol=tol * scale, equal_nan=True, err_msg=name)


@pytest.mark.slow
@pytest.mark.parametrize("example", EXAMPLES, ids=lambda e: e.name)
def test_the_compiled_loop_gives_the_python_loops_digital_run(example):
    controller = example.build()
    assert controller.compiled() is not None, f"{example.name} has no compiled law"
    kw = dict(
        q0=example.q0, period=example.period, sensors=example.sensors,
        actuation=example.actuation or Actuation(delay=1),
    )  # fmt: skip
    a = simulate(example.plant(), controller, example.reference, example.duration,
                 compiled=False, **kw)  # fmt: skip
    b = simulate(example.plant(), controller, example.reference, example.duration,
                 compiled=True, **kw)  # fmt: skip
    assert (a.info["loop"], b.info["loop"]) == ("python", "compiled")
    assert b.completed
    assert np.abs(b.torque).max() > 0.0 and np.abs(b.q - b.q[0]).max() > 1e-4  # it moved
    assert_same(a, b)


CONTINUOUS = [e for e in EXAMPLES if e.continuous]


@pytest.mark.slow
@pytest.mark.parametrize("example", CONTINUOUS, ids=lambda e: e.name)
def test_the_compiled_loop_gives_the_python_loops_continuous_run(example):
    controller = example.build()
    kw = dict(q0=example.q0, output_interval=2e-3, substeps=2)
    a = simulate(example.plant(), controller, example.reference, example.duration,
                 compiled=False, **kw)  # fmt: skip
    b = simulate(example.plant(), controller, example.reference, example.duration,
                 compiled=True, **kw)  # fmt: skip
    assert (a.info["loop"], b.info["loop"]) == ("python", "compiled")
    assert_same(a, b)
