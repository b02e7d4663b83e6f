"""The digital closed loop of app. B in compiled code, for any law kernel and any plant kernel.

Per sample k, in app. B's order (the Python sample loop, :mod:`.python_loop`, takes the same
steps with the same kernels):

1. the plant's outputs at t_k, read through the sensors (:func:`~.sensors.sense`: quantization,
   noise, measured or filtered-difference velocity) and the error filter;
2. the law, once: (u_k, z_out) = law(t_k, T, measured, reference_k, z_k, params, work);
3. delay, rate limit and saturation (:func:`~.actuation.actuate`); the result is held over
   [t_k, t_{k+1}) (zero-order hold); the sample is logged;
4. the internal state advances: z_{k+1} = z_k + T z_out (``update="rate"``) or z_out
   (``"next"``); a law that reads q̈ gets the plant's q̈ under u_k in a second call; a law
   that advances z in place (``in_place``, e.g. a delay line as a ring buffer) did so in step 2
   (z_k's logged entries are logged before the call, and only its logged entries are checked
   against the bound: :mod:`armcontrol.control.law`);
5. the plant's ``advance``: ``substeps`` RK4 steps of T/substeps.

The loop names no controller and no plant: it takes the law and the plant's three kernels as
numba first-class functions of fixed signatures (:mod:`armcontrol.control.law`,
:mod:`armcontrol.sim.plants.base`), so it is compiled once, cached on disk, and shared by every
law and plant. Its other arguments are a few typed records (:mod:`.loop_parts`).
"""

from __future__ import annotations

import numpy as np
from numba import types

from ..control.law import LAW_TYPE, Measured
from ..jit import compile_elsewhere, compile_notice, kernel
from .actuation import ACTUATION_ARGS_TYPE, actuate
from .interrupt import armed, interrupted, stop_requested
from .loop_parts import (
    DATA_TYPE,
    INPUTS_TYPE,
    LOG_TYPE,
    LOOP_SETTINGS_TYPE,
)
from .plants.base import ADVANCE_TYPE, DERIVATIVE_TYPE, OUTPUTS_TYPE
from .sensors import SENSOR_ARGS_TYPE, filter_reference, sense

#: Status codes of :func:`run_samples`.
OK, TORQUE_NOT_FINITE, DIVERGED, BAD_TORQUE_SHAPE, BAD_STATE_SHAPE = 0, 1, 2, 3, 4

_A1 = types.float64[::1]
_I = types.int64
SIGNATURE = types.UniTuple(_I, 2)(
    LAW_TYPE, DATA_TYPE, DERIVATIVE_TYPE, ADVANCE_TYPE, OUTPUTS_TYPE, DATA_TYPE,
    LOOP_SETTINGS_TYPE, SENSOR_ARGS_TYPE, _A1, ACTUATION_ARGS_TYPE, _I, _I, INPUTS_TYPE,
    _A1, _A1, _A1, _A1, LOG_TYPE, _I,
)  # fmt: skip


