"""The robot in another process (backend c): its command line and its subprocess.

``armcontrol robot-server --arm puma560`` (or ``python -m armcontrol.platform.robot_server``)
serves a simulated robot of the named arm (or of any Plant a ``--plant MODULE:FUNCTION``
returns) over a loopback UDP socket, in real time at ``--rate`` (1 kHz by default), with a
watchdog, fault injection for tests, and the protocol of
:mod:`~armcontrol.platform.hardware.protocol`; the server itself is
:class:`~armcontrol.platform.hardware.socket_robot.RobotServer` (its docstring says what it
does each tick). It prints ``listening on HOST:PORT`` once it is ready (``--port 0``: an
ephemeral port) and stops on SIGTERM or SIGINT, powering off and saying BYE to its client.

:func:`start_robot_server` starts it as a subprocess and returns a :class:`RobotProcess` once
the listening line is out. This module imports only the standard library at import time, so
``armcontrol --help`` stays fast.
"""

from __future__ import annotations

import argparse
import ast
import re
import signal
import subprocess
import sys
import threading
import time
from collections import deque

LISTENING = re.compile(r"listening on (\S+):(\d+)")


def _literal(text: str):
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def parse_options(items) -> dict:
    """``["friction=false", "variant='consistent'"]`` → ``{"friction": False, …}``."""
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or not key.strip().isidentifier():
            raise ValueError(f"an arm option must read KEY=VALUE, got {item!r}")
        out[key.strip()] = _literal(value.strip())
    return out


def _vector(text: str, n: int, name: str):
    import numpy as np

    try:
        v = np.array([float(x) for x in text.replace(",", " ").split()])
    except ValueError:
        raise ValueError(f"--{name} must be {n} numbers, got {text!r}") from None
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ValueError(f"--{name} must be {n} finite numbers, got {text!r}")
    return v


def _add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--arm", default="puma560", help="the named arm (default puma560)")
    p.add_argument(
        "--arm-option", action="append", metavar="KEY=VALUE",
        help="an option of the arm's constructor, e.g. friction=false (repeatable)",
    )  # fmt: skip
    p.add_argument(
        "--plant", metavar="MODULE:FUNCTION",
        help="a function returning any armcontrol Plant (called with the arm options)",
    )  # fmt: skip
    p.add_argument("--q0", help="initial joint positions, n numbers (default: nominal or zeros)")
    p.add_argument("--rate", type=float, default=1000.0, help="robot rate [Hz] (default 1000)")
    p.add_argument("--substeps", type=int, default=5, help="RK4 steps per period (default 5)")
    p.add_argument(
        "--watchdog", type=float, default=0.05,
        help="seconds without a command before power off, brakes on (default 0.05; 0: none)",
    )  # fmt: skip
    p.add_argument(
        "--spin", type=float, default=2e-4,
        help="seconds before each deadline spent polling, not sleeping (default 0.0002)",
    )  # fmt: skip
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (loopback)")
    p.add_argument("--port", type=int, default=0, help="UDP port (0: an ephemeral port, printed)")
    p.add_argument(
        "--allow-remote", action="store_true", help="accept a --host that is not loopback"
    )
    p.add_argument("--duration", type=float, help="stop after this many seconds")
    p.add_argument(
        "--python-ticks", action="store_true",
        help="every tick in Python (the compiled ticks off; for comparison)",
    )  # fmt: skip
    p.add_argument(
        "--priority", type=int, default=0,
        help="SCHED_FIFO priority 1-99 of the server's thread where permitted (Linux; "
        "default 0: the ordinary scheduler)",
    )  # fmt: skip


def check_priority(priority) -> int:
    """A SCHED_FIFO priority: a whole number 0 (none) … 99 (ValueError naming the value)."""
    if isinstance(priority, bool) or int(priority) != priority or not 0 <= priority <= 99:
        raise ValueError(f"--priority must be a whole number from 0 to 99, got {priority!r}")
    return int(priority)


def set_priority(priority: int) -> str:
    """Ask SCHED_FIFO ``priority`` for the calling thread, as the servo loop does; what was
    granted ("SCHED_OTHER …" when refused or not asked for)."""
    import os

    if priority <= 0 or not hasattr(os, "sched_setscheduler"):
        return "SCHED_OTHER"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        return f"SCHED_FIFO {priority}"
    except OSError as exc:
        return f"SCHED_OTHER (SCHED_FIFO {priority} refused: {exc.strerror or exc})"


def run(args: argparse.Namespace) -> int:
    """Serve the robot the parsed options describe; 0 on a clean stop, 2 on bad options."""
    import numpy as np

    from .hardware.simulated import SimulatedRobot
    from .hardware.socket_robot import RobotServer, build_plant, default_q0

    try:
        if not (np.isfinite(args.rate) and args.rate > 0):
            raise ValueError(f"--rate must be a positive number of Hz, got {args.rate!r}")
        priority = check_priority(getattr(args, "priority", 0))
        plant, info = build_plant(args.arm, parse_options(args.arm_option), args.plant)
        name = info["arm"]
        q0 = default_q0(plant) if args.q0 is None else _vector(args.q0, plant.n, "q0")
        robot = SimulatedRobot(plant, q0, period=1.0 / args.rate, substeps=args.substeps)
        server = RobotServer(
            robot, host=args.host, port=args.port, watchdog=args.watchdog, spin=args.spin,
            allow_remote=args.allow_remote, name=name, info=info,
            compiled=not getattr(args, "python_ticks", False),
        )  # fmt: skip
        host, port = server.open()
    except (ValueError, TypeError, OSError, ImportError, AttributeError) as exc:
        print(f"armcontrol robot-server: {exc}", file=sys.stderr)
        return 2
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: server.stop())
    scheduler = set_priority(priority)
    print(
        f"armcontrol robot server ({name}, {robot.n} joints, {robot.command_interface}, "
        f"{args.rate:g} Hz, watchdog {args.watchdog:g} s, {scheduler}): listening on "
        f"{host}:{port}",
        flush=True,
    )
    try:
        server.serve(args.duration)
    finally:
        server.close()
        print(
            f"robot server: {server.ticks} ticks ({server.compiled_ticks} compiled), max "
            f"lateness {server.max_lateness * 1e6:.0f} µs, {server.overruns} overruns, "
            f"{server.rejected} packets refused",
            file=sys.stderr,
            flush=True,
        )
    return 0


