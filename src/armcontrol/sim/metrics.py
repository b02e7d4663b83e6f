"""Metrics of a :class:`~armcontrol.sim.result.Result`: error, settling, torque, chattering.

Every metric is a function of the logged samples k = 0 … N (uniformly spaced in time, as the
simulator logs them) and returns one number per joint, an array of shape (n,). The tracking
error is the book's e = q_d − q (4.29). :func:`summary` collects them all and
:func:`format_summary` prints them as the table ``armcontrol run`` shows.

A digital run with an ``output_interval`` of k periods logs every k-th sample only; the metric
functions then see the logged samples (a peak between them is missed, and the total variation
of a chattering torque is lost). Such a run computes, from every sample as it goes, the max
and RMS error, the settling time at :data:`DEFAULT_TOLERANCE`, the peak torque and the total
variation (``result.info["every_sample"]``, :mod:`~armcontrol.sim.sample_log`):
:func:`summary` takes those, the steady-state error from the logged samples, and says so
(:attr:`Summary.basis`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .result import Result

#: Settling tolerance of :func:`summary` when none is given [rad or m].
DEFAULT_TOLERANCE = 1e-3
#: Fraction of the run that :func:`summary` takes as the steady-state window when none is given.
DEFAULT_WINDOW_FRACTION = 0.1


def _check_result(result: Result) -> None:
    if not isinstance(result, Result):
        raise TypeError(f"result must be an armcontrol.sim.Result, got {type(result).__name__}")
    if len(result) == 0:
        raise ValueError("result has no samples; a metric needs at least one")


def _samples_after(result: Result, start: float) -> np.ndarray:
    """Boolean mask of the samples with t ≥ ``start`` (at least the last sample)."""
    if not math.isfinite(start):
        raise ValueError(f"start must be a finite time in s, got {start!r}")
    mask = result.t >= start
    if not mask.any():
        raise ValueError(f"start = {start:g} s is after the last sample (t = {result.t[-1]:g} s)")
    return mask


def _torque(result: Result, which: str) -> np.ndarray:
    if which == "applied":
        return result.torque
    if which == "commanded":
        return result.torque_commanded
    raise ValueError(f"which must be 'applied' or 'commanded', got {which!r}")


def rms_error(result: Result, *, start: float = 0.0) -> np.ndarray:
    """Root-mean-square tracking error per joint over the samples with t ≥ ``start``.

    e_rms,i = sqrt( (1/K) Σ_k e_i(t_k)² ), e = q_d − q (4.29), K the number of samples.
    """
    _check_result(result)
    e = result.error[_samples_after(result, start)]
    return np.sqrt(np.mean(e**2, axis=0))


def max_error(result: Result, *, start: float = 0.0) -> np.ndarray:
    """Largest |e_i(t_k)| per joint over the samples with t ≥ ``start``."""
    _check_result(result)
    return np.max(np.abs(result.error[_samples_after(result, start)]), axis=0)


def steady_state_error(result: Result, window: float) -> np.ndarray:
    """Largest |e_i| per joint over the last ``window`` seconds of the run.

    max_{t_k ≥ t_N − window} |e_i(t_k)|. A window longer than the run covers the whole run.
    """
    _check_result(result)
    if not (math.isfinite(window) and window > 0):
        raise ValueError(f"window must be > 0 s, got {window!r}")
    return max_error(result, start=float(result.t[-1]) - window)


def settling_time(result: Result, tolerance) -> np.ndarray:
    """Per joint, the time after which |e_i| stays within ``tolerance``.

    t_s,i = the last sample instant t_k with |e_i(t_k)| > tol_i (a non-finite error counts as
    outside). A joint whose error is inside from the first sample on settles at t_0; a joint
    still outside at the last sample has not settled and gets ``inf``. The answer is exact to
    the sample resolution: the true crossing lies in [t_s, t_s + Δt).

    Parameters
    ----------
    tolerance : float or (n,) array
        Admissible |e_i| [rad or m], > 0.
    """
    _check_result(result)
    n = result.q.shape[1]
    tol = np.asarray(tolerance, dtype=float)
    if tol.ndim == 0:
        tol = np.full(n, float(tol))
    if tol.shape != (n,) or not (np.all(np.isfinite(tol)) and np.all(tol > 0)):
        raise ValueError(f"tolerance must be > 0 (a number or {n} numbers), got {tolerance!r}")
    outside = ~(np.abs(result.error) <= tol)
    out = np.full(n, float(result.t[0]))
    for i in range(n):
        k = np.flatnonzero(outside[:, i])
        if k.size == 0:
            continue
        out[i] = math.inf if k[-1] == len(result) - 1 else float(result.t[k[-1]])
    return out


def peak_torque(result: Result, *, which: str = "applied") -> np.ndarray:
    """Largest |τ_i(t_k)| per joint, of the applied (``"applied"``) or the commanded torque."""
    _check_result(result)
    return np.max(np.abs(_torque(result, which)), axis=0)


def control_total_variation(result: Result, *, which: str = "applied") -> np.ndarray:
    """Total variation of the torque per joint, the chattering measure.

    TV_i = Σ_{k=0}^{N−1} |u_i(t_{k+1}) − u_i(t_k)|. A smooth torque has a TV close to its net
    excursion; a chattering one (e.g. a switching robust term) grows with the number of
    switches: a square wave of amplitude A with m transitions has TV = 2 A m.
    """
    _check_result(result)
    u = _torque(result, which)
    return np.sum(np.abs(np.diff(u, axis=0)), axis=0)


@dataclass(frozen=True, eq=False)
class EndEffectorError:
    """Tool-point error between the actual and the reference pose along a run.

    ``position[k] = ‖p(q(t_k)) − p(q_d(t_k))‖`` [m], ``orientation[k]`` the angle of the
    rotation R(q_d)ᵀ R(q) [rad]; ``max_position``, ``rms_position`` and ``max_orientation``
    summarize them.
    """

    t: np.ndarray
    position: np.ndarray
    orientation: np.ndarray

    @property
    def max_position(self) -> float:
        return float(np.max(self.position))

    @property
    def rms_position(self) -> float:
        return float(np.sqrt(np.mean(self.position**2)))

    @property
    def max_orientation(self) -> float:
        return float(np.max(self.orientation))


def end_effector_error(result: Result, robot) -> EndEffectorError:
    """Position and orientation error of the tool, fkine(q) against fkine(q_d), at every sample.

    The angle of R_dᵀ R is arccos((trace(R_dᵀ R) − 1) / 2), clipped to [0, π].
    """
    _check_result(result)
    if robot.n != result.q.shape[1]:
        raise ValueError(
            f"robot {robot.name!r} has {robot.n} joints, the result {result.q.shape[1]}"
        )
    from ..model.kinematics import fkine_path

    q, q_ref = result.q, result.q_ref
    rows = q.shape[0]
    position, orientation = np.empty(rows), np.empty(rows)
    for a in range(0, max(rows, 1), POSE_BLOCK):  # tool poses a block at a time (4×4 each)
        b = min(rows, a + POSE_BLOCK)
        actual, reference = fkine_path(robot, q[a:b]), fkine_path(robot, q_ref[a:b])
        position[a:b] = np.linalg.norm(actual[:, :3, 3] - reference[:, :3, 3], axis=1)
        trace = np.einsum("kji,kji->k", reference[:, :3, :3], actual[:, :3, :3])
        orientation[a:b] = np.arccos(np.clip(0.5 * (trace - 1.0), -1.0, 1.0))
    return EndEffectorError(t=result.t.copy(), position=position, orientation=orientation)


#: Samples whose tool poses :func:`end_effector_error` holds at once.
POSE_BLOCK = 1 << 16


@dataclass(frozen=True, eq=False)
class Summary:
    """The metrics of one run, per joint (arrays of shape (n,)), with the settings used.

    ``end_effector_max`` / ``end_effector_rms`` are the tool position error [m] (None when no
    robot was given). ``status`` is the run's status ("completed" or "stopped: …").
    """

    rms_error: np.ndarray
    max_error: np.ndarray
    steady_state_error: np.ndarray
    settling_time: np.ndarray
    peak_torque: np.ndarray
    control_total_variation: np.ndarray
    window: float
    tolerance: float
    duration: float
    samples: int
    status: str
    end_effector_max: float | None = None
    end_effector_rms: float | None = None
    basis: str = ""

    @property
    def n(self) -> int:
        return self.rms_error.shape[0]

    def to_dict(self) -> dict:
        """Plain Python values (lists of floats), e.g. for JSON or a batch table."""
        out = {}
        for name in _PER_JOINT:
            out[name] = [float(v) for v in getattr(self, name)]
        for name in (
            "window",
            "tolerance",
            "duration",
            "samples",
            "status",
            "end_effector_max",
            "end_effector_rms",
            "basis",
        ):
            out[name] = getattr(self, name)
        return out

    def __str__(self) -> str:
        return format_summary(self)


_PER_JOINT = (
    "rms_error",
    "max_error",
    "steady_state_error",
    "settling_time",
    "peak_torque",
    "control_total_variation",
)


def summary(
    result: Result,
    robot=None,
    *,
    window: float | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
) -> Summary:
    """All metrics of ``result``.

    Parameters
    ----------
    robot : Robot, optional
        Adds the end-effector position error (max and RMS over the run).
    window : float, optional
        Steady-state window [s]; default the last 10 % of the logged run.
    tolerance : float
        Settling tolerance on |e_i| [rad or m].
    """
    _check_result(result)
    duration = float(result.t[-1] - result.t[0])
    if window is None:
        window = DEFAULT_WINDOW_FRACTION * duration if duration > 0 else 1.0
    ee_max = ee_rms = None
    if robot is not None:
        ee = end_effector_error(result, robot)
        ee_max, ee_rms = ee.max_position, ee.rms_position
    every = result.info.get("every_sample")
    if every is not None and float(every["tolerance"]) == float(tolerance):
        per_joint = {name: np.asarray(every[name], dtype=float) for name in _EVERY_SAMPLE}
        k = int(result.info.get("logged_every", 1))
        basis = (
            f"rms, max error, settling, peak torque and TV from all {every['samples']:,} "
            f"samples (computed during the run); steady-state and end-effector error from the "
            f"{len(result):,} logged (one in {k:,})"
        )
    else:
        per_joint = dict(
            rms_error=rms_error(result),
            max_error=max_error(result),
            settling_time=settling_time(result, tolerance),
            peak_torque=peak_torque(result),
            control_total_variation=control_total_variation(result),
        )
        k = int(result.info.get("logged_every", 1))
        basis = "" if k == 1 else f"from the {len(result):,} logged samples (one in {k:,})"
    return Summary(
        **per_joint,
        steady_state_error=steady_state_error(result, window),
        window=float(window),
        tolerance=float(tolerance),
        duration=duration,
        samples=len(result),
        status=str(result.info.get("status", "unknown")),
        end_effector_max=ee_max,
        end_effector_rms=ee_rms,
        basis=basis,
    )


#: The metrics a decimated run computes from every sample (``info["every_sample"]``).
_EVERY_SAMPLE = ("rms_error", "max_error", "settling_time", "peak_torque",
                 "control_total_variation")  # fmt: skip


def format_summary(summary_or_result: Summary | Result, robot=None, **options) -> str:
    """The metrics as a text table, one row per joint (what ``armcontrol run`` prints).

    Takes a :class:`Summary`, or a :class:`Result` (then ``robot`` and ``options`` go to
    :func:`summary`). Errors are in rad (revolute) or m (prismatic), torques in N m or N.
    """
    s = summary_or_result
    if isinstance(s, Result):
        s = summary(s, robot, **options)
    elif robot is not None or options:
        raise TypeError("robot and options apply only when a Result is given")
    if not isinstance(s, Summary):
        raise TypeError(f"expected a Summary or a Result, got {type(s).__name__}")
    headers = (
        ("joint", ""),
        ("rms error", ""),
        ("max error", ""),
        ("steady-state", f"(last {s.window:.3g} s)"),
        ("settling [s]", f"(|e| ≤ {s.tolerance:.3g})"),
        ("peak torque", ""),
        ("torque TV", "(chattering)"),
    )
    rows = []
    for i in range(s.n):
        ts = s.settling_time[i]
        rows.append(
            (
                str(i + 1),
                f"{s.rms_error[i]:.4g}",
                f"{s.max_error[i]:.4g}",
                f"{s.steady_state_error[i]:.4g}",
                "not settled" if math.isinf(ts) else f"{ts:.4g}",
                f"{s.peak_torque[i]:.4g}",
                f"{s.control_total_variation[i]:.4g}",
            )
        )
    widths = [max(len(h[0]), len(h[1]), *(len(r[j]) for r in rows)) for j, h in enumerate(headers)]
    line = lambda cells: "  ".join(c.rjust(w) for c, w in zip(cells, widths, strict=True))
    out = [
        f"status: {s.status}; {s.duration:.6g} s, {s.samples} samples",
        line([h[0] for h in headers]),
        line([h[1] for h in headers]),
        *(line(r) for r in rows),
        "errors in rad (revolute) or m (prismatic); torques in N m or N",
    ]
    if s.basis:
        out.append(f"metrics: {s.basis}")
    if s.end_effector_max is not None:
        out.append(
            f"end-effector position error: max {s.end_effector_max:.4g} m, "
            f"rms {s.end_effector_rms:.4g} m"
        )
    return "\n".join(out)
