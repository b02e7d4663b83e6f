"""Objects with a lifecycle: the book's ``RoboticObject`` (ch. 10, §10.3) in Python.

Every object of the platform (a manipulator, a trajectory generator, a gripper, the logger)
derives from :class:`RoboticObject` and has

- a **lifecycle**: ``created`` → :meth:`~RoboticObject.configure` → ``configured`` →
  :meth:`~RoboticObject.start` → ``running`` → :meth:`~RoboticObject.start_shutdown` →
  ``shutting down`` → (:meth:`~RoboticObject.is_shutdown_complete`) → ``shutdown complete``
  (the book's ``startShutdown()`` / ``isShutdownComplete()``);
- its own **status** (a stack of recent messages, the book's ``Status`` member) and **error
  state** (:class:`ObjectError`: the message, whether it is fatal, when it happened);
- its **interactive commands** (the book's popup-menu entries: "open gripper"): a name mapped to
  a callable whose arguments are checked by the configuration's field kinds
  (:mod:`armcontrol.config.fields`) before the callable runs, so a bad argument is refused with
  the argument's name and value; a command that moves the arm or changes a gain says so
  (``moves=True``) and the control socket asks for the token before running it;
- its **configuration**: a table checked against the class's :attr:`RoboticObject.CONFIG` spec,
  errors naming the field (``leader.rate``) and the value.

A class registers under the name a configuration file gives in its ``class`` key
(:func:`register_class`), which is how the object manager builds "whichever arm the file names"
(listing 10.1's generic programming).

A fatal error is reported with :meth:`RoboticObject.fail`; the object's manager then shuts every
object down in order (:mod:`armcontrol.platform.manager`).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum

from ..config.fields import INVALID, Field, check_table
from ..config.issues import ConfigError, Issues


class State(StrEnum):
    """Lifecycle states (the value is what status reports)."""

    CREATED = "created"
    CONFIGURED = "configured"
    RUNNING = "running"
    SHUTTING_DOWN = "shutting down"
    SHUTDOWN_COMPLETE = "shutdown complete"


class LifecycleError(RuntimeError):
    """A lifecycle call out of order (start before configure, …)."""


class CommandError(ValueError):
    """A command refused: unknown, bad arguments, or not possible now (the message says why)."""


@dataclass(frozen=True)
class ObjectError:
    """An object's error state: ``message``, ``fatal`` (the platform must shut down), ``kind``
    (a short tag: "torque_limit", "link", …) and the wall-clock ``time`` it was raised."""

    message: str
    fatal: bool = False
    kind: str = "error"
    time: float = field(default_factory=time.time)


@dataclass(frozen=True)
class Command:
    """An interactive command.

    ``func(**arguments)`` runs it; ``arguments`` maps each argument name to a
    :class:`~armcontrol.config.fields.Field` that checks it (a required field has the default
    ``MISSING``); ``moves`` marks a command that moves the arm or changes a gain (the control
    socket then needs the token); ``doc`` says what it does.
    """

    name: str
    func: Callable
    arguments: dict[str, Field] = field(default_factory=dict)
    doc: str = ""
    moves: bool = False

    def describe(self) -> dict:
        """A JSON-ready description (for the control socket and the UI)."""
        args = {}
        for key, spec in self.arguments.items():
            entry = {"kind": type(spec).__name__, "doc": spec.doc, "required": spec.required}
            if not spec.required and spec.default is not None:
                entry["default"] = spec.default
            options = getattr(spec, "options", None)
            if options is not None:
                entry["options"] = list(options)
            args[key] = entry
        return {"name": self.name, "doc": self.doc, "moves": self.moves, "arguments": args}


#: class name (as a configuration file spells it) → class.
CLASSES: dict[str, type] = {}


def register_class(name: str):
    """Class decorator: the class is built by the manager for ``class = "<name>"``."""

    def deco(cls):
        CLASSES[name] = cls
        cls.class_name = name
        return cls

    return deco


class RoboticObject:
    """Base of every platform object (the book's ``RoboticObject``).

    Subclasses set :attr:`CONFIG` (their configuration keys), override :meth:`on_configure`,
    :meth:`on_start`, :meth:`on_shutdown` and :meth:`shutdown_done`, and add commands with
    :meth:`add_command`.
    """

    #: The keys of this class's configuration table (beyond ``class``).
    CONFIG: dict[str, Field] = {}
    #: Order of shutdown: lower first (trajectory generators 10, grippers 20, manipulators 30,
    #: the logger 90: it records everything the others do while they stop).
    SHUTDOWN_ORDER: int = 50
    class_name: str = "RoboticObject"

    def __init__(self, name: str, manager=None):
        self.name = name
        self.manager = manager
        self.state = State.CREATED
        self.config: dict = {}
        self.error: ObjectError | None = None
        self._messages: deque[tuple[float, str]] = deque(maxlen=20)
        self._lock = threading.RLock()
        self.commands: dict[str, Command] = {}
        self.add_command("status", self.status, doc="this object's status")

    # --- configuration ---------------------------------------------------------------------
    def check_config(self, table: dict, issues: Issues) -> dict:
        """The table checked against :attr:`CONFIG` (issues recorded under the object's name)."""
        out = check_table(table, self.CONFIG, self.name, issues)
        return {} if out is INVALID else out

    def configure(self, table: dict | None = None, *, checked: bool = False) -> None:
        """Check and apply the configuration (``checked``: already checked by the manager)."""
        if self.state is not State.CREATED:
            raise LifecycleError(f"{self.name}: configure() in state {self.state.value!r}")
        table = dict(table or {})
        if not checked:
            issues = Issues()
            table = self.check_config(table, issues)
            if issues:
                raise ConfigError(list(issues))
        self.config = table
        self.on_configure(table)
        self.state = State.CONFIGURED
        self.say("configured")

    def on_configure(self, config: dict) -> None:
        """Build what the configuration describes (hardware, loops); raise ConfigError."""

    # --- lifecycle -------------------------------------------------------------------------
    def start(self) -> None:
        """Start (threads, hardware); state ``running``."""
        if self.state is not State.CONFIGURED:
            raise LifecycleError(f"{self.name}: start() in state {self.state.value!r}")
        self.on_start()
        self.state = State.RUNNING
        self.say("running")

    def on_start(self) -> None:
        """Start the object's threads and hardware."""

    def start_shutdown(self, reason: str = "") -> None:
        """Begin an ordered stop (idempotent); the book's ``startShutdown()``."""
        with self._lock:
            if self.state in (State.SHUTTING_DOWN, State.SHUTDOWN_COMPLETE):
                return
            started = self.state is State.RUNNING
            self.state = State.SHUTTING_DOWN
        self.say(f"shutting down{': ' + reason if reason else ''}")
        if started:
            self.on_shutdown(reason)

    def on_shutdown(self, reason: str) -> None:
        """Begin stopping (safe action, brakes, threads); must not block for long."""

    def is_shutdown_complete(self) -> bool:
        """Whether the stop has finished; the book's ``isShutdownComplete()``."""
        with self._lock:
            if self.state is State.SHUTDOWN_COMPLETE:
                return True
            if self.state is not State.SHUTTING_DOWN:
                return False
            if self.shutdown_done():
                self.state = State.SHUTDOWN_COMPLETE
                self.say("shutdown complete")
                return True
            return False

    def shutdown_done(self) -> bool:
        """Whether the object's own stop has finished (threads joined, hardware safe)."""
        return True

    # --- errors and status -----------------------------------------------------------------
    def say(self, message: str) -> None:
        """Push a status message."""
        self._messages.append((time.time(), message))

    def fail(self, message: str, *, kind: str = "error", fatal: bool = True) -> None:
        """Enter the error state; a fatal error asks the manager to shut everything down."""
        with self._lock:
            if self.error is None or (fatal and not self.error.fatal):
                self.error = ObjectError(message, fatal, kind)
        self.say(f"{'FATAL: ' if fatal else 'error: '}{message}")
        if fatal and self.manager is not None:
            self.manager.fatal(self, message, kind)

    def status(self) -> dict:
        """A JSON-ready status: name, class, state, error, recent messages, own fields."""
        err = self.error
        out = {
            "name": self.name,
            "class": self.class_name,
            "state": self.state.value,
            "error": None
            if err is None
            else {"message": err.message, "fatal": err.fatal, "kind": err.kind, "time": err.time},
            "messages": [m for _, m in list(self._messages)[-5:]],
        }
        out.update(self.extra_status())
        return out

    def extra_status(self) -> dict:
        """Fields a subclass adds to :meth:`status`."""
        return {}

    # --- commands --------------------------------------------------------------------------
    def add_command(
        self,
        name: str,
        func: Callable,
        arguments: dict[str, Field] | None = None,
        doc: str = "",
        moves: bool = False,
    ) -> None:
        self.commands[name] = Command(name, func, dict(arguments or {}), doc, moves)

    def call(self, name: str, arguments: dict | None = None):
        """Run command ``name`` with ``arguments`` checked by its fields.

        Raises
        ------
        CommandError
            Unknown command, a refused argument (naming it and its value), or the command's own
            refusal.
        """
        if name not in self.commands:
            raise CommandError(
                f"{self.name} has no command {name!r}; its commands: {', '.join(self.commands)}"
            )
        cmd = self.commands[name]
        issues = Issues()
        args = check_table(
            dict(arguments or {}), cmd.arguments, f"{self.name}.{name}", issues, what="argument"
        )
        if issues:
            raise CommandError("; ".join(str(i) for i in issues))
        assert args is not INVALID  # (a table was checked)
        try:
            return cmd.func(**args)
        except CommandError:
            raise
        except (ValueError, RuntimeError) as exc:
            raise CommandError(f"{self.name}.{name}: {exc}") from None

    def __repr__(self) -> str:
        return f"<{self.class_name} {self.name!r} {self.state.value}>"


class PhysicalObject(RoboticObject):
    """An object with a body in the world (the book's ``PhysicalObject``): it may be put in
    simulation mode (no hardware I/O; backend (a), armcontrol's own plant)."""

    def __init__(self, name: str, manager=None):
        super().__init__(name, manager)
        self.simulation = False

    def set_simulation_mode(self, on: bool = True) -> None:
        """``setSimulationMode``: run on the simulated plant instead of the hardware."""
        if self.state is not State.CREATED:
            raise LifecycleError(f"{self.name}: simulation mode must be set before configure()")
        self.simulation = bool(on)


class FunctionalObject(RoboticObject):
    """An object without a body: trajectory generators, servo controllers, the logger."""


__all__ = [
    "CLASSES",
    "Command",
    "CommandError",
    "FunctionalObject",
    "LifecycleError",
    "ObjectError",
    "PhysicalObject",
    "RoboticObject",
    "State",
    "register_class",
]
