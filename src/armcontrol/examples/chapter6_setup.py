"""Shared set-up of the two-link examples of ch. 6 (6.2-1, 6.2-2, 6.3-1, 6.7-1, 6.7-2).

Book data (notes-ch5-6 §2): the two-link arm with point masses, l1 = l2 = 1 m, true m1 = 0.8,
m2 = 2.3 kg, friction neglected, g = 9.8 (not stated in ch. 6, ch. 5's value); q_d1 = q_d2 = sin t
(6.16); q(0) = q̇(0) = 0. No duration, step or integrator is printed: the examples simulate the
continuous law with RK4 (1 ms steps, the law at every stage), logged every 10 ms.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..control.adaptive.parametrisation import LinearParametrisation
from ..model.arms.two_link import two_link_planar
from ..sim import RigidArm, simulate
from ..trajectory import Sinusoid
from .chapter4_setup import fmt
from .declaration import Run, run_figures
from .run_figures import write_run_figures

__all__ = ["fmt"]

THETA_TRUE = np.array([0.8, 2.3])
#: ex. 6.7-1's disturbance T_d = (2, 1) N·m (6.177)
DISTURBANCE = np.array([2.0, 1.0])


def arm():
    return two_link_planar("ex6.2-1")


def masses() -> LinearParametrisation:
    """θ = (m1, m2) on the controller's model (ex. 6.2-1's estimate m̂ = (0.85, 2.2))."""
    return LinearParametrisation.link_masses(two_link_planar("ex6.2-1-estimate"))


def reference():
    return Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi)


def run(controller, duration: float, disturbance=None):
    """The continuous closed loop from rest at q = 0."""
    if disturbance is None:
        plant = RigidArm(arm())
    else:
        td = np.asarray(disturbance, dtype=float)
        plant = RigidArm(arm(), disturbance=lambda t: np.tile(td, (np.size(t), 1)))
    return simulate(plant, controller, reference(), duration, q0=[0, 0], qd0=[0, 0],
                    output_interval=1e-2, substeps=10)  # fmt: skip


def figures(results: dict, out_dir) -> list[Path]:
    """Every figure of each run into ``out_dir/<run name>/``."""
    return write_run_figures(results, out_dir, arm())


def run_of(key: str, label: str, controller, duration, disturbance=None) -> Run:
    """A declared run of ``controller()`` for ``duration(quick)`` s (see :func:`run`)."""
    return Run(key, lambda quick: run(controller(), duration(quick), disturbance), label)


def declared_figures(m, folder) -> list[Path]:
    """Every figure of each declared run into ``folder/<slug of its label>/``."""
    return run_figures(m, folder, arm())
