"""The ``armcontrol`` command line.

Kept light at import: each command imports what it needs when it runs, so ``armcontrol --help``
answers at once.

Exit status (:data:`EXIT_CODES`): 0 completed; 1 the run stopped early (it diverged: the partial
result is written); 2 invalid input (a job file, a URDF, an argument, an output location: refused
before any work); 3 the output could not be written (the folder is in use by another run, or a
file failed: the others are written); 4 internal error (a bug: the traceback is saved to a file
and named); 130 interrupted by Ctrl-C (the partial result is written; a second Ctrl-C aborts,
leaving only complete files). No input gets a Python traceback.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from typing import Any

EXIT_OK = 0
EXIT_DIVERGED = 1
EXIT_INVALID = 2
EXIT_OUTPUT = 3
EXIT_INTERNAL = 4
EXIT_INTERRUPTED = 130
#: Every status the command line exits with, and what it means.
EXIT_CODES = {
    EXIT_OK: "completed",
    EXIT_DIVERGED: "the run stopped early (diverged); its partial result is written",
    EXIT_INVALID: "invalid input (job file, URDF, argument, output location); nothing ran",
    EXIT_OUTPUT: "the output could not be written (folder in use by another run, or a file "
    "failed; the others are written)",
    EXIT_INTERNAL: "internal error (a bug; the traceback is saved and named)",
    EXIT_INTERRUPTED: "interrupted by Ctrl-C; the partial result is written",
}
_EXIT_TEXT = "exit status:\n" + "\n".join(f"  {c:>3}  {t}" for c, t in EXIT_CODES.items())


class Refused(SystemExit):
    """Invalid input: exits with :data:`EXIT_INVALID` after :func:`main` prints ``message``
    (``str()`` of it is the message)."""

    def __init__(self, message: str):
        super().__init__(EXIT_INVALID)
        self.message = message

    def __str__(self) -> str:
        return self.message


def _parse_vector(text: str, n: int, name: str):
    import math

    import numpy as np

    try:
        values = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise Refused(f"armcontrol: --{name} must be {n} numbers, got {text!r}") from None
    if len(values) != n:
        raise Refused(f"armcontrol: --{name} must be {n} numbers for this arm, got {len(values)}")
    if not all(math.isfinite(v) for v in values):
        raise Refused(f"armcontrol: --{name} must be {n} finite numbers, got {text!r}")
    return np.array(values)


def _parse_locks(items) -> dict[str, float]:
    import math

    locks = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not sep or not name or not math.isfinite(number):
            raise Refused(f"armcontrol: --lock must be JOINT=VALUE (a finite number), got {item!r}")
        locks[name] = number
    return locks


def _load_robot(name: str, args=None):
    from .model.arms import ARMS, get
    from .model.link import ModelError

    urdf_options: dict[str, Any] = {
        "base_link": getattr(args, "base_link", None),
        "tip_link": getattr(args, "tip_link", None),
        "gravity": getattr(args, "gravity", None),
        "locked_joints": _parse_locks(getattr(args, "lock", None)) or None,
    }
    urdf_options = {k: v for k, v in urdf_options.items() if v is not None}
    if name.lower().endswith(".urdf"):
        from .model.urdf import load_urdf

        if "gravity" in urdf_options:
            urdf_options["gravity"] = _parse_vector(urdf_options["gravity"], 3, "gravity")
        try:
            return _quiet(load_urdf, name, **urdf_options)
        except FileNotFoundError as exc:
            raise Refused(f"armcontrol: {exc}") from None
        except (ModelError, ValueError, OSError) as exc:  # the parser's and the model's errors
            raise Refused(f"armcontrol: {name}: cannot be loaded: {_strip(exc, name)}") from None
    given = [f"--{k.replace('_', '-')}" for k in urdf_options]
    if given:
        verb = "applies" if len(given) == 1 else "apply"
        raise Refused(f"armcontrol: {', '.join(given)} {verb} to a .urdf file only, not {name!r}")
    if name not in ARMS:
        raise Refused(
            f"armcontrol: unknown arm {name!r}; known arms: {', '.join(sorted(ARMS))}"
            " (or give a .urdf file)"
        )
    try:
        return get(name)
    except ModelError as exc:
        raise Refused(f"armcontrol: {exc}") from None


def _strip(exc, name: str) -> str:
    """The loader's message without a leading "FILE: " (the caller names the file), with its
    keyword arguments named as this command's options."""
    text = str(exc)
    return _as_options(text[len(name) + 2 :] if text.startswith(f"{name}: ") else text)


