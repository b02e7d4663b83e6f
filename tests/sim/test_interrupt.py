"""A stop request (Ctrl-C inside `stop_on_interrupt`) ends every loop at a sample boundary with
the partial result, which is exactly the first samples of the uninterrupted run (issue 12)."""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

from armcontrol.control import ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, SimulationInterrupted, simulate, stop_on_interrupt
from armcontrol.sim.interrupt import armed, request_stop, stop_requested
from armcontrol.sim.result import ARRAYS
from armcontrol.trajectory import Sinusoid

ROBOT = get("two_link")
SINE = Sinusoid.create(np.array([0.3, -0.2]), 0.4, 2.0)
DURATION = 2.0


class StopAfter:
    """The reference, asking the run to stop once it is sampled beyond ``t_stop``."""

    def __init__(self, t_stop: float):
        self.t_stop = t_stop

    def __call__(self, t, order=0):
        if t > self.t_stop:
            request_stop()
        return SINE(t)


SETTINGS = {
    "digital-compiled": dict(period=1e-3),
    "digital-python": dict(period=1e-3, compiled=False),
    "continuous-rk4": dict(output_interval=1e-3),
    "continuous-RK45": dict(output_interval=1e-3, method="RK45"),
    "continuous-python": dict(output_interval=1e-3, compiled=False),
}


@pytest.mark.slow
@pytest.mark.parametrize("settings", SETTINGS.values(), ids=SETTINGS.keys())
def test_a_stop_request_ends_the_run_with_the_first_samples_of_the_full_run(settings):
    controller = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    full = simulate(RigidArm(ROBOT), controller, SINE, DURATION, **settings)
    with stop_on_interrupt():
        assert armed()
        with pytest.raises(SimulationInterrupted) as stopped:
            simulate(RigidArm(ROBOT), controller, StopAfter(1.2), DURATION, **settings)
    assert not stop_requested() and not armed()  # the request is forgotten on exit
    part = stopped.value.result
    assert 1 < len(part) < len(full)
    assert part.info["status"] == f"interrupted at t = {part.t[-1]:.6g} s"
    assert f"at t = {part.t[-1]:.6g} s" in str(stopped.value)
    assert not part.completed
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[: len(part)])


def test_ctrl_c_asks_once_then_aborts(capsys):
    before = signal.getsignal(signal.SIGINT)  # (SIG_IGN in a job started in the background)
    with stop_on_interrupt():
        os.kill(os.getpid(), signal.SIGINT)  # the first: a request, and one line
        assert stop_requested()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)  # the second: abort
            time.sleep(1.0)  # (the handler runs here, at once)
    assert capsys.readouterr().err.count("Ctrl-C: stopping the simulation") == 1
    assert signal.getsignal(signal.SIGINT) is before  # the handler it found is back


def test_outside_stop_on_interrupt_a_run_is_one_compiled_call(monkeypatch):
    """No request can come: the digital loop keeps its single compiled call (no chunks)."""
    import armcontrol.sim.digital_loop as loop

    calls = []
    original = loop.run_samples

    def counting():
        kernel = original()

        def call(*args):
            calls.append(args[10:12])  # k0, k1
            return kernel(*args)

        return call

    monkeypatch.setattr(loop, "run_samples", counting)
    controller = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    simulate(RigidArm(ROBOT), controller, SINE, 3.0, period=1e-3)
    assert calls == [(0, 3001)]
    calls.clear()
    with stop_on_interrupt():
        simulate(RigidArm(ROBOT), controller, SINE, 3.0, period=1e-3)
    assert calls[0] == (0, loop.CHUNK) and len(calls) == 4
