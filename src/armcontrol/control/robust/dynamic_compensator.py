"""Dynamic compensators for the decoupled double integrator (book §5.2.2, thms 5.2-3 – 5.2-5).

With τ = M̂(q)ν + N̂(q, q̇) (5.11) and an exact model every joint is q̈ = ν, the double
integrator G(s) = 1/s² (5.8). The outer loop is linear and the same for each joint:

    ν = q̈_d + C(s) e,   e = q_d − q   ⇒   ë = −C(s)e (+ η),

i.e. negative unity feedback of 1/s² with C; the closed-loop characteristic polynomial of
C = n_c/d_c is s² d_c + n_c (:func:`closed_loop_characteristic`).

Youla/Bezout (Spong & Vidyasagar, thm 5.2-3, Ex 5.2-3): with a stable coprime factorisation
G = N D⁻¹ and stable X, Y solving the Bezout identity Y D + X N = 1 (5.71), every stabilising
controller is C = (X + Q D)/(Y − Q N) (5.73, SISO per joint), Q stable; then D(Y − QN) +
N(X + QD) = 1, so the closed loop is stable by construction.

The printed factorisation is wrong (notes-ch5-6 §2 Ex 5.2-3, §5 #11): (5.72) X = (2s+1)/(s+1)²,
Y = (s+1)²/(s+1)² violates (5.71); Q = k/(s(s+1)) (5.75) is not stable; the controllers (5.74),
(5.76) and the realisation (5.78)–(5.79) all give unstable closed loops with 1/s² (the last:
s³ + s² + (1+2k)s + k² + 4k + 1).
:func:`armcontrol.examples.chapter5_misprints.printed_example_5_2_3` keeps them so that the
example and the tests show these failures, and :func:`bezout_family` gives the correct stable
proper family used instead

    N = 1/(s+1)²,  D = s²/(s+1)²,  X = ((1+2k)s + k)/(s+k),  Y = (s+k+2)/(s+k),

whose central controller C = ((1+2k)s + k)/(s+k+2) gives the closed loop (s+1)²(s+k)
(generalised to a factorisation pole p: closed loop (s+p)²(s+k)).

Transfer functions are :class:`Rational` (numerator/denominator ``numpy.polynomial.Polynomial``,
ascending powers). This small class is kept instead of python-control's ``TransferFunction``
for two operations that one lacks: a/d + b/d keeps the shared denominator d (python-control
always cross-multiplies to (a d + b d)/d², so the Youla form (X + QD)/(Y − QN) would carry
spurious pole–zero pairs into the compensator's realisation and its state), and equality of
rational functions (num·den' = num'·den, :meth:`Rational.equals`); the arithmetic itself is
numpy's polynomials, with no import of python-control (about a second) for a design that only
builds a fraction. Everything else is python-control's: root cancellation
(:meth:`Rational.reduced` is ``minreal``), :meth:`Rational.to_control` /
:meth:`Rational.from_control` convert (and every design that takes a compensator accepts a
python-control ``TransferFunction``), and the realisation below is
``control.ss(tf, method="scipy")`` (SciPy's controllable canonical form, so it does not depend
on whether slycot is installed). A proper or relative-degree −1 (PD-like, using ė) C is
realised as the controller's internal state (:class:`LinearCompensator`), so it runs in the
simulator: the laws' kernels (:func:`linear_compensator_law`, :func:`two_degree_of_freedom_law`)
read the realisation's c_d, D, A, B, C_m from their parameters (:meth:`Realisation.packed`) and
return the compensator state's rate ẋ = A x + B u (``update="rate"``: a digital run advances it
by forward Euler). python-control is imported only where it is used (``import control`` costs
about a second).

Thm 5.2-5 (Sugie et al., 2-DOF, :class:`TwoDegreeOfFreedom`): u = s²K1 v + K2(K1 v − q),
v = q_d (5.86), so q = K1 q_d (5.87). The printed ν (5.91) drops the s²K1q_d feed-forward and
the printed K2 (5.89) (a1 s + ω2)/(s(s+b2) + b1) destabilises 1/s² (s⁴+10s³+10s²+2s+12,
:func:`armcontrol.examples.chapter5_misprints.sugie_printed_k2`); the
PID consistent with "s³ + b2 s² + b1 s + 1 stable" is K2 = (b2ω2 s² + b1ω2² s + ω2³)/s, closed
loop ω2³ p(s/ω2), p(x) = x³ + b2 x² + b1 x + 1 (notes §2 Ex 5.2-5, §5 #12 — inferred).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import Polynomial
from numpy.typing import ArrayLike

from ...jit import kernel
from ..base import Controller, Measurement, Reference, python_fallback, tracking_error
from ..law import Law, pack, take_matrix, take_vector
from .feedback_linearisation import as_nominal, nominal_torque
from .nominal_model import NominalModel, nominal_two_velocity, packed_nominal, take_nominal


def _poly(p) -> Polynomial:
    if isinstance(p, Polynomial):
        return p
    return Polynomial(np.atleast_1d(np.asarray(p, dtype=float)))


@dataclass(frozen=True, eq=False)
class Rational:
    """num(s)/den(s), coefficients in ascending powers of s (numpy.polynomial convention)."""

    num: Polynomial
    den: Polynomial

    @classmethod
    def of(cls, num, den=1.0) -> Rational:
        n, d = _poly(num), _poly(den)
        if not np.any(d.coef != 0):
            raise ValueError("Rational: zero denominator")
        return cls(n, d)

    @classmethod
    def from_descending(cls, num, den) -> Rational:
        """From coefficient lists in descending powers (scipy.signal convention)."""
        return cls.of(np.asarray(num, dtype=float)[::-1], np.asarray(den, dtype=float)[::-1])

    @classmethod
    def from_control(cls, tf) -> Rational:
        """From a SISO python-control ``TransferFunction`` (continuous time)."""
        if tf.ninputs != 1 or tf.noutputs != 1:
            raise ValueError(
                f"Rational: need a single-input single-output transfer function, got "
                f"{tf.noutputs} outputs × {tf.ninputs} inputs"
            )
        if tf.dt not in (0, None):
            raise ValueError(
                f"Rational: need a continuous-time transfer function, got dt={tf.dt!r}"
            )
        return cls.from_descending(tf.num_array[0, 0], tf.den_array[0, 0])

    def to_control(self):
        """The python-control ``TransferFunction`` num(s)/den(s) (for its analysis tools)."""
        import control

        return control.tf(self.num.coef[::-1], self.den.coef[::-1])

    def __add__(self, other) -> Rational:
        o = as_rational(other)
        if not np.any(o.num.coef):
            return self
        if not np.any(self.num.coef):
            return o
        if _same(self.den, o.den):  # keep a shared denominator (no spurious common factor)
            return Rational(self.num + o.num, self.den)
        return Rational(self.num * o.den + o.num * self.den, self.den * o.den)

    __radd__ = __add__

    def __neg__(self) -> Rational:
        return Rational(-self.num, self.den)

    def __sub__(self, other) -> Rational:
        return self + (-as_rational(other))

    def __rsub__(self, other) -> Rational:
        return as_rational(other) - self

    def __mul__(self, other) -> Rational:
        o = as_rational(other)
        return Rational(self.num * o.num, self.den * o.den)

    __rmul__ = __mul__

    def __truediv__(self, other) -> Rational:
        o = as_rational(other)
        if not np.any(o.num.coef):
            raise ZeroDivisionError("Rational: division by zero")
        if _same(self.den, o.den):  # (a/d)/(b/d) = a/b
            return Rational(self.num, o.num)
        return Rational(self.num * o.den, self.den * o.num)

    def reduced(self, tol: float | None = None) -> Rational:
        """Cancel coinciding numerator and denominator roots: python-control's ``minreal``
        (``tol`` the absolute distance; default 1000·√ε·|z| for a zero z)."""
        return Rational.from_control(self.to_control().minreal(tol))

    def __call__(self, s):
        return self.num(s) / self.den(s)

    def relative_degree(self) -> int:
        return _degree(self.den) - _degree(self.num)

    def is_proper(self) -> bool:
        return self.relative_degree() >= 0

    def poles(self) -> np.ndarray:
        """Roots of the denominator (no cancellation with the numerator is attempted)."""
        return _roots(self.den)

    def is_stable(self, tol: float = 1e-9) -> bool:
        """Proper and all poles in Re s < 0 (a stable factor in the Youla sense).

        Pole–zero cancellations are not removed: pass reduced fractions.
        """
        return self.is_proper() and bool(np.all(self.poles().real < -tol))

    def equals(self, other, tol: float = 1e-9) -> bool:
        """num·den' = num'·den as polynomials (relative tolerance)."""
        o = as_rational(other)
        diff = (self.num * o.den - o.num * self.den).coef
        scale = max(np.abs((self.num * o.den).coef).max(), np.abs((o.num * self.den).coef).max())
        return bool(np.all(np.abs(diff) <= tol * max(scale, 1.0)))


def as_rational(x) -> Rational:
    """A :class:`Rational` from a Rational, a python-control ``TransferFunction`` or a number."""
    if isinstance(x, Rational):
        return x
    control = sys.modules.get("control")  # a TransferFunction exists only once it is imported
    if control is not None and isinstance(x, control.TransferFunction):
        return Rational.from_control(x)
    return Rational.of(float(x), 1.0)


def _same(a: Polynomial, b: Polynomial) -> bool:
    ca, cb = np.trim_zeros(a.coef, "b"), np.trim_zeros(b.coef, "b")
    return ca.shape == cb.shape and bool(np.allclose(ca, cb, rtol=1e-12, atol=0.0))


def _degree(p: Polynomial) -> int:
    c = np.trim_zeros(p.coef, "b")
    return len(c) - 1 if len(c) else -1


def _roots(p: Polynomial) -> np.ndarray:
    c = np.trim_zeros(p.coef, "b")
    return Polynomial(c).roots() if len(c) > 1 else np.zeros(0)


S = Rational.of([0.0, 1.0])  #: the Laplace variable s


def double_integrator() -> Rational:
    """G(s) = 1/s² (5.8), one joint of the linearised arm."""
    return Rational.of(1.0, [0.0, 0.0, 1.0])


def bezout_residual(y: Rational, x: Rational, n: Rational, d: Rational) -> Rational:
    """Y D + X N − 1 (zero iff the Bezout identity (5.71) holds)."""
    return y * d + x * n - 1.0


def satisfies_bezout(y, x, n, d, tol: float = 1e-9) -> bool:
    """Whether Y D + X N = 1 (5.71) as rational functions."""
    return (y * d + x * n).equals(1.0, tol)


def closed_loop_characteristic(controller: Rational, plant: Rational | None = None) -> Polynomial:
    """d_p d_c + n_p n_c for negative unity feedback u = C e, e = r − y, y = P u.

    Default plant 1/s²: s² d_c + n_c (ë = −C e for ν = q̈_d + C e). This is the denominator
    of python-control's ``feedback(P*C, 1)``; formed here by the same two polynomial products,
    so that a stability check does not import python-control (about a second).
    """
    p = double_integrator() if plant is None else plant
    return p.den * controller.den + p.num * controller.num


def is_hurwitz(poly: Polynomial, tol: float = 1e-9) -> bool:
    """All roots in Re s < −tol."""
    return bool(np.all(_roots(poly).real < -tol))


def youla_controller(
    x: Rational, y: Rational, n: Rational, d: Rational, q: ArrayLike = 0.0
) -> Rational:
    """C = (X + Q D)/(Y − Q N) (5.73, scalar per joint); Q stable (checked), Bezout checked."""
    q_ = as_rational(q)
    if not q_.is_stable():
        raise ValueError(
            f"Youla parameter Q must be stable and proper; relative degree "
            f"{q_.relative_degree()}, poles {q_.poles().tolist()}"
        )
    if not satisfies_bezout(y, x, n, d):
        raise ValueError("X, Y, N, D do not satisfy the Bezout identity Y D + X N = 1 (5.71)")
    if not np.any(q_.num.coef):
        return x / y
    return (x + q_ * d) / (y - q_ * n)


@dataclass(frozen=True)
class BezoutFamily:
    """A stable coprime factorisation G = N/D of 1/s² and a Bezout pair (X, Y)."""

    n: Rational
    d: Rational
    x: Rational
    y: Rational

    def controller(self, q: ArrayLike = 0.0) -> Rational:
        """Youla controller for the stable parameter Q (0: the central controller X/Y)."""
        return youla_controller(self.x, self.y, self.n, self.d, q)


def bezout_family(k: float, pole: float = 1.0) -> BezoutFamily:
    """N = 1/(s+p)², D = s²/(s+p)², X = ((p²+2pk)s + kp²)/(s+k), Y = (s+k+2p)/(s+k), k, p > 0.

    Y D + X N = [s²(s+k+2p) + (p²+2pk)s + kp²]/[(s+k)(s+p)²] = 1 (tested). The central
    controller X/Y = ((p²+2pk)s + kp²)/(s+k+2p) gives the closed loop (s+p)²(s+k). With the
    book's factorisation pole p = 1 (5.69)–(5.70) this is the family ((1+2k)s+k)/(s+k),
    (s+k+2)/(s+k) whose coefficients 1+2k, k+2 are those of the printed (5.79) (notes §2
    Ex 5.2-3, inferred candidate); ``pole`` p is a generalisation (own) that sets the bandwidth.
    """
    for name, v in (("k", k), ("pole", pole)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"Bezout family parameter {name} must be > 0, got {v!r}")
    p = float(pole)
    sp = Polynomial([p, 1.0]) ** 2
    return BezoutFamily(
        n=Rational.of(1.0, sp),
        d=Rational.of([0.0, 0.0, 1.0], sp),
        x=Rational.of([k * p * p, p * p + 2.0 * p * k], [k, 1.0]),
        y=Rational.of([k + 2.0 * p, 1.0], [k, 1.0]),
    )


def integral_action_parameter(family: BezoutFamily) -> float:
    """The constant Q = Y(0)/N(0) that puts a pole of C at s = 0 (integral action), so that a
    constant perturbation η leaves no steady error (C = (X+QD)/(Y−QN), D(0) = 0)."""
    return float(family.y(0.0) / family.n(0.0))


# --------------------------------------------------------------------------- realisation


@dataclass(frozen=True, eq=False)
class Realisation:
    """C(s) = c_d s + D + C_m(sI − A)⁻¹B (relative degree ≥ −1), single input / output.

    y = c_d u̇ + D u + C_m x, ẋ = A x + B u: the derivative term needs u̇ (ė is measured).
    """

    derivative: float
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: float

    @classmethod
    def of(cls, tf) -> Realisation:
        """The realisation of a :class:`Rational` or a python-control ``TransferFunction``."""
        tf = as_rational(tf)
        if tf.relative_degree() < -1:
            raise ValueError(
                f"compensator must have relative degree ≥ −1 (PD-like at most), got "
                f"{tf.relative_degree()}"
            )
        lead = np.trim_zeros(tf.den.coef, "b")[-1]
        num, den = (
            Polynomial(tf.num.coef / lead),
            Polynomial(np.trim_zeros(tf.den.coef, "b") / lead),
        )
        quotient, remainder = divmod(num, den)
        qc = np.zeros(2)
        qc[: min(2, len(quotient.coef))] = quotient.coef[:2]
        if _degree(den) == 0:
            a, b, c = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0))
        else:
            rc = np.zeros(_degree(den))
            rc[: len(remainder.coef)] = remainder.coef[: len(rc)]
            num_desc = np.trim_zeros(rc[::-1], "f")
            import control

            ss = control.ss(
                control.tf(num_desc if num_desc.size else [0.0], den.coef[::-1]), method="scipy"
            )
            a, b, c = ss.A, ss.B, ss.C
        return cls(derivative=float(qc[1]), a=a, b=b[:, 0], c=c[0], d=float(qc[0]))

    @property
    def order(self) -> int:
        return self.a.shape[0]

    def transfer_function(self) -> Rational:
        """Back to c_d s + D + C_m(sI − A)⁻¹B (for checks)."""
        if self.order == 0:
            return Rational.of([self.d, self.derivative])
        import control

        tf = control.ss2tf(control.ss(self.a, self.b[:, None], self.c[None, :], 0.0))
        return Rational.from_control(tf) + Rational.of([self.d, self.derivative])

    def packed(self) -> np.ndarray:
        """(c_d, D, order, A, B, C_m) flat, as :func:`take_realisation` reads them."""
        return pack(self.derivative, self.d, self.order, self.a, self.b, self.c)


@kernel(inline="always")
def take_realisation(params, offset):
    """((c_d, D, A, B, C_m), next offset) stored by :meth:`Realisation.packed`."""
    cd = params[offset]
    d = params[offset + 1]
    m = int(params[offset + 2])
    a, o = take_matrix(params, offset + 3, m, m)
    b, o = take_vector(params, o, m)
    c, o = take_vector(params, o, m)
    return (cd, d, a, b, c), o


@kernel(inline="always")
def realisation_step(realisation, x, u, ud, rate):
    """y = c_d u̇ + D u + C_m x (returned) and rate ← ẋ = A x + B u, one SISO channel."""
    cd, d, a, b, c = realisation
    m = x.shape[0]
    y = cd * ud + d * u
    for i in range(m):
        y += c[i] * x[i]
        r = b[i] * u
        for k in range(m):
            r += a[i, k] * x[k]
        rate[i] = r
    return y


@kernel
def linear_compensator_law(t, period, measured, reference, state, params, work):
    """τ = M̂(q)(q̈_d + C(s)e) + N̂(q, q̇), e = q_d − q, the SISO C(s) = c_d s + D + C_m(sI − A)⁻¹B
    on every joint (thms 5.2-3, 5.2-4; (5.73)); state x_j per joint, ẋ_j = A x_j + B e_j.
    params (realisation, nominal model)."""
    n = measured.q.shape[0]
    realisation, o = take_realisation(params, 0)
    nominal, o = take_nominal(params, o, n)
    m = realisation[2].shape[0]
    nu = work[:n]
    tau = work[n : 2 * n]
    rate = work[2 * n : 2 * n + n * m]
    for j in range(n):
        e = reference[0, j] - measured.q[j]
        ed = reference[1, j] - measured.qd[j]
        x = state[j * m : (j + 1) * m]
        v = realisation_step(realisation, x, e, ed, rate[j * m : (j + 1) * m])
        nu[j] = reference[2, j] + v
    nominal_two_velocity(nominal, measured.q, measured.qd, measured.qd, nu, tau)
    return tau, rate


@kernel
def two_degree_of_freedom_law(t, period, measured, reference, state, params, work):
    """Sugie's 2-DOF law (thm 5.2-5, (5.86), (5.90), (5.91) with s²K1 q_d restored):
    τ = M̂ν + N̂, ν = ẅ + K2(s)(w − q), w = K1 q_d, ẅ = ω1²(q_d − w) − 2ζω1 ẇ; state per
    joint [w, ẇ, x_K2], rates [ẇ, ẅ, A x + B(w − q)]. params (ω1, ζ, K2's realisation,
    nominal model)."""
    n = measured.q.shape[0]
    omega1 = params[0]
    zeta = params[1]
    realisation, o = take_realisation(params, 2)
    nominal, o = take_nominal(params, o, n)
    m = realisation[2].shape[0]
    width = 2 + m
    nu = work[:n]
    tau = work[n : 2 * n]
    rate = work[2 * n : 2 * n + n * width]
    for j in range(n):
        z = state[j * width : (j + 1) * width]
        w, wd = z[0], z[1]
        wdd = omega1**2 * (reference[0, j] - w) - 2.0 * zeta * omega1 * wd
        eps = w - measured.q[j]
        epsd = wd - measured.qd[j]
        r = rate[j * width : (j + 1) * width]
        r[0] = wd
        r[1] = wdd
        v = realisation_step(realisation, z[2:], eps, epsd, r[2:])
        nu[j] = wdd + v
    nominal_two_velocity(nominal, measured.q, measured.qd, measured.qd, nu, tau)
    return tau, rate


@dataclass(frozen=True, eq=False)
class LinearCompensator(Controller):
    """τ = M̂(q)(q̈_d + C(s)e) + N̂(q, q̇), the same SISO C(s) on every joint (thm 5.2-3/5.2-4).

    State: the realisation of C for each joint, (n, order) flattened joint by joint, zero at
    t0. ``transfer_function`` is C; a relative degree −1 part uses ė.
    """

    nominal: NominalModel
    transfer_function: Rational
    realisation: Realisation

    @classmethod
    def create(cls, nominal, compensator, n: int | None = None) -> LinearCompensator:
        """C(s) ``compensator``: a :class:`Rational` or a python-control ``TransferFunction``."""
        nom = as_nominal(nominal, n)
        compensator = as_rational(compensator)
        return cls(
            nominal=nom, transfer_function=compensator, realisation=Realisation.of(compensator)
        )

    @property
    def n(self) -> int:
        return self.nominal.n

    def state_size(self) -> int:
        return self.n * self.realisation.order

    def state_names(self) -> list[str]:
        return [f"x{j + 1}_{i + 1}" for j in range(self.n) for i in range(self.realisation.order)]

    def outer_loop(self, e, ed, state) -> np.ndarray:
        """v = C(s)e per joint (c_d ė + D e + C_m x_j)."""
        r = self.realisation
        x = state.reshape(self.n, r.order)
        return r.derivative * ed + r.d * e + x @ r.c

    def compiled_law(self) -> Law | None:
        """:func:`linear_compensator_law` (None for a nominal model written in Python)."""
        nominal = packed_nominal(self.nominal)
        if nominal is None:
            return None
        n, m = self.n, self.realisation.order
        return Law(
            linear_compensator_law, pack(self.realisation.packed(), nominal), n * m, "rate",
            2 * n + n * m, name="LinearCompensator",
        )  # fmt: skip

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a nominal model written in Python, the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        e, ed = tracking_error(measurement, reference)
        nu = reference.qdd + self.outer_loop(e, ed, state)
        return nominal_torque(self.nominal, measurement.q, measurement.qd, nu)

    @python_fallback
    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's ẋ; for a nominal model written in Python, ẋ_j = A x_j + B e_j here."""
        if self.built_law() is not None:
            return super().state_rate(t, measurement, reference, state)
        r = self.realisation
        e = reference.q - measurement.q
        x = state.reshape(self.n, r.order)
        return (x @ r.a.T + np.outer(e, r.b)).ravel()


