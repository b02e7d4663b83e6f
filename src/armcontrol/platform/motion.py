"""The trajectory generator: a motion queue planned into references ahead of the servo loop.

The book's ``DefaultTrajectoryGenerator`` (ch. 10, §10.3): goals are queued with
:meth:`TrajectoryGenerator.move_to` (a joint goal q, or a Cartesian tool position solved by
:func:`~armcontrol.model.inverse_kinematics.damped_least_squares_ik` from the previous goal),
:meth:`~TrajectoryGenerator.move_via` (via points) or :meth:`~TrajectoryGenerator.follow` (any
joint :class:`~armcontrol.trajectory.Trajectory`). The generator runs in its own thread at its
own ``rate`` (100 Hz by default) and each time samples the plan onto the servo grid up to
``lookahead`` seconds ahead of the servo loop (:class:`~armcontrol.platform.loop.RefRing`:
q_d, q̇_d, q̈_d and three higher derivatives per sample), so the servo never evaluates a
trajectory in Python.

Each move is planned when it becomes current, from the reference's state (q, q̇, q̈) at its
first sample, so the reference is continuous in position, velocity and acceleration across
moves:

- ``profile = "quintic"``: a quintic from that state to the goal at rest
  (:func:`~armcontrol.trajectory.quintic.quintic_segment`), of duration
  D = max(15/8·|Δq|/V, √(10/√3·|Δq|/A)) over the joints (the rest-to-rest quintic's peak
  velocity and acceleration are 15/8·Δq/D and 10/√3·Δq/D²), at least ``min_duration``;
- ``profile = "lspb"``: a synchronised LSPB within V and A
  (:class:`~armcontrol.trajectory.SynchronisedLSPB`) when the move starts at rest (else the
  quintic);
- ``blend = true``: the joint goals of one group (queued in one :meth:`TrajectoryGenerator.
  group` block, or due at one servo time: a program's motion steps without ``wait``) are one
  quintic through them as via points (velocity at each via point by the heuristic rule of
  §4.2.2, :func:`~armcontrol.trajectory.cubic.via_velocities`): the arm passes the
  intermediate goals without stopping, the book's "blending at via points". The group is
  fixed when the goals are queued, so whether the generator's thread planned the first goal
  before the next was queued cannot change the motion.

**When a motion starts.** A goal due at a servo time ``at`` (:meth:`~TrajectoryGenerator.
group`; a program step's time, config.run_program) holds the reference until the first sample
at or after ``at`` and is planned there, so the reference is a function of servo time and of
the goals alone; a goal queued after the generator has written past its time starts at the
first sample not yet written, recorded in ``late_starts`` and as a ``program.late`` event. A
goal without a time starts when it becomes current (the first sample not yet written).

:meth:`~TrajectoryGenerator.stop` clears the queue and brings the reference to rest with a
quintic. A generator swapped in while the arm moves (:meth:`Manipulator.
set_trajectory_generator`) continues from the last sample its predecessor wrote, with that
sample's q, q̇, q̈, so the swap is invisible to the servo (references C²; the torque bound of
the servo swap is not needed).
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config.fields import Choice, Flag, Numbers, Real, Text
from ..config.issues import MISSING
from ..model.inverse_kinematics import damped_least_squares_ik
from ..trajectory.cubic import via_velocities
from ..trajectory.piecewise import PiecewisePolynomial
from ..trajectory.quintic import QuinticViaPoints
from ..trajectory.reference import Trajectory
from ..trajectory.sinusoid import Sinusoid
from ..trajectory.synchronised import SynchronisedLSPB
from .loop import REF_ROWS
from .objects import CommandError, FunctionalObject, register_class

#: Peak |q̇| and |q̈| of the rest-to-rest quintic over Δq in time D: (15/8) Δq/D, (10/√3) Δq/D².
QUINTIC_PEAK_VELOCITY = 15.0 / 8.0
QUINTIC_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)


def sample_block(traj: Trajectory, times: np.ndarray, rows: int = REF_ROWS) -> np.ndarray:
    """(len(times), rows, n): d^k q_d/dt^k at ``times`` for k < rows.

    A :class:`~armcontrol.trajectory.piecewise.PiecewisePolynomial` is evaluated for all times
    at once, with the formula of its ``derivative`` (end values held outside [t₀, t_f]); any
    other trajectory is asked sample by sample.
    """
    times = np.asarray(times, dtype=float)
    n = traj.n
    out = np.zeros((times.size, rows, n))
    if isinstance(traj, Shifted):
        return sample_block(traj.inner, times - traj.shift, rows)
    if isinstance(traj, _Hold):
        out[:, 0] = traj.q
        return out
    if type(traj) is Sinusoid:  # closed form, vectorised over time (as the simulator samples it)
        tt = times[:, None]
        for k in range(rows):
            out[:, k] = traj.derivative(tt, k)
        return out
    if isinstance(traj, PiecewisePolynomial):
        b = traj.breaks
        c = traj.coefficients
        inside = (times >= traj.t0) & (times <= traj.tf)
        tt = np.clip(times, traj.t0, traj.tf)
        j = np.clip(np.searchsorted(b, tt, "right") - 1, 0, c.shape[0] - 1)
        s = tt - b[j]
        d = c.shape[1]
        for k in range(min(rows, d)):
            m = np.arange(k, d)
            factor = np.array([math.perm(int(mm), k) for mm in m], dtype=float)
            powers = factor * s[:, None] ** (m - k)
            block = np.einsum("tm,tmi->ti", powers, c[j, k:])
            if k > 0:
                block[~inside] = 0.0
            out[:, k] = block
        return out
    for r, t in enumerate(times):
        for k in range(rows):
            out[r, k] = traj.derivative(float(t), k)
    return out


@dataclass(frozen=True, eq=False)
class Shifted(Trajectory):
    """``inner`` delayed by ``shift`` seconds: q_d(t) = inner(t − shift)."""

    inner: Trajectory
    shift: float

    @property
    def n(self) -> int:
        return self.inner.n

    def derivative(self, t: float, k: int) -> np.ndarray:
        return self.inner.derivative(t - self.shift, k)


@dataclass
class Segment:
    """A planned motion on the servo's time axis: ``traj`` from ``start`` to ``end`` [s]."""

    traj: Trajectory
    start: float
    end: float
    label: str = ""


