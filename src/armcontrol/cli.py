"""The ``armcontrol`` command line.

Kept light at import: each command imports what it needs when it runs, so ``armcontrol --help``
answers at once.
"""

from __future__ import annotations

import argparse
import sys


def _parse_vector(text: str, n: int, name: str):
    import numpy as np

    try:
        values = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise SystemExit(f"armcontrol: --{name} must be {n} numbers, got {text!r}") from None
    if len(values) != n:
        raise SystemExit(
            f"armcontrol: --{name} must be {n} numbers for this arm, got {len(values)}"
        )
    return np.array(values)


def _load_robot(name: str):
    from .model.arms import ARMS, get
    from .model.link import ModelError

    if name.endswith(".urdf"):
        from .model.urdf import load_urdf

        return load_urdf(name)
    if name not in ARMS:
        raise SystemExit(
            f"armcontrol: unknown arm {name!r}; known arms: {', '.join(sorted(ARMS))}"
            " (or give a .urdf file)"
        )
    try:
        return get(name)
    except ModelError as exc:
        raise SystemExit(f"armcontrol: {exc}") from None


def _model(args) -> int:
    import numpy as np

    from .model import gravity, inertia
    from .model.kinematics import fkine, jacobian

    if args.list:
        from .model.arms import ARMS

        for name, target in sorted(ARMS.items()):
            print(f"{name:14s} {target}")
        return 0
    if not args.arm:
        raise SystemExit("armcontrol model: name an arm (see --list) or a .urdf file")
    robot = _load_robot(args.arm)
    if args.q is not None:
        q = _parse_vector(args.q, robot.n, "q")
    elif robot.name == "puma560":
        from .model.arms.puma560 import nominal_configuration

        q = nominal_configuration()
    else:
        q = np.zeros(robot.n)
    np.set_printoptions(precision=5, suppress=True, linewidth=120)
    print(robot.describe())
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


def _execute(job, out: str | None, progress: bool) -> int:
    """Run a checked job, print its summary and the files written; 1 if it stopped early."""
    from .config import run_job

    folder = out if out is not None else job.outputs.folder
    print(f"running {job.source or 'the job'} → {folder}", flush=True)
    outcome = run_job(job, folder, progress=progress)
    print()
    print(outcome.summary)
    print("\nwrote:")
    for path in outcome.files:
        print(f"  {path}")
    if not outcome.completed:
        print(f"armcontrol: {outcome.reason}", file=sys.stderr)
        print(f"armcontrol: the partial result and its figures are in {folder}", file=sys.stderr)
        return 1
    return 0


def _run(args) -> int:
    job = _load_job(args.file)
    if job is None:
        return 2
    return _execute(job, args.out, not args.no_progress)


def _demo(args) -> int:
    from .config import load_demo

    return _execute(load_demo(), args.out, not args.no_progress)


def _validate(args) -> int:
    job = _load_job(args.file)
    if job is None:
        return 2
    print(f"{args.file}: valid: {job.describe()}")
    if args.show:
        from .config import dumps

        print()
        print(dumps(job.config), end="")
    return 0


def _example(args) -> int:
    """Run a worked example of the book, write its figures and print its verdict."""
    from .examples import EXAMPLES, get

    if args.list:
        for name in EXAMPLES:
            doc = (get(name).__doc__ or "").strip().splitlines()
            print(f"{name:8s} {doc[0] if doc else ''}")
        return 0
    if not args.id:
        raise SystemExit("armcontrol example: name an example (see --list)")
    if args.id not in EXAMPLES:
        raise SystemExit(
            f"armcontrol: unknown example {args.id!r}; known examples: {', '.join(EXAMPLES)}"
        )
    out = args.out if args.out is not None else f"armcontrol-example-{args.id}"
    outcome = get(args.id).run(out_dir=out, quick=args.quick)
    print(outcome.table())
    print()
    print(outcome.verdict)
    print("\nwrote:")
    for path in outcome.files:
        print(f"  {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="armcontrol",
        description="Model, control and simulate serial robot manipulators "
        "(Lewis, Dawson & Abdallah; Yu et al. 2020).",
    )
    parser.add_argument("--version", action="version", version=f"armcontrol {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser("model", help="print an arm's description, M(q), G(q) and tool pose")
    p.add_argument("arm", nargs="?", help="a named arm (see --list) or a .urdf file")
    p.add_argument("--q", help="joint configuration, n numbers (default: the arm's nominal pose)")
    p.add_argument("--list", action="store_true", help="list the named arms")
    p.set_defaults(func=_model)

    exit_codes = "exit status: 0 completed, 1 the run stopped early (diverged), 2 bad configuration"
    p = sub.add_parser(
        "run",
        help="run a TOML job file: result file, figures and a metric summary",
        epilog=exit_codes,
    )
    p.add_argument("file", help="the job file (see `armcontrol demo` and data/demo.toml)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: outputs.folder)")
    p.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    p.set_defaults(func=_run)

    p = sub.add_parser(
        "demo",
        help="run the built-in job: PUMA 560, computed torque, sinusoid, 1 kHz, 10 s",
        epilog=exit_codes,
    )
    p.add_argument("--out", metavar="DIR", help="output folder (default: armcontrol-demo)")
    p.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    p.set_defaults(func=_demo)

    p = sub.add_parser(
        "validate",
        help="check a TOML job file without running it",
        epilog="exit status: 0 valid, 2 refused (every problem is listed)",
    )
    p.add_argument("file", help="the job file")
    p.add_argument("--show", action="store_true", help="print it with every default filled in")
    p.set_defaults(func=_validate)

    p = sub.add_parser(
        "example",
        help="run a worked example of the book: figures, metrics and a verdict",
    )
    p.add_argument("id", nargs="?", help="the example, e.g. 4.4-1 (see --list)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: armcontrol-example-ID)")
    p.add_argument("--quick", action="store_true", help="shorter runs where the example allows")
    p.add_argument("--list", action="store_true", help="list the examples")
    p.set_defaults(func=_example)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
