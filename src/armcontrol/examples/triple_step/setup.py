"""The triple-step paper's §4 set-up: arm, paths, initial positions, plant, controllers, metrics.

Everything the paper leaves open is chosen as in notes-triple-step §3 and stated here:

* arm: :func:`~armcontrol.model.arms.triple_step.triple_step_arm` reading P0 (point-mass links,
  r = l/2, joint-level inertias I2 = I3 = m l²/12, I1 = I2 + I3), table 1's m, l, g;
* friction f_i = c_i arctan(100 q̇_i), c = (0.2, 0.25, 0.15) (eq. (1), argument corrected), in
  the plant and known to the controller;
* initial state: the printed end position mapped to joints by IK branch θ'_1, at rest, χ(0) = 0;
* reference: :class:`~.reference.PaperReference` (the paper's nearest-solution IK rule);
* digital control at T_s = 1 ms with zero-order hold, plant by RK4 with h = 0.25 ms (the paper
  says only "MATLAB 2016b"); 20 s (``quick``: 8 s), "steady state" = the last 5 s (quick: 3 s);
  the triple-step controller then runs in the compiled loop as its reduced form (17), equal to
  the three literal parts to rounding (``tests/sim/test_compiled_loop.py``); ``compiled=False``
  in :func:`armcontrol.sim.simulate` runs the parts themselves;
* payload: a 10 kg point mass at the tip, in the plant only (the robustness test), or also in
  the controller's model ("known");
* disturbance d = 3 sin 2t N·m added to every joint torque, τ = u + d (plant only), the sign of
  eq. (19) ÿ = A ẏ + g₁ f₂ + B u + d; the variant "d on q̈" adds the same d to q̈ as (19)
  writes it. :class:`~armcontrol.sim.RigidArm` *subtracts* its τ_d (M q̈ + N + τ_d = u, book
  (3.92)), so :func:`plant` hands it τ_d = −d on the torques and +d on q̈.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...control.triple_step import PAPER_GAINS, RigidArmForm, TripleStep
from ...model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm, triple_step_position
from ...model.inverse_kinematics.triple_step import triple_step_ik_solutions
from ...sim import RigidArm, SimulationError, simulate
from ...sim.metrics import control_total_variation, end_effector_error, settling_time
from ...sim.result import Result
from ...trajectory.trigonometric_path import TrigonometricPath
from ..chapter4_setup import fmt as fmt  # re-exported: examples call setup.fmt
from .reference import PaperReference

PERIOD = 1e-3  # control sample period T_s (s)
SUBSTEPS = 4  # RK4 steps per sample: h = 0.25 ms
PAYLOAD = 10.0  # kg, §4
HORIZON = 20.0
QUICK_HORIZON = 8.0
TOLERANCES = (1e-3, 1e-5)  # rad, settling-time tolerances of the issue (the paper claims 1e-5)

#: §4.1 x = 0.4 + 0.3 sin t, y = 0.3 + 0.2 sin 2t, z = 0.
LEMNISCATE = TrigonometricPath.create(
    [0.4, 0.3, 0.0], terms=[(1.0, [0, 0, 0], [0.3, 0, 0]), (2.0, [0, 0, 0], [0, 0.2, 0])]
)
#: §4.2 x = 0.3 + 0.1 cos t, y = 0.3 + 0.1 sin t, z = 0.2 − 0.033 t.
HELIX = TrigonometricPath.create(
    [0.3, 0.3, 0.2], velocity=[0, 0, -0.033], terms=[(1.0, [0.1, 0, 0], [0, 0.1, 0])]
)
#: §4.3 p = (0.3, 0.3, 0.3) + 0.2 (u cos t + v sin t).
CIRCLE = TrigonometricPath.create(
    [0.3, 0.3, 0.3],
    terms=[
        (1.0, 0.2 * np.array([0.4243, 0.5657, 0.7071]), 0.2 * np.array([-0.5778, 0.7704, -0.2696]))
    ],
)
PATHS = {"lemniscate": LEMNISCATE, "helix": HELIX, "circle": CIRCLE}

#: The printed initial end positions (m): figs. 2, 3, 4 (lemniscate) and 5–8.
STARTS = {
    "fig2": (0.465, 0.264, 0.107),
    "fig3": (0.234, 0.365, -0.134),
    "fig4": (0.597, 0.408, 0.109),
    "fig5": (0.373, 0.384, 0.4987),
}


def disturbance(t):
    """d = 3 sin 2t on every joint (§4.3), added to the torques or to q̈ (shape (len(t), 3))."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.repeat((3.0 * np.sin(2.0 * t))[:, None], 3, axis=1)


def book_sign_disturbance(t):
    """τ_d = −d: what :class:`~armcontrol.sim.RigidArm` subtracts so that τ = u + d."""
    return -disturbance(t)


def initial_joints(start, branch: int = 0) -> np.ndarray:
    """IK solution θ'_{branch+1} of a printed end position (default θ'_1, notes §3)."""
    return triple_step_ik_solutions(np.asarray(start, dtype=float))[branch]


