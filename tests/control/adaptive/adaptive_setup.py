"""Shared set-up of the ch. 6 two-link tests: ex. 6.2-1 arm, q_d1 = q_d2 = sin t (6.16)."""

import math

import numpy as np

from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.model import forward_dynamics
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.trajectory import Sinusoid

TRUE = two_link_planar("ex6.2-1")
MASSES = LinearParametrisation.link_masses(two_link_planar("ex6.2-1-estimate"))
THETA_TRUE = np.array([0.8, 2.3])
SINE = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi)


def run_with_measured_acceleration(controller, robot, reference, duration, h, disturbance=None):
    """RK4 of plant + controller state where the controller's measurement carries the true q̈
    (the simulator's continuous mode reports q and q̇ only). Returns (t, q, qd, state)."""
    from armcontrol.control.adaptive.adaptive_computed_torque import (
        MeasurementWithAcceleration as Meas,
    )

    n = robot.n

    def f(t, X):
        q, qd, z = X[:n], X[n : 2 * n], X[2 * n :]
        ref = reference(t)
        tau = controller.torque(t, Meas(q=q, qd=qd), ref, z)
        if disturbance is not None:
            tau = tau - disturbance
        qdd = forward_dynamics(robot, q, qd, tau)
        rate = controller.state_rate(t, Meas(q=q, qd=qd, qdd=qdd), ref, z)
        return np.concatenate([qd, qdd, rate])

    ref0 = reference(0.0)
    from armcontrol.control.base import Measurement

    z0 = controller.initial_state(0.0, Measurement(q=np.zeros(n), qd=np.zeros(n)), ref0)
    X = np.concatenate([np.zeros(2 * n), z0])
    steps = int(round(duration / h))
    out = np.empty((steps + 1, X.size))
    out[0] = X
    for k in range(steps):
        t = k * h
        k1 = f(t, X)
        k2 = f(t + h / 2, X + h / 2 * k1)
        k3 = f(t + h / 2, X + h / 2 * k2)
        k4 = f(t + h, X + h * k3)
        X = X + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[k + 1] = X
    t = h * np.arange(steps + 1)
    return t, out[:, :n], out[:, n : 2 * n], out[:, 2 * n :]
