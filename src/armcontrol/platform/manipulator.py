"""The manipulator objects (the book's ``Manipulator``, ``Puma560``, ``DefaultGripper``).

A :class:`Manipulator` owns its robot (a hardware interface: backend ``simulated`` (a),
``mujoco`` (b) or ``remote`` (c)), its servo loop (:class:`~armcontrol.platform.loop.
ServoLoop`), its servo controller (any armcontrol controller; from the configuration's
``controller`` table, whose keys are those of a job file's ``[controller]``) and its trajectory
generator (:class:`~armcontrol.platform.motion.TrajectoryGenerator`; one is created when the
configuration names none, as the book's ``Puma560`` creates a default one). ``Puma560`` and
``TwoLink`` are manipulators whose arm is fixed; ``Manipulator`` takes ``arm = "..."``, so one
program drives whichever arm the configuration file names (listing 10.1).
"""

from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING

import numpy as np

from ..config.context import BuildContext
from ..config.fields import (
    INVALID,
    AnyTable,
    Choice,
    Field,
    Flag,
    Integer,
    Numbers,
    Real,
    Table,
    Text,
    check_table,
)
from ..config.issues import MISSING, ConfigError, Issues
from .objects import CommandError, PhysicalObject, register_class
from .safety import SAFETY, SafetyConfig

if TYPE_CHECKING:
    from ..control.base import Controller
    from ..model.robot import Robot
    from .hardware.interface import HardwareInterface
    from .loop import ServoLoop
    from .motion import TrajectoryGenerator
    from .robot_server import RobotProcess

BACKENDS = ("simulated", "mujoco", "remote")


def _arm_names() -> list[str]:
    from ..model.arms import ARMS

    return sorted(ARMS)


def build_controller(table: dict, model, path: str, issues: Issues, q0=None):
    """The controller of a ``controller`` table (``type`` and the family's keys, as in a job
    file), or None after recording issues under ``path``."""
    from ..config.controllers import CONTROLLERS
    from ..config.schema import CONTROLLER_COMMON

    if not isinstance(table, dict):
        issues.add(path, table, "must be a table (type = ..., and the family's gains)")
        return None
    before = len(issues)
    head = check_table(
        {"type": table["type"]} if "type" in table else {}, CONTROLLER_COMMON, path, issues
    )
    if head is INVALID or "type" not in head:  # (a table is given: never INVALID)
        return None
    kind = CONTROLLERS[head["type"]]
    spec = dict(CONTROLLER_COMMON) | dict(kind.fields)
    checked = check_table(table, spec, path, issues, what=f"key for {path} type {head['type']!r}")
    if checked is INVALID:
        return None
    nominal = np.zeros(model.n) if q0 is None else np.asarray(q0, dtype=float)
    ctx = BuildContext(
        path, checked, model.n, nominal, issues, checked.get("allow_unstable", False)
    )
    try:
        controller = kind.build(model, ctx)
    except (ValueError, TypeError) as exc:
        issues.add(path, table, str(exc))
        return None
    if len(issues) > before:
        return None
    return controller


SWAP: dict[str, Field] = {
    "max_step": Real(0.5, "largest torque change a swap adds in one sample [N m]", gt=0),
    "blend_time": Real(0.05, "shortest blend of a swap [s]", ge=0),
}
REALTIME = {
    "priority": Integer(
        20,
        "SCHED_FIFO priority of the servo thread and of a robot process the "
        "platform starts (0: do not ask)",
        ge=0,
        le=99,
    ),
    "helper_priority": Integer(
        10,
        "SCHED_FIFO priority of the platform's other threads "
        "(trajectory generator, log writer, program; 0: do not ask)",
        ge=0,
        le=99,
    ),
    "cpu": Integer(None, "the CPU the servo thread is pinned to (default: none)", ge=0),
    "spin": Real(
        None,
        "the servo sleeps until this long before a deadline, then spins [s] (default: "
        "200 µs, at most half the period)",
        ge=0,
    ),
    "switch_interval": Real(
        1e-4, "the interpreter's thread switch interval while running [s]", gt=0
    ),
    "compiled": Flag(
        True,
        "run the servo cycles, and the ticks of a robot process the platform starts, in "
        "compiled code where they can (false: every cycle in Python, for comparison)",
    ),
}

