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
from .declaration import Claim, Example, Metric, Run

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


def _duration(quick: bool) -> float:
    return 3.0 if quick else 10.0


def _hold_time(quick: bool) -> float:
    return 4.0 if quick else 8.0


def simulate_tracking(quick: bool):
    """PID computed torque on ex. 4.4-1's reference, exact model, from rest at q = 0."""
    robot = setup.arm()
    q0, qd0 = setup.initial_state()
    return simulate(RigidArm(robot), _pid(robot), setup.reference(), _duration(quick),
                    q0=q0, qd0=qd0, output_interval=1e-3, substeps=5)  # fmt: skip


def _pid(robot) -> ComputedTorquePID:
    return ComputedTorquePID.create(robot, setup.KP, setup.KV, KI)


def _pd(robot) -> ComputedTorquePD:
    return ComputedTorquePD.create(robot, setup.KP, setup.KV)


def simulate_set_point(law):
    """(b) the arm with m2 = 2 kg (problem 4.4-4), unknown to ``law``, held at the set point."""

    def simulate_one(quick: bool):
        heavy = get("two_link", parameter_set="prob4.4-4")
        hold = Sinusoid.create(SET_POINT, 0.0, 1.0)
        return simulate(RigidArm(heavy), law(setup.arm()), hold, _hold_time(quick),
                        q0=SET_POINT, output_interval=1e-3, substeps=5)  # fmt: skip

    return simulate_one


def measure(m) -> dict:
    tracking = m.runs["tracking"]
    pid = _pid(setup.arm())
    sample = slice(None, None, 50)  # the analytic solution every 50 ms
    offset = {k: np.abs(m.runs[f"setpoint_{k}"].error[-1]) for k in ("pd", "pid")}
    return {
        "duration": _duration(m.quick),
        "hold_time": _hold_time(m.quick),
        "deviation": float(
            np.max(np.abs(tracking.error[sample] - _analytic(pid, tracking.t[sample])))
        ),
        "poles": np.linalg.eigvals(pid.error_system_matrix()),
        "cubic": np.roots([1.0, setup.KV, setup.KP, KI]),
        "offset": offset,
        "size": {k: float(np.linalg.norm(v)) for k, v in offset.items()},
    }


def _poles(m):
    holds = all(np.sum(np.abs(m.poles - r) < 1e-6) == 2 for r in m.cubic) and bool(
        np.all(m.poles.real < 0)
    )
    return holds, (
        f"poles {np.round(np.sort_complex(m.cubic), 4).tolist()} (each twice); "
        f"k_i = {KI:g} < k_v k_p = {setup.KV * setup.KP:g}"
    )


def _integral_removes_offset(m):
    size, offset = m.size, m.offset
    return size["pd"] > 1e-2 and size["pid"] < 1e-2 * size["pd"], (
        f"|e({m.hold_time:g} s)|: PD {setup.fmt(offset['pd'])}, PID {setup.fmt(offset['pid'])} "
        f"rad (norms {size['pd']:.3g}, {size['pid']:.3g})"
    )


def figures(m, folder: Path) -> list[Path]:
    """errors_<run>.png of the three runs (log scale) and the integral states of the tracking."""
    from ..sim.figures import controller_states, tracking_errors

    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for key, result in m.runs.items():
        path = folder / f"errors_{key}.png"
        tracking_errors(result, log=True, path=path)
        files.append(path)
    path = folder / "integral_tracking.png"
    controller_states(m.runs["tracking"], path=path)
    files.append(path)
    return files


EXAMPLE = Example(
    id="4.4-2",
    title=TITLE,
    runs=(
        Run("tracking", simulate_tracking),
        Run("setpoint_pd", simulate_set_point(_pd), "set point PD"),
        Run("setpoint_pid", simulate_set_point(_pid), "set point PID"),
    ),
    measure=measure,
    claims=(
        Claim(
            "third_order_error",
            "with an exact model the error follows the third-order closed loop (4.72)",
            "derived",
            lambda m: (
                m.deviation < 1e-6,
                f"max |e − e_analytic| = {m.deviation:.2e} rad over {m.duration:g} s",
            ),
        ),
        Claim(
            "cubic_poles",
            "the eigenvalues of (4.72) are the roots of s³ + k_v s² + k_p s + k_i, all stable "
            "for k_i < k_v k_p",
            "derived",
            _poles,
        ),
        Claim(
            "integral_removes_offset",
            "with m2 = 2 kg unknown to the controller, at a set point the PD outer loop keeps a "
            "steady error and the PID outer loop removes it",
            "own",
            _integral_removes_offset,
        ),
    ),
    metrics=(
        Metric("tracking", "max |e| [rad]", lambda m: setup.fmt(max_error(m.runs["tracking"]))),
        Metric("tracking", "max |e − e_analytic| [rad]", lambda m: f"{m.deviation:.2e}"),
        Metric(
            "set point, m2 unknown, PD", "|e| at the end [rad]", lambda m: setup.fmt(m.offset["pd"])
        ),
        Metric(
            "set point, m2 unknown, PID",
            "|e| at the end [rad]",
            lambda m: setup.fmt(m.offset["pid"]),
        ),
    ),
    notes=(
        "ex. 4.4-2 is absent from the translation: the set-up, K_i = 500, the initial state "
        "and part (b) are documented defaults, and every number is this implementation's",
    ),
    figures=figures,
)
