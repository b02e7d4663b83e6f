"""``armcontrol ui``: the page for a finished result, or attached to a running platform.

- ``armcontrol ui RESULT.h5``: replay a result file (:mod:`.replay`);
- ``armcontrol ui --attach HOST:PORT``: the live page of a running platform, a client of its
  control socket (:mod:`.live`); commands need the token printed at the platform's start,
  typed into the page (or given with ``--token``: then every browser that opens the page may
  command the arm).

Exit status: 0 served until stopped (Ctrl-C, SIGTERM, ``--for``), 2 refused (a file, an
address or an argument; nothing served). Kept light at import (argparse only).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

EXIT_OK = 0
EXIT_INVALID = 2


class Refused(Exception):
    """Invalid input: the message says what and why."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``armcontrol ui``."""
    p.add_argument("result", nargs="?", help="a result file (HDF5) written by `armcontrol run`, "
                   "or a platform log (MCAP)")  # fmt: skip
    p.add_argument("--attach", metavar="HOST:PORT",
                   help="attach to a running platform's control socket instead")  # fmt: skip
    p.add_argument("--token", help="--attach: the platform's token (default: typed in the page)")
    p.add_argument("--config", metavar="FILE", help="--attach: the platform's configuration, to "
                   "draw each arm's workspace box and walls")  # fmt: skip
    p.add_argument("--rate", type=float, default=30.0, help="--attach: scene redraws per second")
    p.add_argument(
        "--arm",
        help="the arm the result ran (a named arm or a .urdf file), when the "
        "result does not record it; for a platform log, the manipulator object",
    )
    # fmt: skip
    p.add_argument("--host", default="127.0.0.1", help="address to serve the page on "
                   "(default loopback)")  # fmt: skip
    p.add_argument("--port", type=int, default=8080, help="port of the page (default 8080, the "
                   "next free one if taken; 0: any free port)")  # fmt: skip
    p.add_argument("--allow-remote", action="store_true",
                   help="serve the page on a host other than loopback")  # fmt: skip
    p.add_argument(
        "--workspace",
        metavar="XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX",
        help="replay: draw a workspace box [m] (--workspace=-1,... for negatives)",
    )
    p.add_argument("--wall", action="append", default=[], metavar="NX,NY,NZ,D0",
                   help="replay: draw a virtual wall nᵀx + d₀ = 0 (repeatable)")  # fmt: skip
    p.add_argument("--speed", default="1", help="replay speed (0.1, 0.25, 0.5, 1, 2 or 5)")
    p.add_argument("--for", dest="duration", type=float, default=None, metavar="SECONDS",
                   help="stop serving after this long (default: until Ctrl-C)")  # fmt: skip


def add_subparser(sub) -> argparse.ArgumentParser:
    """Register ``ui`` on the ``armcontrol`` command line's sub-parsers."""
    p = sub.add_parser(
        "ui",
        help="the browser page: replay a result (ui RESULT.h5) or attach to a running platform "
        "(ui --attach HOST:PORT)",
        description="Serve the platform's browser page on 127.0.0.1: `armcontrol ui RESULT.h5` "
        "replays a result file (the arm in 3-D, its plots); `armcontrol ui --attach HOST:PORT` "
        "attaches to a running platform's control socket (live scene and plots, control "
        "panels, manual move, teach pendant, e-stop). Commands need the token the platform "
        "printed at start, typed into the page (or --token: then every browser that opens the "
        "page may command the arm).",
        epilog="exit status: 0 served until stopped, 2 refused (nothing served)",
    )
    add_arguments(p)
    p.set_defaults(func=main)
    return p


def _numbers(text: str, n: int, what: str):
    import numpy as np

    try:
        values = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise Refused(f"{what} must be {n} numbers, got {text!r}") from None
    if len(values) != n or not np.all(np.isfinite(values)):
        raise Refused(f"{what} must be {n} finite numbers, got {text!r}")
    return np.array(values)


