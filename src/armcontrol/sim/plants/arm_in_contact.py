"""The arm in contact with its environment: M q̈ + V_m q̇ + G + F + τ_d + J_pᵀ(q) f = u (9.14).

State x = [q, q̇] and, with a force sensor that has a bandwidth, the sensor's filter state s
(3: the force components, :mod:`armcontrol.sim.force_sensor`); input u the joint torques;
outputs q, q̇ and ``force`` = the sensor's reading of f, the force the arm exerts on the
environments at the tool point (world frame; the moment about the tool point is zero for a
point contact). f is the sum over the environments of :mod:`armcontrol.sim.environments`
(surfaces that push back only in contact, a viscous medium, a general Python surface) at the
tool point p(q) and its velocity ṗ = J_p q̇; τ_e = J_pᵀ f (9.15) from power balance
q̇ᵀτ_e = ṗᵀf (9.16).

q̈ by the articulated-body algorithm on u − τ_d − J_pᵀ f. The environments are the plant's: the
controller has its own model of them (a stiffness k_e, a surface), as it has its own Robot.
:meth:`ArmInContact.contact_log` rebuilds the true force, the reading, the penetration and the
contact flag at every logged sample of a run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...control.force.geometry import SURFACE_WIDTH, surface_eval
from ...control.force.task import tool_jacobian, tool_pose
from ...control.law import Measured, pack, take_matrix, take_vector
from ...jit import kernel
from ...model.articulated_body import (
    WORKSPACE_WIDTH,
    inward_inertias,
    joint_trig,
    outward_accelerations,
    outward_velocities,
)
from ...model.kernels import CHAIN_WIDTH, REVOLUTE, TOOL, TYPE, E, R, _chain_local
from ...model.robot import Robot
from ..environments.contact import (
    ENV_WIDTH,
    ENVIRONMENT_TYPES,
    MEDIUM_KIND,
    ImplicitSurface,
    environment_force_at,
    pack_environments,
)
from ..force_sensor import SENSOR_HEAD, ForceSensor
from .base import Plant, PlantKernels, rk4_advance


@kernel
def _layout(params):
    """(n, chain, environments, extra force (3), sensor head, bias (3), noise table (3 × L))
    of the plant's params [n, chain, count, environments, extra, sensor block]."""
    n = int(params[0])
    chain, o = take_matrix(params, 1, n + 1, CHAIN_WIDTH)
    ne = int(params[o])
    envs, o = take_matrix(params, o + 1, ne, ENV_WIDTH)
    extra, o = take_vector(params, o, 3)
    head, o = take_vector(params, o, SENSOR_HEAD)
    bias, o = take_vector(params, o, 3)
    L = int(head[4])
    table, o = take_matrix(params, o, 3 if L > 0 else 0, L)
    return n, chain, envs, extra, head, bias, table