@dataclass
class Goal:
    """A queued motion: a joint goal (``q``), via points (``points``) or a trajectory."""

    kind: str
    q: np.ndarray | None = None
    points: np.ndarray | None = None
    traj: Trajectory | None = None
    duration: float | None = None
    label: str = ""
    #: servo time [s] the motion is due to start (a program step's time; None: when current)
    at: float | None = None
    #: goals of one group (one :meth:`TrajectoryGenerator.group` block without a time, or one
    #: servo time ``at``) are the only ones ``blend`` passes as via points of one motion
    group: object = 0
    #: servo time [s] the planned motion ends (set when it is planned)
    end: float | None = None
    #: servo time [s] the planned motion starts (set when it is planned)
    start: float | None = None


TRAJECTORY_CONFIG = {
    "manipulator": Text(None, "the manipulator this generator drives (else attach it in code)"),
    "rate": Real(100.0, "the generator's own rate [Hz]", gt=0),
    "lookahead": Real(0.05, "how far ahead of the servo the references are written [s]", gt=0),
    "profile": Choice(("quintic", "lspb"), "quintic", "the profile of a move"),
    "max_velocity": Numbers(1.0, "V: joint speed limit of a planned move [rad/s]", gt=0),
    "max_acceleration": Numbers(
        2.0, "A: joint acceleration limit of a planned move [rad/s²]", gt=0
    ),
    "min_duration": Real(0.2, "shortest move [s]", gt=0),
    "blend": Flag(
        True,
        "goals of one group (one program time, one group() block) pass their intermediate "
        "goals without stopping",
    ),
}