def _as_options(text: str) -> str:
    """The URDF loader's words with its keyword arguments named as this command's options
    (``locked_joints={'j2': value}`` → ``--lock j2=VALUE``)."""
    import re

    def locks(match) -> str:
        names = re.findall(r"'([^']+)': value", match.group(1))
        return " ".join(f"--lock {j}=VALUE" for j in names)

    text = re.sub(r"\blocked_joints=\{((?:'[^']+': value(?:, )?)+)\}", locks, text)
    text = re.sub(r"\btip_link=\s*", "--tip-link ", text)
    text = re.sub(r"\bbase_link=\s*", "--base-link ", text)
    return re.sub(r"\blocked_joints=\s*", "--lock JOINT=VALUE, as in ", text)


def _quiet(load, *args, **kwargs):
    """``load(...)`` with its warnings printed as one ``armcontrol: note:`` line each."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = load(*args, **kwargs)
    for w in caught:
        print(f"armcontrol: note: {_as_options(str(w.message))}", file=sys.stderr)
    return robot


def _model(args) -> int:
    import numpy as np

    from .model import gravity, inertia
    from .model.kinematics import fkine, jacobian

    if args.list:
        from .model.arms import DESCRIPTIONS

        for name, (what, source) in sorted(DESCRIPTIONS.items()):
            print(f"{name:14s} {what} — {source}")
        return 0
    if not args.arm:
        raise Refused("armcontrol model: name an arm (see --list) or a .urdf file")
    robot = _load_robot(args.arm, args)
    if args.q is not None:
        q = _parse_vector(args.q, robot.n, "q")
    elif robot.name == "puma560":
        from .model.arms.puma560 import nominal_configuration

        q = nominal_configuration()
    else:
        q = np.zeros(robot.n)
    np.set_printoptions(precision=5, suppress=True, linewidth=120)
    print(robot.describe())
    why = robot.dynamics_problem()
    if why:
        print(f"\nnote: this model cannot be simulated: {why}")
    print(f"\nat q = {q}")
    print("\nM(q) =")
    print(inertia(robot, q))
    print("\nG(q) =")
    print(gravity(robot, q))
    print("\ntool pose T(q) =")
    print(fkine(robot, q))
    sigma = np.linalg.svd(jacobian(robot, q), compute_uv=False)
    print(f"\nsingular values of the tool Jacobian J (6×{robot.n}): {sigma}")
    print("(a zero singular value: a singular configuration, or a direction the arm cannot move)")
    return 0


def _load_job(path: str):
    """The checked job of a TOML file, or None after printing why it is refused."""
    from .config import ConfigError, load_config

    try:
        return load_config(path)
    except ConfigError as exc:
        print(f"armcontrol: {exc}", file=sys.stderr)
        return None


def _out_folder(out: str | None, job) -> str:
    if out is not None and not out.strip():
        raise Refused(
            "armcontrol: --out is an empty name (it would write into the current folder); "
            "name a folder, e.g. --out results"
        )
    return str(job.outputs.folder) if out is None else out


def _execute(job, out: str | None, progress: bool) -> int:
    """Run a checked job, print its summary and the files written; the exit status."""
    from .config import run_job
    from .config.output import OutputError

    folder = _out_folder(out, job)
    try:
        outcome = _start(run_job, job, folder, progress)
    except OutputError as exc:
        print(f"armcontrol: {exc}", file=sys.stderr)
        return EXIT_OUTPUT if exc.busy else EXIT_INVALID
    print()
    print(outcome.summary)
    print("\nwrote:")
    for path in outcome.files:
        print(f"  {path}")
    code = EXIT_OK
    if outcome.interrupted:
        print(f"armcontrol: {outcome.reason}", file=sys.stderr)
        print(f"armcontrol: the partial result and its figures are in {folder}", file=sys.stderr)
        code = EXIT_INTERRUPTED
    elif not outcome.completed:
        print(f"armcontrol: {outcome.reason}", file=sys.stderr)
        print(f"armcontrol: the partial result and its figures are in {folder}", file=sys.stderr)
        code = EXIT_DIVERGED
    if outcome.write_errors:
        for problem in outcome.write_errors:
            print(f"armcontrol: not written: {problem}", file=sys.stderr)
        code = code if code == EXIT_INTERRUPTED else EXIT_OUTPUT
    return code


def _start(run_job, job, folder: str, progress: bool):
    print(f"running {job.source or 'the job'} → {folder}", flush=True)
    return run_job(job, folder, progress=progress)


def _run(args) -> int:
    job = _load_job(args.file)
    if job is None:
        return EXIT_INVALID
    return _execute(job, args.out, not args.no_progress)


def _demo(args) -> int:
    from .config import load_demo

    return _execute(load_demo(), args.out, not args.no_progress)


def _validate(args) -> int:
    from .config.output import OutputError, check_location
    from .config.run import planned_files, result_bytes

    job = _load_job(args.file)
    if job is None:
        return EXIT_INVALID
    try:  # what `run` checks before it moves: the folder it would write
        check_location(job.outputs.folder, planned_files(job), result_bytes(job))
    except OutputError as exc:
        print(f"armcontrol: {args.file}: outputs.folder = {str(job.outputs.folder)!r}: {exc}",
              file=sys.stderr)  # fmt: skip
        return EXIT_INVALID
    print(f"{args.file}: valid: {job.describe()}")
    if args.show:
        from .config import dumps

        print()
        print(dumps(job.config), end="")
    return EXIT_OK


def _describe(doc: str) -> str:
    """An example's one-line description for ``--list``: its docstring's first line without
    the "Example X:" prefix and the references to the project's working notes."""
    import re

    text = re.sub(r"^Examples? [^:]*:\s*", "", doc.strip())
    text = text.replace("表 ", "table ")
    match = re.search(r"\s*\(([^()]*)\)\.?$", text)
    if match:
        kept, notes = [], False
        for item in (part.strip() for part in re.split(r"[,;]", match.group(1))):
            notes = item.startswith("notes") or (notes and item.startswith("§"))
            if not notes and item not in ("lost", "rebuilt"):
                kept.append(item)
        text = text[: match.start()] + (f" ({', '.join(kept)})" if kept else "")
    return text.rstrip(".")


