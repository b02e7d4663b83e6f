"""Shared set-up of the two-link examples of ch. 7 (7.2-1 DCAL, 7.2-2 RCL, 7.3-1 adaptive robust).

Book data (notes-ch7-8 §2): the two-link arm of ex. 6.2-1 with point masses, l1 = l2 = 1 m,
m1 = 0.8, m2 = 2.3 kg, g = 9.8 (not stated); 7.3-1 adds F_d q̇ = 3q̇ (7.93) and
T_d = (0.5 sin t, 0.2 cos t) (7.94). The text gives neither q(0), q̇(0), a duration nor a step:
q(0) = q̇(0) = 0 (as ex. 6.2-1) and the durations of each example's docstring are this
implementation's choices.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..model.arms.two_link import two_link_planar
from ..sim import RigidArm, simulate
from ..trajectory import Sinusoid
from .chapter4_setup import fmt
from .chapter6_setup import THETA_TRUE, masses
from .declaration import run_figures

__all__ = ["THETA_TRUE", "fmt", "masses"]

PERIOD = 2.0 * math.pi  # of q_d = sin t, cos t


def arm():
    """The true arm of ex. 7.2-1 and 7.2-2 (ex. 6.2-1's)."""
    return two_link_planar("ex6.2-1")


def arm_with_friction():
    """The true arm of ex. 7.3-1: ex. 6.2-1's with F_d q̇ = 3q̇ (7.93)."""
    return two_link_planar("ex7.3-1")


def same_sines():
    """q_d1 = q_d2 = sin t (ex. 7.2-1)."""
    return Sinusoid.create([0.0, 0.0], 1.0, PERIOD)


def sine_cosine(t0: float = 0.0):
    """q_d1 = sin t, q_d2 = cos t (ex. 7.2-2, 7.3-1), shifted to start at t0."""
    w0 = 2.0 * math.pi * t0 / PERIOD
    return Sinusoid.create([0.0, 0.0], 1.0, PERIOD, phase=[w0, w0 + 0.5 * math.pi])


def disturbance(t):
    """T_d = (0.5 sin t, 0.2 cos t) (7.94), shape (len(t), 2)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.stack([0.5 * np.sin(t), 0.2 * np.cos(t)], axis=1)


def run_continuous(controller, plant, reference, duration: float):
    """The continuous closed loop from rest at q = 0: RK4 at 0.5 ms, logged every 10 ms."""
    return simulate(plant, controller, reference, duration, q0=[0, 0], qd0=[0, 0],
                    output_interval=1e-2, substeps=20)  # fmt: skip


def rigid(robot, with_disturbance: bool = False):
    return RigidArm(robot, disturbance=disturbance if with_disturbance else None)


def windows(t, values, edges) -> list[float]:
    """max |values| over each window [edges[i], edges[i+1]] (all columns)."""
    out = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        w = (t >= a - 1e-9) & (t <= b + 1e-9)
        out.append(float(np.abs(values[w]).max()))
    return out


def spread(values, digits: int = 3) -> str:
    """Numbers as "a, b, c" at ``digits`` significant digits (the windowed peaks of a claim)."""
    return ", ".join(f"{v:.{digits}g}" for v in values)


def figures(m, folder: Path, robot=arm) -> list[Path]:
    """Every figure of each run into ``folder/<slug of the run's label>/`` (``robot()`` the arm
    drawn)."""
    return run_figures(m, folder, robot())
