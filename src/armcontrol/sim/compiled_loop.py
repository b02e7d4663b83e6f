"""The digital closed loop of :mod:`armcontrol.sim.simulate`, compiled whole (numba).

For a built-in controller that offers ``compiled_law()`` (PD, computed-torque PD and PID, the
triple-step controller on a rigid arm, Slotine–Li)
driving a :class:`~armcontrol.sim.plant.RigidArm` without ``extra_torque``, one compiled
function runs every sample of app. B's loop in the Python loop's order: sensors
(quantization, seeded noise, measured or filtered-difference velocity, ch. 1 §1.4.2), the
control law once per sample, delay, rate limit and saturation, zero-order hold, and
``substeps`` RK4 steps of M(q)q̈ + V_m q̇ + G + F + τ_d = u with forward dynamics by the
articulated-body algorithm (:mod:`armcontrol.model.articulated_body`), the integrator the
Python loop's plant uses too (:func:`armcontrol.sim.kernels.rk4_steps`). It writes the same
arrays as the Python loop, the controller's internal state included.

What stays in Python, done once per chunk of samples so the results are the Python loop's:
the reference (q_d, q̇_d, q̈_d) sampled at the sample instants, the noise drawn from the same
seeded stream in the same order, the disturbance sampled at the RK4 stage times, and progress
callbacks.

The laws, with e = q_d − p, ė = q̇_d − v (p, v the measurements):
PD τ = K_p e + K_v ė (§4.4); computed torque τ = M̂(p)(q̈_d + K_v ė + K_p e) + V̂_m(p, v)v + Ĝ(p)
+ F̂(v) (4.32)–(4.37), in one Newton–Euler pass of the controller's model; with a PID loop
(4.69) the integral ε advances as ε + T e, and a smooth friction c arctan(k v) may be added (the
triple-step controller's reduced form (17)); Slotine–Li (表 6.2,
(6.53)–(6.60)) with the internal state θ̂: r = ė + Λe, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė,
Y = Y(p, v, q̇_r, q̈_r) (the two-velocity regressor, n × 13n, of the controller's model),
Y_θ = Y B, τ₀ = Y φ₀ (φ = φ₀ + Bθ), τ = Y_θ θ̂ + τ₀ + K_v r, and the digital update of the
Python loop's default ``discrete_update``, forward Euler θ̂_{k+1} = θ̂_k + T Γ Y_θᵀ r with the
same Y. The state is logged before its update, as the Python loop logs ``controller_state``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..control.base import Controller
from ..model import kernels as _mk
from ..model.articulated_body import WORKSPACE_WIDTH
from ..trajectory.sinusoid import Sinusoid
from .actuation import Actuation
from .kernels import rk4_steps
from .plant import RigidArm
from .result import Result, digital_run_info
from .sensors import Sensors

_JIT = dict(cache=True, nogil=True)

#: Law codes of the compiled loop, by the kind ``compiled_law()`` names.
KINDS = {"pd": 0, "computed_torque": 1, "slotine_li": 2, "computed_torque_pid": 3}
_CHUNK = 1000  # samples per compiled call when progress or a disturbance needs Python

# status codes of _run_samples
_OK, _TORQUE_NOT_FINITE, _DIVERGED = 0, 1, 2

_SLOTINE_LI_KEYS = {"lam", "kv", "gamma", "basis", "offset", "chain", "param_map"}
_PID_KEYS = {"kp", "kv", "ki", "chain", "friction"}


def unsupported(plant, controller, method: str, sensors: Sensors, actuation: Actuation):
    """None when the compiled loop can run this job, else the reason it cannot (a phrase)."""
    if method != "rk4":
        return f"method {method!r} is not the fixed-step RK4"
    if type(plant) is not RigidArm:
        return f"the plant is a {type(plant).__name__}, not a RigidArm"
    if not plant.compiled:
        return "the plant has an extra_torque (a Python function)"
    get_law = getattr(controller, "compiled_law", None)
    law = get_law() if callable(get_law) else None
    name = type(controller).__name__
    if law is None:
        return f"{name} offers no compiled law"
    if law[0] not in KINDS:
        return f"{name}'s law {law[0]!r} is not one the loop knows"
    if getattr(controller, "reference_order", 0) != 0:
        return f"{name} needs higher derivatives of the reference"
    try:
        data = _law_data(law, plant.n)
    except ValueError as exc:
        return f"{name}'s compiled law does not fit this plant: {exc}"
    if controller.state_size() != data.p:
        return f"{name} has a state of {controller.state_size()} entries, its law {data.p}"
    if data.p and type(controller).discrete_update is not Controller.discrete_update:
        return f"{name}'s discrete update is not the forward Euler step of its state rate"
    return None


class _LawData:
    """The arrays of one compiled law, in the one layout :func:`_run_samples` reads.

    ``g1`` is K_p (PD, computed torque) or Λ (Slotine–Li), ``g2`` K_v; ``gamma`` (p × p) Γ
    or, for computed torque with PID, K_i; ``basis`` (13n × p), ``offset`` (13n), ``chain``
    and ``param_map`` the controller's model (zeros where a law has none); ``friction`` the
    rows (c_i, k) of a smooth friction c_i arctan(k v_i) the law adds ((0, 2): none); ``p``
    the size of the law's internal state.
    """

    def __init__(
        self, kind, g1, g2, chain, n, gamma=None, basis=None, offset=None, pmap=None,
        friction=None,
    ):  # fmt: skip
        self.kind = KINDS[kind]
        self.friction = (
            np.zeros((0, 2)) if friction is None else _gain(friction, (n, 2), "friction")
        )
        self.g1 = _gain(g1, (n, n), "K_p" if kind != "slotine_li" else "lam")
        self.g2 = _gain(g2, (n, n), "kv")
        if chain is None:
            chain = np.zeros((n + 1, _mk.CHAIN_WIDTH))
        self.chain = _gain(chain, (n + 1, _mk.CHAIN_WIDTH), "the model chain")
        if kind == "slotine_li":
            self.basis = _gain(basis, (13 * n, np.shape(basis)[-1]), "basis")
            self.p = self.basis.shape[1]
            self.gamma = _gain(gamma, (self.p, self.p), "gamma")
            self.offset = _gain(offset, (13 * n,), "offset")
            self.param_map = _gain(pmap, (n, 10, 10), "param_map")
        elif kind == "computed_torque_pid":
            self.p = n
            self.gamma = _gain(gamma, (n, n), "ki")
            self.basis = np.zeros((13 * n, 0))
            self.offset = np.zeros(13 * n)
            self.param_map = np.zeros((n, 10, 10))
        else:
            self.p = 0
            self.gamma = np.zeros((0, 0))
            self.basis = np.zeros((13 * n, 0))
            self.offset = np.zeros(13 * n)
            self.param_map = np.zeros((n, 10, 10))


def _gain(value, shape, name):
    a = np.ascontiguousarray(value, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{name} has shape {a.shape}, not {shape}")
    return a


def _law_data(law, n) -> _LawData:
    """``compiled_law()``'s answer as :class:`_LawData`: (kind, K_p, K_v, chain or None) for
    PD and computed torque, ("slotine_li", {lam, kv, gamma, basis, offset, chain, param_map})."""
    kind = law[0]
    if kind == "computed_torque_pid":
        _, d = law
        if set(d) != _PID_KEYS:
            raise ValueError(f"its data must have the keys {sorted(_PID_KEYS)}")
        return _LawData(
            kind, d["kp"], d["kv"], d["chain"], n, gamma=d["ki"], friction=d["friction"]
        )
    if kind == "slotine_li":
        _, d = law
        if set(d) != _SLOTINE_LI_KEYS:
            raise ValueError(f"its data must have the keys {sorted(_SLOTINE_LI_KEYS)}")
        return _LawData(
            kind, d["lam"], d["kv"], d["chain"], n, d["gamma"], d["basis"], d["offset"],
            d["param_map"],
        )  # fmt: skip
    kind, kp, kv, model_chain = law
    return _LawData(kind, kp, kv, model_chain, n)


def run_compiled(
    plant: RigidArm,
    controller,
    reference,
    duration: float,
    x0: np.ndarray,
    T: float,
    substeps: int,
    sensors: Sensors,
    actuation: Actuation,
    bound: float,
    progress=None,
) -> Result:
    """The digital-mode run of ``simulate`` in compiled code (check :func:`unsupported` first).

    Raises :class:`~armcontrol.sim.simulate.SimulationError` with the partial result, with the
    same message, when the torque is not finite or the state diverges.
    """
    from .simulate import SimulationError, _diverged

    N = int(round(duration / T))
    if abs(N * T - duration) > 1e-9 * duration:
        raise ValueError(f"duration {duration} s is not a whole number of periods T = {T} s")
    n = plant.n
    m = x0.size
    law = _law_data(controller.compiled_law(), n)
    # the controller's initial state, asked for at t = 0 with the reference there; the
    # measurement passed is the plant's exact (q, q̇) (the compiled laws' initial states do not
    # read it; the Python loop passes its first sensor reading)
    ref0 = reference(0.0)
    z0 = np.asarray(controller.initial_state(0.0, _first_measurement(x0, n), ref0), dtype=float)
    if z0.shape != (law.p,):
        raise ValueError(
            f"{type(controller).__name__}'s initial state has shape {z0.shape}, its law "
            f"needs ({law.p},)"
        )

    step = sensors.step or 0.0
    velocity_mode = 0 if sensors.velocity == "measured" else 1
    draws_position = bool(sensors.position_noise)
    draws_velocity = velocity_mode == 0 and bool(sensors.velocity_noise)
    rng = np.random.default_rng(sensors.seed)
    limit = _per_joint(actuation.torque_limit, n, "actuation.torque_limit")
    rate = _per_joint(actuation.rate_limit, n, "actuation.rate_limit")
    rate_step = rate * T if rate is not None else np.zeros(n)

    rows = N + 1
    out = {
        "t": np.empty(rows),
        "state": np.empty((rows, m)),
        "q": np.empty((rows, n)),
        "qd": np.empty((rows, n)),
        "q_measured": np.empty((rows, n)),
        "qd_measured": np.empty((rows, n)),
        "q_ref": np.empty((rows, n)),
        "qd_ref": np.empty((rows, n)),
        "qdd_ref": np.empty((rows, n)),
        "torque": np.empty((rows, n)),
        "torque_commanded": np.empty((rows, n)),
        "controller_state": np.empty((rows, law.p)),
    }
    info = digital_run_info(
        period=T,
        substeps=substeps,
        method="rk4",
        duration=duration,
        controller=controller,
        actuation=actuation,
        sensors=sensors,
        loop="compiled",
    )
    h = T / substeps
    stage_offsets = 0.5 * h * np.arange(2 * substeps + 1)
    no_noise = np.zeros((1, n))
    no_disturbance = np.zeros((1, 1, n))
    x = np.array(x0, dtype=float)
    x_new = np.empty(m)
    z = z0.copy()
    z_new = np.empty(law.p)
    work = np.empty((n + 1, WORKSPACE_WIDTH))
    chunk = rows if (progress is None and plant.disturbance is None) else _CHUNK
    for k0 in range(0, rows, chunk):
        k1 = min(rows, k0 + chunk)
        times = np.arange(k0, k1) * T
        q_d, qd_d, qdd_d = _sample_reference(reference, times, n)
        pos_noise = vel_noise = no_noise
        if draws_position or draws_velocity:
            draws = rng.standard_normal((k1 - k0, n * (draws_position + draws_velocity)))
            if draws_position:
                pos_noise = np.ascontiguousarray(draws[:, :n])
            if draws_velocity:
                vel_noise = np.ascontiguousarray(draws[:, n * draws_position :])
        dist = no_disturbance
        if plant.disturbance is not None:
            dist = _sample_disturbance(plant, times[: min(k1, N) - k0], stage_offsets, n)
        status, k = _run_samples(
            k0,
            k1,
            N,
            T,
            h,
            substeps,
            x,
            x_new,
            plant.robot.kin.chain,
            law.kind,
            law.g1,
            law.g2,
            law.chain,
            law.gamma,
            law.basis,
            law.offset,
            law.param_map,
            law.friction,
            z,
            z_new,
            q_d,
            qd_d,
            qdd_d,
            pos_noise,
            float(sensors.position_noise),
            vel_noise,
            float(sensors.velocity_noise) if draws_velocity else 0.0,
            dist,
            step,
            velocity_mode,
            float(sensors.filter_alpha),
            limit if limit is not None else np.zeros(n),
            limit is not None,
            rate_step,
            rate is not None,
            int(actuation.delay),
            float(bound),
            out["t"],
            out["state"],
            out["q"],
            out["qd"],
            out["q_measured"],
            out["qd_measured"],
            out["q_ref"],
            out["qd_ref"],
            out["qdd_ref"],
            out["torque"],
            out["torque_commanded"],
            out["controller_state"],
            work,
            plant.friction_table(),
        )
        done = k if status == _TORQUE_NOT_FINITE else (k + 1 if status == _DIVERGED else k1)
        if progress is not None:
            for j in range(k0, done):
                progress(j, N)
        if status == _TORQUE_NOT_FINITE:
            t = k * T
            info["status"] = f"stopped at t = {t:.6g} s: the controller's torque is not finite"
            raise SimulationError(
                f"simulation stopped at t = {t:.6g} s (sample {k}): the "
                "controller returned a torque that is NaN or infinite: "
                f"{out['torque_commanded'][k]}",
                _result(out, k + 1, controller, info),
            )
        if status == _DIVERGED:
            t = k * T
            why = _diverged(x_new, bound) or _diverged(z_new, bound)
            info["status"] = f"stopped at t = {t + T:.6g} s: {why}"
            raise SimulationError(
                f"simulation stopped at t = {t + T:.6g} s (after sample {k}): {why}; "
                f"the result holds the {k + 1} samples before it",
                _result(out, k + 1, controller, info),
            )
    return _result(out, rows, controller, info)


def _first_measurement(x0, n):
    from ..control.base import Measurement

    return Measurement(q=x0[:n].copy(), qd=x0[n : 2 * n].copy())


def _result(out, count, controller, info) -> Result:
    arrays = {name: a[:count] for name, a in out.items()}
    return Result(**arrays, state_names=list(controller.state_names()), info=info)


def _per_joint(value, n, name):
    if value is None:
        return None
    a = np.broadcast_to(np.asarray(value, dtype=float), (n,))
    return np.ascontiguousarray(a)


def _sample_reference(reference, times, n):
    """q_d, q̇_d, q̈_d at ``times`` (rows): vectorised for a Sinusoid, else one call per time."""
    if type(reference) is Sinusoid:
        tt = times[:, None]
        arrays = [reference.derivative(tt, j) for j in range(3)]
    else:
        samples = [reference(t) for t in times]
        arrays = [
            np.array([getattr(r, f) for r in samples], dtype=float) for f in ("q", "qd", "qdd")
        ]
    for name, a in zip(("q", "qd", "qdd"), arrays, strict=True):
        if a.shape != (times.size, n):
            raise ValueError(f"the reference's {name} must have {n} entries, got {a.shape[1:]}")
    return tuple(np.ascontiguousarray(a, dtype=float) for a in arrays)


def _sample_disturbance(plant, times, offsets, n):
    """τ_d at every sample's RK4 stage times t_k + j·h/2 (as RigidArm.advance samples it)."""
    out = np.empty((max(times.size, 1), offsets.size, n))
    for r, t in enumerate(times):
        stage = t + offsets
        d = np.asarray(plant.disturbance(stage), dtype=float)
        if d.shape != (stage.size, n):
            raise ValueError(f"disturbance(t) must return shape (len(t), {n}), got {d.shape}")
        out[r] = d
    return out


