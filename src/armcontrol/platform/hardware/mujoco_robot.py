"""Backend (b): the arm as MuJoCo simulates it, stepped one servo period per cycle.

The model is :func:`armcontrol.model.mjcf.mujoco_model` of the Robot (the same inertias,
frames, armature and joint friction; MuJoCo's own algorithms, tested equal to armcontrol's M and
bias forces). Each :meth:`MuJoCoRobot.write` puts the command in ``qfrc_applied`` (joint
torques, held over the period) and takes ``substeps`` MuJoCo steps of T/substeps with its RK4
integrator, so the robot's time is k·T after k cycles and a run is deterministic, as
:class:`~armcontrol.platform.hardware.simulated.SimulatedRobot`'s is. Brakes and power act as
there: brakes hold the joints (q̇ = 0, q frozen, no step), power off with the brakes released
lets the arm move under zero input.

Chapter 9's walls pass through: ``worldbody`` (MJCF placed in the world), ``contact=True`` and
a ``tool_radius`` > 0 (a sphere at the tool). With a tool sphere and contact on, the robot has
a ``force`` state interface: the force (world frame, N) the tool exerts on whatever it touches,
the sum of MuJoCo's contact forces at the tool geom — the contact plants' convention
(:mod:`armcontrol.sim.environments.contact`). MuJoCo's Coulomb joint friction is its soft
``frictionloss`` constraint, not armcontrol's F_c sgn(q̇): compare the two backends on an arm
without Coulomb friction (``friction=False``) for close agreement.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .interface import StateSample, SteppedRobot


class MuJoCoRobot(SteppedRobot):
    """The Robot ``robot`` in MuJoCo, started at rest at ``q0``.

    Parameters
    ----------
    robot : armcontrol Robot
        The true arm (torque commands; MuJoCo has no motor electrics here).
    q0 : array (n,)
        Joint positions at connect.
    period : float
        The servo period T [s] one write integrates over.
    substeps : int, optional
        MuJoCo steps per period (default 5, as SimulatedRobot's RK4 steps).
    timestep : float, optional
        MuJoCo's step instead of ``substeps``; T must be a whole number of them.
    integrator : MuJoCo's integrator ("RK4"; "Euler", "implicit", "implicitfast").
    friction, contact, tool_radius, worldbody : passed to :func:`~armcontrol.model.mjcf.mjcf`.
    """

    command_interface = "torque"

    def __init__(
        self,
        robot,
        q0,
        period: float = 1e-3,
        substeps: int | None = None,
        *,
        timestep: float | None = None,
        integrator: str = "RK4",
        friction: bool = True,
        contact: bool = False,
        tool_radius: float = 0.0,
        worldbody: str = "",
    ):
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"period must be a positive number of seconds, got {period!r}")
        if substeps is not None and timestep is not None:
            raise ValueError("give substeps or timestep, not both")
        if timestep is not None:
            if not (np.isfinite(timestep) and 0 < timestep <= period):
                raise ValueError(f"timestep must be in (0, period], got {timestep!r}")
            substeps = round(period / timestep)
            if abs(substeps * timestep - period) > 1e-9 * period:
                raise ValueError(
                    f"the period {period} s must be a whole number of timesteps {timestep} s"
                )
        substeps = 5 if substeps is None else substeps
        if int(substeps) != substeps or substeps < 1:
            raise ValueError(f"substeps must be a whole number ≥ 1, got {substeps!r}")
        self.robot = robot
        self.n = robot.n
        self.period = float(period)
        self.substeps = int(substeps)
        q0 = np.asarray(q0, dtype=float).reshape(-1)
        if q0.shape != (self.n,) or not np.all(np.isfinite(q0)):
            raise ValueError(f"q0 must be {self.n} finite joint positions, got {q0!r}")
        self.q0 = q0
        self.options = dict(
            timestep=self.period / self.substeps, integrator=integrator, friction=friction,
            contact=contact, tool_radius=tool_radius, worldbody=worldbody,
        )  # fmt: skip
        self._measures_force = bool(contact and tool_radius > 0)
        self.model: Any = None  # the mujoco.MjModel once connected
        self._powered = False
        self._braked = True

    @property
    def state_interfaces(self) -> tuple[str, ...]:  # type: ignore[override]
        return ("position", "velocity") + (("force",) if self._measures_force else ())

    def connect(self) -> None:
        import mujoco

        from ...model.mjcf import mujoco_model

        self._mj = mujoco
        self.model = mujoco_model(self.robot, **self.options)
        if self.model.nv != self.n:
            raise ValueError(f"the MuJoCo model has {self.model.nv} dofs, the arm {self.n}")
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:] = self.q0
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._tool = (
            mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "tool")
            if self._measures_force
            else -1
        )
        self._f6 = np.zeros(6)
        self.seq = 0
        self.t = 0.0

    label = "MuJoCo robot"

    def _connected(self) -> bool:
        return self.model is not None

    def _input_size(self) -> int:
        return self.n

    def tool_force(self) -> np.ndarray:
        """Σ of the contact forces the tool geom exerts on what it touches (world frame, N)."""
        self._require_connected()
        mj, model, data = self._mj, self.model, self.data
        total = np.zeros(3)
        for i in range(data.ncon):
            c = data.contact[i]
            if self._tool not in (c.geom1, c.geom2):
                continue
            mj.mj_contactForce(model, data, i, self._f6)
            # the contact frame's rows are its axes (the first the normal, from geom1 to
            # geom2); f6[:3] is the force geom1 exerts on geom2 in that frame
            on_geom2 = c.frame.reshape(3, 3).T @ self._f6[:3]
            total += on_geom2 if c.geom1 == self._tool else -on_geom2
        return total

    def read(self, timeout: float = 0.0) -> StateSample:
        self._require_connected()
        force = self.tool_force() if self._measures_force else None
        return StateSample(
            self.t, self.seq, np.array(self.data.qpos), np.array(self.data.qvel), None, force
        )

    def _advance(self, u: np.ndarray) -> None:
        data = self.data
        data.qfrc_applied[:] = u
        step, model = self._mj.mj_step, self.model
        for _ in range(self.substeps):
            step(model, data)

    def _hold(self) -> None:
        self.data.qvel[:] = 0.0
        self.data.qfrc_applied[:] = 0.0
        self._mj.mj_forward(self.model, self.data)
