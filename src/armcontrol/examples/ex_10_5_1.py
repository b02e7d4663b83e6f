"""Example 10.5.1: listing 10.3's pick-and-place, on the simulator and on a separate robot.

Book set-up (§10.5, listings 10.3 and 10.4): a Puma560 with a DefaultGripper and a
DefaultTrajectoryGenerator runs ``moveTo(0.3, 0.2, 0.1)`` → ``gripper.close()`` →
``moveTo(0.3, 0.2, 0.15)`` (lift 0.05 m) → ``moveTo(0.5, 0.4, 0.1)`` → ``gripper.open()``;
listing 10.4 sends the same set points to a simulated and a real arm to compare them. The
listings print no result.

Here the same program (one configuration, one ``[program]``) runs twice on the platform: on
backend (a), armcontrol's own plant stepped by the servo loop, and on backend (c), a robot in
another process (``armcontrol robot-server``) that owns its clock and its plant and is driven
over a loopback socket. The trajectory generator is attached explicitly (as listing 10.4 does;
listing 10.3 forgets to). Goals are tool positions, solved by damped least squares from the
previous goal; each move is a quintic within V = 1 rad/s, A = 2 rad/s². The logs of the two
runs are read back and compared sample by sample at the same servo time (the program's steps
are due at servo times of their own, so the references of the two runs are the same function of
servo time; the robot process's samples are its own clock's, so a sample it made while the
platform was late has no row of its own in that log). The
controller is computed torque, K_p = 100, K_v = 20, with the arm's own model, on the PUMA
without its joint friction (``friction = false``): with it, the digital computed torque's
Coulomb compensation F_c sgn(q̇) chatters at rest (q̇ ≈ 0 changes sign from sample to sample) and
the light wrist joints drift by tens of degrees over the run, a limit of model-based Coulomb
compensation at zero velocity that is not this example's subject. The runs' logs (MCAP) are
written beside the figure.
"""

from __future__ import annotations

import shutil
import tempfile
from functools import partial
from pathlib import Path

import numpy as np

from .declaration import Claim, Example, Metric, Run

TITLE = "Pick-and-place of listing 10.3 on backend (a) and on a robot in another process"
PICK = (0.3, 0.2, 0.1)
LIFT = (0.3, 0.2, 0.15)
PLACE = (0.5, 0.4, 0.1)
#: Backend (a) is the simulator itself; (c) drives the same plant from another process, where a
#: command that misses its robot period is applied one period late (the robot holds the previous
#: one). The references are the same function of servo time on both (the program's timeline,
#: the robot's clock as the servo's time base), so only those held commands separate the
#: paths: with every command on time they agree to rounding. Allowed difference of the joint
#: paths at the same servo times [rad] (own; the measured value is printed).
TOLERANCE = 0.02


def configuration(backend: str, log: str | None = None) -> dict:
    """The platform configuration of the example (the same for both backends but ``backend``)."""
    return {
        "platform": {"log": log} if log else {},
        "puma": {
            "class": "Puma560",
            "backend": backend,
            "trajectory_generator": "tragen",
            "arm_options": {"friction": False},
            "controller": {"type": "computed_torque", "kp": 100.0, "kv": 20.0},
            # tolerances for a shared machine (the robot's own watchdog included): a fault
            # here would be the load's, not the example's
            "safety": {
                "torque_limit": 300.0,
                "deadline_tolerance": 0.1,
                "max_dropped": 50,
                "watchdog": 0.2,
                "late_tolerance": 0.1,
            },
            "robot_watchdog": 0.2,
        },
        "tragen": {
            "class": "DefaultTrajectoryGenerator",
            "max_velocity": 1.0,
            "max_acceleration": 2.0,
            # references written 0.2 s ahead: the generator's thread may be that late on a
            # loaded machine before the servo would run out of them
            "lookahead": 0.2,
        },
        "gripper": {"class": "DefaultGripper", "manipulator": "puma"},
        "program": {
            "steps": [
                {"object": "tragen", "command": "move_to", "args": {"position": list(PICK)}},
                {"object": "gripper", "command": "close"},
                {"object": "tragen", "command": "move_to", "args": {"position": list(LIFT)}},
                {"object": "tragen", "command": "move_to", "args": {"position": list(PLACE)}},
                {"object": "gripper", "command": "open"},
            ]
        },
    }


BACKENDS = ("simulated", "remote")
GOALS = (PICK, LIFT, PLACE)


