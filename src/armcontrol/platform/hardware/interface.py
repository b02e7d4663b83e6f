"""The hardware interface every backend implements (the platform's view of a robot).

As in ros2_control, a robot exposes *state interfaces* — joint positions and velocities, and
where the hardware has them motor currents, a wrist force/torque and further states (the motor
angles of a flexible joint) — and one *command interface*: joint torques (or motor voltages).
Beside them it has power (amplifiers enabled or not) and brakes.

The servo loop's cycle is::

    sample = hw.read()          # the newest measurement, with its time stamp and sequence
    u = law(sample, reference)  # the controller's one compiled law
    hw.write(u)                 # held until the next write (zero-order hold)

``read`` never blocks longer than the ``timeout`` it is given; a backend that has no new
sample returns the previous one again (``sample.seq`` unchanged: the loop counts it as a
dropped sample) and raises :class:`LinkLost` only when the link is gone. Safety decisions
(limits, stuck encoders, NaNs) are the loop's, not the backend's: a backend reports what it
measured, NaN included.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


class HardwareFault(RuntimeError):
    """The robot reported a fault or cannot be driven (the message says which and why)."""


class LinkLost(HardwareFault):
    """No contact with the robot (its process died, its socket closed, its watchdog fired)."""


class CommandRejected(HardwareFault):
    """The robot refused a command (wrong length, power off, brakes engaged)."""


@dataclass(frozen=True)
class StateSample:
    """One measurement of the robot.

    t : the robot's own clock at the measurement [s]; seq : its sequence number (increases by
    one per robot sample); q, qd : joint positions and velocities (n,); current, force, extra :
    None where the hardware has no such sensor.
    """

    t: float
    seq: int
    q: np.ndarray
    qd: np.ndarray
    current: np.ndarray | None = None
    force: np.ndarray | None = None
    extra: np.ndarray | None = None


class HardwareInterface(ABC):
    """A robot the servo loop drives. Subclasses set ``n`` and ``command_interface``.

    Lifecycle: :meth:`connect` (resources, link), :meth:`enable_power` / :meth:`set_brakes`
    (False releases), the read/write cycle, :meth:`disable_power`, :meth:`disconnect`.
    Writing while the power is off or the brakes are on raises :class:`CommandRejected`.
    """

    n: int
    #: "torque" (N m) or "voltage" (V): what :meth:`write` takes.
    command_interface: str = "torque"
    #: The state interfaces this robot has, of "position", "velocity", "current", "force",
    #: "extra".
    state_interfaces: tuple[str, ...] = ("position", "velocity")

    @abstractmethod
    def connect(self) -> None:
        """Open the link (start the simulated plant, connect the socket)."""

    @abstractmethod
    def disconnect(self) -> None:
        """Close the link; the robot is left with power off and brakes on. Idempotent."""

    @abstractmethod
    def read(self, timeout: float = 0.0) -> StateSample:
        """The newest measurement, waiting at most ``timeout`` seconds for a new one."""

    @abstractmethod
    def write(self, command: np.ndarray) -> None:
        """Apply ``command`` (n,) from now until the next write."""

    @abstractmethod
    def enable_power(self) -> None:
        """Enable the amplifiers (commands take effect)."""

    @abstractmethod
    def disable_power(self) -> None:
        """Disable the amplifiers (zero torque); the brakes are engaged."""

    @abstractmethod
    def set_brakes(self, engaged: bool) -> None:
        """Engage (hold every joint) or release the brakes."""

    @property
    def powered(self) -> bool:
        return bool(getattr(self, "_powered", False))

    @property
    def braked(self) -> bool:
        return bool(getattr(self, "_braked", True))

    def _check_command(self, command) -> np.ndarray:
        u = np.ascontiguousarray(command, dtype=float).reshape(-1)
        if u.shape != (self.n,):
            raise CommandRejected(
                f"a {self.command_interface} command must have {self.n} entries, got {u.size}"
            )
        if not self.powered:
            raise CommandRejected("the power is off: enable_power() first")
        if self.braked:
            raise CommandRejected("the brakes are engaged: set_brakes(False) first")
        return u


class SteppedRobot(HardwareInterface):
    """A simulated robot whose time is its write count: each :meth:`write` (or :meth:`idle`)
    advances it by one servo period T, so its run does not depend on the wall clock (the servo
    loop never skips a deadline for it: ``stepped``). Brakes hold the joints still; power off
    engages them. Subclasses give :meth:`_connected`, :meth:`_advance` (one period under u),
    :meth:`_hold` (velocities to zero) and :meth:`_input_size`.
    """

    stepped = True
    #: What the messages call this robot.
    label = "simulated robot"
    period: float
    seq: int = 0
    t: float = 0.0

    @abstractmethod
    def _connected(self) -> bool: ...

    @abstractmethod
    def _advance(self, u: np.ndarray) -> None: ...

    @abstractmethod
    def _hold(self) -> None: ...

    @abstractmethod
    def _input_size(self) -> int: ...

    def _require_connected(self) -> None:
        if not self._connected():
            raise CommandRejected(f"the {self.label} is not connected: connect() first")

    def write(self, command) -> None:
        self._require_connected()
        self._step(self._check_command(command))

    def idle(self) -> None:
        """One period with no command: zero input, or held still when braked."""
        self._require_connected()
        self._step(np.zeros(self._input_size()))

    def _step(self, u: np.ndarray) -> None:
        if self._braked:
            self._hold()
        else:
            self._advance(u)
        self.seq += 1
        self.t = self.seq * self.period

    def disconnect(self) -> None:
        self._powered = False
        self._braked = True

    def enable_power(self) -> None:
        self._require_connected()
        self._powered = True

    def disable_power(self) -> None:
        self._powered = False
        self._braked = True
        if self._connected():
            self._hold()

    def set_brakes(self, engaged: bool) -> None:
        self._require_connected()
        self._braked = bool(engaged)
        if self._braked:
            self._hold()
