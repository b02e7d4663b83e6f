"""Example 4.4-2: PID computed-torque control of the two-link arm (book §4.4.2; lost).

The translation does not contain this example at all (notes-ch4.md §0.1): ex. 4.4-4(b) only
cites it for the integrator states x(5), x(6) of a PID outer loop. It is rebuilt here from the
book's own law and ex. 4.4-1's set-up, and every number it reports is this implementation's.

Law (4.68)–(4.72): τ = M(q)(q̈_d + K_v ė + K_p e + K_i ε) + N(q, q̇), ε = ∫e dt, e = q_d − q.
With an exact model the error obeys the third-order system of (4.72),
[ε̇; ė; ë] = [[0, I, 0], [0, 0, I], [−K_i, −K_p, −K_v]] [ε; e; ė], stable for k_i < k_v k_p
(Routh).

Documented defaults: ex. 4.4-1's arm, reference and K_p = 100, K_v = 20; K_i = 500 (a quarter of
the Routh limit k_v k_p = 2000); start at rest at q = 0, ε(0) = 0; continuous simulation, RK4
with 0.2 ms steps, logged every 1 ms; 10 s (``quick``: 3 s). Part (b): the arm after problem
4.4-4's change (m2 = 2 kg, unknown to the controller, which keeps m2 = 1) held at the set point
q_d = (0.1, 0.1) rad: the integral removes the steady error that the PD outer loop leaves.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.linalg import expm

from ..control import ComputedTorquePD, ComputedTorquePID
from ..model.arms import get
from ..sim import RigidArm, simulate
from ..sim.metrics import max_error
from ..trajectory import Sinusoid
from . import chapter4_setup as setup
from .result import ExampleResult, Statement

TITLE = "PID computed-torque control of the two-link arm (continuous; rebuilt)"
KI = 500.0
SET_POINT = np.array([0.1, 0.1])


def _analytic(controller: ComputedTorquePID, t: np.ndarray) -> np.ndarray:
    """e(t) of the exact closed loop (4.72) from ε(0) = 0 and ex. 4.4-1's e(0), ė(0)."""
    e0 = setup.analytic_error(np.array([0.0]))[0]
    ed0 = np.array([0.1 * np.pi, 0.0])  # ė(0) = q̇_d(0) − 0
    x0 = np.concatenate([np.zeros(2), e0, ed0])
    A = controller.error_system_matrix()
    return np.array([(expm(A * tk) @ x0)[2:4] for tk in t])


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    """Simulate the rebuilt ex. 4.4-2, check it, and (with ``out_dir``) write its figures."""
    duration = 3.0 if quick else 10.0
    robot = setup.arm()
    pid = ComputedTorquePID.create(robot, setup.KP, setup.KV, KI)
    q0, qd0 = setup.initial_state()
    tracking = simulate(
        RigidArm(robot),
        pid,
        setup.reference(),
        duration,
        q0=q0,
        qd0=qd0,
        output_interval=1e-3,
        substeps=5,
    )
    sample = slice(None, None, 50)  # the analytic solution every 50 ms
    deviation = float(np.max(np.abs(tracking.error[sample] - _analytic(pid, tracking.t[sample]))))
    poles = np.linalg.eigvals(pid.error_system_matrix())
    cubic = np.roots([1.0, setup.KV, setup.KP, KI])

    # (b) an unknown payload at a set point: PD leaves an offset, PID removes it
    heavy = get("two_link", parameter_set="prob4.4-4")
    hold = Sinusoid.create(SET_POINT, 0.0, 1.0)
    hold_time = 4.0 if quick else 8.0
    runs = {}
    for name, ctl in (
        ("PD", ComputedTorquePD.create(robot, setup.KP, setup.KV)),
        ("PID", ComputedTorquePID.create(robot, setup.KP, setup.KV, KI)),
    ):
        runs[name] = simulate(
            RigidArm(heavy), ctl, hold, hold_time, q0=SET_POINT, output_interval=1e-3, substeps=5
        )
    offset = {k: np.abs(r.error[-1]) for k, r in runs.items()}
    size = {k: float(np.linalg.norm(v)) for k, v in offset.items()}

    statements = [
        Statement(
            "with an exact model the error follows the third-order closed loop (4.72)",
            "derived",
            deviation < 1e-6,
            f"max |e − e_analytic| = {deviation:.2e} rad over {duration:g} s",
        ),
        Statement(
            "the eigenvalues of (4.72) are the roots of s³ + k_v s² + k_p s + k_i, all stable "
            "for k_i < k_v k_p",
            "derived",
            all(np.sum(np.abs(poles - r) < 1e-6) == 2 for r in cubic)
            and bool(np.all(poles.real < 0)),
            f"poles {np.round(np.sort_complex(cubic), 4).tolist()} (each twice); "
            f"k_i = {KI:g} < k_v k_p = {setup.KV * setup.KP:g}",
        ),
        Statement(
            "with m2 = 2 kg unknown to the controller, at a set point the PD outer loop keeps a "
            "steady error and the PID outer loop removes it",
            "own",
            size["PD"] > 1e-2 and size["PID"] < 1e-2 * size["PD"],
            f"|e({hold_time:g} s)|: PD {setup.fmt(offset['PD'])}, PID {setup.fmt(offset['PID'])} "
            f"rad (norms {size['PD']:.3g}, {size['PID']:.3g})",
        ),
    ]
    metrics = [
        ("tracking", "max |e| [rad]", setup.fmt(max_error(tracking))),
        ("tracking", "max |e − e_analytic| [rad]", f"{deviation:.2e}"),
        ("set point, m2 unknown, PD", "|e| at the end [rad]", setup.fmt(offset["PD"])),
        ("set point, m2 unknown, PID", "|e| at the end [rad]", setup.fmt(offset["PID"])),
    ]
    outcome = ExampleResult(
        example="4.4-2",
        title=TITLE,
        results={"tracking": tracking, "set point PD": runs["PD"], "set point PID": runs["PID"]},
        metrics=metrics,
        statements=statements,
        notes=[
            "ex. 4.4-2 is absent from the translation: the set-up, K_i = 500, the initial state "
            "and part (b) are documented defaults, and every number is this implementation's"
        ],
    )
    if out_dir is not None:
        from ..sim.figures import controller_states, tracking_errors

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = []
        for name, result in (
            ("tracking", tracking),
            ("setpoint_pd", runs["PD"]),
            ("setpoint_pid", runs["PID"]),
        ):
            path = out / f"errors_{name}.png"
            tracking_errors(result, log=True, path=path)
            files.append(path)
        path = out / "integral_tracking.png"
        controller_states(tracking, path=path)
        files.append(path)
        outcome.files = files
    return outcome