@njit(**_JIT)
def _errors(p, v, q_d, qd_d, e, ed):
    for i in range(p.shape[0]):
        e[i] = q_d[i] - p[i]
        ed[i] = qd_d[i] - v[i]


@njit(**_JIT)
def _pd(kp, kv, e, ed, tau):
    """τ = K_p e + K_v ė (§4.4)."""
    n = e.shape[0]
    for i in range(n):
        s1 = 0.0
        s2 = 0.0
        for j in range(n):
            s1 += kp[i, j] * e[j]
            s2 += kv[i, j] * ed[j]
        tau[i] = s1 + s2


@njit(**_JIT)
def _computed_torque(kp, kv, model_chain, p, v, qdd_d, e, ed, acc, tau):
    """τ = M̂(p)(q̈_d + K_v ė + K_p e) + V̂_m(p, v)v + Ĝ(p) + F̂(v) (4.32)–(4.37)."""
    n = e.shape[0]
    for i in range(n):
        s1 = 0.0
        s2 = 0.0
        for j in range(n):
            s1 += kv[i, j] * ed[j]
            s2 += kp[i, j] * e[j]
        acc[i] = qdd_d[i] + s1 + s2
    _mk.rnea_two_velocity(model_chain, p, v, v, acc, 1.0, tau)
    _mk.friction(model_chain, v, tau)


