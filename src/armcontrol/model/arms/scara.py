"""The SCARA arm (AdeptOne / AdeptTwo type, RRPR) of book app. C, (C.3)–(C.16).

Printed (g = 9.8; M(q)q̈ + N(q, q̇) = τ (C.1.1), gravity inside N)::

    m11 = m1L1² + Izz1 + m2(L1² + L2² + 2L1L2C2) + Izz2 + m3(L1² + L2² + 2L1L2C2)
    m12 = m2(L2² + L1L2C2) + Izz2 + m3(L2² + L1L2C2),   m22 = m2L2² + Izz2 + m3L2²
    m33 = m3,   m44 = Izz4,   m13 = m14 = m23 = m24 = m34 = 0
    n1 = −(m2 + m3)L1L2S2(2q̇1q̇2 + q̇2²),   n2 = (m2 + m3)L1L2S2q̇1²,   n3 = −m3g,   n4 = 0

This model is internally consistent (n1, n2 are the Christoffel terms of M,
``notes-ch9-10-app.md`` §6.1), and a standard-DH chain reproduces it exactly:

====  =====  ====  ====  =====  ==============================================================
link  θ      d     a     α      inertia
====  =====  ====  ====  =====  ==============================================================
1     q1     d1    L1    0      point mass m1 at the link end, Izz1 about its centre (disc)
2     q2     0     L2    180°   point mass m2 at the link end, Izz2 about its centre (disc)
3     0      q3    0     0      point mass m3 on the quill (no rotational inertia)
4     q4     0     0     0      massless; Izz4 as a joint armature
====  =====  ====  ====  =====  ==============================================================

α2 = 180° turns z2 downward, so the quill q3 is positive downward: P = −m3 g q3 and
n3 = −m3 g (gravity [0, 0, −g]). The discs diag(I/2, I/2, I) are a choice; only Izz enters,
because links 1 and 2 turn about vertical axes only.

The book's simplifications (not misprints) and how the description matches them: link 4's
inertia does not couple with joints 1, 2 (a rigid wrist turning about a vertical axis would add
Izz4 to m11, m12, m22 and give m14 = m24 = ±Izz4), so Izz4 is a joint-level armature on joint 4
(it adds to m44 only); the quill has no Izz3 (its spin about the vertical is carried by
joint 4), so link 3 is a point mass.

The book gives no numbers. Defaults (documented choices, not from the book): AdeptOne link
lengths L1 = 0.425 m, L2 = 0.375 m; m1 = 10, m2 = 8, m3 = 2 kg; Izz1 = 0.2, Izz2 = 0.1,
Izz4 = 0.01 kg·m²; base height d1 = 0.
"""

from __future__ import annotations

import math

import numpy as np

from ..link import Link, ModelError
from ..robot import Robot
from ._parameters import check_parameter


def _check(name: str, value: float, *, positive: bool) -> float:
    return check_parameter("scara", name, value, positive=positive)


def scara(
    *,
    m1: float = 10.0,
    m2: float = 8.0,
    m3: float = 2.0,
    L1: float = 0.425,
    L2: float = 0.375,
    Izz1: float = 0.2,
    Izz2: float = 0.1,
    Izz4: float = 0.01,
    d1: float = 0.0,
    g: float = 9.8,
) -> Robot:
    """The SCARA of app. C (C.3)–(C.16), exactly (see the module docstring).

    Parameters
    ----------
    m1, m2, m3 : float
        Point masses at the ends of links 1 and 2 and on the quill, kg.
    L1, L2 : float
        Link lengths, m.
    Izz1, Izz2, Izz4 : float
        Inertias about the vertical of links 1, 2 (about their centres) and of the wrist, kg·m².
    d1 : float
        Height of joint 2's plane above the base, m (kinematic only).
    g : float
        Gravity, m/s², along −z (book value 9.8).
    """
    m1, m2, m3 = (_check(k, v, positive=True) for k, v in (("m1", m1), ("m2", m2), ("m3", m3)))
    L1, L2 = _check("L1", L1, positive=True), _check("L2", L2, positive=True)
    Izz1, Izz2, Izz4 = (
        _check(k, v, positive=False) for k, v in (("Izz1", Izz1), ("Izz2", Izz2), ("Izz4", Izz4))
    )
    g = _check("g", g, positive=False)
    try:
        d1 = float(d1)
    except (TypeError, ValueError):
        d1 = math.nan
    if not math.isfinite(d1):
        raise ModelError(f"scara: d1 must be a finite number, got {d1!r}")

    def disc(izz: float) -> np.ndarray:
        return np.diag([izz / 2, izz / 2, izz])

    links = (
        Link(joint="R", a=L1, d=d1, mass=m1, inertia=disc(Izz1), name="link1"),
        Link(joint="R", a=L2, alpha=math.pi, mass=m2, inertia=disc(Izz2), name="link2"),
        Link(joint="P", mass=m3, name="quill"),
        Link(joint="R", armature=Izz4, name="wrist"),
    )
    return Robot(
        links=links,
        convention="standard",
        gravity=np.array([0.0, 0.0, -g]),
        name="scara",
        source="Lewis–Dawson–Abdallah app. C, (C.3)–(C.16) (AdeptOne-type SCARA)",
    )


__all__ = ["scara"]
