"""The two-link planar elbow (RR) arm, point masses at the link ends (book ex. 3.2-2, ex. 3.3-1).

The book's workhorse: every two-link example of chapters 3–7 uses it. Its closed form (3.46)–(3.49),
repeated as (3.159)–(3.161)::

    M = [[(m1+m2)a1² + m2a2² + 2m2a1a2c2,  m2a2² + m2a1a2c2],
         [m2a2² + m2a1a2c2,                 m2a2²          ]]
    V = [−m2a1a2 s2 (2θ̇1θ̇2 + θ̇2²),  m2a1a2 s2 θ̇1²]
    G = [(m1+m2) g a1 c1 + m2 g a2 c12,  m2 g a2 c12]

is reproduced exactly by a standard-DH chain (app. A ex. A.2-2: (θ1, 0, a1, 0), (θ2, 0, a2, 0))
with point masses at the link-frame origins (the outer link ends) and gravity g = [0, −g, 0] in
the base frame: the arm moves in the x–y plane, θ1 is measured from the horizontal x axis and
P1 = m1 g a1 sin θ1 (3.31), so ``fkine`` returns the book's (x, y) (3.32)–(3.33) directly.
Friction (3.150)–(3.151) is F_i = v_i θ̇_i + k_i sgn θ̇_i.

Printed formulas that are wrong (``notes-ch2-3.md`` T3.9, T3.10):

* (3.168) V_m2 = V_m1ᵀ is not a factorisation (V_m2 q̇ ≠ V); the Christoffel form is V_m1 (3.167),
  which is what the engine's ``coriolis`` returns. (3.169) S is Ṁ − 2V_m2; with V_m1 the sign is
  opposite: S = [[0, h(2θ̇1+θ̇2)], [−h(2θ̇1+θ̇2), 0]], h = m2a1a2 s2.
* (3.176) lists φ as [.., v1, v2, k1, k2] but the hand regressor W (3.177) pairs its columns as
  [θ̇1, sgn θ̇1, θ̇2, sgn θ̇2]; the consistent order (used by :func:`book_regressor` and
  :func:`book_parameters`) is φ = [(m1+m2)a1², m2a2², m2a1a2, (m1+m2)a1, m2a2, v1, k1, v2, k2].

:data:`PARAMETER_SETS` holds the numbers the later chapters use, each citing its example.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..link import Link, ModelError
from ..robot import Robot

#: The keyword parameters of :func:`two_link_planar`, in book symbols.
PARAMETER_NAMES = (
    "m1",
    "m2",
    "a1",
    "a2",
    "g",
    "v1",
    "v2",
    "k1",
    "k2",
    "taulim",
    "qlim",
    "motor_inertia",
    "gear_ratio",
)

_DEFAULTS: Mapping[str, object] = MappingProxyType(
    dict(
        m1=1.0,
        m2=1.0,
        a1=1.0,
        a2=1.0,
        g=9.8,
        v1=0.0,
        v2=0.0,
        k1=0.0,
        k2=0.0,
        taulim=math.inf,
        qlim=(-math.inf, math.inf),
        motor_inertia=0.0,
        gear_ratio=1.0,
    )
)


@dataclass(frozen=True)
class ParameterSet:
    """Numbers of one book example for :func:`two_link_planar`.

    ``values`` overrides the defaults (m1 = m2 = 1 kg, a1 = a2 = 1 m, g = 9.8 m/s², no friction,
    no limits); ``source`` says where the numbers are printed and which examples reuse them.
    """

    values: Mapping[str, object]
    source: str


def _set(source: str, **values) -> ParameterSet:
    unknown = set(values) - set(PARAMETER_NAMES)
    assert not unknown, unknown
    return ParameterSet(MappingProxyType(values), source)


#: Named parameter sets of the two-link arm in the book (``notes-ch4.md``, ``notes-ch5-6.md``,
#: ``notes-ch7-8.md``). Keys are the first example that prints the numbers.
PARAMETER_SETS: Mapping[str, ParameterSet] = MappingProxyType(
    {
        "ex3.3-1": _set(
            "ex. 3.3-1 (bounds and structure, (3.159)–(3.185)) is symbolic; the numeric "
            "sanity values of notes-ch2-3.md (m = a = 1, g = 9.8) and its joint limits "
            "|θ1|, |θ2| ≤ π/2",
            qlim=(-math.pi / 2, math.pi / 2),
        ),
        "ex4.2-1": _set(
            "ex. 4.2-1 (Cartesian circle to joint space, (4.2)–(4.8)): a1 = a2 = 2; masses not "
            "given (1 kg kept), the example is kinematic only",
            a1=2.0,
            a2=2.0,
        ),
        "ex4.4-1": _set(
            "ex. 4.4-1 (PD computed torque): m1 = m2 = 1 kg, a1 = a2 = 1 m, g = 9.8; reused by "
            "ex. 4.4-3, 4.4-4(a, b), 4.5-1 and problems 4.4-2, 4.4-5..7",
        ),
        "ex4.4-4c": _set(
            "ex. 4.4-4(c) (4.106): the ex. 4.4-1 arm with torque saturation |τ_i| ≤ 35 N·m",
            taulim=35.0,
        ),
        "prob4.4-4": _set(
            "problem 4.4-4: the ex. 4.4-1 arm after t = 5 s, m2 changed from 1 to 2 kg (a 1 kg "
            "payload at the tip; the controller keeps m2 = 1)",
            m2=2.0,
        ),
        "prob4.4-8": _set(
            "problem 4.4-8: the ex. 4.4-1 arm with actuators J_m = 0.1 kg·m², gear r = 0.1 "
            "(q = r q_M, so gear_ratio = 1/r = 10); b_m = 0.2 N·m·s/rad and R = 5 Ω belong to the "
            "actuator model (model.actuators), not to the rigid arm",
            motor_inertia=0.1,
            gear_ratio=10.0,
        ),
        "ex5.2-1": _set(
            "ch. 5 common data (text lines 4050–4062): m1 = m2 = 1 kg, a1 = a2 = 1 m, g = 9.8; all "
            "examples 5.2-1 … 5.3-6",
        ),
        "ex6.2-1": _set(
            "ex. 6.2-1 true arm: m1 = 0.8 kg, m2 = 2.3 kg, l1 = l2 = 1 m, friction neglected "
            "(g = 9.8 as in ch. 5); reused by ex. 6.2-2, 6.3-1, 6.7-1, 6.7-2, 7.2-1, 7.2-2",
            m1=0.8,
            m2=2.3,
        ),
        "ex6.2-1-estimate": _set(
            "ex. 6.2-1 fixed controller model m̂1 = 0.85 kg, m̂2 = 2.2 kg (also the initial "
            "estimates of ex. 6.2-2)",
            m1=0.85,
            m2=2.2,
        ),
        "ex7.3-1": _set(
            "ex. 7.3-1 (7.93): the ex. 6.2-1 arm with viscous friction F_d q̇ = [3q̇1, 3q̇2] "
            "(the disturbance T_d (7.94) is not part of the arm)",
            m1=0.8,
            m2=2.3,
            v1=3.0,
            v2=3.0,
        ),
    }
)


def two_link_parameters(parameter_set: str | None = None, **overrides) -> dict:
    """The resolved book parameters: defaults, then ``PARAMETER_SETS[parameter_set]``, then
    every keyword that is not None."""
    values = dict(_DEFAULTS)
    if parameter_set is not None:
        if parameter_set not in PARAMETER_SETS:
            raise ModelError(
                f"two_link_planar: parameter_set must be one of {sorted(PARAMETER_SETS)}, "
                f"got {parameter_set!r}"
            )
        values.update(PARAMETER_SETS[parameter_set].values)
    for name, value in overrides.items():
        if name not in PARAMETER_NAMES:
            raise ModelError(
                f"two_link_planar: unknown parameter {name!r}; known: {PARAMETER_NAMES}"
            )
        if value is not None:
            values[name] = value
    for name in ("m1", "m2", "a1", "a2"):
        _require_positive(name, values[name])
    for name in ("g", "v1", "v2", "k1", "k2"):
        _require_nonnegative(name, values[name])
    return values


def _require_positive(name: str, value) -> None:
    try:
        ok = float(value) > 0.0 and math.isfinite(float(value))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ModelError(f"two_link_planar: {name} must be a finite number > 0, got {value!r}")


def _require_nonnegative(name: str, value) -> None:
    try:
        ok = float(value) >= 0.0 and math.isfinite(float(value))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ModelError(f"two_link_planar: {name} must be a finite number >= 0, got {value!r}")


def two_link_planar(
    parameter_set: str | None = None,
    *,
    m1: float | None = None,
    m2: float | None = None,
    a1: float | None = None,
    a2: float | None = None,
    g: float | None = None,
    v1: float | None = None,
    v2: float | None = None,
    k1: float | None = None,
    k2: float | None = None,
    taulim: float | None = None,
    qlim: tuple[float, float] | None = None,
    motor_inertia: float | None = None,
    gear_ratio: float | None = None,
) -> Robot:
    """The two-link planar elbow arm of ex. 3.2-2 (closed form (3.47)–(3.49)).

    Parameters
    ----------
    parameter_set : str, optional
        A key of :data:`PARAMETER_SETS` (e.g. ``"ex6.2-1"``); its numbers replace the defaults.
    m1, m2 : float
        Point masses at the ends of links 1 and 2, kg (default 1).
    a1, a2 : float
        Link lengths, m (default 1).
    g : float
        Gravity, m/s² (default 9.8, the book's value); it acts along −y of the base frame.
    v1, v2, k1, k2 : float
        Viscous and Coulomb friction of joints 1, 2 (3.151) (default 0).
    taulim : float
        Torque limit |τ_i| on both joints, N·m (default none).
    qlim : (float, float)
        Position limits of both joints, rad (default none).
    motor_inertia, gear_ratio : float
        Drive data for the actuator models of §3.6 (they do not change M).

    Any keyword given explicitly overrides the parameter set.
    """
    p = two_link_parameters(
        parameter_set,
        m1=m1,
        m2=m2,
        a1=a1,
        a2=a2,
        g=g,
        v1=v1,
        v2=v2,
        k1=k1,
        k2=k2,
        taulim=taulim,
        qlim=qlim,
        motor_inertia=motor_inertia,
        gear_ratio=gear_ratio,
    )
    common = dict(
        joint="R",
        alpha=0.0,
        d=0.0,
        taulim=p["taulim"],
        qlim=tuple(p["qlim"]),
        motor_inertia=p["motor_inertia"],
        gear_ratio=p["gear_ratio"],
    )
    links = (
        Link(a=p["a1"], mass=p["m1"], viscous=p["v1"], coulomb=p["k1"], name="link1", **common),
        Link(a=p["a2"], mass=p["m2"], viscous=p["v2"], coulomb=p["k2"], name="link2", **common),
    )
    where = f"parameter set {parameter_set!r}" if parameter_set else "defaults"
    return Robot(
        links=links,
        convention="standard",
        gravity=np.array([0.0, -float(p["g"]), 0.0]),
        name="two_link_planar",
        source=f"Lewis–Dawson–Abdallah ex. 3.2-2, (3.47)–(3.49); {where}",
    )


def book_parameters(parameter_set: str | None = None, **overrides) -> np.ndarray:
    """φ of ex. 3.3-1 in the corrected order (notes T3.10)::

        φ = [(m1+m2)a1², m2a2², m2a1a2, (m1+m2)a1, m2a2, v1, k1, v2, k2]

    The printed (3.176) order [.., v1, v2, k1, k2] does not match the columns of W (3.177).
    Arguments as :func:`two_link_planar`.
    """
    p = two_link_parameters(parameter_set, **overrides)
    m1, m2, a1, a2 = (float(p[k]) for k in ("m1", "m2", "a1", "a2"))
    return np.array(
        [
            (m1 + m2) * a1**2,
            m2 * a2**2,
            m2 * a1 * a2,
            (m1 + m2) * a1,
            m2 * a2,
            float(p["v1"]),
            float(p["k1"]),
            float(p["v2"]),
            float(p["k2"]),
        ]
    )


def book_regressor(q, qd, qdd, g: float = 9.8) -> np.ndarray:
    """The hand regressor W(q, q̇, q̈) of ex. 3.3-1, (3.177)–(3.185), 2 × 9.

    τ = W φ (3.174) = M q̈ + V + F_v q̇ + F_d sgn(q̇) + G with φ from :func:`book_parameters`::

        W = [[w11, w12, w13, w14, w15, θ̇1, sgn θ̇1, 0,  0      ],
             [0,   w22, w23, 0,   w25, 0,  0,       θ̇2, sgn θ̇2]]

    w11 = θ̈1, w12 = w22 = θ̈1 + θ̈2, w13 = (2θ̈1 + θ̈2)c2 − (2θ̇1θ̇2 + θ̇2²)s2, w14 = g c1,
    w15 = w25 = g c12, w23 = θ̈1 c2 + θ̇1² s2.
    """
    q, qd, qdd = (_pair(x, name) for x, name in ((q, "q"), (qd, "qd"), (qdd, "qdd")))
    c1, c2, s2, c12 = math.cos(q[0]), math.cos(q[1]), math.sin(q[1]), math.cos(q[0] + q[1])
    W = np.zeros((2, 9))
    W[0, 0] = qdd[0]
    W[0, 1] = W[1, 1] = qdd[0] + qdd[1]
    W[0, 2] = (2 * qdd[0] + qdd[1]) * c2 - (2 * qd[0] * qd[1] + qd[1] ** 2) * s2
    W[0, 3] = g * c1
    W[0, 4] = W[1, 4] = g * c12
    W[1, 2] = qdd[0] * c2 + qd[0] ** 2 * s2
    W[0, 5], W[0, 6] = qd[0], np.sign(qd[0])
    W[1, 7], W[1, 8] = qd[1], np.sign(qd[1])
    return W


def _pair(x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.shape != (2,):
        raise ValueError(f"book_regressor: {name} must have shape (2,), got {a.shape}")
    return a


__all__ = [
    "PARAMETER_NAMES",
    "PARAMETER_SETS",
    "ParameterSet",
    "book_parameters",
    "book_regressor",
    "two_link_parameters",
    "two_link_planar",
]