def _simulate(backend: str):
    """Run the program on ``backend``; its Result (from the platform's log) carries the log's
    path and completeness, the fault, the program's status and the gripper's events."""

    def simulate(quick: bool):
        from ..platform.config import build_platform
        from ..platform.log import log_result, read_log

        path = Path(tempfile.mkdtemp(prefix="ex10.5-1-")) / f"pick_and_place_{backend}.mcap"
        plat = build_platform(configuration(backend, str(path)))
        with plat:
            status = plat.run_program()
        data = read_log(path)
        result = log_result(data)
        result.info.update(
            fault=plat.fault,
            status=status,
            gripper=[e["kind"] for e in data.events if e["kind"].startswith("gripper.")],
        )
        return result

    return simulate


def common_samples(log_a, log_c):
    """(sample numbers, rows of a, rows of c) of the samples both logs have, the servo
    running (before the ordered stop at the platform's shutdown)."""
    keys = []
    for j, data in enumerate((log_a, log_c)):
        s = data.servo()
        k = sample_numbers(s["t"])
        # a row not running gets a key no row of the other log has
        keys.append(np.where(s["mode"] == 0, k, -1 - 2 * np.arange(k.size) - j))
    return np.intersect1d(keys[0], keys[1], assume_unique=True, return_indices=True)


def sample_numbers(t: np.ndarray) -> np.ndarray:
    """The servo sample number k of each row (t = k·T; rows may skip samples)."""
    return np.rint(t / np.min(np.diff(t))).astype(np.int64)


def move_starts(qd_ref: np.ndarray) -> list[int]:
    """Indices where the reference starts to move (after a sample at rest)."""
    moving = np.any(np.abs(qd_ref) > 1e-12, axis=1)
    return [int(k) for k in np.flatnonzero(moving[1:] & ~moving[:-1]) + 1]


def measure(m) -> dict:
    from ..model.arms import get
    from ..model.kinematics import fkine_path
    from ..platform.log import read_log

    robot = get("puma560")
    res = m.runs
    tool = {b: fkine_path(robot, r.q)[:, :3, 3] for b, r in res.items()}
    starts = {b: move_starts(r.qd_ref) for b, r in res.items()}
    # the tool where each move ends (the sample before the next move starts, or the last)
    reached = {}
    for b, r in res.items():
        ends = [s - 1 for s in starts[b][1:]] + [len(r.t) - 1]
        reached[b] = [tool[b][k] for k in ends[: len(GOALS)]]
    err_goal = max(
        (
            float(np.linalg.norm(p - np.array(g)))
            for b in reached
            for p, g in zip(reached[b], GOALS, strict=False)
        ),
        default=np.inf,
    )
    # the joint paths at the same servo times, move by move (running samples of both runs)
    cycles, xa, xc = common_samples(*(read_log(res[b].info["source"]) for b in BACKENDS))
    a, c = res["simulated"], res["remote"]
    ref_diff = float(np.max(np.abs(a.q_ref[xa] - c.q_ref[xc]), initial=0.0))
    start_cycles = {b: [int(sample_numbers(r.t)[k]) for k in starts[b]] for b, r in res.items()}
    bounds = start_cycles["simulated"] + [int(cycles[-1]) + 1 if cycles.size else 0]
    diffs = []
    for j in range(len(bounds) - 1):
        sel = (cycles >= bounds[j]) & (cycles < bounds[j + 1])
        d = np.abs(a.q[xa[sel]] - c.q[xc[sel]])
        diffs.append(float(np.max(d)) if d.size else np.inf)
    return {
        "tool": tool,
        "starts": starts,
        "err_goal": err_goal,
        "common": cycles,
        "ref_diff": ref_diff,
        "start_cycles": start_cycles,
        "diffs": diffs,
        "diff": max(diffs) if diffs else np.inf,
        "track": {b: float(np.max(np.abs(r.q_ref - r.q))) for b, r in res.items()},
    }


def _reached(m):
    status = {b: r.info["status"] for b, r in m.runs.items()}
    holds = (
        m.err_goal < 1e-3
        and all(s == 0 for s in status.values())
        and all(len(m.starts[b]) == 3 for b in m.starts)
    )
    return holds, (
        f"largest distance of the tool from a goal at the end of its move: {m.err_goal:.2e} m; "
        f"moves per run: { {b: len(s) for b, s in m.starts.items()} }"
    )


def _gripper(m):
    events = {b: r.info["gripper"] for b, r in m.runs.items()}
    return all(e == ["gripper.closed", "gripper.open"] for e in events.values()), (
        f"gripper events: {events}"
    )