def _run_samples(
    law, law_data, derivative, advance, outputs, plant_data, settings, sensor_args,
    sensor_state, actuation, k0, k1, inputs, x, x_new, z, z_new, log, row0,
):  # fmt: skip
    """Samples k0 … k1−1 of the digital loop; x (plant) and z (law) hold the state at t_k0 and
    are advanced in place.

    Sample k is logged in row k − row0 of ``log`` (its integration steps in rows
    (k − row0)·substeps … of ``log.trace``): row0 = 0 for a log of the whole run; a log of one
    chunk (:func:`~.loop_parts.chunk_log`) has row0 = k0 − H, its first H rows holding the
    torques of the H samples before k0 (zeros before the run starts), which the delay and the
    rate limit read.

    Returns (status, k): (OK, k1) when all ran; (TORQUE_NOT_FINITE, k) when the torque at
    sample k is not finite; (DIVERGED, k) when the plant state after sample k (left in
    ``x_new``) or the law state (``z_new``) is NaN/Inf or beyond the bound; (BAD_TORQUE_SHAPE
    or BAD_STATE_SHAPE, k) when the law returned an array of the wrong length.
    """
    T = settings.period
    m = x.shape[0]
    p = z.shape[0]
    logged = log.controller_state.shape[1]
    in_place = settings.update == 3
    checked = logged if in_place else p
    n = log.q.shape[1]
    rows = inputs.reference.shape[1]
    pos = np.empty(n)
    vel = np.empty(n)
    nan = np.full(n, np.nan)
    qdd = np.empty(n)
    u = np.empty(n)
    law_ref = np.empty((rows, n))
    noisy_p = inputs.position_noise.shape[0] > 1
    noisy_v = inputs.velocity_noise.shape[0] > 1
    varying = inputs.disturbance.shape[0] > 1
    trace_on = log.trace.shape[0] > 0
    no_trace = log.trace[0:0]
    for k in range(k0, k1):
        r = k - k0
        row = k - row0
        t = k * T
        ref = inputs.reference[r]
        # 1. sensors
        plant_out = outputs(t, x, plant_data.params, plant_data.work)
        sense(
            k, T, sensor_args, plant_out.q, plant_out.qd,
            inputs.position_noise[r if noisy_p else 0], inputs.velocity_noise[r if noisy_v else 0],
            sensor_state, pos, vel,
        )  # fmt: skip
        for j in range(rows):
            for i in range(n):
                law_ref[j, i] = ref[j, i]
        filter_reference(k, T, sensor_args, ref[0], ref[1], sensor_state, law_ref[1])
        meas = Measured(pos, vel, nan, plant_out.force, plant_out.current, plant_out.extra)
        for i in range(logged):  # z_k, before an in-place law advances it
            log.controller_state[row, i] = z[i]
        # 2. the law, once per sample
        tau, z_out = law(t, T, meas, law_ref, z, law_data.params, law_data.work)
        if tau.shape[0] != n:
            return BAD_TORQUE_SHAPE, k
        if z_out.shape[0] != p:
            return BAD_STATE_SHAPE, k
        for i in range(n):
            log.torque_commanded[row, i] = tau[i]
        if settings.update == 1:
            for i in range(p):
                z_new[i] = z[i] + T * z_out[i]
        elif settings.update == 2:
            for i in range(p):
                z_new[i] = z_out[i]
        elif in_place:  # z is z_{k+1} already: its logged entries, for the check below
            for i in range(logged):
                z_new[i] = z[i]
        # 3. delay, rate limit, saturation; log the sample
        actuate(row, actuation, log.torque_commanded, log.torque, u)
        log.t[row] = t
        for i in range(m):
            log.state[row, i] = x[i]
        for i in range(n):
            log.q[row, i] = plant_out.q[i]
            log.qd[row, i] = plant_out.qd[i]
            log.q_measured[row, i] = pos[i]
            log.qd_measured[row, i] = vel[i]
            log.q_ref[row, i] = ref[0, i]
            log.qd_ref[row, i] = ref[1, i]
            log.qdd_ref[row, i] = ref[2, i]
            log.torque[row, i] = u[i]
        for i in range(n):
            if not np.isfinite(u[i]):
                return TORQUE_NOT_FINITE, k
        if k == settings.last:
            return OK, k1
        dist = inputs.disturbance[r if varying else 0]
        # 4. a law that reads q̈: the plant's, under the torque just applied
        if settings.needs_acceleration and settings.update != 0:
            dx = derivative(t, x, u, dist[0], plant_data.params, plant_data.work)
            o = settings.acc_offset
            for i in range(n):
                qdd[i] = dx[o + i]
            meas = Measured(pos, vel, qdd, plant_out.force, plant_out.current, plant_out.extra)
            _, z_out = law(t, T, meas, law_ref, z, law_data.params, law_data.work)
            if z_out.shape[0] != p:
                return BAD_STATE_SHAPE, k
            for i in range(p):
                z_new[i] = z[i] + T * z_out[i] if settings.update == 1 else z_out[i]
        # 5. the plant over one period
        for i in range(m):
            x_new[i] = x[i]
        s = settings.substeps
        trace = log.trace[row * s : (row + 1) * s] if trace_on else no_trace
        advance(
            derivative, t, x_new, u, dist, settings.h, s, plant_data.params, plant_data.work,
            trace,
        )  # fmt: skip
        for i in range(m):
            xi = x_new[i]
            if not np.isfinite(xi) or abs(xi) > settings.bound:
                return DIVERGED, k
        for i in range(checked):
            zi = z_new[i]
            if not np.isfinite(zi) or abs(zi) > settings.bound:
                return DIVERGED, k
        for i in range(m):
            x[i] = x_new[i]
        if not in_place:
            for i in range(p):
                z[i] = z_new[i]
    return OK, k1


