"""The translation's misprinted compensators of Exs 5.2-3 and 5.2-5, kept to show they fail.

Not controllers to use: the examples and the tests build them to demonstrate the failures the
notes derive (notes-ch5-6 §2 Ex 5.2-3 and Ex 5.2-5, §5 #11–#12); the corrected designs are
:func:`~armcontrol.control.robust.dynamic_compensator.bezout_family` and
:func:`~armcontrol.control.robust.dynamic_compensator.sugie_pid`.

* Ex 5.2-3 (:func:`printed_example_5_2_3`): (5.72) X = (2s+1)/(s+1)², Y = (s+1)²/(s+1)²
  violates the Bezout identity (5.71); Q = k/(s(s+1)) (5.75) is not stable; the controllers
  (5.74), (5.76) and the realisation (5.78)–(5.79) all give unstable closed loops with 1/s²
  (the last: s³ + s² + (1+2k)s + k² + 4k + 1).
* Ex 5.2-5 (:func:`sugie_printed_k2`): (5.89) K2 = (a1 s + ω2)/(s(s+b2) + b1) destabilises 1/s²
  (s⁴ + 10s³ + 10s² + 2s + 12 for the example's numbers).
"""

from __future__ import annotations

from dataclasses import dataclass

from numpy.polynomial import Polynomial

from ..control.robust.dynamic_compensator import Rational

_S = Polynomial([0.0, 1.0])


@dataclass(frozen=True)
class PrintedExample523:
    """The printed, wrong Ex 5.2-3 data (5.69)–(5.79), kept to show that it fails."""

    n: Rational
    d: Rational
    x: Rational
    y: Rational
    central: Rational  # (5.74)
    q: Rational  # (5.75)
    parametrised: Rational  # (5.76)
    realised: Rational  # (5.78)–(5.79)


def printed_example_5_2_3(k: float) -> PrintedExample523:
    """(5.72) X = (2s+1)/(s+1)², Y = (s+1)²/(s+1)²; (5.74) C = (2s+1)/(s+1)²;
    (5.75) Q = k/(s(s+1)); (5.76) C = [(2s+1)(s+1)+k]/(s(s+1)); (5.78)–(5.79) ẋ = −x + ke,
    u = (2+k)x + (1+2k)e, i.e. C = (1+2k) + k(2+k)/(s+1)."""
    sp1 = Polynomial([1.0, 1.0])
    return PrintedExample523(
        n=Rational.of(1.0, sp1**2),
        d=Rational.of([0.0, 0.0, 1.0], sp1**2),
        x=Rational.of([1.0, 2.0], sp1**2),
        y=Rational.of(sp1**2, sp1**2),
        central=Rational.of([1.0, 2.0], sp1**2),
        q=Rational.of(k, _S * sp1),
        parametrised=Rational.of(Polynomial([1.0, 2.0]) * sp1 + k, _S * sp1),
        realised=Rational.of(1.0 + 2.0 * k) + Rational.of(k * (2.0 + k), sp1),
    )


def sugie_printed_k2(a1: float, omega2: float, b1: float, b2: float) -> Rational:
    """The printed (5.89) K2 = (a1 s + ω2)/(s(s + b2) + b1) (destabilises 1/s²)."""
    return Rational.of([omega2, a1], [b1, b2, 1.0])
