"""The sampled-data simulator: the book's TRESP (app. B, §4.3).

Digital mode (``period=T``), per sample k, in app. B's order:

1. the sensors read the plant at t_k = kT (quantization, noise, velocity filter: "filtering
   after" the previous integration step);
2. the controller is called once: u_k = torque(t_k, measurement, reference, z_k)
   ("DIG before the RK call");
3. delay, rate limit and saturation act on u_k; the result is held over [t_k, t_{k+1})
   (zero-order hold);
4. the controller state advances, z_{k+1} = discrete_update(…, T);
5. the plant is integrated over one period by ``substeps`` RK4 steps (T_R = T/substeps) or by
   a scipy solver.

Continuous mode (``period=None``): controller law and controller state are integrated with the
plant, the law evaluated at every integrator stage (Ex. 4.4-1's CTL inside F); samples are
logged every ``output_interval``. A digital run with an ``output_interval`` of k periods
computes every sample and keeps every k-th (:mod:`.sample_log`). With ``stream_to`` a run
(digital or continuous: the output grid is known ahead) writes its result file as it goes,
holding one chunk of samples.

Which loop runs: a controller with a compiled law (every built-in one, or a user's kernel, see
:mod:`armcontrol.control.law`) on a compiled plant runs wholly in compiled code
(:mod:`.digital_loop`, :mod:`.continuous_loop`); otherwise the controller's Python methods are
called once per sample (:mod:`.python_loop`). ``result.info["loop"]`` says which ran.

A run that produces NaN/Inf or leaves ``state_bound`` stops with :class:`SimulationError`,
which says when and why and carries the partial :class:`Result` (every sample computed so far).
A run whose log would not fit in this machine's memory is refused before it starts
(:func:`~.budget.check_budget`); inside :func:`~.interrupt.stop_on_interrupt` a Ctrl-C stops it
at a sample boundary with :class:`~.interrupt.SimulationInterrupted` (the partial result).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..control.base import Controller
from .actuation import Actuation
from .budget import check_budget
from .loop_parts import SimulationError, state_logging
from .plants.base import as_plant
from .result import Result
from .sample_log import SUBSTEPS_DECIMATED
from .sensors import Sensors

METHODS = ("rk4", "RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")

__all__ = ["METHODS", "SimulationError", "simulate", "why_not_compiled"]


def simulate(
    plant,
    controller: Controller,
    reference,
    duration: float,
    *,
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
    x0: ArrayLike | None = None,
    period: float | None = None,
    substeps: int = 5,
    method: str = "rk4",
    output_interval: float | None = None,
    sensors: Sensors | None = None,
    actuation: Actuation | None = None,
    state_bound: float = 1e6,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    progress=None,
    compiled: bool | None = None,
    log_substeps: bool = False,
    stream_to=None,
) -> Result:
    """Simulate ``controller`` driving ``plant`` along ``reference`` for ``duration`` seconds.

    Parameters
    ----------
    plant
        A plant of :mod:`armcontrol.sim.plants` (e.g. :class:`~armcontrol.sim.RigidArm`).
    controller : Controller
    reference : callable t ↦ Reference
        e.g. a :class:`~armcontrol.trajectory.Trajectory`.
    q0, qd0 / x0
        Initial joint state (default: the reference at t = 0, at rest), or a full plant state.
    period : float, optional
        Sample period T of a digital controller; None simulates the continuous-time law.
    substeps : int
        RK4 steps per sample period (digital) or per output interval (continuous).
    method : {"rk4", "RK45", "DOP853", "LSODA", ...}
        Fixed-step RK4, or a scipy ``solve_ivp`` method (tolerances ``rtol``, ``atol``).
    output_interval : float, optional
        Logging interval: in continuous mode (default 1 ms); in digital mode a whole number k
        of periods (default T): every sample is computed, every k-th (and the last) is kept,
        ⌈N/k⌉ + 1 rows. Metrics that need every sample are computed as the run goes
        (``info["every_sample"]``, used by :func:`~armcontrol.sim.metrics.summary`).
    sensors, actuation
        Sensor and actuator models (digital mode; continuous mode takes saturation only).
    state_bound : float
        Largest admissible |x_i| before the run is stopped as diverged.
    progress : callable(k, N), optional
        Called after every sample (e.g. a progress bar's update).
    compiled : bool, optional
        None (default): run the whole loop in compiled code when the controller has a
        compiled law and the plant is compiled, else the Python loop. False: always the
        Python loop (the controller's Python methods). True: the compiled loop, or an error
        saying why not.
    log_substeps : bool
        Digital mode, RK4: also keep the plant state at every integration step
        (``result.t_substeps``, ``result.state_substeps``), as app. B's TRESP shows x(t); in
        memory, or with ``stream_to`` in the file. Not with an ``output_interval`` longer
        than the period (:data:`~armcontrol.sim.sample_log.SUBSTEPS_DECIMATED` says why).
    stream_to : path, optional
        Write the result file (HDF5, :meth:`Result.save`'s layout) while the run goes on,
        digital or continuous, a chunk of samples at a time, instead of holding the log in
        memory (it is written under a temporary name and renamed when the run ends, however
        it ends); the returned result reads its arrays from that file as they are used
        (:class:`~armcontrol.sim.result.StoredResult`). A continuous run by a scipy method
        still holds its solution (the state at every output time) in memory.
    """
    _check_settings(duration, period, substeps, method, output_interval, state_bound)
    plant = as_plant(plant)
    sensors = sensors or Sensors()
    actuation = actuation or Actuation()
    order = getattr(controller, "reference_order", 0)
    ref0 = reference(0.0, order) if order else reference(0.0)
    if x0 is None:
        x0 = plant.initial_state(ref0.q if q0 is None else q0, qd0)
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (plant.state_size(),):
        raise ValueError(f"x0 must have {plant.state_size()} entries, got shape {x0.shape}")
    if log_substeps and (period is None or method != "rk4"):
        raise ValueError("log_substeps needs a digital run (a period T) with method 'rk4'")
    every = 1
    if period is not None:
        every = logged_every(period, output_interval)
        if log_substeps and every > 1:
            raise ValueError(SUBSTEPS_DECIMATED)
    step = period if period is not None else (output_interval or 1e-3)
    solution = 0  # numbers per output sample a scipy solver holds besides the log
    if period is None and method != "rk4":
        solution = x0.size + int(controller.state_size())
    check_budget(  # before anything is allocated: a run too large for this machine's memory
        duration, step, plant.n, x0.size, state_logging(controller)[0], digital=period is not None,
        trace_rows=int(round(duration / step)) * substeps if log_substeps else 0, every=every,
        streamed=stream_to is not None, solution=solution,
    )  # fmt: skip
    law = None
    if compiled is not False:
        why = why_not_compiled(plant, controller, method, period)
        if compiled and why:
            raise ValueError(f"compiled=True, but the compiled loop cannot run this: {why}")
        law = None if why else controller.compiled()
    if period is None:
        from .continuous_loop import check_continuous

        check_continuous(controller, sensors, actuation)
    from .result import ResultWriter

    writer = None if stream_to is None else ResultWriter(stream_to)
    try:
        return _run(
            plant, controller, law, reference, order, duration, x0, period, substeps, method,
            output_interval, sensors, actuation, state_bound, rtol, atol, progress,
            log_substeps, every, writer,
        )  # fmt: skip
    except SimulationError:
        raise  # (its partial result file is complete)
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise


def _run(
    plant, controller, law, reference, order, duration, x0, period, substeps, method,
    output_interval, sensors, actuation, state_bound, rtol, atol, progress, log_substeps, every,
    writer,
):  # fmt: skip
    """The loop that runs this job: digital or continuous, compiled or in Python."""
    if period is not None:
        if law is not None and method == "rk4":
            from .digital_loop import run_digital

            return run_digital(
                plant, controller, law, reference, duration, x0, period, substeps, sensors,
                actuation, state_bound, progress, log_substeps, every, writer,
            )  # fmt: skip
        from .python_loop import run_python

        return run_python(
            plant, controller, reference, order, duration, x0, period, substeps, method,
            sensors, actuation, state_bound, rtol, atol, progress, log_substeps, every, writer,
        )  # fmt: skip
    from .continuous_loop import run_continuous, run_continuous_python

    dt_out = output_interval or 1e-3
    if law is not None:
        return run_continuous(
            plant, controller, law, reference, duration, x0, dt_out, substeps, method,
            actuation, state_bound, rtol, atol, progress, writer,
        )  # fmt: skip
    return run_continuous_python(
        plant, controller, reference, order, duration, x0, dt_out, substeps, method, actuation,
        state_bound, rtol, atol, progress, writer,
    )  # fmt: skip


def logged_every(period: float, output_interval: float | None) -> int:
    """k = output_interval / T of a digital run (1 without an output_interval); a ValueError
    unless it is a whole number of periods ≥ 1."""
    if output_interval is None:
        return 1
    ratio = output_interval / period
    k = round(ratio) if math.isfinite(ratio) and ratio < 2**62 else 0
    if k < 1 or abs(k * period - output_interval) > 1e-9 * output_interval:
        raise ValueError(f"output_interval {interval_rule(period)}, got {output_interval!r}")
    return int(k)


def interval_rule(period: float) -> str:
    """What a digital run's output_interval must be (the API's and the TOML's words)."""
    return f"must be a whole number of periods (period = {period:g} s) in digital mode"


def why_not_compiled(plant, controller, method: str, period) -> str:
    """Why the compiled loop cannot run this job (a phrase), or "" when it can."""
    name = type(controller).__name__
    if not getattr(plant, "compiled", False):
        return f"the plant ({type(plant).__name__}) has a part written in Python"
    if not callable(getattr(controller, "compiled", None)):
        return f"{name} is not a Controller with a law kernel"
    if controller.compiled() is None:
        if controller.compiled_law() is not None:
            return f"{name} overrides the Python methods of its law"
        return f"{name} is written in Python (it has no law kernel)"
    if period is not None and method != "rk4":
        return f"method {method!r} is not the fixed-step RK4"
    return ""


def _check_settings(duration, period, substeps, method, output_interval, state_bound):
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be > 0 s, got {duration!r}")
    if period is not None and not (math.isfinite(period) and 0 < period <= duration):
        raise ValueError(f"period must be > 0 s and at most the duration, got {period!r}")
    if int(substeps) != substeps or substeps < 1:
        raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if output_interval is not None and not (math.isfinite(output_interval) and output_interval > 0):
        raise ValueError(f"output_interval must be > 0 s, got {output_interval!r}")
    if not state_bound > 0:
        raise ValueError(f"state_bound must be > 0, got {state_bound!r}")
