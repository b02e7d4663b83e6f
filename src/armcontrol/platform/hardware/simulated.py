"""Backend (a): armcontrol's own plant as the robot, stepped one servo period per cycle.

Each :meth:`SimulatedRobot.write` holds the command over one period T and integrates the plant
to the next sample with the plant's own compiled ``advance`` kernel (RK4, ``substeps`` steps),
exactly as the simulator's digital loop does; :meth:`~SimulatedRobot.read` returns the plant's
outputs at the current sample. The robot's time is therefore k·T after k cycles, whatever the
wall clock did: the same controller and program give the simulator's run (to rounding) however
late the loop's cycles were. Brakes hold the joints still (q̇ = 0, q frozen); power off with the
brakes released lets the arm move under zero input.
"""

from __future__ import annotations

import numpy as np

from ...sim.plants.base import Plant, PlantKernels, stage_disturbance
from .interface import StateSample, SteppedRobot
from .plant_step import advance_plant, plant_addresses, read_joints


class SimulatedRobot(SteppedRobot):
    """The plant ``plant`` as a robot, started at rest at ``q0``.

    Parameters
    ----------
    plant : Plant
        Any plant of the Plant protocol (rigid arm, arm with motors, flexible joints, contact).
    q0 : array (n,)
        Joint positions at connect.
    period : float
        The servo period T [s] one write integrates over.
    substeps : int
        RK4 steps per period.
    """

    def __init__(self, plant: Plant, q0, period: float = 1e-3, substeps: int = 5):
        if not isinstance(plant, Plant):
            raise TypeError(f"plant must be an armcontrol Plant, got {type(plant).__name__}")
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"period must be a positive number of seconds, got {period!r}")
        if int(substeps) != substeps or substeps < 1:
            raise ValueError(f"substeps must be a whole number ≥ 1, got {substeps!r}")
        self.plant = plant
        self.n = plant.n
        self.command_interface = "voltage" if plant.input_name == "voltage" else "torque"
        self.period = float(period)
        self.substeps = int(substeps)
        q0 = np.asarray(q0, dtype=float).reshape(-1)
        if q0.shape != (self.n,) or not np.all(np.isfinite(q0)):
            raise ValueError(f"q0 must be {self.n} finite joint positions, got {q0!r}")
        self.q0 = q0
        self._kernels: PlantKernels | None = None
        self._plant_addr: np.ndarray | None = None
        self._clock = np.zeros(2)  # (seq, t): an array the compiled loop advances too
        self._powered = False
        self._braked = True

    @property
    def seq(self) -> int:
        return int(self._clock[0])

    @seq.setter
    def seq(self, value: int) -> None:
        self._clock[0] = value

    @property
    def t(self) -> float:
        return float(self._clock[1])

    @t.setter
    def t(self, value: float) -> None:
        self._clock[1] = value

    @property
    def state_interfaces(self) -> tuple[str, ...]:  # type: ignore[override]
        return ("position", "velocity") + tuple(
            name for name, present in self._present.items() if present
        )

    def connect(self) -> None:
        k = self.plant._kernels()
        k.compile()
        self._kernels = k
        self._plant_addr = plant_addresses(k)
        self._work = k.work()
        self.x = np.array(self.plant.initial_state(self.q0), dtype=float)
        self.seq = 0
        self.t = 0.0
        self._trace = np.zeros((0, self.x.size))
        self._no_disturbance = np.zeros((1, self.n))
        out = k.outputs(0.0, self.x, k.params, self._work)
        self._present = {"current": out.current.size > 0, "force": out.force.size > 0,
                         "extra": out.extra.size > 0}  # fmt: skip
        self._qqd = np.zeros(2 * self.n)
        if self._plant_addr is not None:  # compiled (or loaded) now, not in the first period
            u0 = np.zeros(k.input_size)
            advance_plant(self._plant_addr, 0.0, self.x.copy(), u0, self._no_disturbance, 1.0, 0,
                          k.params, self._work, self._trace)  # fmt: skip
            read_joints(self._plant_addr, 0.0, self.x, k.params, self._work, self._qqd)

    def compiled_stepper(self) -> dict | None:
        """What :mod:`~armcontrol.platform.stepped_run` needs to read and step this robot in
        machine code: the plant kernels' addresses (outputs, advance, derivative: cfunc
        wrapper and numba entry each) and the arrays they work on; ``x`` and ``_clock`` are
        this robot's own, advanced in place. None when a step needs Python (a disturbance
        function), the robot is not connected, or a subclass overrides ``read``/``write`` (its
        Python step, e.g. an applied force, would be bypassed)."""
        k = self._kernels
        if k is None or self.plant.disturbance is not None or self._plant_addr is None:
            return None
        cls = type(self)
        if cls.read is not SimulatedRobot.read or cls.write is not SimulatedRobot.write:
            return None
        return dict(
            plant=self._plant_addr,
            params=k.params,
            work=self._work,
            x=self.x,
            trace=self._trace,
            dist=self._no_disturbance,
            clock=self._clock,
            h=self.period / self.substeps,
            substeps=self.substeps,
            period=self.period,
            keep=k,  # the addresses live as long as the dispatchers
        )

    def _connected(self) -> bool:
        return self._kernels is not None

    def _input_size(self) -> int:
        assert self._kernels is not None  # connected
        return self._kernels.input_size

    def read(self, timeout: float = 0.0) -> StateSample:
        self._require_connected()
        k = self._kernels
        assert k is not None  # connected
        if self._plant_addr is not None and not any(self._present.values()):
            read_joints(self._plant_addr, self.t, self.x, k.params, self._work, self._qqd)
            n = self.n
            return StateSample(self.t, self.seq, self._qqd[:n].copy(), self._qqd[n:].copy())
        out = k.outputs(self.t, self.x, k.params, self._work)
        opt = lambda a: np.array(a) if a.size else None
        return StateSample(
            self.t, self.seq, np.array(out.q), np.array(out.qd), opt(out.current),
            opt(out.force), opt(out.extra),
        )  # fmt: skip

    def _advance(self, u: np.ndarray) -> None:
        k = self._kernels
        assert k is not None  # connected
        h = self.period / self.substeps
        d = self.plant.disturbance
        dist = (
            self._no_disturbance if d is None
            else stage_disturbance(d, self.t, h, self.substeps, self.n)
        )  # fmt: skip
        if self._plant_addr is None:
            k.step(self.t, self.x, u, dist, h, self.substeps, self._work, self._trace)
            return
        advance_plant(self._plant_addr, self.t, self.x, u, dist, h, self.substeps, k.params,
                      self._work, self._trace)  # fmt: skip

    def _hold(self) -> None:
        """Brakes: every velocity of the state set to zero (the state's q̇ block)."""
        assert self._kernels is not None  # connected
        off = self._kernels.acceleration_offset  # x = [positions (off), velocities (off), …]
        self.x[off : 2 * off] = 0.0
