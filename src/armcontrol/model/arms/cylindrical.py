"""The three-link cylindrical (RPP) arm (book ex./problem 3.2-3, kinematics ex. A.2-1, ex. 3.5-1).

q = [θ, h, r] (3.51), τ = [n, f_h, f_r] (3.53); J is the base link's inertia. Printed (3.52)::

    M = diag(J + m1 r² + m2 r², m1 + m2, m2),
    V = [2(m1+m2) r ṙ θ̇, 0, −(m1+m2) r θ̇²],   G = [0, (m1+m2) g, 0]

(reproduced by Lagrange from K = ½Jθ̇² + ½m1(r²θ̇² + ḣ²) + ½m2(ṙ² + r²θ̇² + ḣ²), P = (m1+m2) g h,
``notes-ch2-3.md`` §2.B: the convention of ex. 3.2-1, m1 at radius r with no ṙ² term).

Description: standard DH (θ, 0, 0, 0), (−90°, h, 0, −90°), (0, r, 0, 0) [inferred,
``notes-ch9-10-app.md`` §4.4]: joint 1 turns about the vertical z0, joint 2 lifts along z0,
joint 3 slides along the radial direction (cos θ, sin θ, 0); the tool is at (r cos θ, r sin θ,
h), so ``jacobian`` rows 0–2 are (3.253). Gravity [0, 0, −g]. Link 1 has inertia J about z0
(a disc, diag(J/2, J/2, J), mass 0); link 2 is massless; link 3 carries the point mass m1 + m2
at the slider's end.

As for the polar arm, this gives the printed V and G exactly and M except M33 = m1 + m2 (printed
m2): V1, V3 and the r² coefficient of M11 need the mass m1 + m2 on the radial slider, and every
mass on the slider adds to M33 (an armature −m1 would be needed, which :class:`Link` refuses).
The correction is M33 = m1 + m2 (K gets ½ m1 ṙ²); V and G do not change.

Ex. 3.5-1's Cartesian inertia M' = J⁻ᵀ M J⁻¹ (3.240) is misprinted as
diag((J + m1r² + m2r²)/r², m1 + m2, m2) (3.256, ``notes-ch2-3.md`` T3.16). The correct form,
with J' = J/r² + m1 + m2 and M = diag(·, ·, μ) (μ = m2 in print, m1 + m2 here)::

    M' = [[J' sin²θ + μ cos²θ, (μ − J') sin θ cos θ, 0],
          [(μ − J') sin θ cos θ, J' cos²θ + μ sin²θ, 0],
          [0, 0, m1 + m2]]
"""

from __future__ import annotations

import math

import numpy as np

from ..link import Link
from ..robot import Robot
from ._parameters import check_parameter


def _check(name: str, value: float, *, positive: bool) -> float:
    return check_parameter("cylindrical", name, value, positive=positive)


def cylindrical(*, m1: float = 1.0, m2: float = 1.0, J: float = 1.0, g: float = 9.8) -> Robot:
    """The cylindrical RPP arm of ex. 3.2-3 (no numbers in the book; unit values by default).

    Parameters
    ----------
    m1, m2 : float
        The book's masses, kg (see the module docstring for where they sit).
    J : float
        Inertia of the base link about the vertical axis, kg·m².
    g : float
        Gravity, m/s², along −z (book value 9.8).

    Joint 3 is limited to r ≥ 0 (the Jacobian (3.253) is singular at r = 0).
    """
    m1, m2 = _check("m1", m1, positive=True), _check("m2", m2, positive=True)
    J, g = _check("J", J, positive=False), _check("g", g, positive=False)
    links = (
        Link(joint="R", inertia=np.diag([J / 2, J / 2, J]), name="base"),
        Link(joint="P", theta=-math.pi / 2, alpha=-math.pi / 2, name="vertical carriage"),
        Link(joint="P", mass=m1 + m2, qlim=(0.0, math.inf), name="radial slider"),
    )
    return Robot(
        links=links,
        convention="standard",
        gravity=np.array([0.0, 0.0, -g]),
        name="cylindrical",
        source="Lewis–Dawson–Abdallah ex. 3.2-3, (3.52), with M33 = m1 + m2 (see docstring)",
    )


__all__ = ["cylindrical"]