MANIPULATOR = {
    "arm": Choice(_arm_names, MISSING, "the named arm"),
    "arm_options": AnyTable(
        {}, "keyword options of the named arm's constructor (e.g. {friction = false})"
    ),
    "backend": Choice(
        BACKENDS,
        "simulated",
        "the robot: armcontrol's plant (a), MuJoCo (b), a robot in another process (c)",
    ),
    "address": Text(
        None, "host:port of a running robot server (backend remote; default: start one)"
    ),
    "robot_watchdog": Real(0.05, "the watchdog of a robot server the platform starts [s]", gt=0),
    "link_timeout": Real(
        0.1,
        "backend remote: seconds without a packet from the robot after which the link is lost "
        "(more than one servo period)",
        gt=0,
    ),
    "request_timeout": Real(
        1.0, "backend remote: seconds connect and each power or brake request wait [s]", gt=0
    ),
    "q0": Numbers(None, "initial joint positions of a simulated or started robot", ranks=(1,)),
    "rate": Real(1000.0, "servo rate [Hz]", gt=0),
    "substeps": Integer(5, "RK4 steps per servo period of the simulated plant", ge=1),
    "controller": AnyTable(
        None,
        "the servo controller: type = ... and its gains (as in a job "
        "file's [controller]); default computed torque, K_p = 100, K_v = 20",
    ),
    "safety": Table(SAFETY, {}, "limits, fault tolerances and safe actions"),
    "swap": Table(SWAP, {}, "the torque bound of a controller swap"),
    "realtime": Table(REALTIME, {}, "scheduling of the servo thread"),
    "gravity_compensation": AnyTable(
        {},
        "the teach pendant's gravity-compensation mode: damping (K_d ⪰ 0, default 0) and "
        "friction (share of the model's friction compensated, default 0), the keys of the "
        "controller type gravity_compensation",
    ),
    "trajectory_generator": Text(None, "the trajectory generator object (default: one is made)"),
    "read_timeout": Real(None, "longest wait for a new sample in a cycle [s]", ge=0),
}

DEFAULT_CONTROLLER = {"type": "computed_torque", "kp": 100.0, "kv": 20.0}


