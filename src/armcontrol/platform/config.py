"""The platform's configuration file: objects, the ``[platform]`` settings, a ``[program]``.

One TOML file describes a run (the book's ``rp.cfg``, table 10.3.5's settings; syntax
[inferred], see notes-ch9-10-app.md §3)::

    [platform]
    log = "run.mcap"                     # optional; --log overrides
    control_socket = { port = 0 }        # 127.0.0.1, a free port; the token is printed

    [leader]
    class = "Puma560"                    # or Manipulator with arm = "..."
    backend = "simulated"                # simulated (a), mujoco (b), remote (c)
    controller = { type = "computed_torque", kp = 100, kv = 20 }
    safety = { torque_limit = 200, action = "damped_stop" }

    [gripper]
    class = "DefaultGripper"
    manipulator = "leader"

    [program]
    steps = [
      { object = "leader", command = "move_to", args = { position = [0.3, 0.2, 0.1] } },
      { object = "gripper", command = "close" },
    ]

Everything is checked before anything moves (:func:`build_platform`): every object's keys,
gains (by the controller's own checks), limits, the references between objects, and the
program: each step's object, command and arguments, and each Cartesian goal's inverse
kinematics from the goals before it. A :class:`~armcontrol.config.issues.ConfigError` lists
every problem, each with the field (``program.steps[2].args.position``) and the value.
"""

from __future__ import annotations

import sys
import threading
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..config.fields import INVALID, AnyTable, Field, Flag, Integer, Real, Table, Text, check_table
from ..config.issues import ConfigError, Issue, Issues
from . import log as _log  # noqa: F401  (every module the run needs, loaded before it starts)
from . import manipulator as _manipulator  # noqa: F401
from . import motion as _motion  # noqa: F401
from .loop import boosted
from .manager import ObjectManager

SOCKET = {
    "enabled": Flag(True, "serve the control socket"),
    "host": Text("127.0.0.1", "address to bind (loopback unless allow_remote)"),
    "port": Integer(0, "port (0: any free one)", ge=0, le=65535),
    "allow_remote": Flag(False, "allow a non-loopback host"),
}

PLATFORM = {
    "log": Text(None, "the MCAP log file", suffixes=(".mcap",)),
    "flush_interval": Real(0.1, "the log is flushed this often [s]", gt=0),
    "fsync": Flag(False, "force every log flush to the disk"),
    "control_socket": Table(SOCKET, {}, "the control socket"),
    "duration": Real(None, "stop after this long [s] (after the program, if any)", gt=0),
    "step_timeout": Real(120.0, "the longest a program step may take [s]", gt=0),
    "program_start": Real(
        0.5,
        "servo time [s] the program's first step is due at (its steps' times follow from it)",
        ge=0,
    ),
    "title": Text(None, "a name for the run"),
}


#: Servo time [s] the program's first step is due at (``platform.program_start``).
PROGRAM_START = 0.5


class Steps(Field):
    """The ``[program]`` steps: a list of tables (checked against the objects later)."""

    def check(self, value, path, issues):
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            issues.add(
                path, value, "must be a list of tables {object, command, args} or {sleep = seconds}"
            )
            return INVALID
        return [dict(v) for v in value]


PROGRAM: dict[str, Field] = {"steps": Steps([], "the steps, run in order")}
STEP = {
    "object": Text(None, "the object"),
    "command": Text(None, "its command"),
    "args": AnyTable({}, "the command's arguments"),
    "wait": Flag(True, "wait until the object's motion is done before the next step"),
    "sleep": Real(None, "pause [s]", ge=0),
}


