"""Job-file controllers of book chapters 7 and 8: the desired compensation adaptation law
(DCAL, table 7.2.1), the repetitive control law (RCL, table 7.2.2 rebuilt), the adaptive robust
controller (table 7.3.1) and the neural-network controllers (Theorems 8.4-1 and 8.5-1).

Each key is checked by the schema (kind and range); what needs the arm (gain shapes, the NN
input names, the RCL delay line against the sample period) when the job is built, and the
constructors refuse the rest in the words the Python API prints.
"""

from __future__ import annotations

from .context import BuildContext
from .controllers import (
    ESTIMATE_DOC,
    ESTIMATES,
    ControllerType,
    _gains,
    _values,
    parametrisation,
    register_controller,
)
from .fields import Choice, Flag, Gain, Integer, Numbers, Real, Words
from .issues import MISSING


def _gain(doc: str, default=MISSING) -> Gain:
    return Gain(default, doc + ": a number, n numbers or an n×n matrix")


LAM = _gain("Λ of r = ė + Λe (the book's Λ = I)", 1.0)


# --- DCAL ------------------------------------------------------------------------------------
def _build_dcal(model, ctx: BuildContext):
    from ..control.reduced_computation import DesiredCompensation

    gains = _gains(ctx, "lam", "kv", "kp")
    options = _values(ctx, "ka", "gamma", "estimate")
    if gains is None or options is None:
        return None
    lam, kv, kp = gains
    ka, gamma, estimate = options
    par = parametrisation(model, estimate)
    return DesiredCompensation.create(
        par, kv, kp, ka, gamma, lam=lam, allow_unstable=ctx.allow_unstable
    )


register_controller(
    ControllerType(
        name="dcal",
        doc="desired compensation adaptation law, τ = Y_dθ̂ + K_v r + K_p e + k_a‖e‖²r, "
        "θ̂' = ΓY_dᵀr, Y_d on q_d, q̇_d, q̈_d only (table 7.2.1, (7.4) corrected)",
        fields={
            "lam": LAM,
            "kv": _gain("K_v"),
            "kp": _gain("K_p"),
            "ka": Real(MISSING, "nonlinear damping k_a of k_a‖e‖²r, >= 0", ge=0),
            "gamma": Real(MISSING, "adaptation gain Γ = γ I, γ > 0", gt=0),
            "estimate": Choice(ESTIMATES, "payload", ESTIMATE_DOC),
        },
        build=_build_dcal,
    )
)


# --- RCL -------------------------------------------------------------------------------------
def _build_rcl(model, ctx: BuildContext):
    from ..control.reduced_computation import RepetitiveControl, samples_per_period

    sample_period = ctx.config.get("simulation", {}).get("period")
    if sample_period is None:
        if "simulation" in ctx.config:  # else the [simulation] section's issue is recorded
            ctx.issue("type", "rcl", "is discrete by nature (a delay line): set simulation.period")
        return None
    gains = _gains(ctx, "lam", "kv", "kp")
    options = _values(ctx, "ka", "learning_period")
    kl = ctx.vector("kl", scalar=True)
    limit = ctx.vector("learning_limit", scalar=True)
    if gains is None or options is None or kl is None:
        return None
    if "learning_limit" in ctx.params and limit is None:
        return None
    lam, kv, kp = gains
    ka, period = options
    try:
        samples_per_period(period, sample_period)
    except ValueError as exc:
        ctx.issue("learning_period", period, str(exc))
        return None
    return RepetitiveControl.create(
        ctx.n, period, sample_period, kv, kp, ka, kl, lam=lam, learning_limit=limit,
        allow_unstable=ctx.allow_unstable,
    )  # fmt: skip