def _same_reference(m):
    sc = m.start_cycles
    return sc["simulated"] == sc["remote"] and m.ref_diff == 0.0, (
        f"move starts [sample]: {sc}; max |q_d,a − q_d,c| = {m.ref_diff:.3g} rad "
        f"over {m.common.size} common samples"
    )


def _same_paths(m):
    return m.diff <= TOLERANCE, (
        f"max |q_a − q_c| = {m.diff:.3g} rad (per move: {[f'{d:.2g}' for d in m.diffs]})"
    )


def _clean(m):
    faults = {b: r.info["fault"] for b, r in m.runs.items()}
    complete = {b: r.info["complete"] for b, r in m.runs.items()}
    return all(f is None for f in faults.values()) and all(complete.values()), (
        f"faults: {faults}; complete: {complete}"
    )


CLAIMS = (
    Claim(
        "goals_reached",
        "listing 10.3's program brings the tool to (0.3, 0.2, 0.1), lifts it 0.05 m and places "
        "it at (0.5, 0.4, 0.1), on the simulator and on the robot process",
        "book",
        _reached,
    ),
    Claim(
        "gripper_order",
        "the gripper closes at the pick point and opens at the place point",
        "book",
        _gripper,
    ),
    Claim(
        "same_reference",
        "the program's reference is the same function of servo time on backends (a) and (c): "
        "its moves start at the same samples and |q_d,a − q_d,c| = 0",
        "own",
        _same_reference,
    ),
    Claim(
        "same_paths",
        f"the same program gives the same joint paths on backends (a) and (c) at the same servo "
        f"times, move by move (within {TOLERANCE:g} rad)",
        "own",
        _same_paths,
    ),
    Claim(
        "no_fault",
        "both runs ended without a fault and their logs are complete",
        "own",
        _clean,
    ),
)


def _cycles(b: str, m) -> str:
    return str(len(m.runs[b].t))


def _tracking(b: str, m) -> str:
    return f"{m.track[b]:.3g}"


def _peak_torque(b: str, m) -> str:
    return f"{np.max(np.abs(m.runs[b].torque)):.1f}"


def _metrics() -> list[Metric]:
    rows = []
    for b in BACKENDS:
        rows += [
            Metric(b, "cycles", partial(_cycles, b)),
            Metric(b, "max |q_d − q| [rad]", partial(_tracking, b)),
            Metric(b, "max |τ| [N m]", partial(_peak_torque, b)),
        ]
    return rows + [Metric("a vs c", "max |Δq| per move [rad]", lambda m: f"{m.diff:.3g}")]


def figures(m, folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    path = _figure(folder, m.runs, m.tool, m.starts)
    logs = [Path(shutil.copy(m.runs[b].info["source"], folder)) for b in BACKENDS]
    return [path, *logs]


def _figure(out: Path, res, tool, starts) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    ax = axes[0]
    for b, style in (("simulated", "-"), ("remote", "--")):
        p = tool[b]
        ax.plot(p[:, 0], p[:, 1], style, label=f"backend {'a' if b == 'simulated' else 'c'}")
    for g, name in ((PICK, "pick"), (PLACE, "place")):
        ax.plot(g[0], g[1], "ko")
        ax.annotate(name, g[:2])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("tool path (top view)")
    ax.legend(fontsize=8)
    ax = axes[1]
    a, c = res["simulated"], res["remote"]
    ka, kc = starts["simulated"], starts["remote"]
    if ka and kc:
        m = min(len(a.t) - ka[0], len(c.t) - kc[0])
        s = np.arange(m) * (a.t[1] - a.t[0])
        ax.plot(s, a.q[ka[0] : ka[0] + m, :3], lw=1.0)
        ax.plot(s, c.q[kc[0] : kc[0] + m, :3], "k:", lw=0.8)
    ax.set_xlabel("time from the first move [s]")
    ax.set_ylabel("q₁…₃ [rad] (dotted: backend c)")
    ax.set_title("joint paths")
    fig.tight_layout()
    path = out / "pick_and_place.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


EXAMPLE = Example(
    id="10.5-1",
    title=TITLE,
    runs=tuple(Run(b, _simulate(b)) for b in BACKENDS),
    measure=measure,
    claims=CLAIMS,
    metrics=tuple(_metrics()),
    notes=(
        lambda m: f"logs: {m.runs['simulated'].info['source']}, {m.runs['remote'].info['source']}",
    ),
    figures=figures,
)
