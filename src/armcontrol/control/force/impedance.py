"""Hybrid impedance control (book §9.4, rebuilt table 9.4.1; Anderson & Spong 1988).

Impedances (§9.4.1): the environment f(s) = Z_e(s)ẋ(s) (9.84), here of the form
Z(s) = m s + b + k/s (:class:`Impedance`), classified by Z(0) (defs. 9.1–9.3): *inertial* iff
|Z(0)| = 0 (k = b = 0: moving a mass, Z_e = hs (9.85)), *resistive* iff 0 < |Z(0)| < ∞ (k = 0,
b > 0: a fluid, Z_e = b (9.86)), *capacitive* iff |Z(0)| = ∞ (k > 0: a spring, Z_e = b + k/s
(9.87); the text's object also has a mass h, which (9.87) drops: Z_e = hs + b + k/s).

Position and force models (§9.4.2): f = Z_m(ẋ_d − ẋ) (9.88) gives the step-velocity error
E_ss = lim_{s→0} Z_e/(Z_e + Z_m) (9.90); ẋ = Z_m⁻¹(f_d − f) (9.91) gives the step-force error
E_ss = lim_{s→0} Z_m/(Z_e + Z_m) (9.93) (:func:`step_error`). The *duality principle*: a
capacitive environment is force-controlled with a non-capacitive Z_m, an inertial one
position-controlled with a non-inertial Z_m, a resistive one force-controlled with an inertial
Z_m or position-controlled with a capacitive Z_m (:func:`duality`). The text's last sentence of
§9.4.3 swaps the classes (it says Z_pm "non-capacitive", Z_fm "non-inertial"); the principle
and Anderson & Spong give Z_pm non-inertial and Z_fm non-capacitive, which this module uses.

The law (§9.4.3): the linearising torque (9.95) = (9.71) gives ẍ = a (9.96); per task row,

* position-controlled, Z_pm = M_p s + B_p + K_p/s: the printed (9.100)
  a_p = s ẋ_pd − s Z_pm⁻¹ L⁻¹{f_p} mixes domains; its time-domain form is
  a_p = ẍ_pd + M_p⁻¹(B_p ė + K_p e − f_p), e = x_pd − x_p, i.e. M_p ë + B_p ė + K_p e = f_p:
  the closed loop *is* f_p = Z_pm(ẋ_pd − ẋ_p) (9.99). M_p > 0 (a proper s Z_pm⁻¹: only x, ẋ and
  f are needed, problem 9.4-1 with Z_m = hs + Z_r(s); the printed "h + Z_r" lacks the s);
* force-controlled, Z_fm = M_f s + B_f (non-capacitive): the controller the text loses after
  (9.104) is a_f = s Z_fm⁻¹(f_fd − f_f), in time a_f = M_f⁻¹(f_fd − f_f − B_f ẋ_f), i.e.
  M_f ẍ_f + B_f ẋ_f = f_fd − f_f: the closed loop is ẋ_f = Z_fm⁻¹(f_fd − f_f) (9.104). B_f = 0
  is purely inertial (the duality choice against a resistive environment).

Reference rows per task row: (x_pd, ẋ_pd, ẍ_pd) on position rows, f_fd on force rows
(``reference[0]``; its derivatives are not read). f is the measured world force's task
component (the force on the environment, as :mod:`.task` reads it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...jit import kernel
from ...model import Robot
from ...model import kernels as mk
from ..base import Controller
from ..law import Law, pack, take_matrix, take_vector
from ._checks import nonnegative, selection_matrix
from .hybrid import linearising_torque
from .task import TASK_HEAD, TaskFrame, task_state

CLASSES = ("inertial", "resistive", "capacitive")


@dataclass(frozen=True)
class Impedance:
    """Z(s) = mass·s + damping + stiffness/s (each ≥ 0, not all zero)."""

    mass: float = 0.0
    damping: float = 0.0
    stiffness: float = 0.0

    def __post_init__(self):
        for name in ("mass", "damping", "stiffness"):
            object.__setattr__(self, name, nonnegative(getattr(self, name), f"Impedance.{name}"))
        if self.mass == self.damping == self.stiffness == 0.0:
            raise ValueError("Impedance: mass, damping and stiffness are all zero (Z = 0)")

    @property
    def kind(self) -> str:
        """ "inertial", "resistive" or "capacitive" (defs. 9.1–9.3, by |Z(0)|)."""
        if self.stiffness > 0.0:
            return "capacitive"
        if self.damping > 0.0:
            return "resistive"
        return "inertial"

    def __call__(self, s):
        """Z(s) at complex frequencies s."""
        s = np.asarray(s, dtype=complex)
        return self.mass * s + self.damping + self.stiffness / s

    def at_zero(self) -> float:
        """|Z(0)|: 0, the damping, or ∞."""
        if self.stiffness > 0.0:
            return math.inf
        return self.damping


def step_error(environment: Impedance, manipulator: Impedance, mode: str) -> float:
    """E_ss for a unit step: lim_{s→0} Z_e/(Z_e + Z_m) for "position" (9.90), Z_m/(Z_e + Z_m)
    for "force" (9.93), in closed form: with Z = (ms² + bs + k)/s the limit is the ratio of the
    lowest-order coefficients that do not both vanish."""
    if mode not in ("position", "force"):
        raise ValueError(f"mode must be 'position' or 'force', got {mode!r}")
    e, m = environment, manipulator
    for ce, cm in ((e.stiffness, m.stiffness), (e.damping, m.damping), (e.mass, m.mass)):
        if ce + cm > 0.0:
            return (ce if mode == "position" else cm) / (ce + cm)
    raise ValueError("step_error: both impedances are zero")


def duality(environment: Impedance) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """The duality principle (§9.4.2): ((mode, admissible Z_m classes), ...) for Z_e."""
    kind = environment.kind
    if kind == "capacitive":
        return (("force", ("inertial", "resistive")),)
    if kind == "inertial":
        return (("position", ("resistive", "capacitive")),)
    return (("force", ("inertial",)), ("position", ("capacitive",)))


@kernel
def hybrid_impedance_law(t, period, measured, reference, state, params, work):
    """τ of (9.95) with a_p = ẍ_pd + M_p⁻¹(B_p ė + K_p e − f_p) on position rows and
    a_f = M_f⁻¹(f_fd − f_f − B_f ẋ_f) on force rows; params (S (n×n), M_p, B_p, K_p, M_f, B_f
    (n each), task, chain)."""
    n = measured.q.shape[0]
    q, qd = measured.q, measured.qd
    S, o = take_matrix(params, 0, n, n)
    mp, o = take_vector(params, o, n)
    bp, o = take_vector(params, o, n)
    kp, o = take_vector(params, o, n)
    mf, o = take_vector(params, o, n)
    bf, o = take_vector(params, o, n)
    task, o = take_vector(params, o, TASK_HEAD + n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    x = np.empty(n)
    eo = np.empty(n)
    xdot = np.empty(n)
    jdqd = np.empty(n)
    ft = np.empty(n)
    J = np.empty((n, n))
    Jp = task_state(chain, task, q, qd, measured.force, x, eo, xdot, J, jdqd, ft)
    a = np.empty(n)
    for k in range(n):
        if S[k, k] == 1.0:
            e = reference[0, k] - x[k] if task[TASK_HEAD + k] < 3.0 else eo[k]
            ed = reference[1, k] - xdot[k]
            a[k] = reference[2, k] + (bp[k] * ed + kp[k] * e - ft[k]) / mp[k]
        else:
            a[k] = (reference[0, k] - ft[k] - bf[k] * xdot[k]) / mf[k]
    tau = work[:n]
    linearising_torque(chain, q, qd, J, jdqd, a, Jp, measured.force, tau)
    return tau, state


@dataclass(frozen=True, eq=False)
class HybridImpedance(Controller):
    """Hybrid impedance control (§9.4.3, module docstring).

    ``impedances``: one :class:`Impedance` per task row, the target Z_pm of a position row or
    Z_fm of a force row; ``selection`` as for :class:`~.hybrid.HybridPositionForce` (1 position,
    0 force). Z_pm needs a mass (> 0); Z_fm a mass and no stiffness (non-capacitive, the duality
    principle); orientation rows are position rows.
    """

    model: Robot
    task: TaskFrame
    selection: np.ndarray
    impedances: tuple[Impedance, ...]

    @classmethod
    def create(cls, model: Robot, task: TaskFrame, selection, impedances) -> HybridImpedance:
        if not isinstance(task, TaskFrame):
            raise ValueError(f"task must be a TaskFrame, got {type(task).__name__}")
        task.check(model, "HybridImpedance")
        n = model.n
        S = selection_matrix(selection, n)
        imps = tuple(impedances)
        if len(imps) != n or not all(isinstance(z, Impedance) for z in imps):
            raise ValueError(f"impedances must be {n} Impedance values, one per task row")
        for k, (z, pos) in enumerate(zip(imps, np.diag(S), strict=True)):
            if pos == 1.0 and not z.mass > 0.0:
                raise ValueError(
                    f"impedances[{k}] (position row): the target Z_pm needs a mass > 0 so that "
                    "s·Z_pm⁻¹ is proper (problem 9.4-1)"
                )
            if pos == 0.0:
                if not task.position_rows[k]:
                    raise ValueError("selection: orientation rows (3..5) must be position rows")
                if not z.mass > 0.0:
                    raise ValueError(f"impedances[{k}] (force row): Z_fm needs a mass > 0")
                if z.stiffness > 0.0:
                    raise ValueError(
                        f"impedances[{k}] (force row): Z_fm must be non-capacitive (stiffness "
                        "0), the duality principle of §9.4.2"
                    )
        return cls(model, task, S, imps)

    def target(self, row: int) -> Impedance:
        return self.impedances[row]

    def compiled_law(self) -> Law:
        pos = np.diag(self.selection) == 1.0
        z = self.impedances
        mp = np.array([zi.mass if p else 1.0 for zi, p in zip(z, pos, strict=True)])
        bp = np.array([zi.damping if p else 0.0 for zi, p in zip(z, pos, strict=True)])
        kp = np.array([zi.stiffness if p else 0.0 for zi, p in zip(z, pos, strict=True)])
        mf = np.array([1.0 if p else zi.mass for zi, p in zip(z, pos, strict=True)])
        bf = np.array([0.0 if p else zi.damping for zi, p in zip(z, pos, strict=True)])
        params = pack(self.selection, mp, bp, kp, mf, bf, self.task.packed(), self.model.kin.chain)
        return Law(hybrid_impedance_law, params, work_size=self.model.n, name="HybridImpedance")


__all__ = [
    "CLASSES",
    "HybridImpedance",
    "Impedance",
    "duality",
    "hybrid_impedance_law",
    "step_error",
]