@dataclass
class Platform:
    """A checked platform run: its objects (configured, not started), settings and program."""

    manager: ObjectManager
    settings: dict
    program: list[dict] = field(default_factory=list)
    source: str | None = None
    config: dict = field(default_factory=dict)

    def start(self) -> Platform:
        """Start every object (the robots connect, the servo loops run), the generators held
        for the program's first step (:func:`hold_for_program`)."""
        hold_for_program(self)
        self.manager.start()
        return self

    def run_program(self, *, quiet: bool = True) -> int:
        """Run the ``[program]`` steps; 0 done, 1 a step failed or a fault stopped it."""
        with boosted(self.helper_priority):
            return run_program(self, threading.Event(), quiet=quiet)

    @property
    def helper_priority(self) -> int:
        """The lowest helper priority of the manipulators (0: none asks for real time)."""
        from .manipulator import Manipulator

        return min([a.helper_priority for a in self.manager.of(Manipulator)] or [0])

    def shutdown(self, reason: str = "done", timeout: float = 30.0) -> bool:
        """Shut every object down in order (waits at most ``timeout``)."""
        return self.manager.shutdown(reason, timeout=timeout)

    @property
    def fault(self) -> dict | None:
        return self.manager.fault

    def __enter__(self) -> Platform:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.shutdown("the program ended" if exc[0] is None else f"error: {exc[1]}")


def load_toml(path) -> dict:
    """The TOML document of ``path``, or a ConfigError naming the file and the syntax error."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            return tomllib.load(f)
    except OSError as exc:
        raise ConfigError(
            [Issue("(file)", str(p), f"cannot be read: {exc.strerror}")], str(p)
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError([Issue("(file)", str(p), f"is not valid TOML: {exc}")], str(p)) from None


def build_platform(
    data: dict, *, simulation: bool = False, log: str | None = None, source: str | None = None
) -> Platform:
    """Check ``data`` and build its objects (configured, nothing started, nothing moving).

    ``simulation`` puts every physical object on backend (a) (``--simulation``); ``log``
    overrides ``platform.log`` (``--log``). Raises ConfigError listing every problem.
    """
    issues = Issues()
    settings = check_table(data.get("platform", {}), PLATFORM, "platform", issues)
    prog = check_table(data.get("program", {}), PROGRAM, "program", issues)
    settings = {} if settings is INVALID else settings
    prog = {} if prog is INVALID else prog
    manager: ObjectManager | None = None
    try:
        manager = ObjectManager.from_config(data, simulation=simulation, source=source)
    except ConfigError as exc:
        issues.extend(exc.issues)
    if log is not None:
        settings["log"] = log
    from .manipulator import Manipulator

    if manager is not None and not manager.of(Manipulator):
        issues.add(
            "(objects)",
            list(data),
            "the configuration names no manipulator (a table "
            'with class = "Puma560", "TwoLink" or "Manipulator")',
        )
    steps = []
    if manager is not None:
        steps = _check_program(prog.get("steps", []), manager, issues)
    if issues:
        raise ConfigError(list(issues), source)
    assert manager is not None  # (its failure is an issue)
    if settings.get("log"):
        from .log import DataLogger

        logger = DataLogger("log", manager)
        logger.configure(
            {
                "path": settings["log"],
                "flush_interval": settings.get("flush_interval", 0.1),
                "fsync": settings.get("fsync", False),
            }
        )
        logger.config_data = data
        manager.add(logger)
    return Platform(manager, settings, steps, source, data)


def load_platform(path, *, simulation: bool = False, log: str | None = None) -> Platform:
    """:func:`build_platform` of a TOML file."""
    return build_platform(load_toml(path), simulation=simulation, log=log, source=str(path))


def _check_program(steps: list[dict], manager: ObjectManager, issues: Issues) -> list[dict]:
    """Each step's object, command and arguments; Cartesian goals solved in order."""
    from .manipulator import Manipulator
    from .motion import TrajectoryGenerator

    out = []
    goals: dict[str, np.ndarray] = {}
    for k, raw in enumerate(steps):
        path = f"program.steps[{k}]"
        step = check_table(raw, STEP, path, issues)
        if step is INVALID:
            continue
        if "sleep" in step and "object" not in step:
            out.append(step)
            continue
        if "object" not in step or "command" not in step:
            issues.add(path, raw, "needs object and command (or sleep = seconds)")
            continue
        name, cmd = step["object"], step["command"]
        if name not in manager.objects:
            issues.add(
                f"{path}.object", name, f"no such object; objects: {', '.join(manager.objects)}"
            )
            continue
        obj = manager.objects[name]
        if cmd not in obj.commands:
            issues.add(
                f"{path}.command",
                cmd,
                f"{name} has no such command; its commands: {', '.join(obj.commands)}",
            )
            continue
        if not isinstance(step.get("args", {}), dict):
            issues.add(f"{path}.args", step.get("args"), "must be a table")
            continue
        args = check_table(
            step.get("args", {}),
            obj.commands[cmd].arguments,
            f"{path}.args",
            issues,
            what="argument",
        )
        if args is INVALID:
            continue
        if cmd == "move_to":
            arm = obj if isinstance(obj, Manipulator) else None
            if isinstance(obj, TrajectoryGenerator):
                arm = _arm_of(obj, manager)
            if arm is not None:
                _check_goal(arm, args, goals, f"{path}.args", issues)
        step["args"] = args
        out.append(step)
    return out


