"""Example 4.4-1: simulation of PD computed-torque control (book §4.4, notes-ch4.md §2).

Book set-up: the two-link planar elbow arm (m1 = m2 = 1 kg, a1 = a2 = 1 m), the law
τ = M(q)(q̈_d + K_v ė + K_p e) + N(q, q̇) (4.63), e = q_d − q (4.64), the reference
θ1d = 0.1 sin(2πt/2), θ2d = 0.1 cos(2πt/2) (4.65)–(4.66) and K_p = 100, K_v = 20 (time constant
0.1 s, critical damping) (4.67), simulated continuously (TRESP, the controller inside F).

Lost in the translation (notes §0.1): part c (the TRESP subroutines, Fig. 4.4.2) and **all
simulation results**; the initial state and duration; the gravity vector ((4.61) prints M and V
only, so G of ex. 3.2-2 with g = 9.8 is used).

Documented defaults: start at rest at q = 0; 10 s (``quick``: 3 s); RK4 with 0.2 ms steps, the
law evaluated at every RK stage (the book's CTL inside F), logged every 1 ms. With no printed
result, the checks are derived ones (the exact closed loop ë + K_v ė + K_p e = 0 from the default
initial state) and this implementation's own numbers (τ(0) and the steady tracking torques).
"""

from __future__ import annotations

import math

import numpy as np

from ..sim import RigidArm, simulate
from ..sim.metrics import max_error
from . import chapter4_setup as setup
from .declaration import Claim, Example, Metric, Run, run_figures

TITLE = "PD computed-torque control of the two-link arm (continuous)"


def _duration(quick: bool) -> float:
    return 3.0 if quick else 10.0


def simulate_continuous(quick: bool):
    """The law at every RK stage, RK4 0.2 ms, logged every 1 ms, from rest at q = 0."""
    robot = setup.arm()
    q0, qd0 = setup.initial_state()
    return simulate(
        RigidArm(robot),
        setup.controller(robot),
        setup.reference(),
        _duration(quick),
        q0=q0,
        qd0=qd0,
        output_interval=1e-3,
        substeps=5,
    )


def measure(m) -> dict:
    result = m.runs["continuous"]
    t, e, tau = result.t, result.error, result.torque
    duration = _duration(m.quick)
    return {
        "duration": duration,
        "t": t,
        "e": e,
        "tau": tau,
        "deviation": float(np.max(np.abs(e - setup.analytic_error(t)))),
        "i_peak": int(np.argmax(np.abs(e[:, 0]))),
        "tau_steady": np.max(np.abs(tau[t >= duration - 2.0]), axis=0),
    }


def _no_overshoot(m):
    late = np.abs(m.e[m.t >= 1.0])
    holds = bool(np.all(m.e >= -1e-9)) and bool(np.all(late < 1e-3))
    return holds, (
        f"min e = {setup.fmt(m.e.min(axis=0))} rad (no sign change); "
        f"max |e| for t ≥ 1 s = {setup.fmt(late.max(axis=0))} rad"
    )


def _peak(m):
    e1, t1 = m.e[m.i_peak, 0], m.t[m.i_peak]
    holds = abs(e1 - 0.01 * math.pi / math.e) < 1e-5 and abs(t1 - 0.1) < 1.5e-3
    return holds, f"peak e1 = {e1:.6f} rad at t = {t1:.3f} s"


EXAMPLE = Example(
    id="4.4-1",
    title=TITLE,
    runs=(Run("continuous", simulate_continuous),),
    measure=measure,
    claims=(
        Claim(
            "critically_damped",
            "K_p = 100, K_v = 20 give a critically damped error, time constant 0.1 s (4.67): "
            "e decays without overshoot",
            "book",
            _no_overshoot,
        ),
        Claim(
            "analytic_error",
            "e(t) equals the exact closed-loop solution of ë + 20ė + 100e = 0",
            "derived",
            lambda m: (
                m.deviation < 1e-6,
                f"max |e − e_analytic| = {m.deviation:.2e} rad over {m.duration:g} s",
            ),
        ),
        Claim("peak_e1", "peak e1 = 0.01π/e = 0.011557 rad at t = 0.1 s", "derived", _peak),
        Claim(
            "initial_torque",
            "τ(0) = (78.84, 31.38) N·m",
            "own",
            lambda m: (
                np.allclose(m.tau[0], [78.842, 31.379], atol=1e-2),
                f"τ(0) = {setup.fmt(m.tau[0], 5)} N·m",
            ),
        ),
        Claim(
            "steady_torque",
            "steady tracking torque peaks |τ1| ≈ 34.55, |τ2| ≈ 11.92 N·m",
            "own",
            lambda m: (
                np.allclose(m.tau_steady, [34.55, 11.92], atol=0.05),
                f"max |τ| over the last 2 s = {setup.fmt(m.tau_steady, 5)} N·m",
            ),
        ),
    ),
    metrics=(
        Metric("continuous", "max |e| [rad]", lambda m: setup.fmt(max_error(m.runs["continuous"]))),
        Metric(
            "continuous",
            "max |e|, last 2 s [rad]",
            lambda m: setup.fmt(max_error(m.runs["continuous"], start=m.duration - 2)),
        ),
        Metric("continuous", "max |e − e_analytic| [rad]", lambda m: f"{m.deviation:.2e}"),
        Metric("continuous", "τ(0) [N·m]", lambda m: setup.fmt(m.tau[0], 5)),
        Metric("continuous", "max |τ|, last 2 s [N·m]", lambda m: setup.fmt(m.tau_steady, 5)),
    ),
    notes=(
        "the translation prints no result for this example (part c is missing); "
        "initial state q(0) = q̇(0) = 0 and the duration are documented defaults",
    ),
    figures=lambda m, folder: run_figures(m, folder, setup.arm(), nested=False),
)