_compiled: list = []


def run_samples():
    """The compiled loop (compiled on first use, then loaded from the disk cache)."""
    if not _compiled:
        _compiled.append(kernel(_run_samples, signature=SIGNATURE))
    return _compiled[0]


# --- the Python side: inputs in chunks, the compiled loop over each, the result -------------
CHUNK = 1000  # samples per compiled call when progress is shown or a disturbance is sampled


def run_digital(
    plant, controller, law, reference, duration, x0, T, substeps, sensors, actuation, bound,
    progress=None, log_substeps=False, every=1, writer=None,
):  # fmt: skip
    """The digital run of :func:`~armcontrol.sim.simulate` with ``law`` (the controller's
    compiled law) on ``plant``'s kernels, all in compiled code.

    Every sample is computed; every ``every``-th (and the last) is kept, in memory or appended
    to ``writer``'s file (:class:`~.sample_log.SampleLog`).

    Raises :class:`~.loop_parts.SimulationError` with the partial result when the torque is
    not finite or the state diverges, and :class:`~armcontrol.control.law.LawError` when the
    law returns arrays of the wrong length.
    """
    from ..control.law import LawError
    from .loop_parts import (
        Data,
        Inputs,
        LoopSettings,
        SimulationError,
        diverged,
        sample_disturbance,
        sample_reference,
        update_code,
    )
    from .result import digital_run_info
    from .sample_log import SampleLog
    from .sensors import draw_noise

    N = periods(duration, T)
    n = plant.n
    m = x0.size
    pk = plant._kernels()
    kernels = (law.kernel, pk.derivative, pk.advance, pk.outputs)
    with compile_notice(f"the law {law.label}, the plant and the simulation loop", kernels=kernels):
        cold = not pk.compiled_here() and not pk.in_disk_cache()
        plant_side = compile_elsewhere(pk.compile, needed=cold)  # a first run: on another core
        law.compile()
        loop = run_samples()
        plant_side.join()
        pk.compile()
    order = law.reference_order
    ref0 = reference(0.0, order) if order else reference(0.0)
    z0 = _initial_state(controller, plant, x0, ref0, law.state_size)
    info = digital_run_info(
        period=T, substeps=substeps, method="rk4", duration=duration, controller=controller,
        actuation=actuation, sensors=sensors, loop="compiled", plant=plant, every=every,
    )  # fmt: skip
    rows = N + 1
    store = SampleLog(
        rows, n, m, law.logged_state, every=every, delay=actuation.delay, writer=writer,
        substeps=substeps if log_substeps else 0, chunk=CHUNK, period=T,
    )  # fmt: skip
    log = store.log
    if writer is not None:
        writer.start(n, m, law.logged_state, controller.state_names(), plant, info,
                     substeps=store.substeps)  # fmt: skip
    h = T / substeps
    settings = LoopSettings(
        float(T), float(h), int(substeps), int(N), float(bound), update_code(law),
        int(law.needs_acceleration), int(pk.acceleration_offset),
    )  # fmt: skip
    law_data = Data(law.params, law.work())
    plant_data = Data(pk.params, pk.work())
    rng = np.random.default_rng(sensors.seed)
    sensor_state = np.zeros(4 * n)
    act = actuation.args(n, T)
    x = np.array(x0, dtype=float)
    x_new = np.empty(m)
    z = z0.copy()
    z_new = z0.copy()
    one_chunk = progress is None and plant.disturbance is None and not armed()
    chunk = store.chunk_size(one_chunk)

    def result(count):
        store.finish(count, info)
        return store.result(count, controller.state_names(), info, plant)

    for k0 in range(0, rows, chunk):
        k1 = min(rows, k0 + chunk)
        times = np.arange(k0, k1) * T
        pos, vel = draw_noise(rng, sensors, k1 - k0, n)
        inputs = Inputs(
            sample_reference(reference, times, n, order), pos, vel,
            sample_disturbance(plant, times[: min(k1, N) - k0], h, substeps),
        )  # fmt: skip
        status, k = loop(
            law.kernel, law_data, pk.derivative, pk.advance, pk.outputs, plant_data, settings,
            sensors.args(), sensor_state, act, k0, k1, inputs, x, x_new, z, z_new, log,
            store.row0(k0),
        )  # fmt: skip
        done = k + 1 if status in (TORQUE_NOT_FINITE, DIVERGED) else k1
        if status in (BAD_TORQUE_SHAPE, BAD_STATE_SHAPE):
            done = k
        if status == TORQUE_NOT_FINITE:
            bad_torque = log.torque_commanded[k - store.row0(k0)].copy()
        store.keep(k0, min(done, rows))
        if progress is not None:
            for j in range(k0, min(done, rows)):
                progress(j, N)
        if status == OK:
            if k1 < rows and stop_requested():  # Ctrl-C: stop at this chunk's end
                raise interrupted(info, (k1 - 1) * T, k1, result)
            continue
        t = k * T
        if status == TORQUE_NOT_FINITE:
            info["status"] = f"stopped at t = {t:.6g} s: the controller's torque is not finite"
            raise SimulationError(
                f"simulation stopped at t = {t:.6g} s (sample {k}): the controller returned a "
                f"torque that is NaN or infinite: {bad_torque}",
                result(k + 1),
            )
        if status == DIVERGED:
            checked = z_new[: law.logged_state] if law.in_place else z_new
            why = diverged(x_new, bound) or diverged(checked, bound)
            info["status"] = f"stopped at t = {t + T:.6g} s: {why}"
            raise SimulationError(
                f"simulation stopped at t = {t + T:.6g} s (after sample {k}): {why}; the result "
                f"holds the {k + 1} samples before it",
                result(k + 1),
            )
        what = "torque" if status == BAD_TORQUE_SHAPE else "state output"
        size = n if status == BAD_TORQUE_SHAPE else law.state_size
        raise LawError(
            f"law {law.label} returned a {what} of the wrong length at t = {t:.6g} s "
            f"(it must have {size} entries)"
        )
    return result(rows)


def periods(duration: float, T: float) -> int:
    """N with N·T = duration, or a ValueError."""
    N = int(round(duration / T))
    if abs(N * T - duration) > 1e-9 * duration:
        raise ValueError(f"duration {duration} s is not a whole number of periods T = {T} s")
    return N


def _initial_state(controller, plant, x0, ref0, p):
    """The controller's state at t = 0, asked with the plant's exact outputs at x0."""
    z0 = np.asarray(controller.initial_state(0.0, plant.measure(x0), ref0), dtype=float)
    if z0.shape != (p,):
        raise ValueError(
            f"{type(controller).__name__}'s initial state has shape {z0.shape}, its law needs "
            f"({p},)"
        )
    return np.ascontiguousarray(z0)