register_controller(
    ControllerType(
        name="rcl",
        doc="repetitive control law, τ = û_d + K_v r + K_p e + k_a‖e‖²r, û_d(t) = û_d(t − T) + "
        "K_L r (table 7.2.2 rebuilt; digital: T a whole number of simulation.period)",
        fields={
            "lam": LAM,
            "kv": _gain("K_v"),
            "kp": _gain("K_p"),
            "ka": Real(MISSING, "nonlinear damping k_a of k_a‖e‖²r, >= 0", ge=0),
            "kl": Numbers(MISSING, "learning gain K_L: a number or n numbers, > 0", gt=0),
            "learning_period": Real(
                MISSING, "period T of the reference the delay line learns [s], > 0", gt=0
            ),
            "learning_limit": Numbers(
                doc="bound L on |û_d| per joint (problem 7.2-4): a number or n numbers, > 0",
                gt=0,
            ),
        },
        build=_build_rcl,
    )
)


# --- adaptive robust -------------------------------------------------------------------------
def _build_adaptive_robust(model, ctx: BuildContext):
    from ..control.robust.adaptive_robust import AdaptiveRobust

    gains = _gains(ctx, "lam", "kv")
    options = _values(ctx, "gamma", "k_eps", "eps0", "theta0", "per_joint")
    if gains is None or options is None:
        return None
    lam, kv = gains
    gamma, k_eps, eps0, theta0, per_joint = options
    assert ctx.n is not None  # controllers are built for an arm
    return AdaptiveRobust.create(
        ctx.n, kv, gamma, k_eps, eps0, lam=lam, theta0=theta0, per_joint=per_joint
    )


register_controller(
    ControllerType(
        name="adaptive_robust",
        doc="adaptive robust control, τ = K_v r + v_R with ρ̂ = Sθ̂ and a decaying ε(t) "
        "(table 7.3.1)",
        fields={
            "lam": LAM,
            "kv": _gain("K_v (symmetric)"),
            "gamma": Real(MISSING, "adaptation gain γ of θ̂' (7.67), > 0", gt=0),
            "k_eps": Real(MISSING, "decay rate k_ε of ε' = −k_ε ε, > 0", gt=0),
            "eps0": Real(MISSING, "ε(0), > 0", gt=0),
            "theta0": Numbers(
                [0.0, 0.0, 0.0], "θ̂(0) = (δ̂₀, δ̂₁, δ̂₂), each >= 0", ranks=(1,), ge=0, length=3
            ),
            "per_joint": Flag(False, "the per-joint variant of the robust term"),
        },
        build=_build_adaptive_robust,
    )
)


# --- neural networks -------------------------------------------------------------------------
def _grid(ctx: BuildContext):
    """The RBFGrid of ``grid_inputs`` (names of x), or None after an issue."""
    from ..control.neural import RBFGrid, input_names

    names = ctx.params.get("grid_inputs")
    if names is None:
        ctx.issue("grid_inputs", MISSING, 'required with basis = "rbf": names of x, e.g. '
                  '["q_d1", "q_d2"]')  # fmt: skip
        return None
    allowed = input_names(ctx.n)[1:]
    bad = [v for v in names if v not in allowed]
    if bad:
        ctx.issue("grid_inputs", names, f"unknown name {bad[0]!r}; allowed: {', '.join(allowed)}")
        return None
    lower, upper = ctx.params.get("grid_lower", -1.0), ctx.params.get("grid_upper", 1.0)
    if upper <= lower:
        ctx.issue("grid_upper", upper, f"must be > grid_lower ({lower:g})")
        return None
    inputs = [allowed.index(v) for v in names]
    return RBFGrid.create(inputs, lower, upper, ctx.params.get("grid_nodes", 5))


def _build_flnn(model, ctx: BuildContext):
    from ..control.neural import FunctionalLinkNN

    gains = _gains(ctx, "lam", "kv")
    options = _values(ctx, "F", "kappa", "basis", "scale", "seed", "H")
    if gains is None or options is None:
        return None
    F, kappa, basis, scale, seed, H = options
    kwargs = dict(basis=basis, scale=scale, seed=seed, H=H)
    if basis == "rbf":
        if "hidden" in ctx.params:
            ctx.issue("hidden", ctx.params["hidden"], 'applies to the random bases, not "rbf" '
                      "(its size is the grid's)")  # fmt: skip
            return None
        kwargs["grid"] = _grid(ctx)
        if kwargs["grid"] is None:
            return None
    else:
        for key in ("grid_inputs", "grid_lower", "grid_upper", "grid_nodes"):
            if key in ctx.params:
                ctx.issue(key, ctx.params[key], f'applies to basis "rbf", not {basis!r}')
                return None
        if "hidden" not in ctx.params:
            ctx.issue("hidden", MISSING, f"required with basis {basis!r}: the number of units")
            return None
        kwargs["hidden"] = ctx.params["hidden"]
    return FunctionalLinkNN.create(ctx.n, *gains, F, kappa, **kwargs)


