"""The rigid arm: M(q)q̈ + V_m(q, q̇)q̇ + G(q) + F(q̇) + τ_d(t) = u   (book (3.92), (4.28)).

State x = [q, q̇]; input u the joint torques; outputs q, q̇. The arm's true parameters (payload,
parameter errors) are its own Robot; the controller has its own model. Forward dynamics by the
articulated-body algorithm (:mod:`armcontrol.model.articulated_body`), whose three passes the
integrator calls directly (see :func:`~armcontrol.model.articulated_body.aba_in` for why).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...control.law import Measured, pack, take_matrix
from ...jit import kernel
from ...model.articulated_body import (
    COS,
    SIN,
    WORKSPACE_WIDTH,
    inward_inertias,
    joint_trig,
    joint_trig_near,
    outward_accelerations,
    outward_velocities,
)
from ...model.kernels import CHAIN_WIDTH
from ...model.link import ModelError
from ...model.robot import Robot
from ...model.smooth_friction import SmoothFriction
from .base import Plant, PlantKernels

#: Where the disturbance acts: on the joint torques (the book's τ_d) or on q̈ itself.
DISTURBANCE_ON = ("torque", "acceleration")


@dataclass(frozen=True, eq=False)
class RigidArm(Plant):
    """A rigid arm; state x = [q, q̇].

    Parameters
    ----------
    robot : Robot
        The *true* arm (with its payload and parameter errors; the controller has its own model).
    disturbance : callable t ↦ τ_d (n,), optional
        Additive disturbance with the book's sign, M q̈ + N + τ_d = u (3.92). It must accept an
        array of times and return shape (len(t), n) (it is sampled at every integrator stage).
    disturbance_on : {"torque", "acceleration"}
        "acceleration" adds the disturbance to q̈ instead (q̈ = M⁻¹(u − N) + d, the triple-step
        paper's eq. (19) reading).
    extra_torque : callable (t, q, q̇) ↦ (n,), optional
        Further joint forces on the left side, in Python: the plant is then integrated in
        Python (by :func:`~armcontrol.sim.plants.base.rk4_python` on :meth:`derivative`).
    smooth_friction : SmoothFriction, optional
        Joint friction c_i arctan(k q̇_i) beside the Robot's own F_v q̇ + F_c sgn(q̇) (e.g. the
        triple-step paper's arm), in the compiled kernels.
    """

    robot: Robot
    disturbance: Callable | None = None
    extra_torque: Callable | None = None
    smooth_friction: SmoothFriction | None = None
    disturbance_on: str = "torque"

    def __post_init__(self):
        why = self.robot.dynamics_problem()
        if why:
            raise ModelError(f"{self.robot.name}: {why}")
        f = self.smooth_friction
        if f is not None and (not isinstance(f, SmoothFriction) or f.n != self.robot.n):
            raise ValueError(
                f"smooth_friction must be a SmoothFriction for the {self.robot.n} joints of "
                f"{self.robot.name}, got {f!r}"
            )
        if self.disturbance_on not in DISTURBANCE_ON:
            raise ValueError(
                f"disturbance_on must be one of {DISTURBANCE_ON}, got {self.disturbance_on!r}"
            )

    @property
    def n(self) -> int:  # type: ignore[override]  # Plant.n: int, here the robot's
        return self.robot.n

    def state_size(self) -> int:
        return 2 * self.robot.n

    def state_names(self) -> list[str]:
        n = self.n
        return [f"q{i + 1}" for i in range(n)] + [f"qd{i + 1}" for i in range(n)]

    def initial_state(self, q0, qd0=None) -> np.ndarray:
        q0 = np.asarray(q0, dtype=float)
        qd0 = np.zeros(self.n) if qd0 is None else np.asarray(qd0, dtype=float)
        for name, v in (("q0", q0), ("qd0", qd0)):
            if v.shape != (self.n,):
                raise ValueError(
                    f"{name} must have {self.n} entries for {self.robot.name}, got shape {v.shape}"
                )
        return np.concatenate([q0, qd0])

    def friction_table(self) -> np.ndarray:
        """(c_i, k) rows of the smooth friction ((0, 2): none)."""
        if self.smooth_friction is None:
            return np.zeros((0, 2))
        return self.smooth_friction.table()

    @property
    def compiled(self) -> bool:
        return self.extra_torque is None

    def kernels(self) -> PlantKernels:
        return rigid_arm_kernels(
            self.robot.kin.chain, self.friction_table(), self.disturbance_on == "acceleration"
        )

    def derivative(self, t: float, x, u) -> np.ndarray:
        if self.extra_torque is not None:
            n = self.n
            x = self._check_state(x)
            extra = np.asarray(self.extra_torque(t, x[:n], x[n:]), dtype=float)
            u = np.asarray(u, dtype=float) - extra
        return super().derivative(t, x, u)


def rigid_arm_kernels(chain, friction_table, on_acceleration=False, input_gain=None):
    """The rigid-arm kernels on a model ``chain``: M q̈ + V_m q̇ + G + F + f_s(q̇) + τ_d = g ∘ u
    with a smooth friction table f_s and an input gain g (ones: u is the joint torque)."""
    n = chain.shape[0] - 1
    fr = np.asarray(friction_table, dtype=float).reshape(-1, 2)
    gain = np.ones(n) if input_gain is None else np.asarray(input_gain, dtype=float)
    params = pack(chain, fr.shape[0], fr, float(on_acceleration), gain)
    work = max(_advance_work(n), _derivative_work(n))
    return PlantKernels(
        derivative=rigid_arm_derivative,
        advance=rigid_arm_advance,
        outputs=rigid_arm_outputs,
        params=params,
        work_size=work,
        acceleration_offset=n,
        input_size=n,
    )


def _advance_work(n: int) -> int:
    # u − τ_d (3n), a1 … a4 (4n), the stage state (2n), cos/sin/q at the start (3n), W, tf (n),
    # g ∘ u (n)
    return 14 * n + (n + 1) * WORKSPACE_WIDTH


def _derivative_work(n: int) -> int:
    # W, τ − F (n), ẋ (2n)
    return (n + 1) * WORKSPACE_WIDTH + 3 * n


@kernel(inline="always")
def _unpack(params, n):
    """(chain, friction table, disturbance on q̈, input gain) from the plant's params."""
    chain, o = take_matrix(params, 0, n + 1, CHAIN_WIDTH)
    nf = int(params[o])
    fr, o = take_matrix(params, o + 1, nf, 2)
    return chain, fr, params[o] != 0.0, params[o + 1 : o + 1 + n]


@kernel(inline="always")
def _with_friction(fr, tau, x, n, tf):
    """tau − c arctan(k q̇) at the state x = (q, q̇) into tf, or tau itself without friction."""
    if fr.shape[0] == 0:
        return tau
    for i in range(n):
        tf[i] = tau[i] - fr[i, 0] * np.arctan(fr[i, 1] * x[n + i])
    return tf


@kernel
def rk4_steps(
    chain, x, u, dist, h, substeps, tau, a1, a2, a3, a4, xs, cs, W, fr, tf, on_acc, trace
):
    """x ← x after ``substeps`` RK4 steps of length h with u held (in place).

    ``fr`` (n, 2) holds rows (c_i, k) of a smooth friction c_i arctan(k q̇_i) subtracted from
    u − τ_d at every stage's velocity (shape (0, 2): none); ``tf`` (n) is its scratch.
    ``dist`` holds τ_d at the stage times t + j·h/2, j = 0 … 2·substeps (one row of zeros when
    there is no disturbance), subtracted from u, or added to q̈ when ``on_acc``; ``tau`` (3, n),
    ``a1`` … ``a4`` (n), ``xs`` (2n), ``cs`` (3, n) and the ABA workspace ``W`` are scratch;
    ``trace`` (substeps or 0 rows) receives x after each step. cos q and sin q are evaluated by
    libm at the call's start and carried to every later stage by the angle-addition formula
    (:func:`~armcontrol.model.articulated_body.joint_trig_near`), each from the start. For the
    state x = (q, q̇), the stages are k1 = (q̇, a1(x)), k2 = (q̇ + ½h a1, a2(x + ½h k1)),
    k3 = (q̇ + ½h a2, a3(x + ½h k2)), k4 = (q̇ + h a3, a4(x + h k3)),
    x += h/6 (k1 + 2k2 + 2k3 + k4): the arithmetic of :func:`~.base.rk4_advance`.
    """
    n = chain.shape[0] - 1
    varying = dist.shape[0] > 1
    # u − τ_d at the step's start, middle and end (one vector when τ_d is constant: no views
    # are made in the loop, each costs a reference count)
    tau_start = tau[0]
    tau_mid = tau[1] if varying else tau_start
    tau_end = tau[2] if varying else tau_start
    if not varying:
        for i in range(n):
            tau_start[i] = u[i] - (0.0 if on_acc else dist[0, i])
    half = 0.5 * h
    sixth = h / 6.0
    # cos q, sin q by libm at the call's start; every later stage from there (angle addition)
    joint_trig(chain, x, 0, W)
    for i in range(n):
        cs[0, i] = W[i, COS]
        cs[1, i] = W[i, SIN]
        cs[2, i] = x[i]
    for s in range(substeps):
        j0 = 2 * s if varying else 0
        j1 = 2 * s + 1 if varying else 0
        j2 = 2 * s + 2 if varying else 0
        if varying:
            for i in range(n):
                if on_acc:
                    tau_start[i] = u[i]
                    tau_mid[i] = u[i]
                    tau_end[i] = u[i]
                else:
                    tau_start[i] = u[i] - dist[j0, i]
                    tau_mid[i] = u[i] - dist[j1, i]
                    tau_end[i] = u[i] - dist[j2, i]
        if s > 0:
            joint_trig_near(chain, x, cs, W)
        outward_velocities(chain, x, 0, x, n, W)
        inward_inertias(chain, x, n, _with_friction(fr, tau_start, x, n, tf), W)
        outward_accelerations(chain, a1, W)
        if on_acc:
            for i in range(n):
                a1[i] += dist[j0, i]
        for i in range(n):
            xs[i] = x[i] + half * x[n + i]
            xs[n + i] = x[n + i] + half * a1[i]
        joint_trig_near(chain, xs, cs, W)
        outward_velocities(chain, xs, 0, xs, n, W)
        inward_inertias(chain, xs, n, _with_friction(fr, tau_mid, xs, n, tf), W)
        outward_accelerations(chain, a2, W)
        if on_acc:
            for i in range(n):
                a2[i] += dist[j1, i]
        for i in range(n):
            xs[i] = x[i] + half * (x[n + i] + half * a1[i])
            xs[n + i] = x[n + i] + half * a2[i]
        joint_trig_near(chain, xs, cs, W)
        outward_velocities(chain, xs, 0, xs, n, W)
        inward_inertias(chain, xs, n, _with_friction(fr, tau_mid, xs, n, tf), W)
        outward_accelerations(chain, a3, W)
        if on_acc:
            for i in range(n):
                a3[i] += dist[j1, i]
        for i in range(n):
            xs[i] = x[i] + h * (x[n + i] + half * a2[i])
            xs[n + i] = x[n + i] + h * a3[i]
        joint_trig_near(chain, xs, cs, W)
        outward_velocities(chain, xs, 0, xs, n, W)
        inward_inertias(chain, xs, n, _with_friction(fr, tau_end, xs, n, tf), W)
        outward_accelerations(chain, a4, W)
        if on_acc:
            for i in range(n):
                a4[i] += dist[j2, i]
        for i in range(n):
            v1 = x[n + i]
            v2 = v1 + half * a1[i]
            v3 = v1 + half * a2[i]
            v4 = v1 + h * a3[i]
            x[i] += sixth * (v1 + 2.0 * v2 + 2.0 * v3 + v4)
            x[n + i] = v1 + sixth * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
        if trace.shape[0] > 0:
            for i in range(2 * n):
                trace[s, i] = x[i]


@kernel
def rigid_arm_advance(derivative, t, x, u, dist, h, substeps, params, work, trace):
    """The plant's ``advance``: :func:`rk4_steps` on the arm's params and scratch."""
    n = u.shape[0]
    chain, fr, on_acc, gain = _unpack(params, n)
    tau, o = take_matrix(work, 0, 3, n)
    a1 = work[o : o + n]
    a2 = work[o + n : o + 2 * n]
    a3 = work[o + 2 * n : o + 3 * n]
    a4 = work[o + 3 * n : o + 4 * n]
    xs = work[o + 4 * n : o + 6 * n]
    cs, o = take_matrix(work, o + 6 * n, 3, n)
    W, o = take_matrix(work, o, n + 1, WORKSPACE_WIDTH)
    tf = work[o : o + n]
    ug = work[o + n : o + 2 * n]
    for i in range(n):
        ug[i] = gain[i] * u[i]
    rk4_steps(
        chain, x, ug, dist, h, substeps, tau, a1, a2, a3, a4, xs, cs, W, fr, tf, on_acc, trace
    )


@kernel
def rigid_arm_derivative(t, x, u, tau_d, params, work):
    """ẋ = [q̇; M⁻¹(g ∘ u − τ_d − V_m q̇ − G − F − c arctan(k q̇))] (or + τ_d on q̈), by the
    ABA."""
    n = u.shape[0]
    chain, fr, on_acc, gain = _unpack(params, n)
    W, o = take_matrix(work, 0, n + 1, WORKSPACE_WIDTH)
    tau = work[o : o + n]
    dx = work[o + n : o + 3 * n]
    for i in range(n):
        tau[i] = gain[i] * u[i] - (0.0 if on_acc else tau_d[i])
        if fr.shape[0] > 0:
            tau[i] -= fr[i, 0] * np.arctan(fr[i, 1] * x[n + i])
    joint_trig(chain, x, 0, W)
    outward_velocities(chain, x, 0, x, n, W)
    inward_inertias(chain, x, n, tau, W)
    qdd = dx[n:]
    outward_accelerations(chain, qdd, W)
    for i in range(n):
        dx[i] = x[n + i]
        if on_acc:
            qdd[i] += tau_d[i]
    return dx


@kernel
def rigid_arm_outputs(t, x, params, work):
    """Measured (q, q̇): the two halves of the state."""
    n = x.shape[0] // 2
    empty = work[0:0]
    return Measured(x[:n], x[n:], empty, empty, empty, empty)