@njit(**_JIT)
def _computed_torque_pid(
    kp, kv, ki, model_chain, fr, p, v, qdd_d, z, T, e, ed, acc, tau, z_new
):  # fmt: skip
    """τ = M̂(p)(q̈_d + K_v ė + K_p e + K_i χ) + V̂_m(p, v)v + Ĝ(p) + F̂(v) + c arctan(k v)
    and χ_{k+1} = χ + T e → ``z_new`` ((4.69), (4.71); the triple-step controller's reduced
    form (17) for a rigid arm, with its smooth friction ``fr``), in the order of
    ``ComputedTorquePID.torque``."""
    n = e.shape[0]
    for i in range(n):
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        for j in range(n):
            s1 += kv[i, j] * ed[j]
            s2 += kp[i, j] * e[j]
            s3 += ki[i, j] * z[j]
        acc[i] = qdd_d[i] + s1 + s2 + s3
    _mk.rnea_two_velocity(model_chain, p, v, v, acc, 1.0, tau)
    _mk.friction(model_chain, v, tau)
    for i in range(fr.shape[0]):
        tau[i] += fr[i, 0] * np.arctan(fr[i, 1] * v[i])
    for i in range(n):
        z_new[i] = z[i] + T * e[i]


@njit(**_JIT)
def _slotine_li(
    lam, kv, gamma, basis, offset, model_chain, param_map, p, v, qd_d, qdd_d, z, T, e, ed,
    tau, z_new, r, qdr, qddr, Y, Yb, tau0, yr,
):  # fmt: skip
    """τ = Y_θ θ̂ + τ₀ + K_v r and θ̂_{k+1} = θ̂ + T Γ Y_θᵀ r → ``z_new`` (表 6.2), with
    r = ė + Λe, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė, Y = Y(p, v, q̇_r, q̈_r), Y_θ = Y B,
    τ₀ = Y φ₀; in the order of operations of ``SlotineLi.torque`` / ``state_rate``."""
    n = e.shape[0]
    for i in range(n):
        le = 0.0
        led = 0.0
        for j in range(n):
            le += lam[i, j] * e[j]
            led += lam[i, j] * ed[j]
        r[i] = ed[i] + le
        qdr[i] = qd_d[i] + le
        qddr[i] = qdd_d[i] + led
    _mk.regressor_link_frames(model_chain, param_map, p, v, qdr, qddr, Y)
    n_phi = basis.shape[0]
    n_theta = basis.shape[1]
    for i in range(n):  # Y_θ = Y B, τ₀ = Y φ₀
        t0 = 0.0
        for c in range(n_phi):
            t0 += Y[i, c] * offset[c]
        tau0[i] = t0
        for b in range(n_theta):
            acc_b = 0.0
            for c in range(n_phi):
                acc_b += Y[i, c] * basis[c, b]
            Yb[i, b] = acc_b
    for i in range(n):  # τ = Y_θ θ̂ + τ₀ + K_v r
        s1 = 0.0
        for b in range(n_theta):
            s1 += Yb[i, b] * z[b]
        s2 = 0.0
        for j in range(n):
            s2 += kv[i, j] * r[j]
        tau[i] = s1 + tau0[i] + s2
    for b in range(n_theta):  # Y_θᵀ r
        acc_b = 0.0
        for i in range(n):
            acc_b += Yb[i, b] * r[i]
        yr[b] = acc_b
    for a in range(n_theta):  # θ̂ + T Γ (Y_θᵀ r)
        acc_a = 0.0
        for b in range(n_theta):
            acc_a += gamma[a, b] * yr[b]
        z_new[a] = z[a] + T * acc_a


