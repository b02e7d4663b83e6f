"""The sliding-mode baseline of the triple-step paper's Figs. 6–8 (the paper prints no law).

Chosen from chapter 5's family: Slotine's controller, thm 5.3-2 (5.106), in the library's sign
convention (:class:`~armcontrol.control.robust.sliding_mode.SlotineSlidingMode`),

    τ = M̂(q)q̈_r + V̂_m(q, q̇)q̇_r + Ĝ(q) + F̂(q̇) + K sw(s),  s = ė + Λe,
    q̇_r = q̇* + Λe,  q̈_r = q̈* + Λė,  e = q* − q,

with the same nominal model as the triple-step controller (no payload unless known, the
paper's arctan friction known), in two variants: "SMC-sign" (sw = sgn) and "SMC-BL"
(sw = sat(s/φ), boundary layer φ).

Gains, and why:

* Λ = 15 I (= k₁ of the triple-step controller, so both shape the error alike on s = 0);
* K from the gain condition (5.116), k_i ≥ |d_i| + β_i, d = (M̂ − M)q̈_r + (V̂_m − V_m)q̇_r
  + Ĝ − G − τ_d, evaluated along the circle's reference with the 10 kg payload unknown to the
  controller and the 3 N m disturbance, plus β_i = 5 N m (:func:`design_gain`); one K for every
  case, so the comparison does not retune the baseline per case;
* φ such that the sampled boundary layer is stable: inside it the law is a PD with velocity
  gain K/φ, and a 1 ms sample needs K T/(φ μ_min) < 2 (μ_min the smallest eigenvalue of M
  along the path); φ is chosen so that this ratio is 0.6.

The law and its switching gain are a legitimate choice the paper leaves open, and ts-4.3's
comparisons with the baseline depend on it. A second documented choice, ``gains="notes"``,
takes the switching gain of notes-triple-step §3: K = 60 rad/s² at the acceleration level
(u = M̂(q̈_r + K sgn s) + …; it covers the matched uncertainty of all three paths with the 10 kg
payload unknown, 38–53 rad/s², and |M̂⁻¹τ_d| ≤ 6 rad/s²), carried to Slotine's torque-level
law as k_i = 60 · max Σ_j |M̂_ij(q)| along the circle (so k_i ≥ |(M̂ K sgn s)_i|: the constant
gain dominates the notes' switching term), φ by the same 0.6 rule. It is several times
stronger than (5.116)'s; ``ts-variants`` runs ts-4.3's comparisons under both choices and says
which of its lines depend on the choice.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...control.robust.nominal_model import RobotNominal
from ...control.robust.sliding_mode import SlotineSlidingMode
from ...model import Robot, inertia, two_velocity
from ...model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm
from . import setup as S

LAMBDA = 15.0
MARGIN = 5.0  # β_i of (5.116), N m
BOUNDARY_RATIO = 0.6  # K T / (φ μ_min)
VARIANTS = ("SMC-sign", "SMC-BL")
#: The documented gain choices (module docstring): Slotine's gain condition (5.116), or the
#: acceleration-level gain of notes-triple-step §3 carried through M̂.
GAIN_CHOICES = ("5.116", "notes")
NOTES_GAIN = 60.0  # rad/s², notes-triple-step §3


def nominal(payload_known: float = 0.0) -> RobotNominal:
    """The triple-step controller's model (no payload unless known) with the paper's friction."""
    return RobotNominal(triple_step_arm(payload=payload_known), PAPER_FRICTION_LAW)


def _uncertainty(plant: Robot, model: Robot, ref, q, disturbance: float) -> np.ndarray:
    """|d| of (5.116) on the reference (q = q*, q̇ = q̇*, so q̇_r = q̇*, q̈_r = q̈*)."""
    d = two_velocity(model, q, ref.qd, ref.qd, ref.qdd) - two_velocity(
        plant, q, ref.qd, ref.qd, ref.qdd
    )
    return np.abs(d) + disturbance


@lru_cache(maxsize=len(GAIN_CHOICES))
def design_gain(gains: str = "5.116") -> tuple[np.ndarray, float]:
    """(K, φ) of a gain choice (:data:`GAIN_CHOICES`): K per joint from (5.116) along the circle
    (10 kg unknown, |τ_d| ≤ 3 N m) + β, or from the notes' 60 rad/s² through the nominal M̂;
    φ from the sampled boundary-layer condition (module docstring)."""
    if gains not in GAIN_CHOICES:
        raise ValueError(f"sliding-mode gains must be one of {GAIN_CHOICES}, got {gains!r}")
    reference, _ = S.reference_for(S.Case("design", "design", "circle", "fig5"), 2 * np.pi)
    plant, model = triple_step_arm(payload=S.PAYLOAD), triple_step_arm()
    worst = np.zeros(3)
    row_sums = np.zeros(3)
    mu_min = np.inf
    for k in range(0, reference.times.size, 10):
        ref = reference(reference.times[k])
        worst = np.maximum(worst, _uncertainty(plant, model, ref, ref.q, 3.0))
        row_sums = np.maximum(row_sums, np.abs(inertia(model, ref.q)).sum(axis=1))
        mu_min = min(mu_min, float(np.linalg.eigvalsh(inertia(plant, ref.q))[0]))
    K = worst + MARGIN if gains == "5.116" else NOTES_GAIN * row_sums
    phi = float(K.max() * S.PERIOD / (BOUNDARY_RATIO * mu_min))
    return K, phi


def sliding_mode(
    variant: str, payload_known: float = 0.0, gains: str = "5.116"
) -> SlotineSlidingMode:
    """The baseline ``variant`` ("SMC-sign" or "SMC-BL") with the gains of choice ``gains``."""
    if variant not in VARIANTS:
        raise ValueError(f"sliding-mode variant must be one of {VARIANTS}, got {variant!r}")
    K, phi = design_gain(gains)
    if variant == "SMC-sign":
        return SlotineSlidingMode.create(nominal(payload_known), LAMBDA, K, "sign")
    return SlotineSlidingMode.create(nominal(payload_known), LAMBDA, K, "saturation", width=phi)
