"""The named arms of the book and the paper.

``ARMS`` maps a name to ``"module:function"``; :func:`get` builds one. Modules load on first use.
Each constructor's docstring gives its source (book example / appendix, paper equation).
"""

from __future__ import annotations

from importlib import import_module

from ..link import ModelError
from ..robot import Robot

ARMS: dict[str, str] = {
    "puma560": "puma560:puma560",  # app. C, full 6 joints, Armstrong–Khatib–Burdick / Corke data
    "two_link": "two_link:two_link_planar",  # ex. 3.2-2, planar elbow arm, point masses
    "single_link": "single_link:single_link",  # ex. 6.5-1 (6.114), τ = m q̈ + b q̇, horizontal
    "polar": "polar:polar_rp",  # ex. 3.2-1, RP arm in a vertical plane
    "cylindrical": "cylindrical:cylindrical",  # ex. 3.2-3, three-link RPP arm
    "cartesian_pp": "cartesian_pp:cartesian_pp",  # ch. 9, two-link Cartesian PP arm
    "scara": "scara:scara",  # app. C (C.3)–(C.16), AdeptOne-type SCARA
    "stanford": "stanford:stanford",  # app. C (C.17)–(C.27), corrected
    "triple_step": "triple_step:triple_step_arm",  # Yu et al. 2020 eq. (1), corrected
}


def get(name: str, **options) -> Robot:
    """Build the named arm, e.g. ``get("two_link", m1=1.0)``."""
    try:
        module, func = ARMS[name].split(":")
    except KeyError:
        raise ModelError(f"unknown arm {name!r}; known arms: {', '.join(sorted(ARMS))}") from None
    return getattr(import_module(f"{__name__}.{module}"), func)(**options)


from .puma560 import puma560  # noqa: E402  (the function shadows its module on purpose)

__all__ = ["ARMS", "get", "puma560"]
