"""The digital closed loop with the controller called from Python, once per sample.

It runs a controller written in plain Python (or any controller, with ``compiled=False``), a
plant with a Python part, or a scipy integrator between samples. It takes the steps of
:mod:`.digital_loop` in the same order, and calls the same kernels for everything but the
controller: the sensors (:func:`~.sensors.sense`), the error filter, the actuation
(:func:`~.actuation.actuate`) and the plant's ``advance``; the reference, noise and
disturbance come from the same samplers (:mod:`.loop_parts`). So for a built-in law, whose
Python methods evaluate its kernel, both loops give the same run: the same logged state entries
(the law's ``logged_state``) and the same bound check (all of z_{k+1}, or an in-place law's
logged entries; :mod:`armcontrol.control.law`).
"""

from __future__ import annotations

import numpy as np

from ..control.base import Measurement
from ..trajectory.reference import Reference
from .actuation import actuate
from .digital_loop import CHUNK, _initial_state, periods
from .interrupt import interrupted, stop_requested
from .loop_parts import (
    SimulationError,
    diverged,
    sample_disturbance,
    sample_reference,
    state_logging,
)
from .result import Result, digital_run_info
from .sensors import draw_noise, filter_reference, sense


class NotFinite(ArithmeticError):
    """A scipy right-hand side returned NaN/Inf (scipy's step control would retry forever)."""

    def __init__(self, t: float):
        super().__init__(t)
        self.t = t


def finite(rate):
    """``rate`` for solve_ivp, raising :class:`NotFinite` where it is NaN or infinite."""

    def checked(t, y):
        dy = rate(t, y)
        if not np.all(np.isfinite(dy)):
            raise NotFinite(t)
        return dy

    return checked


