"""The single-link arm of ex. 6.5-1, 6.5-2 and 6.6-1 – 6.6-3: τ = m q̈ + b q̇ (6.114).

One revolute joint moving in the horizontal plane (no gravity torque), a point mass ``m`` at
radius ``radius`` from the joint axis and viscous joint friction ``b``, so that

    τ = m r² q̈ + b q̇,

which is the book's model (6.114) for the default radius r = 1 m. It is built as a standard-DH
chain of one link (θ, d = 0, a = r, α = 0) with the mass at the link frame's origin (the outer
end), as the two-link arm of ex. 3.2-2, and zero gravity.
"""

from __future__ import annotations

import numpy as np

from ..link import Link, ModelError
from ..robot import Robot


def single_link(mass: float = 1.0, viscous: float = 1.0, radius: float = 1.0) -> Robot:
    """The arm τ = m r² q̈ + b q̇; defaults m = 1 kg, b = 1 N·m·s, r = 1 m (ex. 6.5-2 (6.125))."""
    if not (np.isfinite(radius) and radius > 0):
        raise ModelError(f"single link: radius must be > 0 m, got {radius!r}")
    link = Link(joint="R", a=float(radius), mass=mass, viscous=viscous, name="link")
    return Robot(
        links=(link,),
        gravity=np.zeros(3),
        name="single_link",
        source="book ex. 6.5-1 (6.114): tau = m qdd + b qd, horizontal plane",
    )


__all__ = ["single_link"]