def sugie_prefilter(omega1: float, zeta: float) -> Rational:
    """K1 = ω1²/(s² + 2ζω1 s + ω1²) (5.88): stable, K1(0) = 1, relative degree 2."""
    return Rational.of(omega1**2, [omega1**2, 2.0 * zeta * omega1, 1.0])


def sugie_pid(omega2: float, b1: float, b2: float) -> Rational:
    """K2 = (b2ω2 s² + b1ω2² s + ω2³)/s: the PID that gives the closed loop ω2³ p(s/ω2),
    p(x) = x³ + b2x² + b1x + 1, with 1/s² (inferred reading of (5.89), notes §5 #12)."""
    return Rational.of([omega2**3, b1 * omega2**2, b2 * omega2], [0.0, 1.0])


@dataclass(frozen=True, eq=False)
class TwoDegreeOfFreedom(Controller):
    """Sugie 2-DOF (thm 5.2-5): τ = M̂ν + N̂, ν = s²K1 q_d + K2(s)(K1 q_d − q) ((5.86), (5.90),
    (5.91) with the s² restored).

    K1 = ω1²/(s² + 2ζω1 s + ω1²) is realised as w = K1 q_d, ẅ = ω1²(q_d − w) − 2ζω1 ẇ (so
    s²K1 q_d = ẅ exactly); K2 (relative degree ≥ −1) acts on ε = w − q, ε̇ = ẇ − q̇. State
    per joint: [w, ẇ, x_K2], zero at t0 (zero filter initial conditions) unless
    ``prefilter_at_reference`` starts w at q_d(0), ẇ at q̇_d(0).
    """

    nominal: NominalModel
    omega1: float
    zeta: float
    k2: Rational
    realisation: Realisation
    prefilter_at_reference: bool = False

    @classmethod
    def create(
        cls, nominal, omega1: float, zeta: float, k2: Rational, n=None, prefilter_at_reference=False
    ) -> TwoDegreeOfFreedom:
        for name, v in (("omega1", omega1), ("zeta", zeta)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be > 0, got {v!r}")
        nom = as_nominal(nominal, n)
        k2 = as_rational(k2)
        return cls(nom, float(omega1), float(zeta), k2, Realisation.of(k2), prefilter_at_reference)

    @property
    def n(self) -> int:
        return self.nominal.n

    @property
    def _width(self) -> int:
        return 2 + self.realisation.order

    def state_size(self) -> int:
        return self.n * self._width

    def state_names(self) -> list[str]:
        names = []
        for j in range(self.n):
            names += [f"w{j + 1}", f"wd{j + 1}"]
            names += [f"x{j + 1}_{i + 1}" for i in range(self.realisation.order)]
        return names

    def initial_state(self, t0, measurement, reference) -> np.ndarray:
        z = np.zeros((self.n, self._width))
        if self.prefilter_at_reference:
            z[:, 0], z[:, 1] = reference.q, reference.qd
        return z.ravel()

    def _parts(self, reference, state):
        z = state.reshape(self.n, self._width)
        w, wd, x = z[:, 0], z[:, 1], z[:, 2:]
        wdd = self.omega1**2 * (reference.q - w) - 2.0 * self.zeta * self.omega1 * wd
        return w, wd, wdd, x

    def compiled_law(self) -> Law | None:
        """:func:`two_degree_of_freedom_law` (None for a nominal model written in Python)."""
        nominal = packed_nominal(self.nominal)
        if nominal is None:
            return None
        n, p = self.n, self.state_size()
        params = pack(self.omega1, self.zeta, self.realisation.packed(), nominal)
        return Law(
            two_degree_of_freedom_law, params, p, "rate", 2 * n + p, name="TwoDegreeOfFreedom"
        )

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a nominal model written in Python, the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        w, wd, wdd, x = self._parts(reference, state)
        r = self.realisation
        eps, epsd = w - measurement.q, wd - measurement.qd
        nu = wdd + r.derivative * epsd + r.d * eps + x @ r.c
        return nominal_torque(self.nominal, measurement.q, measurement.qd, nu)

    @python_fallback
    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's rates; for a nominal model written in Python, the same here."""
        if self.built_law() is not None:
            return super().state_rate(t, measurement, reference, state)
        w, wd, wdd, x = self._parts(reference, state)
        r = self.realisation
        eps = w - measurement.q
        xd = x @ r.a.T + np.outer(eps, r.b)
        return np.column_stack([wd, wdd, xd]).ravel()