def run_python(
    plant, controller, reference, order, duration, x0, T, substeps, method, sensors, actuation,
    bound, rtol, atol, progress=None, log_substeps=False, every=1, writer=None,
) -> Result:  # fmt: skip
    """The digital run of :func:`~armcontrol.sim.simulate` with the controller's Python methods
    (every ``every``-th sample kept, in memory or in ``writer``'s file:
    :class:`~.sample_log.SampleLog`)."""
    from .sample_log import SampleLog

    N = periods(duration, T)
    n = plant.n
    m = x0.size
    x = np.array(x0, dtype=float)
    ref0 = reference(0.0, order) if order else reference(0.0)
    z = _initial_state(controller, plant, x0, ref0, controller.state_size())
    p = z.size
    logged, in_place = state_logging(controller)
    if log_substeps and (method != "rk4" or not plant.compiled):
        raise ValueError("log_substeps needs the fixed-step RK4 and a compiled plant")
    info = digital_run_info(
        period=T, substeps=substeps, method=method, duration=duration, controller=controller,
        actuation=actuation, sensors=sensors, loop="python", plant=plant, every=every,
    )  # fmt: skip
    store = SampleLog(
        N + 1, n, m, logged, every=every, delay=actuation.delay, writer=writer,
        substeps=substeps if log_substeps else 0, chunk=CHUNK, period=T,
    )  # fmt: skip
    log = store.log
    if writer is not None:
        writer.start(n, m, logged, controller.state_names(), plant, info,
                     substeps=store.substeps)  # fmt: skip
    k0 = 0

    def result(count):
        store.keep(k0, count)
        store.finish(count, info)
        return store.result(count, controller.state_names(), info, plant)

    rng = np.random.default_rng(sensors.seed)
    args = sensors.args()
    sensor_state = np.zeros(4 * n)
    act = actuation.args(n, T)
    needs_qdd = getattr(controller, "needs_acceleration", False)
    pos, vel, qd_seen = np.empty(n), np.empty(n), np.empty(n)
    u = np.empty(n)
    h = T / substeps
    for k0 in range(0, N + 1, store.chunk):
        k1 = min(N + 1, k0 + store.chunk)
        row0 = store.row0(k0)
        times = np.arange(k0, k1) * T
        pos_noise, vel_noise = draw_noise(rng, sensors, k1 - k0, n)
        refs = sample_reference(reference, times, n, order)
        dists = sample_disturbance(plant, times[: min(k1, N) - k0], h, substeps)
        for k in range(k0, k1):
            r = k - k0
            row = k - row0
            t = k * T
            ref = refs[r]
            out = plant.measure(x)
            sense(
                k, T, args, out.q, out.qd, pos_noise[r if pos_noise.shape[0] > 1 else 0],
                vel_noise[r if vel_noise.shape[0] > 1 else 0], sensor_state, pos, vel,
            )  # fmt: skip
            filter_reference(k, T, args, ref[0], ref[1], sensor_state, qd_seen)
            meas = Measurement(
                q=pos.copy(), qd=vel.copy(), force=out.force, current=out.current,
                extra=out.extra,
            )  # fmt: skip
            law_ref = Reference(q=ref[0], qd=qd_seen.copy(), qdd=ref[2], higher=tuple(ref[3:]))
            u_cmd = np.asarray(controller.torque(t, meas, law_ref, z), dtype=float)
            if u_cmd.shape != (n,):
                raise ValueError(
                    f"{type(controller).__name__}.torque returned shape {u_cmd.shape}; the arm "
                    f"has {n} joints"
                )
            log.torque_commanded[row] = u_cmd
            actuate(row, act, log.torque_commanded, log.torque, u)
            log.t[row] = t
            log.state[row] = x
            log.q[row], log.qd[row] = out.q, out.qd
            log.q_measured[row], log.qd_measured[row] = pos, vel
            log.q_ref[row], log.qd_ref[row], log.qdd_ref[row] = ref[0], ref[1], ref[2]
            log.torque[row] = u
            log.controller_state[row] = z[:logged]
            if not np.all(np.isfinite(u)):
                info["status"] = f"stopped at t = {t:.6g} s: the controller's torque is not finite"
                raise SimulationError(
                    f"simulation stopped at t = {t:.6g} s (sample {k}): the controller returned "
                    f"a torque that is NaN or infinite: {u_cmd}",
                    result(k + 1),
                )
            if progress is not None:
                progress(k, N)
            if k == N:
                break
            if stop_requested():  # Ctrl-C: stop after this sample
                raise interrupted(info, t, k + 1, result)
            dist = dists[r if dists.shape[0] > 1 else 0]
            if needs_qdd and p:  # an ideal accelerometer: q̈ of the plant under u
                dx = plant.derivative(t, x, u)
                meas = Measurement(
                    q=meas.q, qd=meas.qd, qdd=plant.joint_acceleration(dx), force=meas.force,
                    current=meas.current, extra=meas.extra,
                )  # fmt: skip
            z_new = np.asarray(controller.discrete_update(t, meas, law_ref, z, T), dtype=float)
            if method == "rk4":
                trace = log.trace[row * substeps : (row + 1) * substeps] if log_substeps else None
                x_new = _advance(plant, t, x, u, dist, h, substeps, trace)
            else:
                x_new = _solve(plant, t, x, u, T, method, rtol, atol, info, k, result)
            why = diverged(x_new, bound) or diverged(z_new[:logged] if in_place else z_new, bound)
            if why:
                info["status"] = f"stopped at t = {t + T:.6g} s: {why}"
                raise SimulationError(
                    f"simulation stopped at t = {t + T:.6g} s (after sample {k}): {why}; the "
                    f"result holds the {k + 1} samples before it",
                    result(k + 1),
                )
            x, z = x_new, z_new
        if k1 <= N:
            store.keep(k0, k1)
    return result(N + 1)


def _advance(plant, t, x, u, dist, h, substeps, trace):
    """The plant over one period by RK4: its kernel, or Python RK4 on a Python plant."""
    if not plant.compiled:
        return plant.advance(t, x, u, h * substeps, substeps)
    pk = plant._kernels()
    out = np.array(x, dtype=float)
    tr = np.zeros((0, x.size)) if trace is None else trace
    pk.step(float(t), out, u, dist, h, int(substeps), pk.work(), tr)
    return out


def _solve(plant, t, x, u, T, method, rtol, atol, info, k, result):
    """The plant over one period by a scipy solver (u held)."""
    from scipy.integrate import solve_ivp  # here: scipy.integrate is slow to import

    try:
        sol = solve_ivp(
            finite(lambda s, y: plant.derivative(s, y, u)), (t, t + T), x, method=method,
            rtol=rtol, atol=atol,
        )  # fmt: skip
        failed = None if sol.success else f"the {method} solver failed: {sol.message}"
    except NotFinite as exc:
        failed = f"the state derivative became NaN or infinite at t = {exc.t:.6g} s"
    if failed:  # sol.y[:, -1] would be a state short of t + T
        info["status"] = f"stopped at t = {t:.6g} s: {failed}"
        raise SimulationError(
            f"simulation stopped at t = {t:.6g} s (sample {k}): {failed}; the result holds the "
            f"{k + 1} samples before it",
            result(k + 1),
        )
    return sol.y[:, -1]
