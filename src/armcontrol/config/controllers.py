"""The controllers a configuration can name: ``controller.type`` → how to build it.

A later controller joins by registering a :class:`ControllerType` with the keys of its table
(gains, adaptation rates, …) and a builder; validation, error messages and the command line then
know it. Every controller table also takes ``type``, ``model`` (the arm the controller believes
in: ``"nominal"``, the default, or ``"plant"``, the true arm with its payload and parameter
errors) and ``allow_unstable``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .context import BuildContext
from .fields import Field, Gain
from .issues import MISSING


@dataclass(frozen=True)
class ControllerType:
    """A controller family as the configuration sees it.

    ``build(model, ctx)`` gets the controller's own Robot and the checked table (via ``ctx``)
    and returns the controller, or None after recording issues in ``ctx``.
    """

    name: str
    doc: str
    fields: dict[str, Field]
    build: Callable[[object, BuildContext], object | None]


CONTROLLERS: dict[str, ControllerType] = {}


def register_controller(kind: ControllerType) -> ControllerType:
    """Add (or replace) a controller type in the registry."""
    CONTROLLERS[kind.name] = kind
    return kind


def _gain(doc: str) -> Gain:
    return Gain(MISSING, doc)


def _gains(ctx: BuildContext, *names: str):
    gains = [ctx.gain(name) for name in names]
    return None if any(g is None for g in gains) else gains


def _build_pd(model, ctx: BuildContext):
    from ..control.pd import PD

    gains = _gains(ctx, "kp", "kv")
    return None if gains is None else PD.create(ctx.n, *gains)


def _build_computed_torque(model, ctx: BuildContext):
    from ..control.computed_torque import ComputedTorquePD

    gains = _gains(ctx, "kp", "kv")
    return None if gains is None else ComputedTorquePD.create(model, *gains)


register_controller(
    ControllerType(
        name="pd",
        doc="independent-joint PD, τ = K_p e + K_v ė (book §4.4)",
        fields={
            "kp": _gain("position gain K_p: a number, n numbers or an n×n matrix"),
            "kv": _gain("velocity gain K_v: a number, n numbers or an n×n matrix"),
        },
        build=_build_pd,
    )
)
register_controller(
    ControllerType(
        name="computed_torque",
        doc="computed torque with a PD outer loop, τ = M̂(q̈_d + K_v ė + K_p e) + N̂ (4.34)",
        fields={
            "kp": _gain("outer-loop gain K_p: a number, n numbers or an n×n matrix"),
            "kv": _gain("outer-loop gain K_v: a number, n numbers or an n×n matrix"),
        },
        build=_build_computed_torque,
    )
)
