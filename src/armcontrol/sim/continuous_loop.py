"""Continuous-time control: the law and its state integrated with the plant (book §4.3).

The closed loop is one ODE in X = [x, z]: the plant's ẋ = f(t, x, u) with u = sat(τ(t, x, z))
evaluated at every integrator stage (ex. 4.4-1's CTL inside F), and the law's ż. For a compiled
law on a compiled plant its right-hand side is one kernel, :func:`closed_loop_rate`, which the
compiled fixed-step RK4 loop (:func:`run_continuous`) and scipy's ``solve_ivp`` (the other
methods) both call; a Python controller or plant runs the same ODE in Python
(:func:`run_continuous_python`). Samples are logged every ``output_interval``: the state, and
the law's torque at that instant, and the law's logged state entries (``logged_state``, all of
z unless the law declares fewer; an in-place law is digital only: :mod:`armcontrol.control.law`).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import types

from ..control.base import Measurement
from ..control.law import LAW_TYPE, Measured
from ..jit import compile_notice, kernel
from .actuation import ACTUATION_ARGS_TYPE
from .digital_loop import _initial_state
from .interrupt import armed, interrupted, stop_requested
from .loop_parts import (
    DATA_TYPE,
    INPUTS_TYPE,
    LOG_TYPE,
    Data,
    Inputs,
    SimulationError,
    diverged,
    sample_reference,
    state_logging,
)
from .plants.base import DERIVATIVE_TYPE, OUTPUTS_TYPE, rk4_python, stage_disturbance
from .python_loop import NotFinite, finite

_A1, _A2, _F, _I = types.float64[::1], types.float64[:, ::1], types.float64, types.int64

#: Settings of a continuous run: output interval, RK4 step h, steps per interval, index of the
#: last sample, state bound, plant state size, whether the law reads q̈ and where q̈ is in ẋ.
ContinuousSettings = namedtuple(
    "ContinuousSettings",
    ("interval", "h", "substeps", "last", "bound", "plant_size", "needs_acceleration",
     "acc_offset"),
)  # fmt: skip
CONTINUOUS_SETTINGS_TYPE = types.NamedTuple((_F, _F, _I, _I, _F, _I, _I, _I), ContinuousSettings)


@kernel
def _saturate(actuation, tau, u):
    n = u.shape[0]
    for i in range(n):
        ui = tau[i]
        if actuation.has_limit:
            lim = actuation.limit[i]
            ui = -lim if ui < -lim else (lim if ui > lim else ui)
        u[i] = ui


@kernel
def closed_loop_rate(
    law, law_data, derivative, outputs, plant_data, settings, actuation, t, X, ref, dist, dX,
    u_cmd, u,
):  # fmt: skip
    """dX ← [ẋ, ż] of the closed loop at (t, X), with ``ref`` the reference rows at t and
    ``dist`` τ_d at t; u_cmd, u ← the law's torque and the saturated torque applied. Returns
    False if the law returned arrays of the wrong length."""
    n = u.shape[0]
    m = settings.plant_size
    p = X.shape[0] - m
    x = X[:m]
    z = X[m:]
    out = outputs(t, x, plant_data.params, plant_data.work)
    nan = np.full(n, np.nan)
    meas = Measured(out.q, out.qd, nan, out.force, out.current, out.extra)
    tau, z_out = law(t, 0.0, meas, ref, z, law_data.params, law_data.work)
    if tau.shape[0] != n or z_out.shape[0] != p:
        return False
    for i in range(n):
        u_cmd[i] = tau[i]
    for i in range(p):
        dX[m + i] = z_out[i]
    _saturate(actuation, u_cmd, u)
    dx = derivative(t, x, u, dist, plant_data.params, plant_data.work)
    for i in range(m):
        dX[i] = dx[i]
    if settings.needs_acceleration and p:
        o = settings.acc_offset
        qdd = np.empty(n)
        for i in range(n):
            qdd[i] = dx[o + i]
        meas = Measured(out.q, out.qd, qdd, out.force, out.current, out.extra)
        _, z_out = law(t, 0.0, meas, ref, z, law_data.params, law_data.work)
        if z_out.shape[0] != p:
            return False
        for i in range(p):
            dX[m + i] = z_out[i]
    return True


RATE_SIGNATURE = types.boolean(
    LAW_TYPE, DATA_TYPE, DERIVATIVE_TYPE, OUTPUTS_TYPE, DATA_TYPE, CONTINUOUS_SETTINGS_TYPE,
    ACTUATION_ARGS_TYPE, _F, _A1, _A2, _A1, _A1, _A1, _A1,
)  # fmt: skip


def _run_continuous(
    law, law_data, derivative, outputs, plant_data, settings, actuation, k0, k1, inputs, X,
    log, row0,
):  # fmt: skip
    """Output samples k0 … k1−1 of a continuous run by fixed-step RK4 (``substeps`` steps per
    output interval ``period``); X = [x, z] advanced in place; sample k is logged in row
    k − row0 (a log of the whole run: row0 = 0; a chunk log: :mod:`.sample_log`).
    ``inputs.reference`` holds the reference at every stage time, row (k − k0)·(2·substeps + 1)
    + j for t_k + j·h/2.

    Returns (status, k): (0, k1), (2, k) when X at sample k is NaN/Inf or beyond the bound
    (not logged), (3, k) for a law output of the wrong length."""
    dt = settings.interval
    h = settings.h
    s = settings.substeps
    M = X.shape[0]
    n = log.q.shape[1]
    m = settings.plant_size
    stages = 2 * s + 1
    k1s = np.empty(M)
    k2s = np.empty(M)
    k3s = np.empty(M)
    dX = np.empty(M)
    Xs = np.empty(M)
    u_cmd = np.empty(n)
    u = np.empty(n)
    varying = inputs.disturbance.shape[0] > 1
    for k in range(k0, k1):
        r = k - k0
        t = k * dt
        for i in range(M):
            if not np.isfinite(X[i]) or abs(X[i]) > settings.bound:
                return 2, k
        base = r * stages
        dist = inputs.disturbance[r if varying else 0]
        dv = inputs.disturbance.shape[1] > 1
        ref = inputs.reference[base]
        if not closed_loop_rate(
            law, law_data, derivative, outputs, plant_data, settings, actuation, t, X, ref,
            dist[0], dX, u_cmd, u,
        ):  # fmt: skip
            return 3, k
        out = outputs(t, X[:m], plant_data.params, plant_data.work)
        row = k - row0
        log.t[row] = t
        for i in range(m):
            log.state[row, i] = X[i]
        for i in range(n):
            log.q[row, i] = out.q[i]
            log.qd[row, i] = out.qd[i]
            log.q_measured[row, i] = out.q[i]
            log.qd_measured[row, i] = out.qd[i]
            log.q_ref[row, i] = ref[0, i]
            log.qd_ref[row, i] = ref[1, i]
            log.qdd_ref[row, i] = ref[2, i]
            log.torque[row, i] = u[i]
            log.torque_commanded[row, i] = u_cmd[i]
        for i in range(log.controller_state.shape[1]):
            log.controller_state[row, i] = X[m + i]
        if k == settings.last:
            return 0, k1
        for j in range(s):
            ts = t + j * h
            a = base + 2 * j
            d0 = dist[2 * j if dv else 0]
            d1 = dist[2 * j + 1 if dv else 0]
            d2 = dist[2 * j + 2 if dv else 0]
            if j == 0:  # the logged evaluation at t_k is the first stage
                for i in range(M):
                    k1s[i] = dX[i]
            elif not closed_loop_rate(
                law, law_data, derivative, outputs, plant_data, settings, actuation, ts, X,
                inputs.reference[a], d0, k1s, u_cmd, u,
            ):  # fmt: skip
                return 3, k
            for i in range(M):
                Xs[i] = X[i] + 0.5 * h * k1s[i]
            if not closed_loop_rate(
                law, law_data, derivative, outputs, plant_data, settings, actuation,
                ts + 0.5 * h, Xs, inputs.reference[a + 1], d1, k2s, u_cmd, u,
            ):  # fmt: skip
                return 3, k
            for i in range(M):
                Xs[i] = X[i] + 0.5 * h * k2s[i]
            if not closed_loop_rate(
                law, law_data, derivative, outputs, plant_data, settings, actuation,
                ts + 0.5 * h, Xs, inputs.reference[a + 1], d1, k3s, u_cmd, u,
            ):  # fmt: skip
                return 3, k
            for i in range(M):
                Xs[i] = X[i] + h * k3s[i]
            if not closed_loop_rate(
                law, law_data, derivative, outputs, plant_data, settings, actuation, ts + h,
                Xs, inputs.reference[a + 2], d2, dX, u_cmd, u,
            ):  # fmt: skip
                return 3, k
            for i in range(M):
                X[i] += (h / 6.0) * (k1s[i] + 2.0 * k2s[i] + 2.0 * k3s[i] + dX[i])
    return 0, k1


RUN_SIGNATURE = types.UniTuple(_I, 2)(
    LAW_TYPE, DATA_TYPE, DERIVATIVE_TYPE, OUTPUTS_TYPE, DATA_TYPE, CONTINUOUS_SETTINGS_TYPE,
    ACTUATION_ARGS_TYPE, _I, _I, INPUTS_TYPE, _A1, LOG_TYPE, _I,
)  # fmt: skip
_compiled: dict = {}


def _get(name):
    """The compiled loop ("run") or the right-hand side callable from Python ("rate")."""
    if name not in _compiled:
        fn, sig = {"rate": (closed_loop_rate.py_func, RATE_SIGNATURE),
                   "run": (_run_continuous, RUN_SIGNATURE)}[name]  # fmt: skip
        _compiled[name] = kernel(fn, signature=sig)
    return _compiled[name]


# --- drivers ----------------------------------------------------------------------------------
CHUNK = 1000


def check_continuous(controller, sensors, actuation):
    """Refuse what continuous time cannot model, naming it."""
    from .sensors import Sensors

    if sensors != Sensors():
        raise ValueError(
            "continuous mode measures q and q̇ exactly; sensor models need a digital "
            "controller (give period=T)"
        )
    if actuation.delay or actuation.rate_limit is not None:
        raise ValueError("delay and rate limits need a digital controller (give period=T)")
    get = getattr(controller, "compiled", None)
    law = get() if callable(get) else None
    if not getattr(controller, "continuous", True) or (law is not None and not law.continuous):
        raise ValueError(f"{type(controller).__name__} is discrete by nature; give period=T")


def intervals(duration: float, dt: float) -> int:
    N = int(round(duration / dt))
    if abs(N * dt - duration) > 1e-9 * duration:
        raise ValueError(f"duration {duration} s is not a whole number of output intervals {dt} s")
    return N


def _info(dt_out, substeps, method, duration, controller, actuation, loop, plant):
    return dict(
        mode="continuous", plant=type(plant).__name__, input=plant.input_name,
        output_interval=dt_out, substeps=substeps, method=method, duration=duration,
        controller=type(controller).__name__, torque_limit=actuation.torque_limit, loop=loop,
        status="completed",
    )  # fmt: skip


def _sample_log(N, n, m, p, writer, controller, plant, info):
    """The run's :class:`~.sample_log.SampleLog` (every sample kept: the output grid is the
    log's), started on ``writer``'s file when streamed; and its ``result(count)``."""
    from .sample_log import SampleLog

    store = SampleLog(N + 1, n, m, p, writer=writer, chunk=CHUNK)
    names = controller.state_names()
    if writer is not None:
        writer.start(n, m, p, names, plant, info)

    def result(count):
        store.finish(count, info)
        return store.result(count, names, info, plant)

    return store, result


def run_continuous(
    plant, controller, law, reference, duration, x0, dt_out, substeps, method, actuation, bound,
    rtol, atol, progress=None, writer=None,
):  # fmt: skip
    """A continuous run of a compiled law on a compiled plant: the closed-loop right-hand side
    :func:`closed_loop_rate` in compiled code, integrated by the compiled RK4 loop (``rk4``)
    or by scipy's ``solve_ivp`` (the other methods). With a ``writer`` (``stream_to``) the
    samples go to its file a chunk at a time (the RK4 loop holds one chunk; a scipy method
    still holds its solution, the state at every output time)."""
    from ..control.law import LawError

    N = intervals(duration, dt_out)
    n = plant.n
    pk = plant._kernels()
    m = x0.size
    kernels = (law.kernel, pk.derivative, pk.outputs)
    what = f"the law {law.label}, the plant and the continuous-time loop"
    with compile_notice(what, kernels=kernels):
        law.compile()
        pk.compile()
        _get("run" if method == "rk4" else "rate")
    order = law.reference_order
    ref0 = reference(0.0, order) if order else reference(0.0)
    z0 = _initial_state(controller, plant, x0, ref0, law.state_size)
    info = _info(dt_out, substeps, method, duration, controller, actuation, "compiled", plant)
    h = dt_out / substeps
    settings = ContinuousSettings(
        float(dt_out), float(h), int(substeps), int(N), float(bound), int(m),
        int(law.needs_acceleration), int(pk.acceleration_offset),
    )  # fmt: skip
    law_data = Data(law.params, law.work())
    plant_data = Data(pk.params, pk.work())
    act = actuation.args(n, None)
    store, result = _sample_log(N, n, m, law.logged_state, writer, controller, plant, info)
    log = store.log
    X = np.concatenate([x0, z0])
    bad_law = LawError(f"law {law.label} returned a torque or state output of the wrong length")
    if method == "rk4":
        loop = _get("run")
        stages = 2 * substeps + 1
        offsets = 0.5 * h * np.arange(stages)
        one_chunk = progress is None and plant.disturbance is None and not armed()
        chunk = store.chunk_size(one_chunk)
        for k0 in range(0, N + 1, chunk):
            k1 = min(N + 1, k0 + chunk)
            times = np.arange(k0, k1) * dt_out
            stage_times = (times[:, None] + offsets[None, :]).ravel()
            refs = sample_reference(reference, stage_times, n, order)
            dist = np.zeros((1, 1, n))
            if plant.disturbance is not None:
                dist = np.stack(
                    [stage_disturbance(plant.disturbance, float(t), h, substeps, n) for t in times]
                )
            status, k = loop(
                law.kernel, law_data, pk.derivative, pk.outputs, plant_data, settings, act, k0,
                k1, Inputs(refs, np.zeros((1, n)), np.zeros((1, n)), dist), X, log,
                store.row0(k0),
            )  # fmt: skip
            store.keep(k0, k if status else k1)
            if progress is not None:
                for j in range(k0, k if status else k1):
                    progress(j, N)
            if not status and k1 <= N and stop_requested():  # Ctrl-C: stop at the chunk's end
                raise interrupted(info, (k1 - 1) * dt_out, k1, result)
            if status == 3:
                raise bad_law
            if status == 2:
                why = diverged(X, bound)
                info["status"] = f"stopped at t = {k * dt_out:.6g} s: {why}"
                raise SimulationError(
                    f"simulation stopped at t = {k * dt_out:.6g} s (sample {k}): {why}; the "
                    f"result holds the {k} samples before it",
                    result(k),
                )
        return result(N + 1)
    rate = _get("rate")

    def rhs(t, Y, log_row=None):
        ref = sample_reference(reference, np.array([t]), n, order)[0]
        d = stage_disturbance(plant.disturbance, float(t), 0.0, 0, n)[0]
        dY = np.empty(Y.size)
        u_cmd, u = np.empty(n), np.empty(n)
        ok = rate(
            law.kernel, law_data, pk.derivative, pk.outputs, plant_data, settings, act, float(t),
            np.ascontiguousarray(Y), ref, d, dY, u_cmd, u,
        )  # fmt: skip
        if not ok:
            raise bad_law
        return (dY, ref, u_cmd, u) if log_row else dY

    times = dt_out * np.arange(N + 1)
    states, failed, t_stop = _solve(rhs, X, duration, times, method, rtol, atol, bound)
    for k in range(N + 1):
        if k >= states.shape[0]:
            return _stopped(info, failed, t_stop, bound, k, result)
        Xk = np.ascontiguousarray(states[k])
        why = diverged(Xk, bound)
        if why:
            info["status"] = f"stopped at t = {times[k]:.6g} s: {why}"
            raise SimulationError(
                f"simulation stopped at t = {times[k]:.6g} s (sample {k}): {why}; the result "
                f"holds the {k} samples before it",
                result(k),
            )
        _, ref, u_cmd, u = rhs(times[k], Xk, log_row=True)
        out = plant.measure(Xk[:m])
        _write(log, store.row(k), times[k], Xk[:m], out.q, out.qd, out.q, out.qd, ref, u, u_cmd,
               Xk[m:])  # fmt: skip
        if progress is not None:
            progress(k, N)
    return result(N + 1)


def _write(log, k, t, x, q, qd, qm, qdm, ref, u, u_cmd, z):
    log.t[k] = t
    log.state[k] = x
    log.q[k], log.qd[k] = q, qd
    log.q_measured[k], log.qd_measured[k] = qm, qdm
    log.q_ref[k], log.qd_ref[k], log.qdd_ref[k] = ref[0], ref[1], ref[2]
    log.torque[k], log.torque_commanded[k] = u, u_cmd
    log.controller_state[k] = z[: log.controller_state.shape[1]]


def _solve(f, X, duration, times, method, rtol, atol, bound):
    """scipy's solve_ivp over the run, stopping at the bound; (states at ``times`` reached,
    why it failed or None, when it stopped)."""
    from scipy.integrate import solve_ivp  # here: scipy.integrate is slow to import

    def escape(t, Y):
        return bound - np.max(np.abs(Y)) if np.all(np.isfinite(Y)) else -1.0

    escape.terminal = True  # type: ignore[attr-defined]  # solve_ivp's event attributes
    # Ctrl-C: the step at which it was seen ends the run (a root at that instant)
    asked: list[float] = []

    def stop(t, Y):
        if not stop_requested():
            return 1.0
        if not asked:
            asked.append(t)
        return asked[0] - t

    stop.terminal = True  # type: ignore[attr-defined]
    failed = None
    try:
        sol = solve_ivp(
            finite(f), (0.0, duration), X, method=method, t_eval=times, rtol=rtol, atol=atol,
            events=(escape, stop),
        )  # fmt: skip
        states = sol.y.T
        t_stop = sol.t_events[0][0] if sol.t_events[0].size else sol.t[-1]
        if sol.status == -1:
            failed = f"the {method} solver failed: {sol.message}"
        elif sol.t_events[1].size and not sol.t_events[0].size:
            failed = INTERRUPTED
    except NotFinite as exc:
        # solve_ivp returns nothing then: integrate again up to the last sample before it
        failed = f"the state derivative became NaN or infinite at t = {exc.t:.6g} s"
        t_stop, keep = exc.t, times[times < exc.t]
        states = X[None, :]
        if keep.size > 1:
            try:
                states = solve_ivp(
                    finite(f), (0.0, keep[-1]), X, method=method, t_eval=keep, rtol=rtol,
                    atol=atol,
                ).y.T  # fmt: skip
            except NotFinite:
                pass
    return states, failed, t_stop


INTERRUPTED = "interrupted"


def _stopped(info, failed, t_stop, bound, k, result):
    if failed == INTERRUPTED:
        raise interrupted(info, float(info["output_interval"]) * (k - 1), k, result)
    why = failed or f"|state| reached state_bound = {bound:g} (or became NaN)"
    info["status"] = f"stopped at t = {t_stop:.6g} s: " + (failed or "the state left state_bound")
    raise SimulationError(
        f"simulation stopped at t = {t_stop:.6g} s: {why}; the result holds the {k} samples "
        "before it",
        result(k),
    )


def run_continuous_python(
    plant, controller, reference, order, duration, x0, dt_out, substeps, method, actuation,
    bound, rtol, atol, progress=None, writer=None,
):  # fmt: skip
    """A continuous run with the controller's (or the plant's) Python methods (``writer``: as
    :func:`run_continuous`)."""
    N = intervals(duration, dt_out)
    n = plant.n
    m = x0.size
    ref0 = reference(0.0, order) if order else reference(0.0)
    z0 = _initial_state(controller, plant, x0, ref0, controller.state_size())
    s = z0.size
    info = _info(dt_out, substeps, method, duration, controller, actuation, "python", plant)
    p = state_logging(controller)[0]
    store, result = _sample_log(N, n, m, p, writer, controller, plant, info)
    log = store.log
    needs_qdd = getattr(controller, "needs_acceleration", False)

    def law(t, X):
        x, z = X[:m], X[m:]
        out = plant.measure(x)
        ref = reference(t, order) if order else reference(t)
        u_cmd = np.asarray(controller.torque(t, out, ref, z), dtype=float)
        u = actuation.apply(u_cmd, u_cmd, None)
        return out, ref, u, u_cmd, z

    def f(t, X):
        meas, ref, u, _, z = law(t, X)
        dx = plant.derivative(t, X[:m], u)
        if not s:
            return dx
        if needs_qdd:  # the state law reads q̈: the plant's, under the torque u
            meas = Measurement(
                q=meas.q, qd=meas.qd, qdd=plant.joint_acceleration(dx), force=meas.force,
                current=meas.current, extra=meas.extra,
            )  # fmt: skip
        return np.concatenate([dx, controller.state_rate(t, meas, ref, z)])

    X = np.concatenate([x0, z0])
    times = dt_out * np.arange(N + 1)
    if method != "rk4":
        states, failed, t_stop = _solve(f, X, duration, times, method, rtol, atol, bound)
    for k in range(N + 1):
        if method == "rk4":
            if k > 0:
                X = rk4_python(lambda t, Y, _u: f(t, Y), times[k - 1], X, None, dt_out, substeps)
        else:
            if k >= states.shape[0]:
                return _stopped(info, failed, t_stop, bound, k, result)
            X = states[k]
        why = diverged(X, bound)
        if why:
            info["status"] = f"stopped at t = {times[k]:.6g} s: {why}"
            raise SimulationError(
                f"simulation stopped at t = {times[k]:.6g} s (sample {k}): {why}; the result "
                f"holds the {k} samples before it",
                result(k),
            )
        meas, ref, u, u_cmd, z = law(times[k], X)
        refrows = np.vstack([ref.q, ref.qd, ref.qdd])
        _write(log, store.row(k), times[k], X[:m], meas.q, meas.qd, meas.q, meas.qd, refrows, u,
               u_cmd, z)  # fmt: skip
        if progress is not None:
            progress(k, N)
        if method == "rk4" and k < N and stop_requested():  # Ctrl-C: stop after this sample
            raise interrupted(info, times[k], k + 1, result)  # (a scipy run: its stop event)
    return result(N + 1)