@register_class("DefaultTrajectoryGenerator")
class TrajectoryGenerator(FunctionalObject):
    """The motion queue and its planner (module docstring). Attach to a manipulator with
    :meth:`Manipulator.set_trajectory_generator`."""

    CONFIG = TRAJECTORY_CONFIG
    SHUTDOWN_ORDER = 10

    def __init__(self, name: str, manager=None):
        super().__init__(name, manager)
        self.manipulator = None
        self.rate = 100.0
        self.lookahead = 0.05
        self.profile = "quintic"
        self.V: np.ndarray | float = 1.0
        self.A: np.ndarray | float = 2.0
        self.min_duration = 0.2
        self.blend = True
        #: servo time [s] beyond which no hold reference is written while the queue is empty
        #: (a running program's next step time: :meth:`hold_until`); None: no limit
        self.horizon: float | None = None
        self._queue: deque[Goal] = deque()
        self._current: Segment | None = None
        self._hold_q: np.ndarray | None = None
        self._last_goal: np.ndarray | None = None
        self._lock = threading.RLock()
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.moves_done = 0
        self._busy_until = 0.0
        self._groups = 0
        self._stamp = threading.local()
        self.late_starts: list[tuple[float, float]] = []  # (program time, planned start) [s]
        self.default_for: str | None = None
        pos = Numbers(None, "a Cartesian tool position [x, y, z] (m)", ranks=(1,), length=3)
        self.add_command(
            "move_to",
            self._cmd_move_to,
            {
                "q": Numbers(None, "a joint goal (n numbers)", ranks=(1,)),
                "position": pos,
                "duration": Real(None, "the move's duration [s] (default: from the limits)", gt=0),
            },
            "queue a move to a joint goal q or a tool position",
            moves=True,
        )
        self.add_command(
            "move_via",
            self._cmd_move_via,
            {
                "points": Numbers(MISSING, "via points: a list of joint vectors", ranks=(2,)),
                "duration": Real(None, "total duration [s]", gt=0),
            },
            "queue a motion through joint via points",
            moves=True,
        )
        self.add_command("stop", self.stop, doc="clear the queue and come to rest", moves=True)

    # --- configuration ------------------------------------------------------------------------
    def on_configure(self, config: dict) -> None:
        self.rate = float(config.get("rate", 100.0))
        self.lookahead = float(config.get("lookahead", 0.05))
        self.profile = config.get("profile", "quintic")
        self.V = np.asarray(config.get("max_velocity", 1.0), dtype=float)
        self.A = np.asarray(config.get("max_acceleration", 2.0), dtype=float)
        self.min_duration = float(config.get("min_duration", 0.2))
        self.blend = bool(config.get("blend", True))

    # --- the servo side -----------------------------------------------------------------------
    def attach(self, manipulator, resume: bool = False) -> None:
        """Drive ``manipulator``'s reference ring. ``resume``: continue from the last sample
        already written (a swap while moving), else start holding ``hold_q`` at sample 0."""
        with self._lock:
            self.manipulator = manipulator
            loop = manipulator.loop
            if resume and loop is not None and loop.refs.filled:
                row = loop.refs.row(loop.refs.filled - 1)
                t = (loop.refs.filled - 1) * loop.T
                q, v, a = row[0].copy(), row[1].copy(), row[2].copy()
                if np.any(v != 0) or np.any(a != 0):
                    self._current = self._rest_segment(t, q, v, a)
                    self._busy_until = self._current.end
                else:
                    self._current = Segment(_Hold(q), t, t, "hold")
                self._hold_q = q
                self._last_goal = q.copy()

    def detach(self) -> None:
        """Stop writing references (the thread ends)."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        self._thread = None
        with self._lock:
            self.manipulator = None

    def reset(self, q0) -> None:
        """Hold ``q0`` from sample 0 (before the servo loop starts)."""
        with self._lock:
            q0 = np.asarray(q0, dtype=float).copy()
            self._hold_q = q0
            self._last_goal = q0.copy()
            if self._current is None:
                self._current = Segment(_Hold(q0), 0.0, 0.0, "hold")
            self._fill_to(self._target_row())

    @property
    def _loop(self):
        m = self.manipulator
        return None if m is None else m.loop

    def _target_row(self) -> int:
        loop = self._loop
        if loop is None:
            return 0
        return loop.cycle_index + int(math.ceil(self.lookahead / loop.T)) + 1

    def on_start(self) -> None:
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name=f"{self.name}-tg", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        from .loop import boost_thread

        period = 1.0 / self.rate
        m = self.manipulator
        if m is not None:
            boost_thread(m.helper_priority)
        while not self._stop.is_set():
            try:
                with self._lock:
                    self._fill_to(self._target_row())
            except Exception as exc:  # a planning bug: stop moving, report
                self.fail(
                    f"the trajectory generator failed: {type(exc).__name__}: {exc}",
                    kind="trajectory",
                )
                return
            self._stop.wait(period)

    def on_shutdown(self, reason: str) -> None:
        self._stop.set()

    def shutdown_done(self) -> bool:
        return self._thread is None or not self._thread.is_alive()

    # --- planning -------------------------------------------------------------------------------
    def _fill_to(self, upto: int) -> None:
        loop = self._loop
        if loop is None:
            return
        refs = loop.refs
        T = loop.T
        k = refs.filled
        while k < upto:
            t = k * T
            seg = self._current
            if seg is None:
                assert self._hold_q is not None  # set when the loop attached
                seg = self._current = Segment(_Hold(self._hold_q), t, t, "hold")
            due = bool(self._queue) and self._due(self._queue[0], k, T)
            if (t > seg.end + 1e-12 and (due or seg.label != "hold")) or (
                seg.label == "hold" and due
            ):
                state = self._state_at(seg, t)
                nxt = self._plan_next(t, state)
                if nxt is not None:
                    self._current = seg = nxt
                    self._busy_until = max(self._busy_until, nxt.end)
                elif seg.label != "hold":
                    self.moves_done += 1
                    self._hold_q = state[0]
                    self._current = seg = Segment(_Hold(state[0]), t, t, "hold")
            if seg.label == "hold" or not math.isfinite(seg.end):
                stop = upto
                if seg.label == "hold" and self._queue and self._queue[0].at is not None:
                    # hold until the sample the next motion is due at, and plan it there
                    stop = min(upto, max(k + 1, self._due_row(self._queue[0].at, T)))
                elif seg.label == "hold" and not self._queue and self.horizon is not None:
                    # a program's next step is due at the horizon: hold no further (the
                    # servo holds on an underrun if the program is later than the arm)
                    stop = min(upto, self._due_row(self.horizon, T))
                    if stop <= k:
                        break
            else:
                stop = min(upto, int(math.floor(seg.end / T + 1e-9)) + 1)
                stop = max(stop, k + 1)
            times = np.arange(k, stop) * T
            refs.write(k, sample_block(seg.traj, times))
            k = stop

    @staticmethod
    def _due_row(at: float, T: float) -> int:
        """The first servo sample at or after servo time ``at``."""
        return int(math.ceil(at / T - 1e-9))

    def _due(self, goal: Goal, k: int, T: float) -> bool:
        return goal.at is None or k >= self._due_row(goal.at, T)

    def _state_at(self, seg: Segment, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        b = sample_block(seg.traj, np.array([t]), 3)[0]
        return b[0], b[1], b[2]

    def _duration(self, dq: np.ndarray) -> float:
        a = np.abs(dq)
        if self.profile == "lspb":
            n = dq.size
            D = SynchronisedLSPB.minimum_duration(
                np.zeros(n), dq, np.broadcast_to(self.V, n), np.broadcast_to(self.A, n)
            )
        else:
            D = float(
                np.max(
                    np.maximum(
                        QUINTIC_PEAK_VELOCITY * a / self.V,
                        np.sqrt(QUINTIC_PEAK_ACCELERATION * a / self.A),
                    )
                )
            )
        return max(D, self.min_duration)

    def _plan_next(self, t: float, state) -> Segment | None:
        T = self._loop.T
        if not self._queue or not self._due(self._queue[0], int(round(t / T)), T):
            return None
        q0, v0, a0 = state
        goal = self._queue.popleft()
        taken = [goal]
        seg = self._plan(t, state, goal, taken)
        for g in taken:
            g.start, g.end = t, seg.end
        if goal.at is None:  # a command of its own (not a program's step): no horizon
            self.horizon = None
        elif self.horizon is not None:
            # a program's motion: its next step is due when it ends, at the earliest
            self.horizon = max(self.horizon, seg.end)
        T = self._loop.T
        if goal.at is not None and int(round(t / T)) > self._due_row(goal.at, T):
            self.late_starts.append((goal.at, t))
            if self.manager is not None:
                self.manager.event(
                    "program.late",
                    f"{self.name}: {goal.label} was due at servo time {goal.at:.4f} s and starts "
                    f"at {t:.4f} s (the program step came {1e3 * (t - goal.at):.1f} ms late)",
                    source=self.name,
                    t=t,
                )
        return seg

    def _plan(self, t: float, state, goal: Goal, taken: list[Goal]) -> Segment:
        q0, v0, a0 = state
        if goal.kind == "trajectory":
            traj = goal.traj
            assert traj is not None  # (what a "trajectory" goal holds)
            start = goal.duration  # the requested start time, or None: now
            t0 = float(getattr(traj, "t0", 0.0))  # a trajectory without a start starts at 0
            shift = t - t0 if start is None else start - t0
            inner = traj if abs(shift) < 1e-15 else Shifted(traj, shift)
            end = float(getattr(traj, "tf", np.inf)) + shift  # without an end: forever
            return Segment(inner, t, end, goal.label or "follow")
        if goal.kind == "joint":
            points: list[Any] = [goal.q]  # (what a "joint" goal holds)
            while (
                self.blend
                and self._queue
                and self._queue[0].kind == "joint"
                and self._queue[0].group == goal.group
                and goal.duration is None
                and self._queue[0].duration is None
            ):
                taken.append(self._queue.popleft())
                points.append(taken[-1].q)
        else:
            assert goal.points is not None  # (what a "points" goal holds)
            points = list(goal.points)
        path = np.vstack([q0, *points])
        legs = [self._duration(path[k + 1] - path[k]) for k in range(len(points))]
        if goal.duration is not None:
            total = sum(legs)
            legs = [leg * goal.duration / total for leg in legs]
        times = t + np.concatenate([[0.0], np.cumsum(legs)])
        at_rest = not (np.any(v0) or np.any(a0))
        if len(points) == 1 and self.profile == "lspb" and at_rest:
            n = q0.size
            traj = SynchronisedLSPB.create(
                q0,
                points[0],
                np.broadcast_to(self.V, n),
                np.broadcast_to(self.A, n),
                duration=max(
                    legs[0],
                    SynchronisedLSPB.minimum_duration(
                        q0, points[0], np.broadcast_to(self.V, n), np.broadcast_to(self.A, n)
                    ),
                ),
                t0=t,
            )
            return Segment(traj, t, traj.tf, goal.label or "move")
        vel = via_velocities(times, path, "heuristic") if len(points) > 1 else np.zeros_like(path)
        vel[0] = v0
        vel[-1] = 0.0
        acc = np.zeros_like(path)
        acc[0] = a0
        traj = QuinticViaPoints.create(times, path, vel, acc)
        return Segment(traj, t, float(times[-1]), goal.label or "move")

    def _rest_segment(self, t, q, v, a) -> Segment:
        """A quintic from (q, v, a) to rest at q + v·D/2 (D from the limits)."""
        D = max(self.min_duration, float(np.max(2.0 * np.abs(v) / np.asarray(self.A))))
        goal = q + 0.5 * D * v
        traj = QuinticViaPoints.create(
            [t, t + D], [q, goal], [v, np.zeros_like(v)], [a, np.zeros_like(a)]
        )
        return Segment(traj, t, t + D, "stop")

    # --- when queued goals start, and which blend ------------------------------------------
    def _stamped(self, goal: Goal) -> Goal:
        """``goal`` with this thread's program time and group (:meth:`scheduled`,
        :meth:`group`), else a group of its own, due when it becomes current."""
        stamp = getattr(self._stamp, "value", None)
        if stamp is None:
            self._groups += 1
            goal.group = self._groups
        else:
            goal.at, goal.group = stamp
            self._stamp.goals.append(goal)
        return goal

    @contextmanager
    def group(self, at: float | None = None):
        """Goals queued by this thread inside the block are one group: with ``blend`` they are
        one motion through the intermediate goals. ``at``: the servo time [s] the group is due
        to start (the reference holds until then; every block with the same ``at`` is one
        group), else when it becomes current. The block
        yields the list of the goals it queued (each gets ``start`` and ``end`` when planned).

        The decision is made when the goals are queued, so a motion is the same whenever the
        generator's thread happens to plan it (goals queued one by one outside a block are
        never blended: whether the next one were already queued when the first was planned
        would be a race between the threads)."""
        with self._lock:
            self._groups += 1
            key: object = self._groups if at is None else ("at", float(at))
        outer = getattr(self._stamp, "value", None), getattr(self._stamp, "goals", None)
        self._stamp.value, self._stamp.goals = (None if at is None else float(at), key), []
        try:
            yield self._stamp.goals
        finally:
            self._stamp.value, self._stamp.goals = outer[0], outer[1] or []

    def frontier(self) -> float:
        """Servo time [s] up to which references are written (a motion due before it comes
        late)."""
        loop = self._loop
        return 0.0 if loop is None else loop.refs.filled * loop.T

    # --- the motion commands ----------------------------------------------------------------
    def _model(self):
        if self.manipulator is None:
            raise CommandError(f"{self.name} is not attached to a manipulator")
        return self.manipulator.robot

    def move_to(self, q=None, *, position=None, duration: float | None = None) -> np.ndarray:
        """Queue a move to joint goal ``q`` or tool ``position`` (x, y, z); returns the joint
        goal. A position is solved by damped least squares from the previous goal."""
        robot = self._model()
        if (q is None) == (position is None):
            raise CommandError("give exactly one of q (a joint goal) or position (x, y, z)")
        if q is not None:
            goal = np.asarray(q, dtype=float).reshape(-1)
            if goal.shape != (robot.n,) or not np.all(np.isfinite(goal)):
                raise CommandError(f"q must be {robot.n} finite numbers, got {q!r}")
            lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
            bad = np.flatnonzero((goal < lo) | (goal > hi))
            if bad.size:
                i = int(bad[0])
                raise CommandError(
                    f"q[{i}] = {goal[i]:.6g} is outside joint {i + 1}'s limits "
                    f"[{lo[i]:.6g}, {hi[i]:.6g}]"
                )
            label = "move"
        else:
            p = np.asarray(position, dtype=float).reshape(-1)
            if p.shape != (3,) or not np.all(np.isfinite(p)):
                raise CommandError(f"position must be 3 finite numbers, got {position!r}")
            guess = self._last_goal if self._last_goal is not None else np.zeros(robot.n)
            sol = damped_least_squares_ik(robot, p, guess, tolerance=1e-9)
            if not sol.converged:
                raise CommandError(
                    f"position {p.tolist()} is not reachable from q = {np.round(guess, 4).tolist()}"
                    f" (inverse kinematics residual {sol.residual:.3g} m)"
                )
            goal = sol.q
            label = f"move to {p.tolist()}"
        with self._lock:
            self._queue.append(self._stamped(Goal("joint", q=goal, duration=duration, label=label)))
            self._last_goal = goal.copy()
        return goal

    def move_via(self, points, duration: float | None = None) -> None:
        """Queue one motion through joint via points (quintic, heuristic via velocities)."""
        robot = self._model()
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != robot.n or not np.all(np.isfinite(pts)):
            raise CommandError(f"points must be a list of {robot.n}-joint vectors")
        with self._lock:
            self._queue.append(
                self._stamped(Goal("via", points=pts, duration=duration, label="via"))
            )
            self._last_goal = pts[-1].copy()

    def follow(self, traj: Trajectory, start: float | None = None) -> None:
        """Queue ``traj`` (any joint trajectory), started when it becomes current (or at servo
        time ``start``); it must begin where the reference then is."""
        robot = self._model()
        if getattr(traj, "n", robot.n) != robot.n:
            raise CommandError(f"the trajectory has {traj.n} joints, the arm {robot.n}")
        with self._lock:
            self._queue.append(
                self._stamped(Goal("trajectory", traj=traj, duration=start, label="follow"))
            )
            t_end = getattr(traj, "tf", None)
            if t_end is not None:
                self._last_goal = np.asarray(traj.derivative(t_end, 0), dtype=float)

    def hold_until(self, at: float | None) -> None:
        """While a program runs, write the hold reference no further than servo time ``at``
        (None: no limit) when no motion is queued; a motion planned from a program step moves
        it to the motion's end. So a program step that is queued after its predecessor's
        motion was planned, however late its thread runs, still starts at its own time (the
        generator does not run ahead of the program with a hold)."""
        with self._lock:
            self.horizon = None if at is None else float(at)

    def stop(self) -> None:
        """Clear the queue and bring the reference to rest (and lift a program's horizon)."""
        with self._lock:
            self.horizon = None
            self._queue.clear()
            loop = self._loop
            if loop is None or not loop.refs.filled:
                return
            k = loop.refs.filled
            row = loop.refs.row(k - 1)
            t = (k - 1) * loop.T
            self._current = self._rest_segment(t, row[0].copy(), row[1].copy(), row[2].copy())
            self._busy_until = max(self._busy_until, self._current.end)
            self._last_goal = self._current.traj.derivative(self._current.end, 0)

    def _cmd_move_to(self, q=None, position=None, duration=None):
        return {"goal": self.move_to(q, position=position, duration=duration).tolist()}

    def _cmd_move_via(self, points, duration=None):
        self.move_via(points, duration)
        return {"queued": len(points)}

    # --- waiting ----------------------------------------------------------------------------------
    @property
    def idle(self) -> bool:
        """No motion queued or under way (the servo has passed the last move's end)."""
        loop = self._loop
        with self._lock:
            if self._queue:
                return False
            if self._busy_until <= 0.0:
                return True
            if loop is None:
                return False
            # the generator plans ahead: idle once the servo has run (and logged) the sample
            # at the end of the last motion planned
            return (loop.cycle_index - 1) * loop.T >= self._busy_until

    def wait(self, timeout: float = 60.0) -> bool:
        """Block until :attr:`idle` (True) or ``timeout`` / the servo loop has stopped (False)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            loop = self._loop
            if loop is not None and loop.done.is_set():
                return False
            if self.idle:
                return True
            time.sleep(0.005)
        return False

    def extra_status(self) -> dict:
        seg = self._current
        return dict(
            manipulator=None if self.manipulator is None else self.manipulator.name,
            rate=self.rate,
            profile=self.profile,
            queued=len(self._queue),
            current=None if seg is None else dict(label=seg.label, start=seg.start, end=seg.end),
            moves_done=self.moves_done,
            idle=self.idle,
        )


@dataclass(frozen=True, eq=False)
class _Hold(Trajectory):
    """q_d = q (constant), every derivative zero."""

    q: np.ndarray

    @property
    def n(self) -> int:
        return self.q.shape[0]

    def derivative(self, t: float, k: int) -> np.ndarray:
        return self.q.copy() if k == 0 else np.zeros_like(self.q)


__all__ = ["Segment", "Shifted", "TrajectoryGenerator", "sample_block"]
