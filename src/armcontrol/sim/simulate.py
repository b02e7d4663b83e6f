"""The sampled-data simulator: the book's TRESP (app. B, §4.3) in Python.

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
logged every ``output_interval``.

A run that produces NaN/Inf or leaves ``state_bound`` stops with :class:`SimulationError`,
which says when and why and carries the partial :class:`Result` (every sample computed so far).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from scipy.integrate import solve_ivp

from ..control.base import Controller, Measurement
from .actuation import Actuation
from .plant import rk4_python
from .result import Result, digital_run_info
from .sensors import Sensors

METHODS = ("rk4", "RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


class SimulationError(RuntimeError):
    """A run that could not go on; ``result`` holds every sample computed before it stopped."""

    def __init__(self, message: str, result: Result):
        super().__init__(message)
        self.result = result


def simulate(
    plant,
    controller: Controller,
    reference,
    duration: float,
    *,
    q0=None,
    qd0=None,
    x0=None,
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
) -> Result:
    """Simulate ``controller`` driving ``plant`` along ``reference`` for ``duration`` seconds.

    Parameters
    ----------
    plant
        e.g. :class:`~armcontrol.sim.plant.RigidArm`.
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
        Logging interval in continuous mode (default 1 ms).
    sensors, actuation
        Sensor and actuator models (digital mode; continuous mode takes saturation only).
    state_bound : float
        Largest admissible |x_i| before the run is stopped as diverged.
    progress : callable(k, N), optional
        Called after every sample (e.g. a progress bar's update).
    compiled : bool, optional
        Digital mode only. None (default): run the whole loop in compiled code
        (:mod:`~armcontrol.sim.compiled_loop`) when plant, controller and settings allow it
        (a built-in controller, a RigidArm without extra_torque, RK4), else in Python.
        False: always the Python loop. True: the compiled loop, or an error saying why not.
    """
    _check_settings(duration, period, substeps, method, output_interval, state_bound)
    sensors = sensors or Sensors()
    actuation = actuation or Actuation()
    order = getattr(controller, "reference_order", 0)
    ref0 = reference(0.0, order) if order else reference(0.0)
    if x0 is None:
        x0 = plant.initial_state(ref0.q if q0 is None else q0, qd0)
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (plant.state_size(),):
        raise ValueError(f"x0 must have {plant.state_size()} entries, got shape {x0.shape}")
    if period is not None:
        if compiled is not False:
            from . import compiled_loop

            why = compiled_loop.unsupported(plant, controller, method, sensors, actuation)
            if why is None:
                return compiled_loop.run_compiled(
                    plant,
                    controller,
                    reference,
                    duration,
                    x0,
                    period,
                    substeps,
                    sensors,
                    actuation,
                    state_bound,
                    progress,
                )
            if compiled:
                raise ValueError(f"compiled=True, but the compiled loop cannot run this: {why}")
        return _digital(
            plant,
            controller,
            reference,
            order,
            duration,
            x0,
            period,
            substeps,
            method,
            sensors,
            actuation,
            state_bound,
            rtol,
            atol,
            progress,
        )
    return _continuous(
        plant,
        controller,
        reference,
        order,
        duration,
        x0,
        output_interval or 1e-3,
        substeps,
        method,
        sensors,
        actuation,
        state_bound,
        rtol,
        atol,
        progress,
    )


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


class _Log:
    """Preallocated sample arrays, filled row by row."""

    def __init__(self, rows: int, n: int, m: int, s: int):
        z = lambda *shape: np.full(shape, np.nan)
        self.a = {
            "t": z(rows),
            "state": z(rows, m),
            "q": z(rows, n),
            "qd": z(rows, n),
            "q_measured": z(rows, n),
            "qd_measured": z(rows, n),
            "q_ref": z(rows, n),
            "qd_ref": z(rows, n),
            "qdd_ref": z(rows, n),
            "torque": z(rows, n),
            "torque_commanded": z(rows, n),
            "controller_state": z(rows, s),
        }
        self.count = 0

    def write(self, k, t, x, q, qd, meas, ref, u, u_cmd, zc):
        a = self.a
        a["t"][k] = t
        a["state"][k] = x
        a["q"][k] = q
        a["qd"][k] = qd
        a["q_measured"][k] = meas.q
        a["qd_measured"][k] = meas.qd
        a["q_ref"][k] = ref.q
        a["qd_ref"][k] = ref.qd
        a["qdd_ref"][k] = ref.qdd
        a["torque"][k] = u
        a["torque_commanded"][k] = u_cmd
        a["controller_state"][k] = zc
        self.count = k + 1

    def result(self, controller, info) -> Result:
        arrays = {name: v[: self.count] for name, v in self.a.items()}
        return Result(**arrays, state_names=list(controller.state_names()), info=info)


def _diverged(x: np.ndarray, bound: float) -> str | None:
    if x.size == 0:
        return None
    if not np.all(np.isfinite(x)):
        return "the state became NaN or infinite"
    big = float(np.max(np.abs(x)))
    if big > bound:
        return f"|state| reached {big:.3g}, beyond state_bound = {bound:g}"
    return None


class _NotFinite(ArithmeticError):
    """A scipy right-hand side returned NaN/Inf (scipy's step control would retry forever)."""

    def __init__(self, t: float):
        super().__init__(t)
        self.t = t


def _finite(rate):
    """``rate`` for solve_ivp, raising :class:`_NotFinite` where it is NaN or infinite."""

    def checked(t, y):
        dy = rate(t, y)
        if not np.all(np.isfinite(dy)):
            raise _NotFinite(t)
        return dy

    return checked


def _digital(
    plant,
    controller,
    reference,
    order,
    duration,
    x0,
    T,
    substeps,
    method,
    sensors,
    actuation,
    bound,
    rtol,
    atol,
    progress,
) -> Result:
    N = int(round(duration / T))
    if abs(N * T - duration) > 1e-9 * duration:
        raise ValueError(f"duration {duration} s is not a whole number of periods T = {T} s")
    n = plant.n
    sens = sensors.start(n)
    x = x0.copy()
    q, qd = plant.joint_state(x)
    p, v = sens.read(q, qd, T)
    ref = reference(0.0, order) if order else reference(0.0)
    meas = Measurement(q=p, qd=v)
    z = np.asarray(controller.initial_state(0.0, meas, ref), dtype=float)
    log = _Log(N + 1, n, x.size, z.size)
    info = digital_run_info(
        period=T,
        substeps=substeps,
        method=method,
        duration=duration,
        controller=controller,
        actuation=actuation,
        sensors=sensors,
        loop="python",
    )
    pending: deque = deque()
    u_prev = np.zeros(n)
    needs_qdd = getattr(controller, "needs_acceleration", False)
    for k in range(N + 1):
        t = k * T
        if k > 0:
            q, qd = plant.joint_state(x)
            p, v = sens.read(q, qd, T)
            ref = reference(t, order) if order else reference(t)
            meas = Measurement(q=p, qd=v)
        u_cmd = np.asarray(controller.torque(t, meas, ref, z), dtype=float)
        if actuation.delay:
            pending.append(u_cmd)
            u_use = pending.popleft() if len(pending) > actuation.delay else np.zeros(n)
        else:
            u_use = u_cmd
        u = actuation.apply(u_use, u_prev, T)
        log.write(k, t, x, q, qd, meas, ref, u, u_cmd, z)
        if not np.all(np.isfinite(u)):
            info["status"] = f"stopped at t = {t:.6g} s: the controller's torque is not finite"
            raise SimulationError(
                f"simulation stopped at t = {t:.6g} s (sample {k}): the "
                f"controller returned a torque that is NaN or infinite: {u_cmd}",
                log.result(controller, info),
            )
        if progress is not None:
            progress(k, N)
        if k == N:
            break
        if needs_qdd:  # an ideal accelerometer: q̈ of the plant under the torque u just applied
            _, qdd = plant.joint_state(plant.derivative(t, x, u))
            meas = Measurement(q=meas.q, qd=meas.qd, qdd=qdd)
        z = np.asarray(controller.discrete_update(t, meas, ref, z, T), dtype=float)
        if method == "rk4":
            x_new = plant.advance(t, x, u, T, substeps)
        else:
            try:
                sol = solve_ivp(
                    _finite(lambda s, y, u=u: plant.derivative(s, y, u)),
                    (t, t + T),
                    x,
                    method=method,
                    rtol=rtol,
                    atol=atol,
                )
                failed = None if sol.success else f"the {method} solver failed: {sol.message}"
            except _NotFinite as exc:
                failed = f"the state derivative became NaN or infinite at t = {exc.t:.6g} s"
            if failed:  # sol.y[:, -1] would be a state short of t + T
                info["status"] = f"stopped at t = {t:.6g} s: {failed}"
                raise SimulationError(
                    f"simulation stopped at t = {t:.6g} s (sample {k}): {failed}; "
                    f"the result holds the {k + 1} samples before it",
                    log.result(controller, info),
                )
            x_new = sol.y[:, -1]
        why = _diverged(x_new, bound) or _diverged(z, bound)
        if why:
            info["status"] = f"stopped at t = {t + T:.6g} s: {why}"
            raise SimulationError(
                f"simulation stopped at t = {t + T:.6g} s (after sample {k}): {why}; "
                f"the result holds the {k + 1} samples before it",
                log.result(controller, info),
            )
        x = x_new
        u_prev = u
    return log.result(controller, info)


def _continuous(
    plant,
    controller,
    reference,
    order,
    duration,
    x0,
    dt_out,
    substeps,
    method,
    sensors,
    actuation,
    bound,
    rtol,
    atol,
    progress,
) -> Result:
    if sensors != Sensors():
        raise ValueError(
            "continuous mode measures q and q̇ exactly; sensor models need a "
            "digital controller (give period=T)"
        )
    if actuation.delay or actuation.rate_limit is not None:
        raise ValueError("delay and rate limits need a digital controller (give period=T)")
    if not getattr(controller, "continuous", True):
        raise ValueError(f"{type(controller).__name__} is discrete by nature; give period=T")
    N = int(round(duration / dt_out))
    if abs(N * dt_out - duration) > 1e-9 * duration:
        raise ValueError(
            f"duration {duration} s is not a whole number of output intervals {dt_out} s"
        )
    n = plant.n
    m = x0.size
    ref0 = reference(0.0, order) if order else reference(0.0)
    q, qd = plant.joint_state(x0)
    z0 = np.asarray(controller.initial_state(0.0, Measurement(q=q, qd=qd), ref0), dtype=float)
    s = z0.size

    def law(t, X):
        x, z = X[:m], X[m:]
        q, qd = plant.joint_state(x)
        ref = reference(t, order) if order else reference(t)
        meas = Measurement(q=q, qd=qd)
        u_cmd = np.asarray(controller.torque(t, meas, ref, z), dtype=float)
        u = actuation.apply(u_cmd, u_cmd, None)
        return meas, ref, u, u_cmd, z

    needs_qdd = getattr(controller, "needs_acceleration", False)

    def f(t, X):
        meas, ref, u, _, z = law(t, X)
        dx = plant.derivative(t, X[:m], u)
        if not s:
            return dx
        if needs_qdd:  # the state law reads q̈: the plant's, under the torque u
            _, qdd = plant.joint_state(dx)
            meas = Measurement(q=meas.q, qd=meas.qd, qdd=qdd)
        return np.concatenate([dx, controller.state_rate(t, meas, ref, z)])

    log = _Log(N + 1, n, m, s)
    info = dict(
        mode="continuous",
        output_interval=dt_out,
        substeps=substeps,
        method=method,
        duration=duration,
        controller=type(controller).__name__,
        torque_limit=actuation.torque_limit,
        status="completed",
    )
    X = np.concatenate([x0, z0])
    times = dt_out * np.arange(N + 1)
    if method != "rk4":

        def escape(t, X):
            return bound - np.max(np.abs(X)) if np.all(np.isfinite(X)) else -1.0

        escape.terminal = True
        failed = None
        try:
            sol = solve_ivp(
                _finite(f), (0.0, duration), X, method=method, t_eval=times, rtol=rtol,
                atol=atol, events=escape,
            )  # fmt: skip
            states = sol.y.T
            t_stop = sol.t_events[0][0] if sol.t_events[0].size else sol.t[-1]
            if sol.status == -1:
                failed = f"the {method} solver failed: {sol.message}"
        except _NotFinite as exc:
            # solve_ivp returns nothing then: integrate again up to the last sample before it
            failed = f"the state derivative became NaN or infinite at t = {exc.t:.6g} s"
            t_stop, keep = exc.t, times[times < exc.t]
            states = X[None, :]
            if keep.size > 1:
                try:
                    states = solve_ivp(
                        _finite(f), (0.0, keep[-1]), X, method=method, t_eval=keep, rtol=rtol,
                        atol=atol,
                    ).y.T  # fmt: skip
                except _NotFinite:
                    pass
    else:
        states = None
    for k in range(N + 1):
        if method == "rk4":
            if k > 0:
                X = rk4_python(lambda t, Y, _u: f(t, Y), times[k - 1], X, None, dt_out, substeps)
        else:
            if k >= states.shape[0]:
                why = failed or f"|state| reached state_bound = {bound:g} (or became NaN)"
                info["status"] = f"stopped at t = {t_stop:.6g} s: " + (
                    failed or "the state left state_bound"
                )
                raise SimulationError(
                    f"simulation stopped at t = {t_stop:.6g} s: {why}; "
                    f"the result holds the {k} samples before it",
                    log.result(controller, info),
                )
            X = states[k]
        why = _diverged(X, bound)
        if why:
            info["status"] = f"stopped at t = {times[k]:.6g} s: {why}"
            raise SimulationError(
                f"simulation stopped at t = {times[k]:.6g} s (sample {k}): {why}; "
                f"the result holds the {k} samples before it",
                log.result(controller, info),
            )
        meas, ref, u, u_cmd, z = law(times[k], X)
        x = X[:m]
        q, qd = plant.joint_state(x)
        log.write(k, times[k], x, q, qd, meas, ref, u, u_cmd, z)
        if progress is not None:
            progress(k, N)
    return log.result(controller, info)
