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
from .fields import Choice, Field, Gain, Real
from .issues import MISSING


@dataclass(frozen=True)
class ControllerType:
    """A controller family as the configuration sees it.

    ``build(model, ctx)`` gets the controller's own Robot and the checked table (via ``ctx``)
    and returns the controller, or None after recording issues in ``ctx``. ``plant`` says what
    the controller drives: ``"rigid"`` (joint torques, the default) or the motor-driven arms
    ``"rled"`` / ``"rlfj"`` of :mod:`~armcontrol.config.actuators`.
    """

    name: str
    doc: str
    fields: dict[str, Field]
    build: Callable[[object, BuildContext], object | None]
    plant: str = "rigid"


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
    assert ctx.n is not None  # controllers are built for an arm
    return None if gains is None else PD.create(ctx.n, *gains, allow_unstable=ctx.allow_unstable)


def _build_computed_torque(model, ctx: BuildContext):
    from ..control.computed_torque import ComputedTorquePD

    gains = _gains(ctx, "kp", "kv")
    if gains is None:
        return None
    return ComputedTorquePD.create(model, *gains, allow_unstable=ctx.allow_unstable)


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


def _values(ctx: BuildContext, *names: str):
    """The checked scalar settings, or None when one was refused (its issue is recorded)."""
    return None if any(name not in ctx.params for name in names) else [ctx.params[n] for n in names]


def _build_computed_torque_pid(model, ctx: BuildContext):
    from ..control.computed_torque_pid import ComputedTorquePID

    gains = _gains(ctx, "kp", "kv", "ki")
    if gains is None:
        return None
    return ComputedTorquePID.create(model, *gains, allow_unstable=ctx.allow_unstable)


def _build_triple_step(model, ctx: BuildContext):
    from ..control.triple_step import RigidArmForm, TripleStep

    gains = _values(ctx, "k0", "k1", "k2")
    return None if gains is None else TripleStep.create(RigidArmForm(model), *gains)


def _build_sliding_mode(model, ctx: BuildContext):
    from ..control.robust import SlotineSlidingMode

    gains = _gains(ctx, "lam", "k")
    options = _values(ctx, "switching", "width", "slope")
    if gains is None or options is None:
        return None
    kind, width, slope = options
    return SlotineSlidingMode.create(
        model,
        *gains,
        kind,
        width=width if kind == "saturation" else None,
        gain=slope if kind == "tanh" else None,
        allow_unstable=ctx.allow_unstable,
    )


def parametrisation(model, estimate: str):
    """The :class:`~armcontrol.control.adaptive.LinearParametrisation` an ``estimate`` names."""
    from ..control.adaptive import LinearParametrisation

    if estimate == "payload":
        return LinearParametrisation.payload(model)
    if estimate == "link_masses":
        return LinearParametrisation.link_masses(model)
    return LinearParametrisation.inertial(model, [model.n - 1])


#: What an adaptive law of a job file estimates (``estimate``).
ESTIMATES = ("payload", "link_masses", "last_link_inertial")
ESTIMATE_DOC = (
    "what is estimated: a tool payload's mass, the link masses, or the 10 inertial parameters "
    "of the last link"
)


def _build_slotine_li(model, ctx: BuildContext):
    from ..control.adaptive import SlotineLi

    gains = _gains(ctx, "lam", "kv")
    options = _values(ctx, "gamma", "estimate")
    if gains is None or options is None:
        return None
    gamma, estimate = options
    return SlotineLi.create(
        parametrisation(model, estimate), *gains, gamma, allow_unstable=ctx.allow_unstable
    )


register_controller(
    ControllerType(
        name="computed_torque_pid",
        doc="computed torque with a PID outer loop, τ = M̂(q̈_d + K_v ė + K_p e + K_i ∫e) + N̂ (4.69)",
        fields={
            "kp": _gain("outer-loop gain K_p: a number, n numbers or an n×n matrix"),
            "kv": _gain("outer-loop gain K_v: a number, n numbers or an n×n matrix"),
            "ki": _gain("integral gain K_i: a number, n numbers or an n×n matrix"),
        },
        build=_build_computed_torque_pid,
    )
)
register_controller(
    ControllerType(
        name="triple_step",
        doc="triple-step controller u_s + u_f + u_e (Yu et al. 2020, eqs. (6), (7), (16))",
        fields={
            "k0": Real(5.0, "integral gain k₀ > 0 (paper: 5)", gt=0),
            "k1": Real(15.0, "virtual-control gain k₁ > 0 (paper: 15)", gt=0),
            "k2": Real(38.0, "error-feedback gain k₂ > 0 (paper: 38)", gt=0),
        },
        build=_build_triple_step,
    )
)
register_controller(
    ControllerType(
        name="sliding_mode",
        doc="Slotine's sliding mode, τ = M̂q̈_r + V̂_m q̇_r + Ĝ + K sw(s), s = ė + Λe (thm 5.3-2)",
        fields={
            "lam": _gain("sliding-surface slope Λ: a number or n numbers (diagonal)"),
            "k": _gain("switching gain K: a number or n numbers (diagonal), N m"),
            "switching": Choice(
                ("sign", "saturation", "tanh"), "saturation", "switching function sw(s)"
            ),
            "width": Real(0.05, "boundary-layer width φ of sat(s/φ), rad/s", gt=0),
            "slope": Real(100.0, "slope g of tanh(g s)", gt=0),
        },
        build=_build_sliding_mode,
    )
)
register_controller(
    ControllerType(
        name="slotine_li",
        doc="Slotine–Li adaptive control, τ = Y θ̂ + K_v r, θ̂' = Γ Yᵀ r (table 6.2)",
        fields={
            "lam": _gain("Λ of r = ė + Λe: a number, n numbers or an n×n matrix"),
            "kv": _gain("K_v: a number, n numbers or an n×n matrix"),
            "gamma": Real(10.0, "adaptation gain Γ = γ I, γ > 0", gt=0),
            "estimate": Choice(ESTIMATES, "payload", ESTIMATE_DOC),
        },
        build=_build_slotine_li,
    )
)


def _build_gravity_compensation(model, ctx: BuildContext):
    from ..control.base import as_gain
    from ..control.gravity_compensation import GravityCompensation

    options = _values(ctx, "damping", "friction")
    if options is None or ctx.n is None:
        return None
    damping, friction = options
    try:
        as_gain(damping, ctx.n, "damping")
        return GravityCompensation.create(model, damping, friction)
    except ValueError as exc:
        ctx.issue("damping", damping, str(exc))
        return None


register_controller(
    ControllerType(
        name="gravity_compensation",
        doc="gravity compensation, τ = Ĝ(q) + c_f F̂(q̇) − K_d q̇: the arm floats where it is "
        "put (the teach pendant's mode; (4.88) with K_p = 0)",
        fields={
            "damping": Gain(0.0, "injected damping K_d ⪰ 0: a number, n numbers or an n×n matrix"),
            "friction": Real(0.0, "share c_f of the model's friction F̂(q̇) compensated", ge=0, le=1),
        },
        build=_build_gravity_compensation,
    )
)


# the families of later chapters register themselves (book ch. 7–8)
from . import actuators, controllers_ch7_8  # noqa: E402, F401