@kernel
def tool_point_jacobian(chain, W, S):
    """From the local frames (E_i, r_i) in W's columns E, R (the ABA's pass 1, or
    ``_chain_local``): S[3i : 3i+3] ← column i of J_p, S[3n : 3n+3] ← the tool point p.

    The world frames are carried as scalars (no arrays: this runs at every integrator stage);
    the joint axes z_i and origins o_i are parked in S[3n+3 : 3n+3+6n] for the second pass.
    """
    n = chain.shape[0] - 1
    a = 3 * n + 3  # z_i, o_i
    r00 = r11 = r22 = 1.0
    r01 = r02 = r10 = r12 = r20 = r21 = 0.0
    o0 = o1 = o2 = 0.0
    for i in range(n):
        x0, x1, x2 = W[i, R], W[i, R + 1], W[i, R + 2]
        o0, o1, o2 = (o0 + r00 * x0 + r01 * x1 + r02 * x2, o1 + r10 * x0 + r11 * x1 + r12 * x2,
                      o2 + r20 * x0 + r21 * x1 + r22 * x2)  # fmt: skip
        e = W[i]
        n00 = r00 * e[E] + r01 * e[E + 3] + r02 * e[E + 6]
        n01 = r00 * e[E + 1] + r01 * e[E + 4] + r02 * e[E + 7]
        n02 = r00 * e[E + 2] + r01 * e[E + 5] + r02 * e[E + 8]
        n10 = r10 * e[E] + r11 * e[E + 3] + r12 * e[E + 6]
        n11 = r10 * e[E + 1] + r11 * e[E + 4] + r12 * e[E + 7]
        n12 = r10 * e[E + 2] + r11 * e[E + 5] + r12 * e[E + 8]
        n20 = r20 * e[E] + r21 * e[E + 3] + r22 * e[E + 6]
        n21 = r20 * e[E + 1] + r21 * e[E + 4] + r22 * e[E + 7]
        n22 = r20 * e[E + 2] + r21 * e[E + 5] + r22 * e[E + 8]
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = n00, n01, n02, n10, n11, n12, n20, n21, n22
        S[a + 6 * i], S[a + 6 * i + 1], S[a + 6 * i + 2] = r02, r12, r22
        S[a + 6 * i + 3], S[a + 6 * i + 4], S[a + 6 * i + 5] = o0, o1, o2
    t0, t1, t2 = chain[n, TOOL + 3], chain[n, TOOL + 7], chain[n, TOOL + 11]
    p0 = o0 + r00 * t0 + r01 * t1 + r02 * t2
    p1 = o1 + r10 * t0 + r11 * t1 + r12 * t2
    p2 = o2 + r20 * t0 + r21 * t1 + r22 * t2
    for i in range(n):
        z0, z1, z2 = S[a + 6 * i], S[a + 6 * i + 1], S[a + 6 * i + 2]
        if chain[i, TYPE] == REVOLUTE:
            d0, d1, d2 = p0 - S[a + 6 * i + 3], p1 - S[a + 6 * i + 4], p2 - S[a + 6 * i + 5]
            S[3 * i], S[3 * i + 1], S[3 * i + 2] = z1 * d2 - z2 * d1, z2 * d0 - z0 * d2, \
                z0 * d1 - z1 * d0  # fmt: skip
        else:
            S[3 * i], S[3 * i + 1], S[3 * i + 2] = z0, z1, z2
    S[3 * n], S[3 * n + 1], S[3 * n + 2] = p0, p1, p2


@kernel
def contact_force_at(chain, envs, params, ox, qd, W, S):
    """The contact at the local frames in W and the velocities q̇: S ← [J_p (3n), p, ṗ, f]
    (f the total force on the environments, plus the Python force at params[ox : ox + 3])."""
    n = qd.shape[0]
    tool_point_jacobian(chain, W, S)
    o = 3 * n
    for a in range(3):
        s = 0.0
        for j in range(n):
            s += S[3 * j + a] * qd[j]
        S[o + 3 + a] = s
    environment_force_at(envs, S, o)
    for a in range(3):
        S[o + 6 + a] += params[ox + a]


def derivative_work(n: int, m: int) -> int:
    """Scratch of the derivative: the ABA workspace, then J_p, p, ṗ, f (3n + 9), the axes and
    origins (6n), τ (n), ẋ (m)."""
    return (n + 1) * WORKSPACE_WIDTH + 3 * n + 9 + 6 * n + n + m