def _arm_of(tg, manager):
    from .manipulator import Manipulator

    name = tg.config.get("manipulator")
    if name:
        return manager.objects.get(name)
    for arm in manager.of(Manipulator):
        if arm.config.get("trajectory_generator") == tg.name:
            return arm
    return None


def _check_goal(arm, args: dict, goals: dict, path: str, issues: Issues) -> None:
    """A move's goal: joint limits, or the inverse kinematics of a position from the goal before
    it (as the generator will solve it)."""
    robot = arm.robot
    q_prev = goals.get(arm.name, arm.q0)
    if ("q" in args) == ("position" in args):
        issues.add(path, args, "give exactly one of q (a joint goal) or position (x, y, z)")
        return
    if "q" in args:
        q = np.asarray(args["q"], dtype=float)
        if q.shape != (robot.n,):
            issues.add(f"{path}.q", args["q"], f"must have {robot.n} entries")
            return
        lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
        bad = np.flatnonzero((q < lo) | (q > hi))
        if bad.size:
            i = int(bad[0])
            issues.add(
                f"{path}.q",
                args["q"],
                f"q[{i}] is outside joint {i + 1}'s limits [{lo[i]:g}, {hi[i]:g}]",
            )
            return
        goals[arm.name] = q
        return
    from ..model.inverse_kinematics import damped_least_squares_ik

    sol = damped_least_squares_ik(robot, np.asarray(args["position"]), q_prev, tolerance=1e-9)
    if not sol.converged:
        issues.add(
            f"{path}.position",
            args["position"],
            f"not reachable by {arm.name} from the previous goal (inverse kinematics "
            f"residual {sol.residual:.3g} m)",
        )
        return
    goals[arm.name] = sol.q


def run_program(plat, stop: threading.Event, quiet: bool = False) -> int:
    """Run the ``[program]`` steps (:func:`run_steps`) with every trajectory generator a step
    moves held to the program's time (:meth:`TrajectoryGenerator.hold_until`: no hold
    reference written past the next step's time while the program has not queued it)."""
    generators = hold_for_program(plat)
    try:
        return run_steps(plat, stop, quiet, generators)
    finally:
        for tg in generators:
            tg.hold_until(None)


def hold_for_program(plat) -> list:
    """Hold every trajectory generator a program step moves to the program's first step time
    (``platform.program_start``), before the servo loops start when called before
    :meth:`ObjectManager.start`: however long the start takes, the generators then cannot
    write a hold past the first step's time before the program has queued it. Returns them."""
    manager = plat.manager
    generators: list = []
    for step in plat.program:
        if "object" in step:
            tg = _generator_of(manager.objects[step["object"]], step["command"])
            if tg is not None and tg not in generators:
                generators.append(tg)
    P0 = float(plat.settings.get("program_start", PROGRAM_START))
    for tg in generators:
        tg.hold_until(P0)
    return generators