@register_class("Manipulator")
class Manipulator(PhysicalObject):
    """A robot arm: hardware interface, servo loop, controller, trajectory generator."""

    CONFIG = MANIPULATOR
    SHUTDOWN_ORDER = 30
    #: Set by subclasses whose arm is fixed.
    ARM: str | None = None

    def __init__(self, name: str, manager=None):
        super().__init__(name, manager)
        self.robot: Robot | None = None
        self.controller: Controller | None = None
        self.controller_table: dict | None = None
        self.safety: SafetyConfig | None = None
        self.hw: HardwareInterface | None = None
        self.loop: ServoLoop | None = None
        self.tragen: TrajectoryGenerator | None = None
        self.process: RobotProcess | None = None
        self.q0: np.ndarray | None = None
        self._hardware: HardwareInterface | None = None
        self._done = threading.Event()
        pos = Numbers(None, "a Cartesian tool position [x, y, z] (m)", ranks=(1,), length=3)
        self.add_command(
            "move_to",
            self._cmd_move_to,
            {
                "q": Numbers(None, "a joint goal (n numbers)", ranks=(1,)),
                "position": pos,
                "duration": Real(None, "the move's duration [s]", gt=0),
            },
            "queue a move (joint goal q or tool position)",
            moves=True,
        )
        self.add_command("hold", self._cmd_hold, doc="stop moving and hold", moves=True)
        self.add_command(
            "estop",
            self._cmd_estop,
            {"reason": Text("e-stop command", "why")},
            "e-stop: the safety's estop_action, then every object shuts down",
        )
        self.add_command(
            "set_gains",
            self._cmd_set_gains,
            {"gains": AnyTable(MISSING, "the controller keys to change, e.g. {kp = 50}")},
            "change gains: a new controller built with them, checked by its own checks, swapped "
            "in at a sample boundary (or refused with the reason)",
            moves=True,
        )
        self.add_command(
            "set_controller",
            self._cmd_set_controller,
            {"controller": AnyTable(MISSING, "a controller table: type = ... and its gains")},
            "swap in another controller while moving",
            moves=True,
        )
        self.add_command("gains", self._cmd_gains, doc="the controller's table (type and gains)")
        self.add_command(
            "gravity_compensation",
            self.gravity_compensation,
            {"on": Flag(MISSING, "true: enter the mode; false: leave it")},
            "the teach pendant's mode: τ = Ĝ(q) (+ friction, damping as configured), swapped "
            "in through the blended swap, so the arm may be moved by hand; leaving it brings "
            "the reference to the measured pose and swaps the previous controller back",
            moves=True,
        )
        self.teach: tuple | None = None  # (controller, table) to restore on leaving the mode

    # --- configuration ------------------------------------------------------------------------
    def check_config(self, table: dict, issues: Issues) -> dict:
        table = dict(table)
        if self.ARM is not None:
            if "arm" in table and table["arm"] != self.ARM:
                issues.add(
                    f"{self.name}.arm",
                    table["arm"],
                    f"a {self.class_name} is always the {self.ARM} arm",
                )
            table["arm"] = self.ARM
        out = super().check_config(table, issues)
        if "arm" not in out:
            return out
        from ..model.arms import get

        try:
            robot = get(out["arm"], **out.get("arm_options", {}))
        except Exception as exc:  # an arm that cannot be built, or an unknown option
            issues.add(
                f"{self.name}.arm_options" if out.get("arm_options") else f"{self.name}.arm",
                out.get("arm_options") or out["arm"],
                str(exc),
            )
            return out
        n = robot.n
        if "q0" in out and len(out["q0"]) != n:
            issues.add(f"{self.name}.q0", out["q0"], f"must have {n} entries (one per joint)")
        elif "q0" in out:
            lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
            q0 = np.asarray(out["q0"])
            bad = np.flatnonzero((q0 < lo) | (q0 > hi))
            if bad.size:
                i = int(bad[0])
                issues.add(
                    f"{self.name}.q0",
                    out["q0"],
                    f"q0[{i}] is outside joint {i + 1}'s limits [{lo[i]:g}, {hi[i]:g}]",
                )
        table_c = out.get("controller", DEFAULT_CONTROLLER)
        build_controller(table_c, robot, f"{self.name}.controller", issues, out.get("q0"))
        SafetyConfig.build(out.get("safety", {}), robot, issues, f"{self.name}.safety")
        gc = out.get("gravity_compensation") or {}
        if "type" in gc:
            issues.add(
                f"{self.name}.gravity_compensation.type",
                gc["type"],
                "is always gravity_compensation (give damping and friction only)",
            )
        else:
            ctl = build_controller(
                {"type": "gravity_compensation", **gc},
                robot,
                f"{self.name}.gravity_compensation",
                issues,
                out.get("q0"),
            )
            if ctl is not None:
                self._check_damping(ctl, robot, out, gc, issues)
        if out.get("backend") == "remote" and "address" in out:
            host, _, port = out["address"].rpartition(":")
            if not host or not port.isdigit():
                issues.add(f"{self.name}.address", out["address"], "must be host:port")
        for key in ("link_timeout", "request_timeout"):
            if key in table and key in out and out.get("backend", "simulated") != "remote":
                issues.add(
                    f"{self.name}.{key}",
                    table[key],
                    f"applies to backend 'remote' only (this arm's backend is "
                    f"{out.get('backend', 'simulated')!r})",
                )
        if "link_timeout" in table and "link_timeout" in out:
            period = 1.0 / out.get("rate", 1000.0)
            if out["link_timeout"] <= period:
                issues.add(
                    f"{self.name}.link_timeout",
                    table["link_timeout"],
                    f"must exceed the servo period {period:g} s (rate {1 / period:g} Hz): "
                    "otherwise every cycle would lose the link",
                )
        return out

    def _check_damping(self, ctl, robot, out: dict, gc: dict, issues: Issues) -> None:
        """The sampled damping q̇ₖ₊₁ ≈ (1 − K_d,ii T/M_ii) q̇ₖ diverges for K_d,ii T/M_ii > 2 (a
        light wrist at the servo period): refused at half that, K_d,ii T/M_ii ≥ 1, with M(q₀)."""
        from ..model import inertia

        T = 1.0 / out.get("rate", 1000.0)
        q0 = np.asarray(out["q0"], dtype=float) if "q0" in out else np.zeros(robot.n)
        if self.ARM == "puma560" and "q0" not in out:
            from ..model.arms.puma560 import nominal_configuration

            q0 = nominal_configuration()
        try:
            m = np.diag(inertia(robot, q0))
        except Exception:  # an arm whose dynamics cannot be evaluated: its own issue elsewhere
            return
        ratio = np.diag(ctl.damping) * T / m
        if np.any(ratio >= 1.0):
            i = int(np.argmax(ratio))
            issues.add(
                f"{self.name}.gravity_compensation.damping",
                gc.get("damping"),
                f"K_d,{i + 1}{i + 1} = {ctl.damping[i, i]:g} is too large for joint {i + 1} at "
                f"the servo period {T:g} s: K_d T/M_ii = {ratio[i]:.3g} must be below 1 "
                f"(M_ii = {m[i]:.3g}; the sampled damping diverges at 2); give one damping per "
                "joint, scaled with its inertia",
            )

    def on_configure(self, config: dict) -> None:
        from ..model.arms import get

        self.robot = get(config["arm"], **config.get("arm_options", {}))
        issues = Issues()
        if "q0" in config:
            self.q0 = np.asarray(config["q0"], dtype=float)
        elif config["arm"] == "puma560":
            from ..model.arms.puma560 import nominal_configuration

            self.q0 = nominal_configuration()
        else:
            self.q0 = np.zeros(self.robot.n)
        self.controller_table = dict(config.get("controller") or DEFAULT_CONTROLLER)
        self.controller = build_controller(
            self.controller_table, self.robot, f"{self.name}.controller", issues, self.q0
        )
        self.safety = SafetyConfig.build(
            config.get("safety", {}), self.robot, issues, f"{self.name}.safety"
        )
        if issues:
            raise ConfigError(list(issues))
        self.backend = "simulated" if self.simulation else config.get("backend", "simulated")
        if not config.get("trajectory_generator"):
            self._default_trajectory_generator()

    def _default_trajectory_generator(self):
        """The book's Puma560 makes its own trajectory generator: ``<name>.tragen``."""
        from .motion import TrajectoryGenerator

        tg = TrajectoryGenerator(f"{self.name}.tragen", self.manager)
        tg.configure({})
        tg.default_for = self.name
        if self.manager is not None:
            self.manager.add(tg)
        self.tragen = tg
        tg.attach(self)
        return tg

    def set_servo_control(self, controller, *, table: dict | None = None, **swap) -> None:
        """``setServoControl``: before start, the controller to run; while running, a swap with
        the torque bound (``max_step``, ``blend_time``)."""
        if self.loop is None or not self.loop.running:
            self.controller = controller
            self.controller_table = table
            return
        self.loop.swap(controller, **swap)
        self.controller = controller
        self.controller_table = table

    def set_trajectory_generator(self, tg) -> None:
        """``setTrajectoryGenerator``: ``tg`` drives this arm from now on; a swap while moving
        continues from the last reference sample written."""
        old = self.tragen
        moving = self.loop is not None and self.loop.running
        if old is not None and old is not tg:
            old.detach()
        self.tragen = tg
        tg.attach(self, resume=moving)
        if moving and tg.state.value == "configured":
            tg.start()

    @property
    def helper_priority(self) -> int:
        """SCHED_FIFO priority the platform's other threads ask for (below the servo's)."""
        rt = self.config.get("realtime", {})
        prio = int(rt.get("helper_priority", 10))
        servo = int(rt.get("priority", 20))
        return min(prio, servo - 1) if servo > 0 else 0

    def use_hardware(self, hw) -> None:
        """Drive ``hw`` (any HardwareInterface, e.g. a SimulatedRobot of a plant with a
        disturbance) instead of the configured backend; before start."""
        if self.loop is not None:
            raise RuntimeError(f"{self.name}: use_hardware() must come before start()")
        self._hardware = hw

    # --- lifecycle ------------------------------------------------------------------------------
    def _make_robot(self):
        if self._hardware is not None:
            return self._hardware
        assert self.robot is not None  # configured before start
        T = 1.0 / self.config.get("rate", 1000.0)
        if self.backend == "simulated":
            from ..sim.plants import RigidArm
            from .hardware.simulated import SimulatedRobot

            return SimulatedRobot(
                RigidArm(self.robot), self.q0, period=T, substeps=self.config.get("substeps", 5)
            )
        if self.backend == "mujoco":
            from .hardware.mujoco_robot import MuJoCoRobot

            return MuJoCoRobot(self.robot, self.q0, T)
        from .hardware.remote import RemoteRobot

        address = self.config.get("address")
        if address is None:
            from .robot_server import start_robot_server

            self.process = start_robot_server(
                arm=self.config["arm"],
                rate=1.0 / T,
                q0=self.q0,
                arm_options=dict(self.config.get("arm_options", {})),
                watchdog=self.config.get("robot_watchdog", 0.05),
                python_ticks=not self.config.get("realtime", {}).get("compiled", True),
            )
            address = self.process.address
            self._robot_realtime(self.process.pid)
        if isinstance(address, str):
            host, _, port = address.rpartition(":")
            address = (host, int(port))
        return RemoteRobot(
            address,
            self.robot.n,
            timeout=self.config.get("request_timeout", 1.0),
            link_timeout=self.config.get("link_timeout", 0.1),
        )

    def _robot_realtime(self, pid: int) -> None:
        """Ask for SCHED_FIFO for a robot process this object started (where permitted): the
        robot's clock must not be descheduled any more than the servo loop."""
        import os

        prio = int(self.config.get("realtime", {}).get("priority", 20))
        if prio <= 0 or not hasattr(os, "sched_setscheduler"):
            return
        try:
            os.sched_setscheduler(pid, os.SCHED_FIFO, os.sched_param(prio))
            self.say(f"robot process {pid}: SCHED_FIFO {prio}")
        except OSError as exc:
            self.say(f"robot process {pid}: SCHED_FIFO refused ({exc.strerror or exc})")

    def on_start(self) -> None:
        from .loop import ServoLoop

        rt = self.config.get("realtime", {})
        sw = self.config.get("swap", {})
        assert self.safety is not None  # configured before start
        self.hw = self._make_robot()
        self.hw.connect()
        warm_up(self.hw)
        self.loop = ServoLoop(
            self.hw,
            self.controller,
            self.robot,
            self.safety,
            self.config.get("rate", 1000.0),
            spin=rt.get("spin"),
            priority=rt.get("priority", 20),
            cpu=rt.get("cpu"),
            switch_interval=rt.get("switch_interval", 1e-4),
            swap_max_step=sw.get("max_step", 0.5),
            swap_blend_time=sw.get("blend_time", 0.05),
            read_timeout=self.config.get("read_timeout"),
            batch=rt.get("compiled", True),
            on_event=self._on_event,
            on_end=self._on_end,
            name=self.name,
        )
        if self.tragen is None:
            self._default_trajectory_generator()
        assert self.tragen is not None
        first = self.hw.read(timeout=1.0)
        warm_up_motion(self.robot, np.array(first.q, dtype=float))
        # the teach pendant's law, compiled (or loaded) now: never while the loop runs
        self.gravity_compensation_controller()[0].compiled().compile()
        self.tragen.reset(np.array(first.q, dtype=float))
        self.loop.start()
        if not self.loop.started.wait(10.0) and not self.loop.done.is_set():
            raise RuntimeError(f"{self.name}: the servo loop did not start")
        if self.tragen.state.value == "configured":
            self.tragen.start()

    def _on_event(self, kind: str, message: str, t) -> None:
        if self.manager is not None:
            self.manager.event(kind, message, source=self.name, t=t)

    def _on_end(self, fault) -> None:
        self._done.set()
        if fault is not None:
            self.fail(fault.message, kind=fault.kind)

    def on_shutdown(self, reason: str) -> None:
        if self.tragen is not None:
            self.tragen.on_shutdown(reason)
        if self.loop is not None:
            self.loop.stop(reason or "shutdown")

    def shutdown_done(self) -> bool:
        if self.loop is not None and not self.loop.done.is_set():
            return False
        if self.hw is not None:
            try:
                self.hw.disconnect()
            except Exception:
                pass
            self.hw = None
        if self.process is not None:
            try:
                self.process.terminate()
            except Exception:
                pass
            self.process = None
        return True

    # --- commands -------------------------------------------------------------------------------
    def _require_tg(self):
        if self.tragen is None:
            raise CommandError(f"{self.name} has no trajectory generator")
        return self.tragen

    def move_to(self, q=None, *, position=None, duration=None):
        return self._require_tg().move_to(q, position=position, duration=duration)

    def wait(self, timeout: float = 60.0) -> bool:
        return self._require_tg().wait(timeout)

    def inject(self, fault: str, **arguments) -> None:
        """Ask the robot to inject a fault (backend c's ``RemoteRobot.inject``: dropout, stuck,
        nan, late, exit), from the servo thread at a sample boundary."""
        if self.hw is None or not hasattr(self.hw, "inject"):
            raise CommandError(f"{self.name}'s robot ({self.backend}) cannot inject faults")
        assert self.loop is not None  # (it runs while there is a robot)
        self.loop.run_in_loop(lambda: self.hw.inject(fault, **arguments))

    def estop(self, reason: str = "e-stop command") -> None:
        if self.loop is not None:
            self.loop.estop(reason)

    def _cmd_move_to(self, q=None, position=None, duration=None):
        return {"goal": self.move_to(q, position=position, duration=duration).tolist()}

    def _cmd_hold(self):
        self._require_tg().stop()
        return {"holding": True}

    def _cmd_estop(self, reason="e-stop command"):
        self.estop(reason)
        return {"estop": True}

    def _cmd_gains(self):
        return {"controller": self.controller_table, "class": type(self.controller).__name__}

    def _cmd_set_gains(self, gains: dict):
        if self.controller_table is None:
            raise CommandError(
                f"{self.name}'s controller ({type(self.controller).__name__}) was not built from "
                "a table: its gains cannot be changed by name"
            )
        table = dict(self.controller_table) | dict(gains)
        if "type" in gains and gains["type"] != self.controller_table.get("type"):
            raise CommandError("set_gains keeps the controller family; use set_controller")
        return self._swap_table(table)

    def _cmd_set_controller(self, controller: dict):
        return self._swap_table(dict(controller))

    def _swap_table(self, table: dict):
        issues = Issues()
        new = build_controller(table, self.robot, f"{self.name}.controller", issues, self.q0)
        if new is None:
            raise CommandError("refused: " + "; ".join(str(i) for i in issues))
        try:
            self.set_servo_control(new, table=table)
        except RuntimeError as exc:
            raise CommandError(f"refused: {exc}") from None
        return {"controller": table}

    def scenery(self) -> dict | None:
        """The workspace box and the virtual walls the safety checks, as the ``safety`` table
        spells them (``workspace = {min, max}`` or None, ``walls = [{normal, offset}]``, n
        normalised: the allowed side is nᵀx + d₀ ≥ 0), for the status and the page."""
        s = self.safety
        if s is None:
            return None
        cached = getattr(self, "_scenery", None)
        if cached is not None and cached[0] is s:
            return cached[1]
        box = None
        if s.box_min is not None and s.box_max is not None:
            box = {"min": s.box_min.tolist(), "max": s.box_max.tolist()}
        walls = [{"normal": w[:3].tolist(), "offset": float(w[3])} for w in s.walls]
        self._scenery = (s, {"workspace": box, "walls": walls})
        return self._scenery[1]

    # --- gravity compensation (the teach pendant) ----------------------------------------------
    def gravity_compensation_controller(self):
        """The configured :class:`~armcontrol.control.gravity_compensation.
        GravityCompensation` and its table."""
        table = {"type": "gravity_compensation", **(self.config.get("gravity_compensation") or {})}
        issues = Issues()
        ctl = build_controller(table, self.robot, f"{self.name}.gravity_compensation", issues)
        if ctl is None:  # checked at configure: only a changed model could get here
            raise CommandError("; ".join(str(i) for i in issues))
        return ctl, table

    def gravity_compensation(self, on: bool, settle: float = 0.3, timeout: float = 10.0):
        """Enter (``on``) or leave the gravity-compensation mode.

        Entering: the motion queue is cleared (the reference rests), the previous controller
        saved, τ = Ĝ(q) + c_f F̂(q̇) − K_d q̇ swapped in at a sample boundary through the
        blended swap. Leaving: the reference moves to the measured pose in ``settle`` s (the
        controller ignores it meanwhile), then the saved controller is swapped back, so the
        arm stays where it was put instead of springing back."""
        if self.loop is None or not self.loop.running:
            raise CommandError(f"{self.name}: gravity compensation needs the servo loop running")
        tg = self._require_tg()
        if bool(on) == (self.teach is not None):
            return {"gravity_compensation": bool(on), "changed": False}
        if on:
            ctl, table = self.gravity_compensation_controller()
            saved = (self.controller, self.controller_table)
            tg.stop()
            self._swap(ctl, table)
            self.teach = saved
            return {"gravity_compensation": True, "changed": True, "controller": table}
        last = self.loop.last
        tg.stop()
        if last is not None:
            tg.move_to(np.array(last.q, dtype=float), duration=float(settle))
            if not tg.wait(timeout):
                raise CommandError(
                    f"{self.name}: the reference did not reach the measured pose in {timeout} s"
                )
        assert self.teach is not None  # (on == False and the mode is on)
        controller, table = self.teach
        self._swap(controller, table)
        self.teach = None
        return {"gravity_compensation": False, "changed": True, "controller": table}

    def _swap(self, controller, table) -> None:
        try:
            self.set_servo_control(controller, table=table)
        except RuntimeError as exc:
            raise CommandError(f"refused: {exc}") from None

    def extra_status(self) -> dict:
        out = dict(
            arm=None if self.robot is None else self.robot.name,
            backend=getattr(self, "backend", None),
            controller=self.controller_table,
            trajectory_generator=None if self.tragen is None else self.tragen.name,
            safety=self.scenery(),
            gravity_compensation=self.teach is not None,
        )
        if self.loop is not None:
            out["servo"] = self.loop.status()
        if self.hw is not None and hasattr(self.hw, "round_trip"):
            try:
                out["round_trip"] = self.hw.round_trip()
            except Exception:
                pass
        return out


