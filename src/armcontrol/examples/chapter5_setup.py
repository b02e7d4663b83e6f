"""The set-up shared by chapter 5's examples 5.2-1 … 5.3-1 (notes-ch5-6.md §2, §0.4).

Arm: the two-link planar arm of ex. 3.2-2 with point masses, m1 = m2 = 1 kg, a1 = a2 = 1 m,
g = 9.8 (parameter set "ex5.2-1", text lines 4050–4062). Reference (5.38): q_d = [sin t, cos t].

The translation states only "e(0) = 0" / "e(0) = ė(0) = 0" and no duration or integrator; the
documented defaults are q(0) = q_d(0) = [0, 1], q̇(0) = q̇_d(0) = [1, 0] (zero initial error),
10 s, continuous law evaluated at every RK4 stage with 2 ms steps (1 ms without ``quick``), which
is what the notes' own numbers were computed with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..control.robust.nominal_model import NominalModel
from ..model import Robot, coriolis
from ..model.arms.two_link import two_link_planar
from ..sim import RigidArm, simulate
from ..sim.metrics import max_error
from ..trajectory import Sinusoid
from .chapter4_setup import fmt as fmt  # re-exported: examples call setup.fmt
from .declaration import Metric, Run, run_figures

#: The examples' crude nominal inertia (5.140): M̂ = 6I, N̂ = 0.
MHAT = 6.0
DURATION = 10.0


def arm() -> Robot:
    """The ch. 5 two-link arm (m = a = 1, g = 9.8)."""
    return two_link_planar("ex5.2-1")


def reference() -> Sinusoid:
    """(5.38) q_d = [sin t, cos t]."""
    return Sinusoid.create([0.0, 0.0], 1.0, 2.0 * math.pi, phase=[0.0, 0.5 * math.pi])


def initial_state() -> tuple[np.ndarray, np.ndarray]:
    """q(0) = [0, 1], q̇(0) = [1, 0]: e(0) = ė(0) = 0 (the text's "e(0) = 0")."""
    return np.array([0.0, 1.0]), np.array([1.0, 0.0])


def run(controller, robot=None, quick: bool = False, duration: float = DURATION, **kw):
    """Simulate ``controller`` on the ch. 5 arm from the default state (continuous law)."""
    robot = arm() if robot is None else robot
    q0, qd0 = initial_state()
    step = 2e-3 if quick else 1e-3
    return simulate(
        RigidArm(robot),
        controller,
        reference(),
        duration,
        q0=q0,
        qd0=qd0,
        output_interval=step,
        substeps=1,
        **kw,
    )


@dataclass(frozen=True, eq=False)
class VelocityCompensatedNominal(NominalModel):
    """M̂ = constant, V̂_m = V_m of ``robot`` (the quadratic velocity terms known), Ĝ = F̂ = 0
    (Ex 5.2-4's reading of "α2 = 0": only the velocity terms of N are compensated)."""

    matrix: np.ndarray
    robot: Robot

    @property
    def n(self) -> int:
        return self.robot.n

    def inertia(self, q) -> np.ndarray:
        return np.array(self.matrix)

    def coriolis(self, q, qd) -> np.ndarray:
        return coriolis(self.robot, q, qd)

    def gravity(self, q) -> np.ndarray:
        return np.zeros(self.n)

    def friction(self, qd) -> np.ndarray:
        return np.zeros(self.n)

    def friction_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(self.n), np.zeros(self.n)


def run_of(key: str, label: str, controller, robot=arm, **kw) -> Run:
    """A declared run of ``controller()`` on ``robot()`` (both built when it runs), see
    :func:`run`."""
    return Run(key, lambda quick: run(controller(), robot(), quick, **kw), label)


def error_torque_metrics(runs) -> tuple[Metric, ...]:
    """max |e| of every run, then max |τ| of every run (the ch. 5 metrics table)."""
    return tuple(
        Metric(r.label, quantity, partial(lambda key, f, m: fmt(f(m.runs[key])), r.key, f))
        for quantity, f in (
            ("max |e| [rad]", max_error),
            ("max |τ| [N·m]", lambda res: np.abs(res.torque).max(0)),
        )
        for r in runs
    )


def figures(m, folder) -> list:
    """tracking/error/torque figures of every run into ``folder/<run label's slug>/``."""
    return run_figures(m, folder, arm())
