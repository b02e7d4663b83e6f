"""A controller given by a law kernel: how a user's own compiled law becomes a Controller.

Write a numba function with the law signature of :mod:`armcontrol.control.law`, pack its
parameters, and wrap it::

    @numba.njit(cache=True)
    def my_law(t, period, measured, reference, state, params, work):
        ...
        return torque, state_out

    controller = LawController.create(my_law, pack(...), n=arm.n)

The simulator then runs it inside its compiled loop (``result.info["loop"] == "compiled"``),
and its Python methods (``torque``, ``state_rate``, ``discrete_update``) evaluate the same
kernel. A kernel whose signature does not fit is refused with the reason when it is first
compiled; a returned array of the wrong length stops the run with a message naming the law.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Controller, Measurement, Reference
from .law import Law


@dataclass(frozen=True, eq=False)
class LawController(Controller):
    """A controller whose law is ``law`` (a :class:`~armcontrol.control.law.Law`)."""

    law: Law
    n: int
    state0: np.ndarray
    names: tuple[str, ...] = ()

    @classmethod
    def create(
        cls, kernel, params=(), *, n: int, state_size: int = 0, update: str | None = None,
        work_size: int = 0, state0=None, state_names=(), needs_acceleration: bool = False,
        reference_order: int = 0, name: str = "", logged_state: int | None = None,
        in_place: bool = False,
    ) -> LawController:  # fmt: skip
        """The controller of ``kernel`` for an n-joint arm.

        ``update`` is "rate" (the kernel's second output is ż) or "next" (z at the next
        sample); default "rate" for a stateful law, "none" for a static one. ``state0`` is the
        internal state at t0 (zeros by default). ``logged_state`` (the leading state entries
        logged, all by default; ``state_names`` names those) and ``in_place`` (the kernel
        advances its state itself) are those of :class:`~armcontrol.control.law.Law`.
        """
        if int(n) != n or n < 1:
            raise ValueError(f"n must be a positive whole number of joints, got {n!r}")
        if update is None:
            update = "rate" if state_size else "none"
        law = Law(
            kernel, np.asarray(params, dtype=float), int(state_size), update, int(work_size),
            bool(needs_acceleration), int(reference_order), name, logged_state=logged_state,
            in_place=bool(in_place),
        )  # fmt: skip
        z0 = np.zeros(state_size) if state0 is None else np.array(state0, dtype=float)
        if z0.shape != (state_size,) or not np.all(np.isfinite(z0)):
            raise ValueError(f"state0 must be {state_size} finite numbers, got {state0!r}")
        names = tuple(state_names)
        if names and len(names) != law.logged_state:
            raise ValueError(
                f"state_names must name the {law.logged_state} logged state entries, got {names}"
            )
        return cls(law, int(n), z0, names)

    def compiled_law(self) -> Law:
        return self.law

    @property
    def needs_acceleration(self) -> bool:  # type: ignore[override]
        return self.law.needs_acceleration

    @property
    def reference_order(self) -> int:  # type: ignore[override]
        return self.law.reference_order

    @property
    def continuous(self) -> bool:  # type: ignore[override]
        return bool(self.law.continuous)  # a bool after Law.__post_init__

    def state_size(self) -> int:
        return self.law.state_size

    def state_names(self) -> list[str]:
        return list(self.names) or [f"z{i}" for i in range(int(self.law.logged_state or 0))]

    def initial_state(self, t0: float, measurement: Measurement, reference: Reference):
        return self.state0.copy()
