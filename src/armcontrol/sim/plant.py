"""The plant: the arm the controller drives, with what the controller does not know.

A plant is ẋ = f(t, x, u) with a state vector of its own layout (``state_size``), the joint
positions and velocities it exposes to sensors (``joint_state``), and an optional compiled
``advance`` that integrates it between samples. :class:`RigidArm` is
M(q)q̈ + V_m(q, q̇)q̇ + G(q) + F(q̇) + τ_d(t) = u   (book (3.92), (4.28)),
with the arm's true parameters (payload, parameter errors) in its own Robot; actuator dynamics
and contact are further plants with longer state vectors.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import Robot, forward_dynamics
from ..model.smooth_friction import SmoothFriction
from . import kernels as _k


@dataclass(frozen=True, eq=False)
class RigidArm:
    """A rigid arm; state x = [q, q̇].

    Parameters
    ----------
    robot : Robot
        The *true* arm (with its payload and parameter errors; the controller has its own model).
    disturbance : callable t ↦ τ_d (n,), optional
        Additive disturbance torque with the book's sign, M q̈ + N + τ_d = u (3.92). It must
        accept an array of times and return shape (len(t), n) (it is sampled at every
        integrator stage).
    extra_torque : callable (t, q, q̇) ↦ (n,), optional
        Further joint forces on the left side (e.g. contact). A plant with it is integrated in
        Python rather than in compiled code.
    smooth_friction : SmoothFriction, optional
        Joint friction c_i arctan(k q̇_i) beside the Robot's own F_v q̇ + F_c sgn(q̇) (e.g. the
        triple-step paper's arm), integrated in compiled code.
    """

    robot: Robot
    disturbance: Callable | None = None
    extra_torque: Callable | None = None
    smooth_friction: SmoothFriction | None = None

    def __post_init__(self):
        f = self.smooth_friction
        if f is not None and (not isinstance(f, SmoothFriction) or f.n != self.robot.n):
            raise ValueError(
                f"smooth_friction must be a SmoothFriction for the {self.robot.n} joints of "
                f"{self.robot.name}, got {f!r}"
            )

    def friction_table(self) -> np.ndarray:
        """(c_i, k) rows of the smooth friction for the compiled integrator ((0, 2): none)."""
        if self.smooth_friction is None:
            return _NO_FRICTION
        return self.smooth_friction.table()

    @property
    def n(self) -> int:
        return self.robot.n

    def state_size(self) -> int:
        return 2 * self.robot.n

    def initial_state(self, q0, qd0=None) -> np.ndarray:
        q0 = np.asarray(q0, dtype=float)
        qd0 = np.zeros(self.n) if qd0 is None else np.asarray(qd0, dtype=float)
        for name, v in (("q0", q0), ("qd0", qd0)):
            if v.shape != (self.n,):
                raise ValueError(
                    f"{name} must have {self.n} entries for {self.robot.name}, got shape {v.shape}"
                )
        return np.concatenate([q0, qd0])

    def joint_state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = self.n
        return x[:n], x[n : 2 * n]

    def derivative(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        n = self.n
        q, qd = x[:n], x[n:]
        tau = np.array(u, dtype=float)
        if self.disturbance is not None:
            tau = tau - np.asarray(self.disturbance(np.atleast_1d(t)), dtype=float).reshape(n)
        if self.extra_torque is not None:
            tau = tau - np.asarray(self.extra_torque(t, q, qd), dtype=float)
        if self.smooth_friction is not None:
            tau = tau - self.smooth_friction(qd)
        return np.concatenate([qd, forward_dynamics(self.robot, q, qd, tau)])

    @property
    def compiled(self) -> bool:
        """Whether :meth:`advance` runs in compiled code."""
        return self.extra_torque is None

    def advance(
        self, t: float, x: np.ndarray, u: np.ndarray, dt: float, substeps: int
    ) -> np.ndarray:
        """x(t + dt) by ``substeps`` classical RK4 steps with u held (zero-order hold)."""
        if not self.compiled:
            return rk4_python(self.derivative, t, x, u, dt, substeps)
        h = dt / substeps
        if self.disturbance is None:
            dist = _NO_DISTURBANCE.get(self.n)
            if dist is None:
                dist = _NO_DISTURBANCE[self.n] = np.zeros((1, self.n))
        else:
            times = t + 0.5 * h * np.arange(2 * substeps + 1)
            dist = np.ascontiguousarray(self.disturbance(times), dtype=float)
            if dist.shape != (times.size, self.n):
                raise ValueError(
                    f"disturbance(t) must return shape (len(t), {self.n}), got {dist.shape}"
                )
        out = np.empty_like(x)
        _k.rk4_rigid(
            self.robot.kin.chain,
            x,
            np.ascontiguousarray(u, dtype=float),
            dist,
            h,
            substeps,
            self.friction_table(),
            out,
        )
        return out


_NO_DISTURBANCE: dict[int, np.ndarray] = {}
_NO_FRICTION = np.zeros((0, 2))  # writable like a friction table: one compiled signature


def rk4_python(f, t: float, x: np.ndarray, u, dt: float, substeps: int) -> np.ndarray:
    """Classical 4th-order Runge–Kutta (app. B, TRESP) with u held over the step."""
    h = dt / substeps
    for i in range(substeps):
        s = t + i * h
        k1 = f(s, x, u)
        k2 = f(s + 0.5 * h, x + 0.5 * h * k1, u)
        k3 = f(s + 0.5 * h, x + 0.5 * h * k2, u)
        k4 = f(s + h, x + h * k3, u)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x