@kernel
def arm_in_contact_derivative(t, x, u, tau_d, params, work):
    """ẋ = [q̇; M⁻¹(u − τ_d − V_m q̇ − G − F − J_pᵀ f); ω_c(f + σ_w w(t) − s)]."""
    n = int(params[0])
    chain, o = take_matrix(params, 1, n + 1, CHAIN_WIDTH)
    ne = int(params[o])
    envs, ox = take_matrix(params, o + 1, ne, ENV_WIDTH)
    oh = ox + 3  # the sensor block
    W, o = take_matrix(work, 0, n + 1, WORKSPACE_WIDTH)
    S = work[o : o + 10 * n + 9]
    tau = work[o + 10 * n + 9 : o + 11 * n + 9]
    m = x.shape[0]
    dx = work[o + 11 * n + 9 : o + 11 * n + 9 + m]
    qd = x[n : 2 * n]
    # the ABA's pass 1 writes the local frames, from which the tool point and J_p follow;
    # then passes 2 and 3 on u − τ_d − J_pᵀ f
    joint_trig(chain, x, 0, W)
    outward_velocities(chain, x, 0, x, n, W)
    contact_force_at(chain, envs, params, ox, qd, W, S)
    of = 3 * n + 6
    for i in range(n):
        tau[i] = u[i] - tau_d[i] - (S[3 * i] * S[of] + S[3 * i + 1] * S[of + 1]
                                    + S[3 * i + 2] * S[of + 2])  # fmt: skip
    inward_inertias(chain, x, n, tau, W)
    outward_accelerations(chain, dx[n : 2 * n], W)
    for i in range(n):
        dx[i] = qd[i]
    if params[oh] != 0.0:
        w = params[oh + 1]
        sig = params[oh + 2]
        L = int(params[oh + 4])
        ot = oh + SENSOR_HEAD + 3  # the noise table (3 × L), after the bias
        k = int(np.floor(t * params[oh + 3] + 1e-9)) % L if L > 0 else 0
        for a in range(3):
            noise = sig * params[ot + a * L + k] if L > 0 else 0.0
            dx[2 * n + a] = w * (S[of + a] + noise - x[2 * n + a])
    return dx


@kernel
def sensor_reading(head, bias, value, out):
    """out ← sat(value + bias) (the reading, from the true force or the filter state)."""
    lim = head[5]
    for a in range(out.shape[0]):
        v = value[a] + bias[a]
        if lim > 0.0:
            v = -lim if v < -lim else (lim if v > lim else v)
        out[a] = v


@kernel
def arm_in_contact_outputs(t, x, params, work):
    """Measured q, q̇ and force = the sensor's reading (the last 3 entries of the scratch)."""
    n, chain, envs, extra, head, bias, table = _layout(params)
    out = work[work.shape[0] - 3 :]
    if head[0] != 0.0:
        sensor_reading(head, bias, x[2 * n : 2 * n + 3], out)
    else:
        W, o = take_matrix(work, 0, n + 1, WORKSPACE_WIDTH)
        S = work[o : o + 10 * n + 9]
        _chain_local(chain, x, W)
        ox = 1 + (n + 1) * CHAIN_WIDTH + 1 + envs.shape[0] * ENV_WIDTH
        contact_force_at(chain, envs, params, ox, x[n : 2 * n], W, S)
        sensor_reading(head, bias, S[3 * n + 6 : 3 * n + 9], out)
    empty = work[0:0]
    return Measured(x[:n], x[n : 2 * n], empty, out, empty, empty)


