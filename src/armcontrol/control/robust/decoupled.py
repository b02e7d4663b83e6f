"""Decoupled design for an arm with constant diagonal inertia (book §5.4, Ex 5.4-1).

An arm whose dynamics are (5.152) τ = M q̈ + G(q) with (5.153) M = diag(m11, …) constant
(the book's five-bar under (5.151); here any Robot whose M(q) is constant diagonal and whose
Coriolis matrix vanishes, e.g. the Cartesian PP arm) is controlled by (5.154)

    τ = M(q̈_d + K_v ė + K_p e) + G(q),   (5.155) K_p = ω_n² I, K_v = 2ζω_n I,

which gives the exact linear error dynamics ë + K_v ė + K_p e = 0 for any gains.

The printed five-bar decoupling conditions (5.151) m1 = m2, a1 = a2, I1 = I2 are not verified
(Asada's condition is on the mass distribution; notes-ch5-6 §5 #22); the library has no
five-bar model, so :func:`require_decoupled` checks the property itself on the given Robot.

The law is the kernel :func:`decoupled_pd_law`, with G(q) from a Robot's model (the
controller's ``model``, set by :meth:`DecoupledPD.for_robot`); a G given as a Python function
(:meth:`DecoupledPD.create`) runs the same law in Python.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot, coriolis, gravity, inertia
from ...model import kernels as mk
from ..base import Controller, Measurement, Reference, as_gain, python_fallback, tracking_error
from ..law import Law, pack, take_matrix, take_vector


def require_decoupled(robot: Robot, samples, tol: float = 1e-9) -> np.ndarray:
    """The constant diagonal M of ``robot``, checked at the joint ``samples`` (M(q) constant
    and diagonal, V_m(q, q̇) = 0 for unit q̇); ValueError naming the first violation."""
    samples = np.atleast_2d(samples)
    m0 = inertia(robot, samples[0])
    for q in samples:
        m = inertia(robot, q)
        if np.max(np.abs(m - np.diag(np.diag(m)))) > tol:
            raise ValueError(
                f"{robot.name}: M(q) is not diagonal at q = {q.tolist()}: {m.tolist()}"
            )
        if np.max(np.abs(m - m0)) > tol:
            raise ValueError(f"{robot.name}: M(q) is not constant (q = {q.tolist()})")
        if np.max(np.abs(coriolis(robot, q, np.ones(robot.n)))) > tol:
            raise ValueError(f"{robot.name}: V_m(q, q̇) ≠ 0 at q = {q.tolist()}")
    return np.diag(np.diag(m0))


@kernel
def decoupled_pd_law(t, period, measured, reference, state, params, work):
    """τ = M(q̈_d + K_v ė + K_p e) + G(q) (5.154), M = diag(m) constant, e = q_d − q; params
    (m, K_p, K_v, the model chain for G)."""
    n = measured.q.shape[0]
    mass, o = take_vector(params, 0, n)
    kp, o = take_matrix(params, o, n, n)
    kv, o = take_matrix(params, o, n, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    tau = work[:n]
    mk.gravity_torque(chain, measured.q, tau)
    for i in range(n):
        s = reference[2, i]
        for j in range(n):
            s += kv[i, j] * (reference[1, j] - measured.qd[j])
            s += kp[i, j] * (reference[0, j] - measured.q[j])
        tau[i] += mass[i] * s
    return tau, state


@dataclass(frozen=True, eq=False)
class DecoupledPD(Controller):
    """τ = M(q̈_d + K_v ė + K_p e) + G(q) (5.154): ``mass`` the constant diagonal M (n,),
    ``gravity_term(q)`` the exact G; ``model`` the Robot whose G(q) ``gravity_term`` is (set by
    :meth:`for_robot`; the compiled law evaluates G from it), None for a G given only as a
    Python function."""

    mass: np.ndarray
    gravity_term: Callable
    kp: np.ndarray
    kv: np.ndarray
    model: Robot | None = None

    @classmethod
    def create(cls, mass, gravity_term: Callable, kp: ArrayLike, kv: ArrayLike) -> DecoupledPD:
        m = np.asarray(mass, dtype=float)
        if m.ndim == 2:
            if np.max(np.abs(m - np.diag(np.diag(m)))) > 0:
                raise ValueError(f"mass must be diagonal, got {m.tolist()}")
            m = np.diag(m)
        if m.ndim != 1 or not np.all(np.isfinite(m)) or np.any(m <= 0):
            raise ValueError(f"mass must be n positive numbers (the diagonal of M), got {mass!r}")
        if not callable(gravity_term):
            raise ValueError(f"gravity_term must be a callable q -> G(q), got {gravity_term!r}")
        n = m.shape[0]
        return cls(m, gravity_term, as_gain(kp, n, "kp"), as_gain(kv, n, "kv"))

    @classmethod
    def for_robot(cls, robot: Robot, kp: ArrayLike, kv: ArrayLike, samples=None) -> DecoupledPD:
        """From a Robot checked by :func:`require_decoupled` (default samples: 50 random q in
        the joint limits, seed 0), with G(q) = ``gravity(robot, q)``."""
        if samples is None:
            lim = np.where(np.isfinite(robot.qlim), robot.qlim, [-1.0, 1.0])
            samples = np.random.default_rng(0).uniform(lim[:, 0], lim[:, 1], (50, robot.n))
        m = require_decoupled(robot, samples)
        return replace(cls.create(np.diag(m), lambda q: gravity(robot, q), kp, kv), model=robot)

    @classmethod
    def natural_frequency(cls, robot: Robot, omega_n: float, zeta: float = 1.0) -> DecoupledPD:
        """(5.155) K_p = ω_n² I, K_v = 2ζω_n I."""
        if not (math.isfinite(omega_n) and omega_n > 0 and math.isfinite(zeta) and zeta > 0):
            raise ValueError(f"omega_n and zeta must be > 0, got {omega_n!r}, {zeta!r}")
        return cls.for_robot(robot, omega_n**2, 2.0 * zeta * omega_n)

    @property
    def n(self) -> int:
        return self.mass.shape[0]

    def compiled_law(self) -> Law | None:
        """:func:`decoupled_pd_law`; None when G is only a Python function (no ``model``)."""
        if self.model is None:
            return None
        params = pack(self.mass, self.kp, self.kv, self.model.kin.chain)
        return Law(decoupled_pd_law, params, work_size=self.n, name="DecoupledPD")

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a G given as a Python function, the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        e, ed = tracking_error(measurement, reference)
        nu = reference.qdd + self.kv @ ed + self.kp @ e
        return self.mass * nu + np.asarray(self.gravity_term(measurement.q), dtype=float)

    def error_system_matrix(self) -> np.ndarray:
        """A of d/dt[e; ė] = A[e; ė], A = [[0, I], [−K_p, −K_v]] (exact closed loop)."""
        n = self.n
        return np.block([[np.zeros((n, n)), np.eye(n)], [-self.kp, -self.kv]])
