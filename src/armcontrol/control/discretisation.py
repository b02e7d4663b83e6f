"""Digital versions of a continuous compensator (book §4.5.1, (4.107)–(4.111)).

A continuous LTI compensator from the tracking error ξ to the command v,

    ẋ = A x + B ξ,   v = C x + D ξ              (transfer matrix K(s) = C (sI − A)⁻¹ B + D)

is approximated by a discrete one x_{k+1} = Φ x_k + Γ ξ_k, v_k = C_d x_k + D_d ξ_k by
replacing s with

* Euler (4.110), s ≈ (z − 1)/T:  Φ = I + T A, Γ = T B, C_d = C, D_d = D;
* bilinear / Tustin (4.111), s ≈ (2/T)(z − 1)/(z + 1) (trapezoidal rule; maps the open left
  half plane into the unit disc): with W = (I − T A/2)⁻¹,
  Φ = W (I + T A/2), Γ = T W B, C_d = C W, D_d = D + (T/2) C W B.

Both are computed by python-control's ``sample_system`` (methods "euler" and "bilinear", which
calls :func:`scipy.signal.cont2discrete`); the tests check these closed forms and
K_d(z) = K(s(z)) at sample points. :func:`discretise` takes a python-control ``StateSpace`` or
``TransferFunction`` as well as a :class:`StateSpace`.

Euler of a PID's derivative (z − 1)/T is non-causal as a difference equation (notes-ch4 C7),
so here the compensator is given in state space with a proper K(s) (e.g. a PD with a
lead/filter pole, or the derivative taken from the measured ė as an input).

:class:`StateSpace` is kept as a frozen, checked holder of the float matrices the compensator's
kernel packs (python-control's ``StateSpace`` is a mutable I/O system object, and importing
python-control costs about a second, which a digital run that is given its matrices does not
need); its LTI operations are python-control's (:meth:`StateSpace.to_control`,
:meth:`StateSpace.of`, :meth:`StateSpace.frequency_response`).

:class:`DigitalLTIController` runs such a discrete compensator on the tracking error, either
alone (τ = v, an independent-joint law) or as the outer loop of computed torque,
τ = M̂(q̈_d + v) + N̂, i.e. (4.35) with u = −v = −K e (4.108), which gives ë = −v with an
exact model (4.37). The law is one kernel, :func:`digital_lti_law` (``update="next"``: it returns
v_k's torque and x_{k+1}; a digital law with no continuous-time form).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from ..model import Robot
from ..model import kernels as mk
from .base import Controller
from .computed_torque import model_torque
from .law import Law, pack, take_matrix

METHODS = ("euler", "bilinear")


def _matrix(value, name: str) -> np.ndarray:
    a = np.atleast_2d(np.asarray(value, dtype=float))
    if a.ndim != 2 or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite matrix, got {value!r}")
    return a


@dataclass(frozen=True, eq=False)
class StateSpace:
    """A state-space system (A, B, C, D); ``period`` None means continuous, else discrete."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    period: float | None = None

    @classmethod
    def create(
        cls, A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, period: float | None = None
    ) -> StateSpace:
        A, B, C, D = (_matrix(m, name) for m, name in ((A, "A"), (B, "B"), (C, "C"), (D, "D")))
        nx = A.shape[0]
        if A.shape != (nx, nx):
            raise ValueError(f"A must be square, got shape {A.shape}")
        if nx == 0 or B.shape[0] != nx or C.shape[1] != nx:
            raise ValueError(
                f"shapes do not fit: A {A.shape}, B {B.shape}, C {C.shape} "
                "(need B with A's rows and C with A's columns)"
            )
        if D.shape != (C.shape[0], B.shape[1]):
            raise ValueError(f"D must have shape {(C.shape[0], B.shape[1])}, got {D.shape}")
        if period is not None and not (np.isfinite(period) and period > 0):
            raise ValueError(f"period must be > 0, got {period!r}")
        return cls(A, B, C, D, None if period is None else float(period))

    @classmethod
    def of(cls, system) -> StateSpace:
        """A :class:`StateSpace`, or one from a python-control ``StateSpace`` or
        ``TransferFunction`` (converted by ``control.ss``; dt = 0 is continuous)."""
        if isinstance(system, StateSpace):
            return system
        control = sys.modules.get("control")  # an LTI object exists only once it is imported
        if control is None or not isinstance(system, control.LTI):
            raise TypeError(
                f"need an armcontrol StateSpace or a python-control StateSpace/TransferFunction, "
                f"got {type(system).__name__}"
            )
        ss = control.ss(system)
        if ss.dt is True:
            raise ValueError("the python-control system is discrete with an unspecified dt")
        period = None if not ss.dt else float(ss.dt)
        return cls.create(ss.A, ss.B, ss.C, ss.D, period=period)

    def to_control(self):
        """The python-control ``StateSpace`` (dt = 0 for continuous, else the period)."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, 0 if self.period is None else self.period)

    @property
    def inputs(self) -> int:
        return self.B.shape[1]

    @property
    def outputs(self) -> int:
        return self.C.shape[0]

    @property
    def states(self) -> int:
        return self.A.shape[0]

    def frequency_response(self, point: complex) -> np.ndarray:
        """C (pI − A)⁻¹ B + D at the complex point p (s for continuous, z for discrete), an
        (outputs × inputs) matrix, evaluated by python-control."""
        return np.asarray(self.to_control()(point, squeeze=False))


def discretise(system, period: float, method: str = "bilinear") -> StateSpace:
    """The discrete (Φ, Γ, C_d, D_d) of a continuous compensator by Euler (4.110) or bilinear
    (Tustin, 4.111) substitution, by python-control's ``sample_system``. ``system``: a
    continuous :class:`StateSpace` or python-control ``StateSpace``/``TransferFunction``."""
    system = StateSpace.of(system)
    if system.period is not None:
        raise ValueError("system is already discrete (period set); give a continuous one")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if not (np.isfinite(period) and period > 0):
        raise ValueError(f"period must be > 0, got {period!r}")
    import control  # here: python-control costs about a second to import

    return StateSpace.of(control.sample_system(system.to_control(), float(period), method=method))


def pd_lead(kp: ArrayLike, kd: ArrayLike, pole: ArrayLike, n: int | None = None) -> StateSpace:
    """A PD with a lead (filter) pole N, per joint: K(s) = k_p + k_d N s/(s + N).

    Gains are scalars or per-joint arrays; ``n`` repeats scalars over n joints.

    Realisation (diagonal over joints): ẋ = −N x + ξ, v = −k_d N² x + (k_p + k_d N) ξ, since
    k_d N s/(s + N) = k_d N − k_d N²/(s + N). As N → ∞ it tends to the PD k_p + k_d s of (4.109).
    """
    kp, kd, N = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (kp, kd, pole))
    kp, kd, N = np.broadcast_arrays(kp, kd, N)
    if n is not None:
        if kp.size not in (1, n):
            raise ValueError(f"gains have {kp.size} entries, expected 1 or n = {n}")
        kp, kd, N = (np.broadcast_to(v, (n,)) for v in (kp, kd, N))
    if np.any(N <= 0):
        raise ValueError(f"lead pole must be > 0, got {N.tolist()}")
    return StateSpace.create(np.diag(-N), np.eye(N.size), np.diag(-kd * N**2), np.diag(kp + kd * N))


@kernel
def digital_lti_law(t, period, measured, reference, state, params, work):
    """The discrete compensator x_{k+1} = Φ x_k + Γ ξ_k, v_k = C_d x_k + D_d ξ_k on the tracking
    error ξ_k = e_k or [e_k; ė_k] (e = q_d − q), and τ = v_k or, with a model, the computed
    torque τ = M̂(q)(q̈_d + v_k) + N̂(q, q̇) ((4.35) with u = −v, (4.108)–(4.111)).

    params (n_x, width of ξ, T_c the period Φ, Γ were made for, model 1/0, Φ, Γ, C_d, D_d, then
    the model chain if any); ``update="next"``: returns (τ, x_{k+1}). A digital run at a period
    T ≠ T_c raises (``period`` is 0 when only the torque is asked for: no check then).
    """
    n = measured.q.shape[0]
    nx = int(params[0])
    w = int(params[1])
    tc = params[2]
    with_model = params[3] != 0.0
    phi, o = take_matrix(params, 4, nx, nx)
    gamma, o = take_matrix(params, o, nx, w)
    c, o = take_matrix(params, o, n, nx)
    d, o = take_matrix(params, o, n, w)
    if period > 0.0 and abs(period - tc) > 1e-12 * tc:
        raise ValueError(
            "DigitalLTIController: the compensator was discretised for another sample period "
            "than the one it runs at (discretise it for the run's period T)"
        )
    xi = work[:w]
    v = work[w : w + n]
    tau = work[w + n : w + 2 * n]
    nxt = work[w + 2 * n : w + 2 * n + nx]
    for i in range(n):
        xi[i] = reference[0, i] - measured.q[i]
        if w > n:
            xi[n + i] = reference[1, i] - measured.qd[i]
    for i in range(n):
        sx = 0.0
        for j in range(nx):
            sx += c[i, j] * state[j]
        se = 0.0
        for j in range(w):
            se += d[i, j] * xi[j]
        v[i] = sx + se
    for i in range(nx):
        sx = 0.0
        for j in range(nx):
            sx += phi[i, j] * state[j]
        se = 0.0
        for j in range(w):
            se += gamma[i, j] * xi[j]
        nxt[i] = sx + se
    if with_model:
        chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
        for i in range(n):
            v[i] = reference[2, i] + v[i]
        model_torque(chain, measured.q, measured.qd, v, tau)
    else:
        for i in range(n):
            tau[i] = v[i]
    return tau, nxt


@dataclass(frozen=True, eq=False)
class DigitalLTIController(Controller):
    """A discrete compensator on the tracking error, state advanced once per sample.

    Input ξ_k = e_k (``use_velocity=False``, position-only sensing) or [e_k; ė_k]; output
    v_k = C_d x_k + D_d ξ_k; state x_{k+1} = Φ x_k + Γ ξ_k, once per sample
    (:func:`digital_lti_law`).
    Torque: τ = v_k, or with a ``model``, the computed-torque law τ = M̂(q̈_d + v_k) + N̂.
    """

    compensator: StateSpace
    n: int
    model: Robot | None = None
    use_velocity: bool = False
    continuous = False

    @classmethod
    def create(
        cls, compensator, n: int, model: Robot | None = None, use_velocity=False
    ) -> DigitalLTIController:
        """``compensator``: a discrete :class:`StateSpace` or python-control system."""
        compensator = StateSpace.of(compensator)
        if compensator.period is None:
            raise ValueError("compensator is continuous: discretise it first (discretise(...))")
        width = 2 * n if use_velocity else n
        if compensator.inputs != width or compensator.outputs != n:
            raise ValueError(
                f"compensator must have {width} inputs and {n} outputs, got "
                f"{compensator.inputs} inputs and {compensator.outputs} outputs"
            )
        if model is not None and model.n != n:
            raise ValueError(f"model has {model.n} joints, expected n = {n}")
        return cls(compensator=compensator, n=n, model=model, use_velocity=bool(use_velocity))

    def state_size(self) -> int:
        return self.compensator.states

    def state_names(self) -> list[str]:
        return [f"compensator_x{i + 1}" for i in range(self.state_size())]

    def compiled_law(self) -> Law:
        """:func:`digital_lti_law` with (Φ, Γ, C_d, D_d) and, if given, the model."""
        c, n = self.compensator, self.n
        chain = self.model.kin.chain if self.model is not None else np.zeros(0)
        params = pack(
            c.states, c.inputs, c.period, 0.0 if self.model is None else 1.0, c.A, c.B, c.C,
            c.D, chain,
        )  # fmt: skip
        work = c.inputs + 2 * n + c.states
        return Law(digital_lti_law, params, c.states, "next", work, name="DigitalLTIController")