@dataclass(frozen=True, eq=False)
class ArmInContact(Plant):
    """An arm whose tool touches ``environments`` (module docstring).

    Parameters
    ----------
    robot : Robot
        The true arm.
    environments : sequence
        :class:`~armcontrol.sim.environments.CompliantSurface`,
        :class:`~armcontrol.sim.environments.ViscousMedium`,
        :class:`~armcontrol.sim.environments.ImplicitSurface` (the last one makes the plant a
        Python plant).
    sensor : ForceSensor
        The wrist force sensor (default ideal).
    disturbance : callable t ↦ τ_d, optional
        As for :class:`~armcontrol.sim.RigidArm` (sampled at every integrator stage).
    """

    robot: Robot
    environments: tuple = ()
    sensor: ForceSensor = ForceSensor()
    disturbance: Callable | None = None

    def __post_init__(self):
        envs = self.environments
        envs = (envs,) if isinstance(envs, ENVIRONMENT_TYPES) else tuple(envs)
        for e in envs:
            if not isinstance(e, ENVIRONMENT_TYPES):
                raise ValueError(
                    "ArmInContact.environments must hold CompliantSurface, ViscousMedium or "
                    f"ImplicitSurface values, got {type(e).__name__}"
                )
        object.__setattr__(self, "environments", envs)
        if not isinstance(self.sensor, ForceSensor):
            raise ValueError(f"ArmInContact.sensor must be a ForceSensor, got {self.sensor!r}")
        self.sensor.bias_vector(3)  # checks the bias's length

    @property
    def n(self) -> int:  # type: ignore[override]  # Plant.n: int, here the robot's
        return self.robot.n

    def state_size(self) -> int:
        return 2 * self.n + (3 if self.sensor.filtered else 0)

    def state_names(self) -> list[str]:
        n = self.n
        names = [f"q{i + 1}" for i in range(n)] + [f"qd{i + 1}" for i in range(n)]
        if self.sensor.filtered:
            names += ["sensor_fx", "sensor_fy", "sensor_fz"]
        return names

    def output_names(self) -> list[str]:
        return []

    @property
    def python_environments(self) -> tuple:
        return tuple(e for e in self.environments if isinstance(e, ImplicitSurface))

    @property
    def compiled(self) -> bool:
        return not self.python_environments

    def kernels(self) -> PlantKernels:
        n = self.n
        m = self.state_size()
        envs = pack_environments(self.environments)
        params = pack(
            float(n), self.robot.kin.chain, float(envs.shape[0]), envs, np.zeros(3),
            self.sensor.packed(3),
        )  # fmt: skip
        work = 5 * m + derivative_work(n, m) + 3
        return PlantKernels(
            derivative=arm_in_contact_derivative,
            advance=rk4_advance,
            outputs=arm_in_contact_outputs,
            params=params,
            work_size=work,
            acceleration_offset=n,
            input_size=n,
        )

    # --- the Python side -----------------------------------------------------------------
    def _extra_slot(self) -> slice:
        o = 1 + (self.n + 1) * CHAIN_WIDTH + 1
        o += len(pack_environments(self.environments)) * ENV_WIDTH
        return slice(o, o + 3)

    def _python_force(self, q, qd) -> np.ndarray:
        """The force on the Python environments at (q, q̇) (zero without any)."""
        envs = self.python_environments
        if not envs:
            return np.zeros(3)
        from ...model.kinematics import fkine, jacobian

        p = fkine(self.robot, q)[:3, 3]
        pd = jacobian(self.robot, q)[:3] @ np.asarray(qd, dtype=float)
        return sum((e.force(p, pd) for e in envs), np.zeros(3))

    def _with_python_force(self, x, call):
        if not self.python_environments:
            return call()
        k = self._kernels()
        n = self.n
        slot = self._extra_slot()
        k.params[slot] = self._python_force(x[:n], x[n : 2 * n])
        try:
            return call()
        finally:
            k.params[slot] = 0.0

    def derivative(self, t: float, x, u) -> np.ndarray:
        x = self._check_state(x)
        return self._with_python_force(x, lambda: Plant.derivative(self, t, x, u))

    def measure(self, x):
        x = self._check_state(x)
        return self._with_python_force(x, lambda: Plant.measure(self, x))

    def initial_state(self, q0, qd0=None) -> np.ndarray:
        """[q0, q̇0] and, with a filtered sensor, s(0) = the true force at (q0, q̇0) (a settled
        sensor)."""
        n = self.n
        q0 = np.asarray(q0, dtype=float)
        qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, dtype=float)
        for name, v in (("q0", q0), ("qd0", qd0)):
            if v.shape != (n,):
                raise ValueError(
                    f"{name} must have {n} entries for {self.robot.name}, got shape {v.shape}"
                )
        x = np.concatenate([q0, qd0])
        if self.sensor.filtered:
            x = np.concatenate([x, self.contact_force(np.concatenate([x, np.zeros(3)]))])
        return x

    def contact_force(self, x) -> np.ndarray:
        """The true force f (3) on the environments at state x."""
        x = np.ascontiguousarray(x, dtype=float)
        n = self.n
        k = self._kernels()
        chain, envs = self.robot.kin.chain, pack_environments(self.environments)
        W = np.zeros((n + 1, WORKSPACE_WIDTH))
        S = np.zeros(10 * n + 9)
        _chain_local(chain, np.ascontiguousarray(x[:n]), W)
        params = np.array(k.params)
        params[self._extra_slot()] = 0.0
        ox = self._extra_slot().start
        contact_force_at(chain, envs, params, ox, np.ascontiguousarray(x[n : 2 * n]), W, S)
        return S[3 * n + 6 : 3 * n + 9] + self._python_force(x[:n], x[n : 2 * n])

    def contact_log(self, result) -> ContactLog:
        """The true force, the sensor's reading, each environment's penetration and contact
        flag at every sample of ``result`` (a run of this plant)."""
        X = np.asarray(result.state, dtype=float)
        n = self.n
        chain = self.robot.kin.chain
        rows = X.shape[0]
        force = np.empty((rows, 3))
        pen = np.empty((rows, len(self.environments)))
        tool = np.empty((rows, 3))
        for k in range(rows):
            force[k] = self.contact_force(X[k])
            q, qd = X[k, :n], X[k, n : 2 * n]
            p, pd = _tool_point(chain, q, qd)
            tool[k] = p
            for j, e in enumerate(self.environments):
                pen[k, j] = _penetration(e, p)
        if self.sensor.filtered:
            reading = self.sensor.apply(X[:, 2 * n : 2 * n + 3])
        else:
            reading = self.sensor.apply(force)
        names = [getattr(e, "name", type(e).__name__) for e in self.environments]
        return ContactLog(np.asarray(result.t), force, reading, pen, pen > 0.0, tool, names)


