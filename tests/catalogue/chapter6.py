"""The adaptive laws of chapter 6: Slotine–Li's robust modifications, Craig's adaptive computed
torque, the passivity-based class and the composite law, each with its important variants.

All estimate the two link masses of the two-link arm (the plant carries a 0.3 kg payload the
model does not have, so the estimates move). The boxes are tight enough that the projection
acts within the 0.3 s job, and the covariance-reset threshold is reached in it.
"""

from __future__ import annotations

from armcontrol.control.adaptive import (
    AdaptiveComputedTorque,
    BoxProjection,
    CompositeAdaptive,
    LinearParametrisation,
    ModifiedSlotineLi,
    PassivityBasedAdaptive,
    SwitchingSigma,
    SwitchingTerm,
)

from .example import TWO_LINK, Example


def _masses():
    return LinearParametrisation.link_masses(TWO_LINK)


#: m̂ within ± 0.05 kg of the model's (1, 1) kg: the payload pushes m̂₂ onto the bound.
_BOX = BoxProjection.around([1.0, 1.0], [0.05, 0.05])

EXAMPLES = [
    Example(
        "ModifiedSlotineLi (K_d sgn r)",
        lambda: ModifiedSlotineLi.create(
            _masses(), 5.0, 20.0, 2.0, robust_term=SwitchingTerm.create([1.0, 0.5], 2)
        ),
    ),
    Example(
        "ModifiedSlotineLi (K_d sat(r/φ), σ-modification, box)",
        lambda: ModifiedSlotineLi.create(
            _masses(),
            5.0,
            20.0,
            20.0,
            robust_term=SwitchingTerm.create(1.0, 2, boundary=0.05),
            sigma_modification=SwitchingSigma(sigma0=2.0, phi0=1.2),
            projection=_BOX,
        ),
    ),
    Example(
        "ModifiedSlotineLi (σ-modification)",
        lambda: ModifiedSlotineLi.create(
            _masses(), 5.0, 20.0, 20.0, sigma_modification=SwitchingSigma(sigma0=2.0, phi0=1.2)
        ),
    ),
    Example(
        "AdaptiveComputedTorque (measured q̈, box)",
        lambda: AdaptiveComputedTorque.create(_masses(), 100.0, 20.0, 20.0, projection=_BOX),
    ),
    Example(
        "AdaptiveComputedTorque (measured q̈)",
        lambda: AdaptiveComputedTorque.create(_masses(), 100.0, 20.0, 5.0),
    ),
    Example(
        "AdaptiveComputedTorque (filtered q̈, box)",
        lambda: AdaptiveComputedTorque.create(
            _masses(),
            100.0,
            20.0,
            20.0,
            projection=_BOX,
            acceleration="filtered",
            bandwidth=100.0,
        ),
    ),
    Example(
        "PassivityBasedAdaptive (K(s) = Λ)",
        lambda: PassivityBasedAdaptive.create(_masses(), 5.0, 20.0, 2.0),
    ),
    Example(
        "PassivityBasedAdaptive (K(s) = Λ + Ψ/s, Landau PI)",
        lambda: PassivityBasedAdaptive.create(_masses(), 5.0, 20.0, 2.0, psi=4.0, fp=0.05),
    ),
    Example(
        "CompositeAdaptive (consistent)",
        lambda: CompositeAdaptive.create(
            _masses(), 5.0, 20.0, bandwidth=5.0, P0=2.0, theta0=[1.0, 1.0]
        ),
    ),
    Example(
        "CompositeAdaptive (consistent, covariance reset)",
        lambda: CompositeAdaptive.create(
            _masses(), 5.0, 20.0, bandwidth=5.0, P0=2.0, theta0=[1.0, 1.0], reset_below=1.9
        ),
    ),
    Example(
        "CompositeAdaptive (printed, forgetting)",
        lambda: CompositeAdaptive.create(
            _masses(),
            5.0,
            20.0,
            bandwidth=5.0,
            P0=2.0,
            theta0=[1.0, 1.0],
            form="printed",
            gamma=2.0,
            forgetting=0.5,
        ),
    ),
]