@njit(**_JIT)
def _run_samples(
    k0,
    k1,
    N,
    T,
    h,
    substeps,
    x,
    x_new,
    chain,
    kind,
    g1,
    g2,
    model_chain,
    gamma,
    basis,
    offset,
    param_map,
    law_friction,
    z,
    z_new,
    q_d,
    qd_d,
    qdd_d,
    pos_noise,
    pos_sigma,
    vel_noise,
    vel_sigma,
    dist,
    step,
    velocity_mode,
    alpha,
    limit,
    has_limit,
    rate_step,
    has_rate,
    delay,
    bound,
    t_out,
    state,
    q_out,
    qd_out,
    qm,
    qdm,
    qr,
    qdr,
    qddr,
    torque,
    torque_cmd,
    z_out,
    work,
    friction,
):
    """Samples k0 … k1−1 of the digital loop; x holds the plant state and z the controller
    state at t_k0 (in and out).

    Returns (status, k): (0, k1) when all ran, (1, k) when the torque at sample k is not
    finite, (2, k) when the plant state after sample k (left in ``x_new``) or the controller
    state (left in ``z_new``) is NaN/Inf or beyond ``bound``. The velocity filter, the delay
    line and the rate limit read their past from the output arrays, so consecutive calls
    continue one run.
    """
    m = x.shape[0]
    n = chain.shape[0] - 1
    p = np.empty(n)
    v = np.empty(n)
    e = np.empty(n)
    ed = np.empty(n)
    acc = np.empty(n)
    u_cmd = np.empty(n)
    u = np.empty(n)
    n_theta = z.shape[0]
    # Slotine–Li scratch: r, q̇_r, q̈_r, Y (n × 13n), Y_θ (n × p), τ₀, Y_θᵀ r
    sl = (
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty((n, 13 * n)),
        np.empty((n, n_theta)),
        np.empty(n),
        np.empty(n_theta),
    )
    # rk4_steps scratch: u − τ_d (3 × n), a1 … a4, the stage state, cos/sin/q at the start, W
    scratch = (np.empty((3, n)), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(m))
    scratch = scratch + (np.empty((3, n)), work, friction, np.empty(n))
    varying = dist.shape[1] > 1
    for k in range(k0, k1):
        r = k - k0
        # 1. sensors: quantize, add noise, velocity measured or by filtered backward difference
        for i in range(n):
            pi = x[i]
            if step > 0.0:
                pi = step * np.rint(pi / step)
            if pos_sigma != 0.0:
                pi = pi + pos_sigma * pos_noise[r, i]
            p[i] = pi
        for i in range(n):
            if velocity_mode == 0:
                vi = x[n + i]
                if vel_sigma != 0.0:
                    vi = vi + vel_sigma * vel_noise[r, i]
            elif k == 0:
                vi = 0.0
            else:
                vi = ((p[i] - qm[k - 1, i]) / T + alpha * qdm[k - 1, i]) / (1.0 + alpha)
            v[i] = vi
        # 2. the control law, once per sample
        _errors(p, v, q_d[r], qd_d[r], e, ed)
        if kind == 0:
            _pd(g1, g2, e, ed, u_cmd)
        elif kind == 1:
            _computed_torque(g1, g2, model_chain, p, v, qdd_d[r], e, ed, acc, u_cmd)
        elif kind == 3:
            _computed_torque_pid(
                g1, g2, gamma, model_chain, law_friction, p, v, qdd_d[r], z, T, e, ed, acc,
                u_cmd, z_new,
            )  # fmt: skip
        else:
            _slotine_li(
                g1, g2, gamma, basis, offset, model_chain, param_map, p, v, qd_d[r], qdd_d[r],
                z, T, e, ed, u_cmd, z_new, sl[0], sl[1], sl[2], sl[3], sl[4], sl[5], sl[6],
            )  # fmt: skip
        # 3. delay, rate limit, saturation
        for i in range(n):
            if delay == 0:
                ui = u_cmd[i]
            elif k >= delay:
                ui = torque_cmd[k - delay, i]
            else:
                ui = 0.0
            if has_rate:
                prev = torque[k - 1, i] if k > 0 else 0.0
                d = ui - prev
                if d < -rate_step[i]:
                    d = -rate_step[i]
                elif d > rate_step[i]:
                    d = rate_step[i]
                ui = prev + d
            if has_limit:
                if ui < -limit[i]:
                    ui = -limit[i]
                elif ui > limit[i]:
                    ui = limit[i]
            u[i] = ui
        # log the sample
        t_out[k] = k * T
        for i in range(m):
            state[k, i] = x[i]
        for i in range(n):
            q_out[k, i] = x[i]
            qd_out[k, i] = x[n + i]
            qm[k, i] = p[i]
            qdm[k, i] = v[i]
            qr[k, i] = q_d[r, i]
            qdr[k, i] = qd_d[r, i]
            qddr[k, i] = qdd_d[r, i]
            torque[k, i] = u[i]
            torque_cmd[k, i] = u_cmd[i]
        for i in range(n_theta):
            z_out[k, i] = z[i]
        for i in range(n):
            if not np.isfinite(u[i]):
                return 1, k
        if k == N:
            return 0, k1
        # 5. the plant over one period: RK4 with T_R = T/substeps, u held (kernels.rk4_steps)
        for i in range(m):
            x_new[i] = x[i]
        rk4_steps(chain, x_new, u, dist[r if varying else 0], h, substeps, *scratch)
        for i in range(m):
            xi = x_new[i]
            if not np.isfinite(xi) or abs(xi) > bound:
                return 2, k
        for i in range(n_theta):
            zi = z_new[i]
            if not np.isfinite(zi) or abs(zi) > bound:
                return 2, k
        for i in range(m):
            x[i] = x_new[i]
        for i in range(n_theta):
            z[i] = z_new[i]
    return 0, k1
