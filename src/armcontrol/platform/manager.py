"""The object manager: objects from one configuration by class name, ordered shutdown.

The book's ``ObjectManager`` (ch. 10, §10.3): a registry of the live objects and of the
classes (:data:`~armcontrol.platform.objects.CLASSES`), built from one TOML configuration in
which every table with a ``class`` key is an object::

    [leader]
    class = "Puma560"          # or "Manipulator" with arm = "two_link", …
    [tragen]
    class = "DefaultTrajectoryGenerator"
    manipulator = "leader"

:meth:`ObjectManager.get` is listing 10.1's ``createDerivedObject<Manipulator>("leader")``: the
program asks for "a manipulator called leader" and gets whichever arm the file names.

Any object that reports a fatal error (:meth:`~armcontrol.platform.objects.RoboticObject.fail`:
a fault of the servo loop, a torque over its limit, a lost link, an e-stop) makes the manager
shut every object down, in a thread of its own so the reporter is never blocked: objects are
stopped in groups of increasing ``SHUTDOWN_ORDER`` (trajectory generators, grippers,
manipulators, the logger last so that it records the others' stop), each group's
``start_shutdown`` called and then waited for until every ``is_shutdown_complete`` holds (the
book's two calls), with a timeout per group so a shutdown never hangs.
"""

from __future__ import annotations

import difflib
import threading
import time
from collections import deque

from ..config.fields import check_table
from ..config.issues import MISSING, ConfigError, Issues
from .objects import CLASSES, LifecycleError, PhysicalObject, RoboticObject, State

#: Section names that are not objects.
RESERVED = ("platform", "program")


def _load_classes() -> None:
    """Import the modules that register the platform's classes."""
    from . import log, manipulator, motion  # noqa: F401