def _example(args) -> int:
    """Run a worked example of the book, write its figures and print its verdict."""
    from .config.output import OutputError, OutputFolder
    from .examples import EXAMPLES, get, run

    if args.list:
        width = max(len(name) for name in EXAMPLES)
        for name in EXAMPLES:
            doc = (get(name).__doc__ or "").strip().splitlines()
            print(f"{name:<{width}}  {_describe(doc[0]) if doc else ''}")
        return EXIT_OK
    if not args.id:
        raise Refused("armcontrol example: name an example (see --list)")
    if args.id not in EXAMPLES:
        raise Refused(
            f"armcontrol: unknown example {args.id!r}; known examples: {', '.join(EXAMPLES)}"
        )
    out = args.out if args.out is not None else f"armcontrol-example-{args.id}"
    try:  # before any work: the folder can be made and written, and no other run holds it
        folder = OutputFolder(out, ()).open()
    except OutputError as exc:
        print(f"armcontrol: {exc}", file=sys.stderr)
        return EXIT_OUTPUT if exc.busy else EXIT_INVALID
    from .sim.figures import write_errors

    try:
        with write_errors() as failed:  # a figure that cannot be written: the verdict still
            outcome = run(args.id, out_dir=out, quick=args.quick)
    finally:
        folder.close()
    print(outcome.table())
    print()
    print(outcome.verdict)
    print("\nwrote:")
    for path in outcome.files:
        if str(path) not in failed:
            print(f"  {path}")
    for path, problem in failed.items():
        print(f"armcontrol: not written: {path}: {problem}", file=sys.stderr)
    return EXIT_OUTPUT if failed else EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="armcontrol",
        description="Model, control and simulate serial robot manipulators "
        "(Lewis, Dawson & Abdallah; Yu et al. 2020).",
        epilog=_EXIT_TEXT,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"armcontrol {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser(
        "model",
        help="print an arm's description, M(q), G(q) and tool pose",
        epilog="exit status: 0 printed, 2 refused (bad arm, URDF or argument)",
    )
    p.add_argument("arm", nargs="?", help="a named arm (see --list) or a .urdf file")
    p.add_argument("--q", help="joint configuration, n numbers (default: the arm's nominal pose)")
    p.add_argument("--list", action="store_true", help="list the named arms")
    p.add_argument("--base-link", metavar="LINK", help="URDF: the link fixed to the world")
    p.add_argument(
        "--tip-link", metavar="LINK", help="URDF: the end of the chain (a branching tree needs it)"
    )
    p.add_argument(
        "--gravity",
        metavar="'GX GY GZ'",
        help="URDF: gravity in the base frame [m/s²] (default 0 0 -9.81; the shipped two_link.urdf "
        "moves in the x-y plane: '0 -9.8 0')",
    )
    p.add_argument(
        "--lock",
        metavar="JOINT=VALUE",
        action="append",
        help="URDF: hold a joint at a value [rad or m] (repeatable; e.g. a gripper's fingers)",
    )
    p.set_defaults(func=_model)

    exit_codes = _EXIT_TEXT
    p = sub.add_parser(
        "run",
        help="run a TOML job file: result file, figures and a metric summary",
        epilog=exit_codes,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", help="the job file (see `armcontrol demo` and data/demo.toml)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: outputs.folder)")
    p.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    p.set_defaults(func=_run)

    p = sub.add_parser(
        "demo",
        help="run the built-in job: PUMA 560, computed torque, sinusoid, 1 kHz, 10 s",
        epilog=exit_codes,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", metavar="DIR", help="output folder (default: armcontrol-demo)")
    p.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    p.set_defaults(func=_demo)

    p = sub.add_parser(
        "validate",
        help="check a TOML job file without running it (all that run checks before it moves)",
        epilog="exit status: 0 valid, 2 refused (every problem is listed)",
    )
    p.add_argument("file", help="the job file")
    p.add_argument("--show", action="store_true", help="print it with every default filled in")
    p.set_defaults(func=_validate)

    p = sub.add_parser(
        "example",
        help="run a worked example of the book: figures, metrics and a verdict",
        epilog="exit status: 0 done (whatever the verdict), 2 refused (bad ID or output folder), "
        "3 a figure could not be written (the verdict is still printed)",
    )
    p.add_argument("id", nargs="?", help="the example, e.g. 4.4-1 (see --list)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: armcontrol-example-ID)")
    p.add_argument("--quick", action="store_true", help="shorter runs where the example allows")
    p.add_argument("--list", action="store_true", help="list the examples")
    p.set_defaults(func=_example)

    from .platform.robot_server import add_subparser as add_robot_server  # stdlib-only import

    add_robot_server(sub)
    from .platform.app import add_subparsers as add_platform  # stdlib-only import

    add_platform(sub)
    from .platform.ui.command import add_subparser as add_ui  # argparse only: the page loads later

    add_ui(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit status (:data:`EXIT_CODES`)."""
    parser = build_parser()
    args = parser.parse_args(argv)  # a bad argument: argparse's message and exit status 2
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return EXIT_INVALID
    try:
        with warnings.catch_warnings():  # a warning is one line, not a file:line dump
            warnings.showwarning = _show_warning
            return args.func(args)
    except Refused as exc:
        print(exc.message, file=sys.stderr)
        raise
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        sys.stderr.close()
        return EXIT_OK
    except KeyboardInterrupt:  # a second Ctrl-C (or one outside a run): abort
        print("\narmcontrol: aborted (Ctrl-C); files already complete are intact", file=sys.stderr)
        return EXIT_INTERRUPTED
    except MemoryError:
        print("armcontrol: out of memory (see `armcontrol validate` for the job's size)",
              file=sys.stderr)  # fmt: skip
        return EXIT_INTERNAL
    except Exception as exc:
        return _internal_error(exc)


def entry() -> None:
    """The ``armcontrol`` program (and ``python -m armcontrol``): :func:`main`, then the exit.

    By then every file is complete and closed; the atexit handlers run and stdout and stderr
    are flushed, then the process ends without the interpreter's teardown (freeing numba's,
    llvmlite's and matplotlib's modules object by object: ~0.4 s of CPU after a run). A
    command that leaves a non-daemon thread running exits the usual way (Python waits for it).
    """
    import atexit
    import os
    import threading

    code: str | int | None
    try:
        code = main()
    except SystemExit as exc:  # argparse (--help, a bad argument) and Refused
        code = exc.code
    if code is not None and not isinstance(code, int):
        print(code, file=sys.stderr)
        code = 1
    run_exitfuncs = getattr(atexit, "_run_exitfuncs", None)
    waiting = [
        t for t in threading.enumerate() if not t.daemon and t is not threading.main_thread()
    ]
    if run_exitfuncs is None or waiting:  # not CPython, or threads to wait for: the usual exit
        sys.exit(code)
    run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe (`| head`): nothing more to say
            pass
    os._exit(code or 0)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    try:
        print(f"armcontrol: warning: {message}", file=sys.stderr if file is None else file)
    except (OSError, ValueError):
        pass


def _internal_error(exc: BaseException) -> int:
    """A bug: one line on stderr naming a file that holds the traceback (set
    ``ARMCONTROL_DEBUG=1`` to see it raised instead)."""
    import os
    import tempfile
    import traceback

    if os.environ.get("ARMCONTROL_DEBUG"):
        raise exc
    text = "".join(traceback.format_exception(exc))
    where = ""
    try:
        fd, path = tempfile.mkstemp(prefix="armcontrol-crash-", suffix=".txt")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(" ".join(sys.argv) + "\n\n" + text)
        where = f"; the traceback is in {path}"
    except OSError:
        pass
    print(
        f"armcontrol: internal error: {type(exc).__name__}: {exc}{where} (a bug: please "
        "report it with that file)",
        file=sys.stderr,
    )
    return EXIT_INTERNAL


if __name__ == "__main__":
    entry()
