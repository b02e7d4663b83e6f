"""Switching functions of variable-structure control (book §5.3.2): sgn, sat(s/φ), tanh(g s).

The sliding-mode laws (5.106), (5.119) add K·sw(s) with sw = sgn elementwise (5.108). The book's
two remedies for chattering replace sgn by

* the boundary layer sat(s/φ), φ > 0 (ex. 5.3-2, Fig. 5.3.4a): sat(x) = x for |x| ≤ 1,
  sgn(x) otherwise; the error becomes uniformly ultimately bounded instead of asymptotically
  stable;
* tanh(g s), g > 0 the slope at the origin (after ex. 5.3-3, Fig. 5.3.7b): continuously
  differentiable, a good approximation of sgn for large |s|, again UUB.

Each is a small frozen value, selected by name with :func:`switching`. ``width_at(level)`` is
the smallest |s| at which |sw(s)| reaches ``level`` ∈ [0, 1): outside it a switching gain k with
|d| ≤ level·k dominates an uncertainty d, which is what the ultimate bounds are made of.

The classes are for analysis; a law evaluates its switching in its kernel: :func:`switching_params`
stores the kind as a code (SIGN, SATURATION, TANH) and the width φ or gain g per joint, and
:func:`switch` evaluates sw(s_i) from them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, cast

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ..base import check_entries, check_number
from ..law import pack

#: The names :func:`switching` accepts.
SWITCHING_NAMES = ("sign", "saturation", "tanh")


def _positive(value, name: str) -> np.ndarray:
    """A width φ or a slope g: a number > 0, or one per joint (the words of a job file)."""
    a = np.asarray(value, dtype=float)
    if a.ndim > 1:
        raise ValueError(f"{name} must be a number or one number per joint, got {value!r}")
    a = np.array(check_entries(value, a.size, name, gt=0) if a.ndim else check_number(value,
                 name, gt=0))  # fmt: skip
    a.setflags(write=False)
    return a


def _level(level: float) -> float:
    level = float(level)
    if not (0.0 <= level < 1.0):
        raise ValueError(f"level must be in [0, 1), got {level!r}")
    return level


class Switching:
    """sw(s), applied elementwise; |sw(s)| ≤ 1 and s·sw(s) ≥ 0."""

    name: ClassVar[str]
    #: Whether sw is continuous (a continuous simulation may then integrate it adaptively).
    continuous: ClassVar[bool]

    def __call__(self, s) -> np.ndarray:
        raise NotImplementedError

    def width_at(self, level: float) -> np.ndarray | float:
        """The smallest |s| with |sw(s)| ≥ ``level`` (0 ≤ level < 1)."""
        raise NotImplementedError


@dataclass(frozen=True)
class Sign(Switching):
    """sgn(s) elementwise (5.108), sgn(0) = 0: the ideal sliding mode, it chatters."""

    name: ClassVar[str] = "sign"
    continuous: ClassVar[bool] = False

    def __call__(self, s) -> np.ndarray:
        return np.sign(np.asarray(s, dtype=float))

    def width_at(self, level: float) -> float:
        _level(level)
        return 0.0


@dataclass(frozen=True)
class Saturation(Switching):
    """sat(s/φ): s/φ inside the boundary layer |s| ≤ φ, sgn(s) outside (ex. 5.3-2, Fig. 5.3.4a).

    ``width`` φ > 0 is a number or one per joint.
    """

    width: np.ndarray
    name: ClassVar[str] = "saturation"
    continuous: ClassVar[bool] = True

    @classmethod
    def create(cls, width) -> Saturation:
        return cls(width=_positive(width, "width"))

    def __call__(self, s) -> np.ndarray:
        return np.clip(np.asarray(s, dtype=float) / self.width, -1.0, 1.0)

    def width_at(self, level: float):
        return _level(level) * self.width


@dataclass(frozen=True)
class Tanh(Switching):
    """tanh(g s), g > 0 the slope at the origin (book after ex. 5.3-3, Fig. 5.3.7b).

    ``gain`` g is a number or one per joint.
    """

    gain: np.ndarray
    name: ClassVar[str] = "tanh"
    continuous: ClassVar[bool] = True

    @classmethod
    def create(cls, gain: ArrayLike) -> Tanh:
        return cls(gain=_positive(gain, "gain"))

    def __call__(self, s) -> np.ndarray:
        return np.tanh(self.gain * np.asarray(s, dtype=float))

    def width_at(self, level: float):
        return math.atanh(_level(level)) / self.gain


def switching(kind: str | Switching = "sign", *, width=None, gain=None) -> Switching:
    """The switching function named ``kind``: "sign", "saturation" (needs ``width`` φ) or
    "tanh" (needs ``gain`` g). A :class:`Switching` is returned unchanged.
    """
    if isinstance(kind, Switching):
        if width is not None or gain is not None:
            raise ValueError("give width/gain only with a switching name, not with an instance")
        return kind
    if kind == "sign":
        if width is not None or gain is not None:
            raise ValueError("the sign switching takes no width or gain")
        return Sign()
    if kind == "saturation":
        if width is None or gain is not None:
            raise ValueError("the saturation switching needs width=φ (and no gain)")
        return Saturation.create(width)
    if kind == "tanh":
        if gain is None or width is not None:
            raise ValueError("the tanh switching needs gain=g (and no width)")
        return Tanh.create(gain)
    raise ValueError(f"switching must be one of {SWITCHING_NAMES}, got {kind!r}")


# --------------------------------------------------------------------------- kernel form

#: Codes of the switching kind in a law's parameters.
SIGN, SATURATION, TANH = 0.0, 1.0, 2.0


def switching_params(sw: Switching, n: int) -> np.ndarray | None:
    """[code, w_1 … w_n] (w = width φ for SATURATION, gain g for TANH, 0 for SIGN) as
    :func:`switch` reads them; None for a Switching other than Sign, Saturation, Tanh (a
    user's Python function: its law runs in Python)."""
    kind = type(sw)
    if kind is Sign:
        return pack(SIGN, np.zeros(n))
    if kind is Saturation:
        return pack(SATURATION, np.broadcast_to(cast(Saturation, sw).width, (n,)))
    if kind is Tanh:
        return pack(TANH, np.broadcast_to(cast(Tanh, sw).gain, (n,)))
    return None


@kernel(inline="always")
def switch(code, w, s):
    """sw(s) of one joint: sgn(s) (SIGN, sgn(0) = 0), sat(s/w) (SATURATION, w = φ) or tanh(w s)
    (TANH, w = g), as :class:`Sign`, :class:`Saturation`, :class:`Tanh` (5.108), ex. 5.3-2."""
    if code == SATURATION:
        return min(max(s / w, -1.0), 1.0)
    if code == TANH:
        return np.tanh(w * s)
    return np.sign(s)
