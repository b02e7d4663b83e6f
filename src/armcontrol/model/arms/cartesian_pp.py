"""The two-link Cartesian (PP) arm of chapter 9 (ex. 9.2-1 – 9.2-3, §9.3.1 fig. 9.3.1).

q1 is vertical (gravity acts along it), q2 horizontal. Printed model ((9.22), (9.52)–(9.54))::

    M = diag(m1, m2),   G = [m1 g, 0],   V = 0,   F = F_v q̇  (ex. 9.2-1: F = [q̇1, q̇2])

The book writes F(q), meaning F(q̇) (``notes-ch9-10-app.md`` §8 item 2). Ex. 9.2-3 and §9.3.1
ignore friction, so friction is off by default (``v1 = v2 = 1`` gives ex. 9.2-1's).

Description: standard DH (90°, q1, 0, 90°), (0, q2, 0, 0) with base = Rx(−90°), so joint 1
travels along world +y (up) and joint 2 along world +x; the tool is at (q2, q1, 0) and gravity is
[0, −g, 0] (the same vertical x–y plane as the other planar arms).

Joint 1 carries joint 2, so in a rigid chain M11 and G1 see every mass above it. The printed
model is reproduced exactly by reading m1 as the *total* mass moved by joint 1 and m2 as the
mass moved by joint 2: link 2 (the horizontal slide) has mass μ = min(m1, m2), link 1 (the
vertical carriage) m1 − μ, and joint 2 an armature m2 − μ (a drive inertia seen by joint 2
only). Then M = diag(m1, m2), G = [m1 g, 0] and V = 0 exactly for every m1, m2 > 0; for
m1 ≥ m2 (the book's m1 = m2 = 1) the armature is zero.
"""

from __future__ import annotations

import math

import numpy as np

from ..link import Link
from ..robot import Robot
from ..spatial import homogeneous, rotx
from ._parameters import check_parameter


def _check(name: str, value: float, *, positive: bool) -> float:
    return check_parameter("cartesian_pp", name, value, positive=positive)


def cartesian_pp(
    *, m1: float = 1.0, m2: float = 1.0, g: float = 9.8, v1: float = 0.0, v2: float = 0.0
) -> Robot:
    """The Cartesian PP arm of ch. 9 (defaults: ex. 9.2-3's unit masses, g = 9.8, no friction).

    Parameters
    ----------
    m1 : float
        Mass moved by the vertical joint 1 (M11 and G1 = m1 g), kg.
    m2 : float
        Mass moved by the horizontal joint 2 (M22), kg.
    g : float
        Gravity, m/s², along −y.
    v1, v2 : float
        Viscous friction coefficients (ex. 9.2-1: 1 and 1).
    """
    m1, m2 = _check("m1", m1, positive=True), _check("m2", m2, positive=True)
    g = _check("g", g, positive=False)
    v1, v2 = _check("v1", v1, positive=False), _check("v2", v2, positive=False)
    slide = min(m1, m2)
    links = (
        Link(
            joint="P",
            theta=math.pi / 2,
            alpha=math.pi / 2,
            mass=m1 - slide,
            viscous=v1,
            name="vertical carriage",
        ),
        Link(joint="P", mass=slide, armature=m2 - slide, viscous=v2, name="horizontal slide"),
    )
    return Robot(
        links=links,
        convention="standard",
        gravity=np.array([0.0, -g, 0.0]),
        base=homogeneous(rotx(-math.pi / 2), np.zeros(3)),
        name="cartesian_pp",
        source="Lewis–Dawson–Abdallah ch. 9, ex. 9.2-1 (9.22) and (9.52)–(9.54)",
    )


__all__ = ["cartesian_pp"]
