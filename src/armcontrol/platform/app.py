"""``armcontrol platform`` and ``armcontrol log``: the command line of table 10.4.1.

==================  ========================================================================
option              meaning (the book's C++ call)
==================  ========================================================================
``--config FILE``   the configuration (``setConfigFile()``)
``--wait``          wait for the user's start (``setWaitForStart()``): Enter on the terminal, or
                    ``POST /start`` with the token on the control socket
``--simulation``    every robot object on backend (a), armcontrol's plant
                    (``setSimulationMode()``)
``--log FILE``      log every cycle to this MCAP file (``setLogging()``)
==================  ========================================================================

Exit status: 0 the run ended normally, 1 a fault stopped it (safe action taken, every object
shut down), 2 the configuration was refused before anything moved (every problem listed).
"""

from __future__ import annotations

import signal
import sys
import threading
import time


def _say(text: str, stream=None) -> None:
    print(text, file=stream or sys.stdout, flush=True)


def run_platform(
    config: str, *, simulation: bool = False, wait: bool = False, log: str | None = None,
    ui: bool = False, ui_port: int = 8080,
) -> int:  # fmt: skip
    """Run a platform configuration (module docstring); returns the exit status. ``ui``: the
    browser page (``armcontrol ui --attach``, its own process) on 127.0.0.1:``ui_port``."""
    from ..config.issues import ConfigError
    from .config import hold_for_program, load_platform, run_program

    try:
        plat = load_platform(config, simulation=simulation, log=log)
    except ConfigError as exc:
        _say(f"armcontrol platform: {exc}", sys.stderr)
        _say("armcontrol platform: nothing was started", sys.stderr)
        return 2
    manager = plat.manager
    settings = plat.settings
    sock = None
    sock_cfg = settings.get("control_socket", {})
    if sock_cfg.get("enabled", True):
        from .control_socket import ControlSocket

        try:
            sock = ControlSocket(
                manager,
                sock_cfg.get("host", "127.0.0.1"),
                sock_cfg.get("port", 0),
                allow_remote=sock_cfg.get("allow_remote", False),
            ).start()
        except (OSError, ValueError) as exc:
            _say(f"armcontrol platform: platform.control_socket: {exc}", sys.stderr)
            return 2
        _say(f"control socket {sock.url}  token {sock.token}")
    page = None
    if ui and sock is not None:
        from .ui.launch import start_page

        page = start_page(sock.url, port=ui_port, config=config)
        _say(f"page {page.url} (read-only until the token is typed in)")
    stop = threading.Event()

    def on_signal(signum, frame):
        stop.set()
        manager.shutdown(f"signal {signal.Signals(signum).name}", wait=False)

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        if wait:
            _say("waiting for start: press Enter (or POST /start with the token)")
            _wait_for_start(sock, stop)
            if stop.is_set():
                return 0
        hold_for_program(plat)  # before the servo runs: the first step is then on time
        try:
            manager.start()
        except Exception as exc:
            _say(f"armcontrol platform: could not start: {exc}", sys.stderr)
            manager.shutdown("start failed", timeout=20.0)
            return 1
        _say(
            f"running {plat.source} ({'simulation' if simulation else 'as configured'})"
            + (f", logging to {settings['log']}" if settings.get("log") else "")
        )
        from .loop import boost_thread

        boost_thread(plat.helper_priority)  # this process's main thread: the program
        code = run_program(plat, stop)
        duration = settings.get("duration")
        if duration and code == 0:
            end = time.monotonic() + duration
            while time.monotonic() < end and not stop.is_set() and manager.fault is None:
                time.sleep(0.01)
        elif not plat.program and not duration:
            _say("no [program]: serving until Ctrl-C or the e-stop")
            while not stop.is_set() and manager.fault is None:
                time.sleep(0.05)
        manager.shutdown("the program ended" if manager.fault is None else "fault", timeout=30.0)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if page is not None:
            page.stop()
        if sock is not None:
            sock.close()
    if manager.fault is not None:
        f = manager.fault
        _say(
            f"armcontrol platform: FAULT ({f['kind']}) in {f['source']}: {f['message']}", sys.stderr
        )
        _say(
            "armcontrol platform: the safe action was taken and every object shut down", sys.stderr
        )
        return 1
    _say("done: every object shut down")
    return 0


def _wait_for_start(sock, stop: threading.Event) -> None:
    pressed = threading.Event()

    def read_stdin():
        try:
            if sys.stdin is not None and sys.stdin.readline():
                pressed.set()
        except (OSError, ValueError):
            pass

    threading.Thread(target=read_stdin, daemon=True).start()
    while not stop.is_set() and not pressed.is_set():
        if sock is not None and sock.start_event.is_set():
            return
        time.sleep(0.05)


def log_command(action: str, path: str, out: str | None = None) -> int:
    """``armcontrol log summary FILE`` / ``armcontrol log plot FILE [--out PNG]``."""
    from pathlib import Path

    from .log import plot, summary

    if not Path(path).is_file():
        _say(f"armcontrol log: no file {path!r}", sys.stderr)
        return 2
    try:
        if action == "summary":
            _say(summary(path))
            return 0
        png = plot(path, out)
        _say(f"wrote {png}")
        return 0
    except (ValueError, OSError) as exc:
        _say(f"armcontrol log: {exc}", sys.stderr)
        return 2


def _port(text: str) -> int:
    """A TCP port 0–65535 (0: any free one), for argparse."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be a port number 0–65535, got {text!r}")
    return value


def add_subparsers(sub) -> None:
    """Add ``platform`` and ``log`` to the command line's subcommands (stdlib only here)."""
    p = sub.add_parser(
        "platform",
        help="run the robot control platform (book ch. 10) from a TOML configuration",
        description="Build the objects of a configuration by class name, start them (the servo "
        "loops, trajectory generators, the log, the control socket on 127.0.0.1 with the token "
        "printed at start), run its [program] and shut everything down in order.",
        epilog="exit status: 0 done, 1 a fault stopped the run (safe action taken, every object "
        "shut down), 2 the configuration was refused before anything moved",
    )
    p.add_argument("--config", required=True, metavar="FILE", help="the configuration (TOML)")
    p.add_argument(
        "--simulation",
        action="store_true",
        help="every robot object on backend (a), armcontrol's own plant",
    )
    p.add_argument(
        "--wait",
        action="store_true",
        help="wait for the start (Enter, or POST /start with the token)",
    )
    p.add_argument("--log", metavar="FILE", help="log every servo cycle to this MCAP file")
    p.add_argument("--ui", action="store_true", help="serve the browser page (armcontrol ui)")
    p.add_argument("--ui-port", type=_port, default=8080, metavar="PORT",
                   help="the page's port on 127.0.0.1 (default 8080)")  # fmt: skip
    p.set_defaults(
        func=lambda a: run_platform(
            a.config, simulation=a.simulation, wait=a.wait, log=a.log, ui=a.ui, ui_port=a.ui_port
        )  # fmt: skip
    )
    p = sub.add_parser("log", help="read a platform log (MCAP): a summary or a plot")
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    s = actions.add_parser("summary", help="cycles, lateness, tracking, torques, events")
    s.add_argument("file", help="the MCAP log")
    s.set_defaults(func=lambda a: log_command("summary", a.file))
    s = actions.add_parser("plot", help="PNG of tracking errors, torques and lateness")
    s.add_argument("file", help="the MCAP log")
    s.add_argument("--out", metavar="PNG", help="the figure (default: FILE with .png)")
    s.set_defaults(func=lambda a: log_command("plot", a.file, a.out))


__all__ = ["add_subparsers", "log_command", "run_platform"]