class ObjectManager:
    """The live objects of one platform run, and what happens to them together."""

    def __init__(self, *, simulation: bool = False):
        self.objects: dict[str, RoboticObject] = {}
        self.simulation = bool(simulation)
        self.events: deque[dict] = deque(maxlen=10000)
        self.event_count = 0
        self._listeners: list = []
        self._lock = threading.RLock()
        self.fault: dict | None = None
        self.shutdown_reason: str | None = None
        self._shutdown_thread: threading.Thread | None = None
        self.shutdown_complete = threading.Event()
        self.started_at = time.time()

    # --- building ---------------------------------------------------------------------------------
    @classmethod
    def from_config(
        cls, data: dict, *, simulation: bool = False, source: str | None = None, skip=RESERVED
    ) -> ObjectManager:
        """Build and configure every object of ``data`` (a parsed TOML document).

        Everything is checked before anything is created that could move: unknown classes,
        unknown or bad keys, gains, limits, references to other objects. Every problem is
        collected; :class:`~armcontrol.config.issues.ConfigError` lists them all, each naming
        the field (``leader.controller.kp``) and the value.
        """
        _load_classes()
        issues = Issues()
        manager = cls(simulation=simulation)
        checked: dict[str, dict] = {}
        for name, table in data.items():
            if name in skip:
                continue
            if not isinstance(table, dict):
                issues.add(name, table, "must be a table with a class key (an object) ")
                continue
            if "class" not in table:
                issues.add(f"{name}.class", MISSING, f"required: one of {', '.join(CLASSES)}")
                continue
            klass = table["class"]
            if klass not in CLASSES:
                close = difflib.get_close_matches(str(klass), list(CLASSES), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                issues.add(
                    f"{name}.class", klass, f"unknown class; one of: {', '.join(CLASSES)}{hint}"
                )
                continue
            obj = CLASSES[klass](name, manager)
            if isinstance(obj, PhysicalObject) and simulation:
                obj.set_simulation_mode(True)
            body = {k: v for k, v in table.items() if k != "class"}
            checked[name] = obj.check_config(body, issues)
            manager.objects[name] = obj
        from .manipulator import Manipulator
        from .motion import TrajectoryGenerator

        kinds = {"manipulator": Manipulator, "trajectory_generator": TrajectoryGenerator}
        for name in manager.objects:  # references between objects
            for key, kind in kinds.items():
                ref = checked.get(name, {}).get(key)
                if ref is None:
                    continue
                if ref not in manager.objects:
                    issues.add(
                        f"{name}.{key}",
                        ref,
                        f"no object of that name; objects: {', '.join(manager.objects)}",
                    )
                elif not isinstance(manager.objects[ref], kind):
                    fit = [k for k, o in manager.objects.items() if isinstance(o, kind)]
                    issues.add(
                        f"{name}.{key}",
                        ref,
                        f"is a {data[ref]['class']}, not a {kind.__name__}; "
                        f"the {kind.__name__} objects: {', '.join(fit) or 'none'}",
                    )
        if issues:
            raise ConfigError(list(issues), source)
        for name, obj in list(manager.objects.items()):
            obj.configure(checked[name], checked=True)
        manager._connect()
        return manager

    def _connect(self) -> None:
        """Attach trajectory generators to their manipulators."""
        from .manipulator import Manipulator
        from .motion import TrajectoryGenerator

        for obj in list(self.objects.values()):
            if isinstance(obj, Manipulator) and obj.config.get("trajectory_generator"):
                tg = self.objects[obj.config["trajectory_generator"]]
                assert isinstance(tg, TrajectoryGenerator)  # checked by from_config
                obj.set_trajectory_generator(tg)
        for obj in list(self.objects.values()):
            if isinstance(obj, TrajectoryGenerator) and obj.config.get("manipulator"):
                arm = self.objects[obj.config["manipulator"]]
                assert isinstance(arm, Manipulator)  # checked by from_config
                old = arm.tragen
                if old is None or getattr(old, "default_for", None) == arm.name:
                    arm.set_trajectory_generator(obj)
                    if old is not None:
                        self.objects.pop(old.name, None)

    def add(self, obj: RoboticObject) -> RoboticObject:
        """Register an object made in code."""
        with self._lock:
            if obj.name in self.objects and self.objects[obj.name] is not obj:
                raise ValueError(f"an object named {obj.name!r} exists already")
            obj.manager = self
            self.objects[obj.name] = obj
        return obj

    def get(self, name: str, kind: type = RoboticObject) -> RoboticObject:
        """The object ``name``, which must be a ``kind`` (listing 10.1's
        ``createDerivedObject<Manipulator>("leader")``)."""
        if name not in self.objects:
            raise KeyError(f"no object {name!r}; objects: {', '.join(self.objects)}")
        obj = self.objects[name]
        if not isinstance(obj, kind):
            raise TypeError(f"{name!r} is a {obj.class_name}, not a {kind.__name__}")
        return obj

    def of(self, kind: type) -> list:
        """Every object that is a ``kind``."""
        return [o for o in self.objects.values() if isinstance(o, kind)]

    # --- running ------------------------------------------------------------------------------
    def start(self) -> None:
        """Start every object: the logger first (it records the others' start), manipulators,
        then the rest. A failure to start shuts down what was started and re-raises."""
        order = sorted(
            self.objects.values(),
            key=lambda o: (0 if o.SHUTDOWN_ORDER >= 90 else 1, -o.SHUTDOWN_ORDER),
        )
        self.event("platform.start", f"starting {len(order)} objects", source="manager")
        for obj in order:
            if obj.state is not State.CONFIGURED:
                continue
            try:
                obj.start()
            except Exception as exc:
                self.event(
                    "platform.start_failed", f"{obj.name} failed to start: {exc}", source=obj.name
                )
                self.fatal(obj, f"{obj.name} failed to start: {exc}", "start")
                self.wait_shutdown(30.0)
                raise
        for obj in list(self.objects.values()):  # objects created while starting (default TGs)
            if obj.state is State.CONFIGURED:
                obj.start()

    # --- events -------------------------------------------------------------------------------
    def event(self, kind: str, message: str, *, source: str = "", t=None) -> dict:
        """Record an event (kept for status and the socket, passed to the listeners: the log)."""
        with self._lock:
            self.event_count += 1
            ev = {
                "n": self.event_count,
                "wall": time.time(),
                "t": t,
                "source": source,
                "kind": kind,
                "message": message,
            }
            self.events.append(ev)
            listeners = list(self._listeners)
        for fn in listeners:
            try:
                fn(ev)
            except Exception:
                pass
        return ev

    def listen(self, fn) -> None:
        with self._lock:
            self._listeners.append(fn)

    # --- errors and shutdown ----------------------------------------------------------------------
    def fatal(self, obj, message: str, kind: str = "error") -> None:
        """A fatal error of ``obj``: every object is shut down, in order (module docstring)."""
        with self._lock:
            first = self.fault is None
            if first:
                self.fault = {
                    "source": getattr(obj, "name", str(obj)),
                    "kind": kind,
                    "message": message,
                    "wall": time.time(),
                }
        if first:
            self.event("fatal", message, source=getattr(obj, "name", ""))
            self.shutdown(f"fatal error of {getattr(obj, 'name', obj)}: {message}", wait=False)

    def shutdown(
        self, reason: str = "shutdown", *, wait: bool = True, timeout: float = 30.0
    ) -> bool:
        """Shut every object down in order; ``wait``: block until done (or ``timeout``)."""
        with self._lock:
            if self._shutdown_thread is None:
                self.shutdown_reason = reason
                self._shutdown_thread = threading.Thread(
                    target=self._shutdown, args=(reason, timeout), name="shutdown", daemon=True
                )
                self._shutdown_thread.start()
        return self.wait_shutdown(timeout) if wait else False

    def _shutdown(self, reason: str, timeout: float) -> None:
        self.event("platform.shutdown", reason, source="manager")
        groups: dict[int, list] = {}
        for obj in self.objects.values():
            groups.setdefault(obj.SHUTDOWN_ORDER, []).append(obj)
        per_group = max(1.0, timeout / max(1, len(groups)))
        for order in sorted(groups):
            objs = groups[order]
            for obj in objs:
                try:
                    obj.start_shutdown(reason)
                except Exception as exc:
                    obj.say(f"start_shutdown failed: {exc}")
            end = time.monotonic() + per_group
            while time.monotonic() < end:
                if all(_complete(o) for o in objs):
                    break
                time.sleep(0.005)
            late = [o.name for o in objs if not _complete(o)]
            if late:
                self.event(
                    "platform.shutdown_timeout",
                    f"not stopped after {per_group:.1f} s: {', '.join(late)}",
                    source="manager",
                )
        self.shutdown_complete.set()

    def wait_shutdown(self, timeout: float = 30.0) -> bool:
        return self.shutdown_complete.wait(timeout)

    def status(self) -> dict:
        """Every object's status and the platform's own."""
        return {
            "platform": {
                "started": self.started_at,
                "simulation": self.simulation,
                "fault": self.fault,
                "shutdown": self.shutdown_reason,
                "done": self.shutdown_complete.is_set(),
                "events": self.event_count,
            },
            "objects": {name: _safe_status(o) for name, o in list(self.objects.items())},
        }


def _complete(obj) -> bool:
    try:
        return obj.is_shutdown_complete() or obj.state in (State.CREATED, State.CONFIGURED)
    except LifecycleError:
        return True


def _safe_status(obj) -> dict:
    try:
        return obj.status()
    except Exception as exc:
        return {"name": obj.name, "error": f"status failed: {exc}"}


def check_sections(data: dict, spec: dict, issues: Issues) -> dict:
    """The reserved sections checked against ``spec`` (section → fields)."""
    out = {}
    for name, fields in spec.items():
        if name in data:
            out[name] = check_table(data[name], fields, name, issues)
    return out


__all__ = ["ObjectManager", "RESERVED", "check_sections", "ConfigError"]