def _tool_point(chain, q, qd):
    n = q.shape[0]
    Rw, pw, p, R, J6 = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty(3), np.empty((3, 3)), \
        np.empty((6, n))  # fmt: skip
    tool_pose(chain, np.ascontiguousarray(q), Rw, pw, p, R)
    tool_jacobian(chain, Rw, pw, p, J6)
    return p, J6[:3] @ qd


def _penetration(env, p) -> float:
    """δ = φ/|∇φ| of a surface environment at p (0 for a medium: it is everywhere)."""
    if isinstance(env, ImplicitSurface):
        phi, grad = env.geometry(p)
    elif env.row()[0] == MEDIUM_KIND:
        return 0.0
    else:
        grad = np.empty(3)
        phi = surface_eval(env.row()[1 : 1 + SURFACE_WIDTH], np.asarray(p, float), grad)
    g = float(np.linalg.norm(grad))
    return phi / g if g > 0 else 0.0


@dataclass(frozen=True)
class ContactLog:
    """Contact quantities of a run at its samples: the true force f (N×3, world, on the
    environment), the sensor's ``reading`` (N×3), each environment's ``penetration`` δ
    (N×E, > 0 in contact; 0 for a medium) and ``in_contact`` flag, the ``tool`` point (N×3)."""

    t: np.ndarray
    force: np.ndarray
    reading: np.ndarray
    penetration: np.ndarray
    in_contact: np.ndarray
    tool: np.ndarray
    names: list

    def along(self, direction) -> tuple[np.ndarray, np.ndarray]:
        """(true, read) force components along a world direction (normalised)."""
        d = np.asarray(direction, dtype=float).reshape(-1)
        if d.shape == (2,):
            d = np.array([d[0], d[1], 0.0])
        d = d / np.linalg.norm(d)
        return self.force @ d, self.reading @ d


__all__ = ["ArmInContact", "ContactLog", "arm_in_contact_derivative", "arm_in_contact_outputs"]
