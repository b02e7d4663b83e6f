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
    from .model.kinematics import fkine, manipulability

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
    print(f"\nmanipulability √det(J Jᵀ) = {manipulability(robot, q):.6g}")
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
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
