"""The two-link polar (RP) arm in a vertical plane (book ex. 3.2-1, kinematics ex. A.2-3).

q = [θ, r] (3.16), τ = [n, f] (3.17). The book's energies (3.18)–(3.19) put both masses at
radius r::

    K = ½ m1 r² θ̇² + ½ m2 (ṙ² + r² θ̇²),   P = (m1 + m2) g r sin θ

and give (3.26)::

    M = diag((m1+m2) r², m2),   V = [2(m1+m2) r ṙ θ̇, −(m1+m2) r θ̇²],
    G = [(m1+m2) g r cos θ, (m1+m2) g sin θ]

Description: standard DH (θ + 90°, 0, 0, 90°), (0, r, 0, 0) [inferred, ``notes-ch9-10-app.md``
§4.4], so joint 2 slides along the radial direction (cos θ, sin θ, 0) and the tool is at
(r cos θ, r sin θ, 0); gravity [0, −g, 0] (the plane is x–y with y up). Link 1 is massless and
link 2 carries the point mass m1 + m2 at the slider's end.

This gives the printed V and G exactly and M except M22: the engine has M22 = m1 + m2, the
book m2. The printed model is Lagrange-consistent with its K, but that K gives m1 the
centrifugal force (the −(m1+m2) r θ̇² of (3.25)) and the weight (m1+m2) g sin θ along r of a mass
riding the slider while omitting that mass's radial kinetic energy ½ m1 ṙ². No rigid chain
with non-negative parameters has it: the r² coefficient of M11, V and G all need mass m1 + m2
on the slider, and then M22 ≥ m1 + m2 (it would take an armature −m1 on joint 2, which
:class:`Link` refuses). The correction is M22 = m1 + m2 (add ½ m1 ṙ² to (3.18)); V and G are
unchanged by it because M22 is constant.

Also wrong in print (``notes-ch2-3.md`` T3.1): (3.23) row 1, ∂L/∂θ, carries a spurious
+(m1+m2) r θ̇²; the correct value is −(m1+m2) g r cos θ. (3.24)–(3.25) are right.
"""

from __future__ import annotations

import math

import numpy as np

from ..link import Link
from ..robot import Robot
from ._parameters import check_parameter


def _check(name: str, value: float, *, positive: bool) -> float:
    return check_parameter("polar_rp", name, value, positive=positive)


def polar_rp(*, m1: float = 1.0, m2: float = 1.0, g: float = 9.8) -> Robot:
    """The polar RP arm of ex. 3.2-1 (the book gives no numbers; unit masses by default).

    Parameters
    ----------
    m1, m2 : float
        The book's two masses, kg, both at radius r (see the module docstring).
    g : float
        Gravity, m/s², acting along −y of the base frame (book value 9.8).

    Joint 2 is limited to r ≥ 0 (M11 = (m1+m2) r² vanishes at r = 0).
    """
    m1, m2 = _check("m1", m1, positive=True), _check("m2", m2, positive=True)
    g = _check("g", g, positive=False)
    links = (
        Link(joint="R", theta=math.pi / 2, alpha=math.pi / 2, name="rotation"),
        Link(joint="P", mass=m1 + m2, qlim=(0.0, math.inf), name="radial slider"),
    )
    return Robot(
        links=links,
        convention="standard",
        gravity=np.array([0.0, -g, 0.0]),
        name="polar_rp",
        source="Lewis–Dawson–Abdallah ex. 3.2-1, (3.26), with M22 = m1 + m2 (see docstring)",
    )


__all__ = ["polar_rp"]
