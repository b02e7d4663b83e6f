"""The references a configuration can name: ``reference.type`` → how to build it.

``"sinusoid"``: q_d(t) = c + A sin(2πt/P + φ) per joint (the benchmark reference);
``"hold"``: q_d(t) = position, q̇_d = q̈_d = 0 (a set-point). The centre or position defaults
to the arm's nominal pose. Later trajectory families join by registering a
:class:`ReferenceType`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .context import BuildContext
from .fields import Field, Numbers, Real


@dataclass(frozen=True)
class ReferenceType:
    """A reference family: the keys of its table and ``build(ctx)`` → a Trajectory (or None
    after recording issues)."""

    name: str
    doc: str
    fields: dict[str, Field]
    build: Callable[[BuildContext], object | None]


REFERENCES: dict[str, ReferenceType] = {}


def register_reference(kind: ReferenceType) -> ReferenceType:
    """Add (or replace) a reference type in the registry."""
    REFERENCES[kind.name] = kind
    return kind


def _build_sinusoid(ctx: BuildContext):
    from ..trajectory import Sinusoid

    center = ctx.vector("center", default=ctx.nominal)
    amplitude = ctx.vector("amplitude", scalar=True)
    phase = ctx.vector("phase", scalar=True)
    period = ctx.params.get("period")
    if center is None or amplitude is None or phase is None or period is None:
        return None
    return Sinusoid.create(center, amplitude, period, phase)


def _build_hold(ctx: BuildContext):
    from ..trajectory import Sinusoid

    position = ctx.vector("position", default=ctx.nominal)
    if position is None:
        return None
    # A sinusoid of zero amplitude is exactly constant: q_d = position, every derivative 0.
    return Sinusoid.create(position, 0.0, 1.0, 0.0)


register_reference(
    ReferenceType(
        name="sinusoid",
        doc="q_d = center + amplitude·sin(2πt/period + phase), per joint",
        fields={
            "center": Numbers(doc="n numbers; default the arm's nominal pose", ranks=(1,)),
            "amplitude": Numbers(0.5, "a number or n numbers [rad or m]"),
            "period": Real(5.0, "seconds", gt=0),
            "phase": Numbers(0.0, "a number or n numbers [rad]"),
        },
        build=_build_sinusoid,
    )
)
register_reference(
    ReferenceType(
        name="hold",
        doc="a constant set-point q_d = position",
        fields={"position": Numbers(doc="n numbers; default the arm's nominal pose", ranks=(1,))},
        build=_build_hold,
    )
)
