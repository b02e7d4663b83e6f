"""The named arms of the book and the paper.

``ARMS`` maps a name to ``"module:function"``; :func:`get` builds one. Modules load on first use.
``DESCRIPTIONS`` says what each arm is and its source (book example / appendix, paper, data
set); each constructor's docstring gives the details.
"""

from __future__ import annotations

from importlib import import_module

from ..link import ModelError
from ..robot import Robot

ARMS: dict[str, str] = {
    "puma560": "puma560:puma560",
    "two_link": "two_link:two_link_planar",
    "single_link": "single_link:single_link",
    "polar": "polar:polar_rp",
    "cylindrical": "cylindrical:cylindrical",
    "cartesian_pp": "cartesian_pp:cartesian_pp",
    "scara": "scara:scara",
    "stanford": "stanford:stanford",
    "triple_step": "triple_step:triple_step_arm",
}

#: name → (what the arm is, where its model and numbers come from), as ``armcontrol model
#: --list`` prints them.
DESCRIPTIONS: dict[str, tuple[str, str]] = {
    "puma560": (
        "PUMA 560, all six joints (RRRRRR)",
        "book app. C; data set of Armstrong, Khatib & Burdick 1986 as tabulated by Corke",
    ),
    "two_link": (
        "planar elbow arm (RR), point masses at the link ends",
        "book ex. 3.2-2, (3.46)–(3.49); the parameter sets of later examples",
    ),
    "single_link": ("one link in the horizontal plane, τ = m q̈ + b q̇", "book ex. 6.5-1 (6.114)"),
    "polar": ("polar arm (RP) in a vertical plane", "book ex. 3.2-1 (no numbers: unit masses)"),
    "cylindrical": ("cylindrical arm (RPP)", "book ex. 3.2-3 (no numbers: unit values)"),
    "cartesian_pp": ("two-link Cartesian arm (PP)", "book ch. 9, ex. 9.2-1 – 9.2-3"),
    "scara": ("AdeptOne-type SCARA (RRPR)", "book app. C (C.3)–(C.16)"),
    "stanford": ("Stanford arm, first three joints (RRP)", "book app. C (C.17)–(C.27), corrected"),
    "triple_step": (
        "3-DOF arm of the triple-step paper (RRR)",
        "Yu et al. 2020, eq. (1), (3), table 1, corrected",
    ),
}


def get(name: str, **options) -> Robot:
    """Build the named arm, e.g. ``get("two_link", m1=1.0)``."""
    try:
        module, func = ARMS[name].split(":")
    except KeyError:
        raise ModelError(f"unknown arm {name!r}; known arms: {', '.join(sorted(ARMS))}") from None
    return getattr(import_module(f"{__name__}.{module}"), func)(**options)


from .puma560 import puma560  # noqa: E402  (the function shadows its module on purpose)

__all__ = ["ARMS", "DESCRIPTIONS", "get", "puma560"]
