"""What a controller or reference builder sees: its checked table, the arm's size, and helpers
that turn table entries into arrays of the right shape, recording an issue when they do not fit."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .issues import Issues


@dataclass
class BuildContext:
    """One section being built.

    Attributes
    ----------
    section : str
        Its path, e.g. ``"controller"``.
    params : dict
        The section's keys after the schema check (defaults filled in).
    n : int
        Joints of the arm.
    nominal : ndarray
        The arm's nominal pose (the default centre of a reference).
    issues : Issues
        Where refusals go.
    allow_unstable : bool
        Gains need only be finite (``controller.allow_unstable``).
    config : dict
        The whole checked configuration (what a builder needs of other sections, e.g. the
        sample period or the motors of the robot); empty when not given.
    """

    section: str
    params: dict
    n: int | None  # None: no arm (only the gains' signs are checked)
    nominal: np.ndarray | None
    issues: Issues
    allow_unstable: bool = False
    config: dict = field(default_factory=dict)

    def path(self, key: str) -> str:
        return f"{self.section}.{key}"

    def issue(self, key: str, value, allowed: str) -> None:
        self.issues.add(self.path(key), value, allowed)

    def vector(self, key: str, *, default=None, scalar: bool = False) -> np.ndarray | None:
        """``params[key]`` as an (n,) array (a scalar is broadcast when ``scalar``); ``default``
        when absent; None (and an issue) when the length is wrong."""
        if key not in self.params:
            return None if default is None else np.array(default, dtype=float)
        value = self.params[key]
        a = np.asarray(value, dtype=float)
        assert self.n is not None  # vectors are built for an arm
        if a.ndim == 0 and scalar:
            return np.full(self.n, float(a))
        if a.shape != (self.n,):
            what = f"a number or {self.n} numbers" if scalar else f"{self.n} numbers"
            self.issue(key, value, f"must be {what} (one per joint of this {self.n}-joint arm)")
            return None
        return a

    def gain(self, key: str) -> np.ndarray | None:
        """``params[key]`` as an n×n gain (scalar → K I, n numbers → diag, or an n×n matrix),
        required to be positive (definite) unless ``allow_unstable``; None after an issue (or
        when the key is absent: its schema issue is already recorded).

        With ``n`` None (the arm could not be built) only the sign is checked.
        """
        if key not in self.params:
            return None
        value = self.params[key]
        a = np.asarray(value, dtype=float)
        if self.n is None:
            self._check_sign(key, value, a if a.ndim != 2 or a.shape[0] == a.shape[1] else None)
            return None
        if a.ndim == 0:
            a = np.full(self.n, float(a))
        if a.ndim == 1 and a.shape == (self.n,):
            a = np.diag(a)
        if a.shape != (self.n, self.n):
            self.issue(
                key,
                value,
                f"must be a number, {self.n} numbers (diagonal) or a {self.n}×{self.n} matrix "
                f"for this {self.n}-joint arm",
            )
            return None
        return a if self._check_sign(key, value, a) else None

    def _check_sign(self, key: str, value, a: np.ndarray | None) -> bool:
        """Positive entries (number, diagonal) or a positive definite symmetric part (matrix)."""
        from ..control.base import POSITIVE_GAIN, is_positive_gain

        if self.allow_unstable or a is None:
            return True
        ok = is_positive_gain(a)  # the controllers' own check: the same rule and words
        if not ok:
            self.issue(key, value, POSITIVE_GAIN)
        return ok
