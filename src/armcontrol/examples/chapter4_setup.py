"""The set-up shared by chapter 4's examples from ex. 4.4-1 on (notes-ch4.md §0.3, §2).

Arm: the two-link planar elbow arm of ex. 3.2-2, m1 = m2 = 1 kg, a1 = a2 = 1 m, g = 9.8 (parameter
set "ex4.4-1"). Reference (4.65)–(4.66): θ1d = g1 sin(2πt/T_p), θ2d = g2 cos(2πt/T_p), g1 = g2 =
0.1 rad, T_p = 2 s. PD computed torque (4.63) with K_p = 100 I, K_v = 20 I (4.67): ω_n = 10,
critically damped.

The translation states no initial state; the documented default is rest at q = 0 (so e(0) =
(0, 0.1) rad, ė(0) = (0.1π, 0) rad/s), which is what notes-ch4.md computes its numbers from.
"""

from __future__ import annotations

import math

import numpy as np

from ..control import ComputedTorquePD
from ..model.arms import get
from ..trajectory import Sinusoid

KP = 100.0
KV = 20.0
AMPLITUDE = 0.1
TRAJECTORY_PERIOD = 2.0


def arm():
    """The ex. 4.4-1 two-link arm."""
    return get("two_link", parameter_set="ex4.4-1")


def reference() -> Sinusoid:
    """(4.65)–(4.66): 0.1 (sin πt, cos πt) rad."""
    return Sinusoid.create([0.0, 0.0], AMPLITUDE, TRAJECTORY_PERIOD, phase=[0.0, 0.5 * math.pi])


def controller(robot) -> ComputedTorquePD:
    """PD computed torque (4.63) with the book's gains (4.67)."""
    return ComputedTorquePD.create(robot, KP, KV)


def initial_state() -> tuple[np.ndarray, np.ndarray]:
    """The documented default q(0) = q̇(0) = 0 (not stated in the translation)."""
    return np.zeros(2), np.zeros(2)


def analytic_error(t: np.ndarray) -> np.ndarray:
    """e(t) of the exact closed loop ë + 20ė + 100e = 0 from e(0) = (0, 0.1), ė(0) = (0.1π, 0).

    Critically damped, double root −10: e_i = (e_i0 + (ė_i0 + 10 e_i0) t) e^{−10t}, so
    e1 = 0.1π t e^{−10t} (peak 0.01π/e at t = 0.1 s) and e2 = 0.1 (1 + 10t) e^{−10t}.
    """
    t = np.asarray(t, dtype=float)
    decay = np.exp(-10.0 * t)
    return np.column_stack([0.1 * math.pi * t * decay, 0.1 * (1.0 + 10.0 * t) * decay])


def fmt(values, digits: int = 4) -> str:
    """A short text form of a number or a per-joint vector."""
    a = np.atleast_1d(np.asarray(values, dtype=float))
    body = ", ".join(f"{v:.{digits}g}" for v in a)
    return body if a.size == 1 else f"({body})"