@register_class("Puma560")
class Puma560(Manipulator):
    """The PUMA 560 (app. C; 6 joints)."""

    ARM = "puma560"


@register_class("TwoLink")
class TwoLink(Manipulator):
    """The planar two-link arm of ex. 3.2-2."""

    ARM = "two_link"


def warm_up(hw) -> None:
    """Compile (or load) what a backend runs on its first write, before the servo loop starts:
    the plant's kernels of a stepped backend (``PlantKernels.compile``; nothing is compiled
    per process after that, see ``PlantKernels.step``)."""
    plant = getattr(hw, "plant", None)
    if plant is not None and hasattr(plant, "_kernels"):
        plant._kernels().compile()


def warm_up_motion(robot, q) -> None:
    """Load what a first move loads (the kinematics kernels of the inverse kinematics, the
    planner's polynomials) before the servo loop runs: loading compiled code from the disk
    cache holds the interpreter for tens of milliseconds, which the first move must not do
    while the loop runs."""
    from ..model.inverse_kinematics import damped_least_squares_ik
    from ..model.kinematics import fkine, fkine_path, jacobian
    from ..trajectory.quintic import QuinticViaPoints
    from .motion import sample_block

    try:
        q = np.asarray(q, dtype=float)
        jacobian(robot, q)
        fkine_path(robot, q[None])
        damped_least_squares_ik(robot, fkine(robot, q)[:3, 3], q, max_iterations=2)
        traj = QuinticViaPoints.create([0.0, 1.0], [q, q])
        sample_block(traj, np.linspace(0.0, 1.0, 4))
    except Exception:
        pass


