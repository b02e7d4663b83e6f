"""matplotlib figures of a :class:`~armcontrol.sim.result.Result`.

Each function returns a :class:`matplotlib.figure.Figure` and, given ``path``, writes it (PNG,
or any format matplotlib infers from the suffix). Figures are built as plain ``Figure`` objects
rendered by the Agg canvas: no pyplot state, no window, safe in batch jobs and on servers.
matplotlib is imported inside the functions so that ``import armcontrol`` stays fast.

A partial result (``SimulationError.result`` of a diverged run) plots like any other; its
status is in the title (wrapped to the figure's width).

A long run is decimated for plotting: each line keeps, of every one of :data:`PLOT_POINTS`
equal slices of the run, its first sample and the samples where it is smallest and largest
(so no peak is lost, and a figure of 2·10⁶ samples draws as fast as one of 10⁴). The data are
not changed. A result read from its file (a streamed run's :class:`~.result.StoredResult`)
loads only the arrays a figure draws (the end-effector path: only its rows). Inside
:func:`write_errors` a figure that cannot be written is recorded instead of
raising (the command line then still prints its verdict).
"""

from __future__ import annotations

import math
import textwrap
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .result import Result

#: Legends list at most this many entries (a controller may have hundreds of states).
MAX_LEGEND = 12
#: Slices a long line is decimated to (about 3 points each: first, min, max): about one per
#: pixel column of the widest axes (8 in at 120 dpi), so the drawn envelope is the data's; 2000
#: drew the same picture 0.1 s slower per six-axes figure.
PLOT_POINTS = 1000
#: Most tool poses the end-effector figure computes (the path is smooth: a stride suffices).
PATH_POINTS = 20000

_collectors: list[dict] = []


@contextmanager
def write_errors():
    """Within it, a figure whose file cannot be written (OSError) is recorded in the yielded
    dict (path → why) instead of raising."""
    failed: dict[str, str] = {}
    _collectors.append(failed)
    try:
        yield failed
    finally:
        _collectors.remove(failed)


def _thin(t: np.ndarray, y: np.ndarray):
    """(t, y) decimated to the first, smallest and largest sample of each of
    :data:`PLOT_POINTS` slices (unchanged when short)."""
    N = t.shape[0]
    if N <= 3 * PLOT_POINTS:
        return t, y
    b = math.ceil(N / PLOT_POINTS)
    rows = math.ceil(N / b)
    pad = rows * b - N
    yy = np.concatenate([np.asarray(y, dtype=float), np.full(pad, np.nan)]).reshape(rows, b)
    start = np.arange(rows) * b
    low = np.argmin(np.where(np.isnan(yy), np.inf, yy), axis=1) + start
    high = np.argmax(np.where(np.isnan(yy), -np.inf, yy), axis=1) + start
    idx = np.unique(np.concatenate([start, low, high, [N - 1]]))
    idx = idx[idx < N]
    return t[idx], y[idx]


def _figure(rows: int = 1, cols: int = 1, *, height: float = 2.2, width: float = 8.0, **kw):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, max(3.0, height * rows)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False, **kw) if rows * cols else None
    return fig, axes


def _joint_grid(n: int):
    """One axes per joint: a single column up to 3 joints, two columns beyond."""
    cols = 1 if n <= 3 else 2
    rows = math.ceil(n / cols)
    fig, axes = _figure(rows, cols, sharex=True)
    flat = list(axes.flat)
    for ax in flat[n:]:
        ax.remove()
    for c in range(min(cols, n)):
        bottom = flat[max(i for i in range(n) if i % cols == c)]
        bottom.set_xlabel("t [s]")
        bottom.tick_params(labelbottom=True)
    return fig, flat[:n]


def _units(robot, n: int, kind: str) -> list[str]:
    """Per-joint unit of a position ("q") or torque ("tau") given the joint types."""
    if robot is None:
        return ["rad or m" if kind == "q" else "N m or N"] * n
    if robot.n != n:
        raise ValueError(f"robot {robot.name!r} has {robot.n} joints, the result {n}")
    pos = {"R": "rad", "P": "m"}
    tau = {"R": "N m", "P": "N"}
    return [(pos if kind == "q" else tau)[link.joint] for link in robot.links]


def _title(result: Result, what: str) -> str:
    info = result.info
    name = info.get("controller")
    status = info.get("status", "")
    head = f"{what} — {name}" if name else what
    return head if status in ("", "completed") else f"{head} ({status})"