def run_steps(plat, stop: threading.Event, quiet: bool = False, generators=()) -> int:
    """Run the ``[program]`` steps on the program's clock; 1 if a step failed or a fault
    stopped the run.

    The program's time P is servo time [s] (the first manipulator's samples), starting at
    ``platform.program_start``. A motion step (``move_to``/``move_via`` of a manipulator or a
    trajectory generator) is queued due at P (:meth:`TrajectoryGenerator.group`): the
    reference holds until the sample at P and the motion starts there; with ``wait`` (the
    default) the next step's time is the motion's planned end, else P (then the motions of
    consecutive steps are one group: ``blend`` passes their intermediate goals). Any other step
    is done when the servo has run the sample at P, and P advances by the object's
    ``step_duration`` (a gripper's delay) and the step's ``sleep``; a motion step that follows
    it is queued first, due when it ends. So the reference as a function of servo time is
    the program's alone, whenever the threads run; a step that comes too late to be queued
    before its time starts at the first sample the generator has not yet written, and the
    generator records a ``program.late`` event (the rest of the timeline then follows).
    """
    manager = plat.manager
    timeout = plat.settings.get("step_timeout", 120.0)
    steps = plat.program
    clock = _program_clock(manager)
    P = float(plat.settings.get("program_start", PROGRAM_START))
    used: list = []
    queued: dict[int, list] = {}  # motion steps queued ahead (index → their goals)

    def fatal(obj, message: str) -> int:
        if manager.fault is None:
            manager.fatal(obj, message, "program")
        for tg in used:
            tg.stop()
        return 1

    def stopped() -> bool:
        return stop.is_set() or manager.fault is not None

    def refused(k: int, obj, exc: Exception) -> int:
        if not quiet:
            say(f"armcontrol platform: step {k} refused: {exc}", sys.stderr)
        return fatal(obj, f"program step {k} refused: {exc}")

    def queue_motion(k: int, at: float) -> list:
        step = steps[k]
        obj = manager.objects[step["object"]]
        tg = _generator_of(obj, step["command"])
        if tg not in used:
            used.append(tg)
        if not quiet:
            say(f"step {k}: {obj.name}.{step['command']}({step.get('args') or ''}) at {at:.3f} s")
        with tg.group(at) as goals:
            obj.call(step["command"], step.get("args") or {})
        return goals

    def is_motion(k: int) -> bool:
        return _generator_of(manager.objects[steps[k]["object"]], steps[k]["command"]) is not None

    def hold_to_next_motion(j: int, at: float) -> None:
        """Step j is due at ``at``: the generators may hold up to the next motion step's time
        (no motion can be due before it), or without limit when none follows."""
        while j < len(steps) and not ("object" in steps[j] and is_motion(j)):
            st = steps[j]
            if "object" in st and st.get("wait", True):
                obj = manager.objects[st["object"]]
                at += float(getattr(obj, "step_duration", lambda c: 0.0)(st["command"]))
            at += st.get("sleep", 0.0)
            j += 1
        for g in generators:
            g.hold_until(None if j >= len(steps) else max(at, g.horizon or 0.0))

    def wait_until(done, limit: float) -> bool:
        end = time.monotonic() + limit
        while not done():
            if stopped() or time.monotonic() > end or (clock is not None and clock.done.is_set()):
                return False
            time.sleep(0.002)
        return True

    def servo_reached(at: float) -> bool:
        return clock is None or (clock.cycle_index - 1) * clock.T >= at - 1e-9

    def lead(at: float) -> float:  # wall seconds the servo still needs to reach ``at``
        return 0.0 if clock is None else max(0.0, at - clock.cycle_index * clock.T)

    group_at = None  # the program time of the open group of motion steps without wait
    for k, step in enumerate(steps):
        if stopped():
            return 1
        if "object" not in step:
            P += step.get("sleep", 0.0)
            group_at = None
            continue
        obj = manager.objects[step["object"]]
        tg = _generator_of(obj, step["command"])
        if tg is not None:
            at = P if group_at is None else group_at
            try:
                goals = queued.pop(k) if k in queued else queue_motion(k, at)
            except Exception as exc:
                return refused(k, obj, exc)
            if step.get("wait", True):
                group_at = None
                ok = wait_until(
                    lambda goals=goals: all(g.end is not None for g in goals), timeout + lead(at)
                )
                if not ok:
                    return 1 if stopped() else fatal(obj, f"program step {k} was not planned")
                P = max([P] + [g.end for g in goals])
                hold_to_next_motion(k + 1, P + step.get("sleep", 0.0))
            else:
                group_at = at
        else:
            group_at = None
            duration = 0.0
            if step.get("wait", True):
                duration = float(getattr(obj, "step_duration", lambda c: 0.0)(step["command"]))
            after = P + duration + step.get("sleep", 0.0)
            nxt = k + 1
            while nxt < len(steps) and "object" not in steps[nxt]:
                after += steps[nxt].get("sleep", 0.0)
                nxt += 1
            # the motion steps that follow (one group: up to the first that waits) are queued
            # now (before the generator has written past their time), due when this
            # step ends
            while nxt < len(steps) and "object" in steps[nxt] and is_motion(nxt):
                try:
                    queued[nxt] = queue_motion(nxt, after)
                except Exception as exc:
                    return refused(nxt, manager.objects[steps[nxt]["object"]], exc)
                if steps[nxt].get("wait", True):
                    break
                nxt += 1
            hold_to_next_motion(nxt, after)
            if not wait_until(lambda at=P: servo_reached(at), timeout + lead(P)):
                return 1 if stopped() else fatal(obj, f"program step {k}: the servo stopped")
            if not quiet:
                say(f"step {k}: {obj.name}.{step['command']}({step.get('args') or ''})")
            try:
                obj.call(step["command"], step.get("args") or {})
            except Exception as exc:
                return refused(k, obj, exc)
            if (
                step.get("wait", True)
                and hasattr(obj, "wait")
                and step["command"].startswith("move")
                and not obj.wait(timeout)
            ):
                return (
                    1
                    if stopped()
                    else fatal(obj, f"program step {k} did not finish in {timeout:g} s")
                )
            P += duration
        P += step.get("sleep", 0.0)
    for g in generators:  # no step follows: the generators hold without limit
        g.hold_until(None)
    # the program ends when its last motion has been run
    for tg in used:
        if not tg.wait(timeout + lead(P)):
            return (
                1
                if stopped()
                else fatal(tg, f"the program's motions did not finish in {timeout:g} s")
            )
    if not wait_until(lambda at=P: servo_reached(at), timeout + lead(P)):
        return 1
    return 0


def _generator_of(obj, command: str):
    """The trajectory generator a program step's motion command queues on, or None."""
    from .manipulator import Manipulator
    from .motion import TrajectoryGenerator

    if isinstance(obj, TrajectoryGenerator) and command in ("move_to", "move_via"):
        return obj
    if isinstance(obj, Manipulator) and command == "move_to":
        return obj.tragen
    return None


def _program_clock(manager):
    """The servo loop whose samples are the program's time (the first manipulator's)."""
    from .manipulator import Manipulator

    for arm in manager.of(Manipulator):
        if arm.loop is not None:
            return arm.loop
    return None


def say(text: str, stream=None) -> None:
    print(text, file=stream or sys.stdout, flush=True)


__all__ = ["PLATFORM", "Platform", "build_platform", "load_platform", "load_toml", "run_program"]