GRIPPER = {
    "manipulator": Text(None, "the arm it is mounted on"),
    "delay": Real(0.2, "time an open or close takes [s]", ge=0),
}


@register_class("DefaultGripper")
class DefaultGripper(PhysicalObject):
    """Two digital outputs, open and close (the book's ``DefaultGripper``). Here the outputs
    are simulated: the gripper's state and every change are events of the log."""

    CONFIG = GRIPPER
    SHUTDOWN_ORDER = 20

    def __init__(self, name: str, manager=None):
        super().__init__(name, manager)
        self.outputs = {"open": False, "close": False}
        self.position = "relaxed"
        self.add_command("open", self.open, doc="open the gripper", moves=True)
        self.add_command("close", self.close, doc="close the gripper", moves=True)
        self.add_command("relax", self.relax, doc="both outputs off", moves=True)

    def _set(self, open_: bool, close: bool, what: str) -> dict:
        self.outputs = {"open": open_, "close": close}
        time.sleep(float(self.config.get("delay", 0.2)))
        self.position = what
        if self.manager is not None:
            arm = self.manager.objects.get(self.config.get("manipulator") or "")
            t = None if arm is None or arm.loop is None else arm.loop.cycle_index * arm.loop.T
            self.manager.event(f"gripper.{what}", f"{self.name} {what}", source=self.name, t=t)
        return {"gripper": what}

    def step_duration(self, command: str) -> float:
        """Servo time [s] a program step of ``command`` takes (the program's next step is
        due after it): the delay of an open, close or relax."""
        return float(self.config.get("delay", 0.2)) if command in self.commands else 0.0

    def open(self) -> dict:
        return self._set(True, False, "open")

    def close(self) -> dict:
        return self._set(False, True, "closed")

    def relax(self) -> dict:
        return self._set(False, False, "relaxed")

    def extra_status(self) -> dict:
        return {"position": self.position, "outputs": dict(self.outputs)}


__all__ = [
    "BACKENDS",
    "DefaultGripper",
    "Manipulator",
    "Puma560",
    "TwoLink",
    "build_controller",
    "warm_up",
]