def _suptitle(fig, text: str) -> None:
    """A title wrapped to the figure's width (a diverged run's status is long)."""
    width = max(30, int(fig.get_figwidth() * 9.5))
    fig.suptitle(textwrap.fill(text, width))


def _check(result: Result) -> int:
    if not isinstance(result, Result):
        raise TypeError(f"result must be an armcontrol.sim.Result, got {type(result).__name__}")
    if len(result) == 0:
        raise ValueError("result has no samples to plot")
    return result.width("q")


def _finish(fig, path, dpi: int):
    if path is not None:
        path = Path(path)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(path, dpi=dpi)
        except OSError as exc:
            if not _collectors:
                raise
            _collectors[-1][str(path)] = str(exc.strerror or exc)
    return fig


def joint_tracking(result: Result, robot=None, *, path=None, dpi: int = 120):
    """q_i(t) and q_d,i(t), one axes per joint (2 lines each: actual, reference)."""
    n = _check(result)
    fig, axes = _joint_grid(n)
    units = _units(robot, n, "q")
    for i, ax in enumerate(axes):
        ax.plot(*_thin(result.t, result.q[:, i]), label="q (actual)")
        ax.plot(*_thin(result.t, result.q_ref[:, i]), "--", label="q_d (reference)")
        ax.set_ylabel(f"q{i + 1} [{units[i]}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize="small")
    _suptitle(fig, _title(result, "joint tracking"))
    return _finish(fig, path, dpi)


def tracking_errors(result: Result, robot=None, *, log: bool = False, path=None, dpi: int = 120):
    """e_i = q_d,i − q_i (4.29) against t, all joints in one axes (one line per joint).

    With ``log=True`` the axes show |e_i| on a logarithmic scale (exact zeros are left out).
    """
    n = _check(result)
    fig, axes = _figure(1, 1, height=4.0)
    ax = axes[0, 0]
    units = set(_units(robot, n, "q"))
    e = result.error
    for i in range(n):
        ax.plot(*_thin(result.t, np.abs(e[:, i]) if log else e[:, i]), label=f"joint {i + 1}")
    if log and np.any(np.abs(e[np.isfinite(e)]) > 0):
        ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(("|e|" if log else "e = q_d − q") + f" [{' / '.join(sorted(units))}]")
    ax.grid(True, which="both" if log else "major", alpha=0.3)
    if n <= MAX_LEGEND:
        ax.legend(loc="best", fontsize="small", ncols=2 if n > 3 else 1)
    _suptitle(fig, _title(result, "tracking error"))
    return _finish(fig, path, dpi)


def torques(result: Result, robot=None, *, path=None, dpi: int = 120):
    """Applied torque τ_i(t) (held over each sample period), one axes per joint.

    Where the commanded torque differs from the applied one (saturation, rate limit, delay),
    it is drawn too, dashed: 2 lines per joint then, 1 otherwise.
    """
    n = _check(result)
    fig, axes = _joint_grid(n)
    voltage = result.info.get("input") == "voltage"
    units = ["V"] * n if voltage else _units(robot, n, "tau")
    symbol = "v" if voltage else "τ"
    u, c = result.torque, result.torque_commanded
    differs = not np.array_equal(u, c, equal_nan=True)
    for i, ax in enumerate(axes):
        ax.step(*_thin(result.t, u[:, i]), where="post", label="applied")
        if differs:
            ax.step(*_thin(result.t, c[:, i]), "--", where="post", label="commanded", alpha=0.8)
        ax.set_ylabel(f"{symbol}{i + 1} [{units[i]}]")
        ax.grid(True, alpha=0.3)
    if differs:
        axes[0].legend(loc="best", fontsize="small")
    _suptitle(fig, _title(result, "motor voltages" if voltage else "joint torques"))
    return _finish(fig, path, dpi)


#: Units of the plant states beyond q, q̇, by name prefix.
_STATE_UNITS = {"I": "A", "qm": "rad (motor)", "qdm": "rad/s (motor)"}


def extra_plant_states(result: Result) -> dict[str, list[int]]:
    """The plant states beyond the joints' q and q̇ (motor currents, motor angles, …), grouped by
    name (``I1 … In`` → "I"): {prefix: column indices into ``result.state``}."""
    groups: dict[str, list[int]] = {}
    for j, name in enumerate(result.plant_state_names):
        prefix = name.rstrip("0123456789")
        if prefix in ("q", "qd"):
            continue
        groups.setdefault(prefix, []).append(j)
    return groups


def plant_states(result: Result, *, path=None, dpi: int = 120):
    """The plant's own states beyond q, q̇ (e.g. motor currents I, motor angles q_M and
    velocities), one axes per kind, labelled with ``result.plant_state_names``. Raises
    ValueError when the plant has none."""
    _check(result)
    groups = extra_plant_states(result)
    if not groups:
        raise ValueError("the plant has no states beyond q and q̇ to plot")
    fig, axes = _figure(len(groups), 1, height=2.6, sharex=True)
    for ax, (prefix, cols) in zip(axes[:, 0], groups.items(), strict=True):
        for j in cols:
            ax.plot(*_thin(result.t, result.state[:, j]), label=result.plant_state_names[j])
        unit = _STATE_UNITS.get(prefix, "")
        ax.set_ylabel(f"{prefix} [{unit}]" if unit else prefix)
        ax.grid(True, alpha=0.3)
        if len(cols) <= MAX_LEGEND:
            ax.legend(loc="best", fontsize="small", ncols=2 if len(cols) > 4 else 1)
    axes[-1, 0].set_xlabel("t [s]")
    _suptitle(fig, _title(result, "plant states beyond q, q̇"))
    return _finish(fig, path, dpi)


def controller_states(result: Result, *, names=None, path=None, dpi: int = 120):
    """The controller's internal state (e.g. parameter estimates θ̂) against t, one axes.

    Lines are labelled with ``result.state_names``; ``names`` selects a subset by name.
    Raises ValueError when the controller has no internal state.
    """
    _check(result)
    z = result.controller_state
    labels = list(result.state_names) or [f"z{j}" for j in range(z.shape[1])]
    if len(labels) != z.shape[1]:
        raise ValueError(f"result has {z.shape[1]} controller states but {len(labels)} state_names")
    if z.shape[1] == 0:
        raise ValueError("the controller has no internal state to plot")
    if names is None:
        index = list(range(z.shape[1]))
    else:
        unknown = [name for name in names if name not in labels]
        if unknown:
            raise ValueError(f"unknown state names {unknown}; the result has {labels}")
        index = [labels.index(name) for name in names]
    fig, axes = _figure(1, 1, height=4.0)
    ax = axes[0, 0]
    for j in index:
        ax.plot(*_thin(result.t, z[:, j]), label=labels[j])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("internal state z [SI unit of each entry]")
    ax.grid(True, alpha=0.3)
    if len(index) <= MAX_LEGEND:
        ax.legend(loc="best", fontsize="small", ncols=2 if len(index) > 4 else 1)
    _suptitle(fig, _title(result, "controller internal state"))
    return _finish(fig, path, dpi)


def end_effector_path(result: Result, robot, *, path=None, dpi: int = 120, positions=None):
    """The tool-point path, actual against reference (fkine(q) and fkine(q_d)): in 3-D, or in
    the plane of the motion when one coordinate stays constant (a planar arm).

    Two lines (actual, reference) and a marker at the start of each; equal axis scales. A long
    run is drawn through at most :data:`PATH_POINTS` evenly spaced samples (and the last).
    ``positions``: the (actual, reference) tool positions, one row per sample, when already
    computed (fkine is then not called).
    """
    n = _check(result)
    if robot.n != n:
        raise ValueError(f"robot {robot.name!r} has {robot.n} joints, the result {n}")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = len(result)
    step = math.ceil(rows / PATH_POINTS) if rows > PATH_POINTS else 1
    if positions is None:
        part = result if step == 1 else _rows(result, step)
        p = part.end_effector(robot)[:, :3, 3]
        p_ref = part.end_effector_reference(robot)[:, :3, 3]
    else:
        p, p_ref = (np.asarray(a, dtype=float) for a in positions)
        if p.shape != (rows, 3) or p_ref.shape != (rows, 3):
            raise ValueError(
                f"positions must be two ({rows}, 3) arrays, got {p.shape}, {p_ref.shape}"
            )
        keep = np.unique(np.r_[np.arange(0, rows, step), rows - 1])
        p, p_ref = p[keep], p_ref[keep]
    both = np.vstack([p, p_ref])
    both = both[np.all(np.isfinite(both), axis=1)]
    lo, hi = (both.min(axis=0), both.max(axis=0)) if both.size else (np.zeros(3), np.ones(3))
    span = max(float(np.max(hi - lo)), 1e-6)
    mid = 0.5 * (lo + hi)
    flat = [i for i in range(3) if hi[i] - lo[i] <= 1e-9 * span]
    title = _title(result, f"end-effector path ({robot.name})")
    names = ("x [m]", "y [m]", "z [m]")
    if len(flat) == 1:  # planar motion: the plane of the other two coordinates
        a, b = (i for i in range(3) if i != flat[0])
        fig = Figure(figsize=(7.0, 6.0), layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.plot(p[:, a], p[:, b], label="actual")
        ax.plot(p_ref[:, a], p_ref[:, b], "--", label="reference")
        ax.scatter(p[0, a], p[0, b], marker="o", color="C0")
        ax.scatter(p_ref[0, a], p_ref[0, b], marker="x", color="C1")
        ax.set_xlim(mid[a] - 0.55 * span, mid[a] + 0.55 * span)
        ax.set_ylim(mid[b] - 0.55 * span, mid[b] + 0.55 * span)
        ax.set_aspect("equal")
        ax.set_xlabel(names[a])
        ax.set_ylabel(names[b])
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize="small")
        _suptitle(fig, f"{title}, in the plane {names[flat[0]][0]} = {mid[flat[0]]:.4g} m")
        return _finish(fig, path, dpi)
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    ax.plot(p[:, 0], p[:, 1], p[:, 2], label="actual")
    ax.plot(p_ref[:, 0], p_ref[:, 1], p_ref[:, 2], "--", label="reference")
    ax.scatter(*p[0], marker="o", color="C0")
    ax.scatter(*p_ref[0], marker="x", color="C1")
    if both.size:
        ax.set_xlim(mid[0] - span / 2, mid[0] + span / 2)
        ax.set_ylim(mid[1] - span / 2, mid[1] + span / 2)
        ax.set_zlim(mid[2] - span / 2, mid[2] + span / 2)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_zlabel(names[2])
    ax.legend(loc="upper left", fontsize="small")
    _suptitle(fig, title)
    return _finish(fig, path, dpi)


def _rows(result: Result, step: int) -> Result:
    """Every ``step``-th sample of ``result`` and its last (for plotting a long path); of a
    result read from its file (a streamed run's), only those rows are read."""
    from .result import ARRAYS

    rows = len(result)
    keep = np.unique(np.r_[np.arange(0, rows, step), rows - 1])
    read = getattr(result, "read", None)
    arrays = {}
    for name in ARRAYS:
        if read is not None and name not in vars(result):
            arrays[name] = np.concatenate(
                [read(name, slice(0, rows, step)), read(name, slice(rows - 1, rows))]
            )
            if (rows - 1) % step == 0:  # the last sample is on the stride already
                arrays[name] = arrays[name][:-1]
        else:
            arrays[name] = getattr(result, name)[keep]
    return Result(
        **arrays, state_names=list(result.state_names), info=dict(result.info),
        plant_state_names=list(result.plant_state_names),
    )  # fmt: skip


def save_all(result: Result, folder, robot=None, *, dpi: int = 120) -> list[Path]:
    """Write every figure that applies to ``result`` as PNG files in ``folder``.

    tracking.png, errors.png (log scale), torques.png, states.png (if the controller has an
    internal state), plant_states.png (if the plant has states beyond q, q̇: motor currents,
    motor angles) and end_effector.png (if ``robot`` is given). Returns the paths written.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    jobs = [
        ("tracking.png", lambda p: joint_tracking(result, robot, path=p, dpi=dpi)),
        ("errors.png", lambda p: tracking_errors(result, robot, log=True, path=p, dpi=dpi)),
        ("torques.png", lambda p: torques(result, robot, path=p, dpi=dpi)),
    ]
    if result.controller_state.shape[1] > 0:
        jobs.append(("states.png", lambda p: controller_states(result, path=p, dpi=dpi)))
    if extra_plant_states(result):
        jobs.append(("plant_states.png", lambda p: plant_states(result, path=p, dpi=dpi)))
    if robot is not None:
        jobs.append(
            ("end_effector.png", lambda p: end_effector_path(result, robot, path=p, dpi=dpi))
        )
    paths = []
    for name, make in jobs:
        path = folder / name
        make(path)
        paths.append(path)
    return paths