def plant(payload: float = 0.0, disturbed: bool = False, arm_options=None, on="torque"):
    """The true arm (reading P0 unless ``arm_options`` say otherwise), tip payload, the paper's
    friction, optional disturbance d = 3 sin 2t added to the joint torques (τ = u + d) or
    (``on="acceleration"``) to q̈, the sign of eq. (19) either way."""
    arm = triple_step_arm(payload=payload, **(arm_options or {}))
    tau_d = None
    if disturbed:
        tau_d = disturbance if on == "acceleration" else book_sign_disturbance
    return RigidArm(
        arm, disturbance=tau_d, smooth_friction=PAPER_FRICTION_LAW, disturbance_on=on,
    )  # fmt: skip


def triple_step(payload_known: float = 0.0, gains=None, arm_options=None) -> TripleStep:
    """The paper's controller (table 1 gains); its model has no payload unless known."""
    model = triple_step_arm(payload=payload_known, **(arm_options or {}))
    form = RigidArmForm(model, extra_friction=PAPER_FRICTION_LAW)
    return TripleStep.create(form, **(gains or PAPER_GAINS))


#: The :class:`Case` fields a situation or a variant sets (``Case(..., **settings)``).
CaseSettings = dict[str, Any]


@dataclass
class Case:
    """One simulated case of §4 under a stable ``key`` (the run's key; ``name`` is its label):
    path, start, controller (and a baseline's gain choice), payload in the plant and in the
    controller, and the assumptions a variant changes (arm reading, initial IK branch, where the
    disturbance enters, control period: None for continuous-time control)."""

    key: str
    name: str
    path: str
    start: str
    controller: str = "TS"  # "TS", or a sliding-mode baseline name
    smc_gains: str = "5.116"  # the sliding-mode baseline's gain choice (baseline.GAIN_CHOICES)
    payload: float = 0.0
    payload_known: bool = False
    disturbed: bool = False
    arm: dict = field(default_factory=dict)
    branch: int = 0
    disturbance_on: str = "torque"
    period: float | None = PERIOD
    substeps: int = SUBSTEPS


@dataclass
class CaseOutcome:
    """A case's result and its metrics (per joint where an array)."""

    case: Case
    result: Result
    steady_error: np.ndarray  # max |e_i| over the steady window, rad
    settling: dict  # tolerance -> per-joint settling time, s (inf: never)
    tip_error_steady: float  # max tip position error over the steady window, m
    tip_error_max: float
    peak_torque: np.ndarray
    total_variation: np.ndarray
    failed: str = ""


def reference_for(case: Case, duration: float) -> tuple[PaperReference, np.ndarray]:
    q0 = initial_joints(STARTS[case.start], case.branch)
    grid = case.period or PERIOD
    return PaperReference.create(PATHS[case.path], q0, duration, grid), q0


def controller_for(case: Case):
    """The case's controller: the triple-step law, or the sliding-mode baseline (:mod:`.baseline`)
    with the case's gain choice; its model has the payload only when the case says it is known."""
    known = case.payload if case.payload_known else 0.0
    if case.controller == "TS":
        return triple_step(payload_known=known, arm_options=case.arm)
    from .baseline import sliding_mode

    return sliding_mode(case.controller, payload_known=known, gains=case.smc_gains)


def simulate_case(case: Case, duration: float) -> Result:
    """Simulate one case; a diverged run keeps its partial result, the reason in
    ``info["failed"]``."""
    reference, q0 = reference_for(case, duration)
    try:
        return simulate(
            plant(case.payload, case.disturbed, case.arm, case.disturbance_on),
            controller_for(case),
            reference,
            duration,
            q0=q0,
            period=case.period,
            substeps=case.substeps,
            output_interval=None if case.period else PERIOD,
        )
    except SimulationError as exc:
        exc.result.info["failed"] = str(exc)
        return exc.result


def measure_case(case: Case, result: Result, steady_window: float) -> CaseOutcome:
    """The metrics of one case's run, the steady state being the last ``steady_window`` s."""
    t = result.t
    steady = t >= t[-1] - steady_window
    e = np.abs(result.error)
    tip = end_effector_error(result, triple_step_arm()).position
    return CaseOutcome(
        case=case,
        result=result,
        steady_error=e[steady].max(axis=0),
        settling={tol: settling_time(result, tol) for tol in TOLERANCES},
        tip_error_steady=float(tip[steady].max()),
        tip_error_max=float(tip.max()),
        peak_torque=np.abs(result.torque).max(axis=0),
        total_variation=control_total_variation(result),
        failed=str(result.info.get("failed", "")),
    )


def tip_path(result) -> tuple[np.ndarray, np.ndarray]:
    """(actual, reference) tip positions (N, 3) of a result (eq. (3), corrected)."""
    return triple_step_position(result.q), triple_step_position(result.q_ref)