def _activation_names():
    from ..control.neural import ACTIVATIONS

    return ACTIVATIONS


def _bases():
    from ..control.neural import BASES

    return BASES


def _tunings():
    from ..control.neural import TUNINGS

    return TUNINGS


NN_COMMON = {
    "lam": LAM,
    "kv": _gain("K_v of τ = f̂(x) + K_v r"),
    "F": Real(MISSING, "output-layer tuning gain F = f I, > 0", gt=0),
    "kappa": Real(MISSING, "e-modification gain κ, >= 0", ge=0),
    "H": Real(1.0, "output gain H = h I of the tuning law, > 0", gt=0),
    "scale": Real(0.5, "first-layer weights drawn from U(−scale, scale), > 0", gt=0),
    "seed": Integer(0, "seed of the random first-layer weights", ge=0),
}

register_controller(
    ControllerType(
        name="flnn",
        doc="functional-link NN, τ = Ŵᵀφ(x) + K_v r, Ŵ' = F(φrᵀ − κ‖r‖Ŵ) (Theorem 8.4-1); "
        "an RBF grid (8.20) or a fixed random first layer",
        fields=NN_COMMON
        | {
            "basis": Choice(_bases, "rbf", "the basis φ: an RBF grid or a fixed random layer"),
            "grid_inputs": Words(doc='the RBF grid\'s inputs, names of x (e.g. ["q_d1"])'),
            "grid_lower": Real(doc="lower end of the grid on every input (default −1)"),
            "grid_upper": Real(doc="upper end of the grid on every input (default 1)"),
            "grid_nodes": Integer(doc="RBF centres per input (default 5), >= 1", ge=1),
            "hidden": Integer(doc="units of a random basis, >= 1", ge=1),
        },
        build=_build_flnn,
    )
)


def _build_two_layer(model, ctx: BuildContext):
    from ..control.neural import TwoLayerNN

    gains = _gains(ctx, "lam", "kv")
    options = _values(ctx, "hidden", "F", "G", "kappa", "kz", "zb", "activation", "tuning",
                      "H", "scale", "seed")  # fmt: skip
    if gains is None or options is None:
        return None
    hidden, F, G, kappa, kz, zb, activation, tuning, H, scale, seed = options
    return TwoLayerNN.create(ctx.n, hidden, *gains, F, G, kappa, kz, zb, activation=activation,
                             tuning=tuning, H=H, scale=scale, seed=seed)  # fmt: skip


register_controller(
    ControllerType(
        name="two_layer_nn",
        doc="two-layer NN, τ = Ŵᵀσ(V̂ᵀx) + K_v r − v with the augmented back-propagation "
        "tuning and robustifying term of Theorem 8.5-1 (corrected), or plain back-propagation",
        fields=NN_COMMON
        | {
            "hidden": Integer(10, "hidden units L, >= 1", ge=1),
            "G": Real(MISSING, "first-layer tuning gain G = g I, > 0", gt=0),
            "kz": Real(0.0, "robustifying gain K_z of v (8.58), >= 0", ge=0),
            "zb": Real(0.0, "weight bound Z_B of v (8.58), >= 0", ge=0),
            "activation": Choice(_activation_names, "sigmoid", "activation σ"),
            "tuning": Choice(
                _tunings, "augmented", "tuning law: augmented (8.60)–(8.61) or backprop (8.72)"
            ),  # fmt: skip
        },
        build=_build_two_layer,
    )
)