def scenery_of(args):
    """The workspace box and walls of ``--workspace`` and ``--wall``."""
    import numpy as np

    from .replay import Scenery

    scenery = Scenery()
    if args.workspace:
        box = _numbers(args.workspace, 6, "--workspace")
        if np.any(box[:3] >= box[3:]):
            raise Refused("--workspace: each minimum must be below its maximum")
        scenery.box_min, scenery.box_max = box[:3], box[3:]
    walls = []
    for text in args.wall:
        w = _numbers(text, 4, "--wall")
        if not np.any(w[:3]):
            raise Refused(f"--wall: the normal must not be zero, got {text!r}")
        w[:3] /= np.linalg.norm(w[:3])
        walls.append(w)
    scenery.walls = np.array(walls, dtype=float).reshape(-1, 4)
    return scenery


def serve_until_stopped(duration: float | None, stopped: threading.Event | None = None) -> None:
    """Block until Ctrl-C, SIGTERM, ``duration`` seconds, or ``stopped`` is set."""
    done = stopped or threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: done.set())
    try:
        done.wait(duration)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)


def _replay(args) -> int:
    from ...sim.result import Result
    from .replay import SPEEDS, ReplayPage, robot_of_result
    from .server import start_server, url_of

    if args.speed not in SPEEDS:
        raise Refused(f"--speed must be one of {', '.join(SPEEDS)}, got {args.speed!r}")
    scenery = scenery_of(args)
    urdf = None
    if str(args.result).endswith(".mcap"):  # a platform log
        from .replay import replay_of_log

        try:
            result, robot, logged, _ = replay_of_log(args.result, args.arm)
        except (OSError, ValueError, KeyError) as exc:
            raise Refused(f"cannot replay {args.result}: {exc}") from None
        if not (args.workspace or args.wall):
            scenery = logged
    else:
        try:
            result = Result.load(args.result)
        except (OSError, ValueError, KeyError) as exc:
            raise Refused(f"cannot read {args.result}: {exc}") from None
        try:
            robot, urdf = robot_of_result(result, args.arm)
        except (ValueError, OSError) as exc:
            raise Refused(str(exc)) from None
    try:
        server = start_server(args.host, args.port, allow_remote=args.allow_remote)
    except (ValueError, OSError) as exc:
        raise Refused(str(exc)) from None
    try:
        try:
            page = ReplayPage(server, result, robot, urdf=urdf, scenery=scenery)
        except ValueError as exc:
            raise Refused(str(exc)) from None
        page.speed.value = args.speed
        span = result.t[-1] - result.t[0]
        print(f"replaying {args.result} ({robot.name}, {span:g} s) at {url_of(server)}",
              flush=True)  # fmt: skip
        for note in page.notes:
            print(f"note: {note}", file=sys.stderr)
        serve_until_stopped(args.duration)
        page.close()
    finally:
        server.stop()
    return EXIT_OK


def _attach(args) -> int:
    from .live import attach_main

    return attach_main(args, Refused)


def _quiet_viser() -> None:
    """viser prints a banner and "Server stopped" through rich whatever ``verbose`` says; this
    command prints its own line with the URL, so rich is silenced (in this process only)."""
    try:
        import rich

        rich.get_console().quiet = True
    except ImportError:
        pass


def main(args) -> int:
    """Run ``armcontrol ui`` with parsed ``args``; the exit status."""
    _quiet_viser()
    try:
        if args.attach and args.result:
            raise Refused("give a result file or --attach HOST:PORT, not both")
        if args.attach:
            return _attach(args)
        if not args.result:
            raise Refused("give a result file (armcontrol ui RESULT.h5) or --attach HOST:PORT")
        return _replay(args)
    except Refused as exc:
        print(f"armcontrol ui: {exc}", file=sys.stderr)
        return EXIT_INVALID