def add_subparser(subparsers) -> argparse.ArgumentParser:
    """Register ``robot-server`` on an argparse ``subparsers`` (the ``armcontrol`` CLI)."""
    p = subparsers.add_parser(
        "robot-server",
        help="run a simulated robot in this process, driven over a loopback UDP socket",
        epilog="exit status: 0 stopped (SIGTERM, SIGINT or --duration), 2 bad options",
    )
    _add_arguments(p)
    p.set_defaults(func=run)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="armcontrol robot-server",
        description="A simulated robot in its own process, driven over a loopback UDP socket.",
    )
    _add_arguments(parser)
    return run(parser.parse_args(argv))


# --- the server as a subprocess ----------------------------------------------------------------
class RobotProcess:
    """A robot server running as a subprocess (:func:`start_robot_server`); a context manager
    that terminates it on exit."""

    def __init__(self, process: subprocess.Popen, address: tuple[str, int], output: deque):
        self.process = process
        self.address = address
        self._output = output

    @property
    def pid(self) -> int:
        return self.process.pid

    @property
    def alive(self) -> bool:
        return self.process.poll() is None

    @property
    def output(self) -> str:
        """The server's recent output (stdout and stderr)."""
        return "".join(self._output)

    def terminate(self, timeout: float = 5.0) -> int | None:
        """SIGTERM (the server powers off and says BYE), SIGKILL if it has not ended within
        ``timeout`` s; its exit code."""
        if self.alive:
            self.process.terminate()
            try:
                return self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                pass
        return self.kill()

    def kill(self, timeout: float = 5.0) -> int | None:
        """SIGKILL (a crash: no BYE); its exit code."""
        if self.alive:
            self.process.kill()
        try:
            return self.process.wait(timeout)
        except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL cannot be ignored
            return None

    def __enter__(self) -> RobotProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.terminate()


def start_robot_server(
    arm: str = "puma560",
    rate: float = 1000.0,
    q0=None,
    port: int = 0,
    *,
    startup_timeout: float = 120.0,
    python: str | None = None,
    **options,
) -> RobotProcess:
    """Start ``python -m armcontrol.platform.robot_server`` and wait (at most
    ``startup_timeout`` s: the first start compiles the plant) for its listening line.

    ``options``: watchdog, substeps, spin, host, allow_remote, duration, priority,
    python_ticks (as the command line), arm_options (a dict for the arm's constructor) and plant
    ("module:function").
    Raises RuntimeError with the server's output if it ends or does not listen in time.
    """
    import numpy as np

    argv = [python or sys.executable, "-m", "armcontrol.platform.robot_server"]
    argv += ["--arm", str(arm), "--rate", repr(float(rate)), "--port", str(int(port))]
    if q0 is not None:
        argv += ["--q0", " ".join(repr(float(x)) for x in np.ravel(q0))]
    for key, value in (options.pop("arm_options", None) or {}).items():
        argv += ["--arm-option", f"{key}={value!r}"]
    if "priority" in options:
        options["priority"] = check_priority(options["priority"])
    for key in ("watchdog", "substeps", "spin", "host", "duration", "plant", "priority"):
        if key in options:
            argv += [f"--{key}", str(options.pop(key))]
    if options.pop("allow_remote", False):
        argv.append("--allow-remote")
    if options.pop("python_ticks", False):
        argv.append("--python-ticks")
    if options:
        raise TypeError(f"start_robot_server got unknown options {sorted(options)}")
    process = subprocess.Popen(
        argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
        text=True, bufsize=1,
    )  # fmt: skip
    output: deque[str] = deque(maxlen=400)
    found: list[tuple[str, int]] = []
    ready = threading.Event()

    def pump() -> None:  # keeps the pipe drained so the server never blocks on its output
        assert process.stdout is not None  # stdout=PIPE
        for line in process.stdout:
            output.append(line)
            m = LISTENING.search(line)
            if m and not found:
                found.append((m.group(1), int(m.group(2))))
                ready.set()
        ready.set()

    threading.Thread(target=pump, name=f"robot-server-{process.pid}", daemon=True).start()
    deadline = time.monotonic() + startup_timeout
    while not ready.wait(0.05):
        if time.monotonic() > deadline:
            break
    if not found:
        try:  # its output ended: it is ending (or it hangs, silent)
            process.wait(0 if time.monotonic() > deadline else 5)
        except subprocess.TimeoutExpired:
            pass
        alive = process.poll() is None
        process.kill()
        process.wait(5)
        why = "did not say it was listening" if alive else f"ended (exit {process.returncode})"
        raise RuntimeError(
            f"the robot server {why} within {startup_timeout} s; its output:\n{''.join(output)}"
        )
    return RobotProcess(process, found[0], output)


if __name__ == "__main__":
    sys.exit(main())
