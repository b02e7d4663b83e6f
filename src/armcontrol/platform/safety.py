"""Safety and error management: limits, faults, and the safe action each fault leads to.

Every servo cycle (:mod:`armcontrol.platform.loop`) checks, in compiled code, before and after
the law:

=================  ==========================================================================
fault              when
=================  ==========================================================================
``nan``            a measured q or q̇ is NaN or infinite
``stuck``          a joint's q is bitwise unchanged for ``stuck_cycles`` new samples while
                   |q̇| or |q̇_d| exceeds ``stuck_speed`` (an encoder that stopped counting)
``position``       q outside the joint limits (the arm's ``qlim``, shrunk by ``position_margin``)
``velocity``       |q̇_i| above ``velocity_limit``
``workspace``      the tool outside the workspace box or behind a virtual wall
                   (nᵀx + d₀ < 0 for a wall n, d₀)
``torque``         the law's torque NaN/infinite, or |τ_i| above ``torque_limit``
=================  ==========================================================================

and in the loop's Python around it: ``dropped`` (``max_dropped`` consecutive cycles without a new
sample: dropped or late packets), ``late`` (a sample older than ``late_tolerance``, measured
against the oldest age seen), ``link`` (no new sample for ``watchdog`` seconds, or the
backend's :class:`~armcontrol.platform.hardware.LinkLost`), ``robot`` (the robot reports a
fault of its own), ``deadline`` (a cycle later than ``deadline_tolerance``), ``controller`` (the
controller raised, or its law returned arrays of the wrong length), ``hardware`` (the robot
refused a command), ``estop`` (the e-stop command).

Each fault leads to the configured **safe action** (``action``; the e-stop has its own,
``estop_action``):

- ``hold``: the servo keeps running with a hold law, PD + gravity about the position measured
  at the fault (τ = K_p(q_f − q) − K_v q̇ + Ĝ(q), the PD-gravity kernel of §4.4.5) for
  ``hold_time`` seconds, then brakes;
- ``damped_stop``: τ = −K_d q̇ + Ĝ(q) (the same kernel with K_p = 0) until every |q̇_i| is
  below ``stop_speed`` or ``stop_timeout`` has passed, then brakes;

  the gains, unless configured, scale with the arm's inertia M_ii(q) at the start
  (K_p = M_ii ω², K_v = 2 M_ii ω, K_d = M_ii ω_s, ω = ω_s = 20 rad/s by default), since one gain
  for every joint would be either too weak for the shoulder or, for a light wrist,
  unstable at the sample period (K·T/M_ii > 2);
- ``zero_torque``: zero torque at once, brakes engaged, power off.

A fault that leaves no trustworthy measurement (``nan``, ``stuck``, ``dropped``, ``late``,
``link``, ``robot``, ``hardware``) cannot be servoed out of: it degrades to ``zero_torque``
whatever the action, and the message says so. During a safe action the limit checks are off and
torques are saturated at ``torque_limit`` instead of faulting again. Then every object is shut
down in order (:mod:`armcontrol.platform.manager`), the message is printed and the fault is an
event of the log.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.fields import INVALID, Choice, Field, Flag, Integer, Numbers, Real, Table, check_table
from ..config.issues import MISSING, ConfigError, Issues
from ..control.law import Law, pack
from ..control.pd_gravity import pd_gravity_law
from ..jit import kernel
from ..model import kernels as mk

# --- fault codes (the compiled cycle returns these) ---------------------------------------
OK = 0
NAN = 1
STUCK = 2
POSITION = 3
VELOCITY = 4
WORKSPACE = 5
TORQUE_NOT_FINITE = 6
TORQUE_LIMIT = 7
BAD_SHAPE = 8
DROPPED = 9
LINK = 10
DEADLINE = 11
CONTROLLER = 12
HARDWARE = 13
ESTOP = 14
ROBOT = 15
LATE = 16

#: fault code → kind (the name the log, the status and the tests use).
KINDS = {
    NAN: "nan",
    STUCK: "stuck",
    POSITION: "position",
    VELOCITY: "velocity",
    WORKSPACE: "workspace",
    TORQUE_NOT_FINITE: "torque",
    TORQUE_LIMIT: "torque",
    BAD_SHAPE: "controller",
    DROPPED: "dropped",
    LINK: "link",
    DEADLINE: "deadline",
    CONTROLLER: "controller",
    HARDWARE: "hardware",
    ESTOP: "estop",
    ROBOT: "robot",
    LATE: "late",
}
#: Faults after which no measurement can be trusted: the safe action degrades to zero torque.
UNSERVOABLE = {NAN, STUCK, DROPPED, LINK, HARDWARE, ROBOT, LATE}

ACTIONS = ("hold", "damped_stop", "zero_torque")


class Walls(Field):
    """A list of virtual walls ``[{normal = [nx, ny, nz], offset = d0}, …]`` (plane nᵀx + d₀ = 0,
    the allowed side nᵀx + d₀ ≥ 0; n is normalised)."""

    def check(self, value, path, issues):
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            issues.add(path, value, "must be a list of tables {normal = [3 numbers], offset = d0}")
            return INVALID
        out = []
        spec = {
            "normal": Numbers(MISSING, "wall normal n (3 numbers)", ranks=(1,), length=3),
            "offset": Real(0.0, "d₀ of nᵀx + d₀ = 0 [m]"),
        }
        for i, wall in enumerate(value):
            w = check_table(wall, spec, f"{path}[{i}]", issues)
            if w is INVALID or "normal" not in w:
                continue
            n = np.asarray(w["normal"], dtype=float)
            norm = float(np.linalg.norm(n))
            if norm == 0.0:
                issues.add(f"{path}[{i}].normal", wall["normal"], "must not be the zero vector")
                continue
            out.append({"normal": (n / norm).tolist(), "offset": float(w["offset"])})
        return out


BOX: dict[str, Field] = {
    "min": Numbers(None, "lower corner [x, y, z] of the allowed box [m]", ranks=(1,), length=3),
    "max": Numbers(None, "upper corner [x, y, z] of the allowed box [m]", ranks=(1,), length=3),
}

#: The ``safety`` table of a manipulator.
SAFETY = {
    "torque_limit": Numbers(
        None,
        "|τ_i| limit [N m]: a number or n numbers (default: the "
        "arm's own limits, none if it has none)",
        gt=0,
    ),
    "torque_action": Choice(
        ("fault", "saturate"),
        "fault",
        "a torque over its limit: a fault (the book's example of a fatal error) or saturated",
    ),
    "velocity_limit": Numbers(
        None,
        "|q̇_i| limit [rad/s]: a number or n numbers (default: the arm's own, none if it has none)",
        gt=0,
    ),
    "position_limits": Flag(True, "fault when q leaves the arm's joint limits"),
    "position_margin": Real(0.0, "the joint limits shrunk by this much [rad or m]", ge=0),
    "workspace": Table(BOX, None, "the box the tool must stay in"),
    "walls": Walls(None, "virtual walls the tool must stay in front of"),
    "stuck_cycles": Integer(
        20, "new samples with q unchanged (while moving) that make an encoder stuck", ge=2
    ),
    "stuck_speed": Real(0.05, "|q̇| or |q̇_d| above which an unchanged q is stuck [rad/s]", gt=0),
    "max_dropped": Integer(5, "consecutive cycles without a new sample before a fault", ge=1),
    "watchdog": Real(0.05, "seconds without a new sample before the link counts as lost", gt=0),
    "late_tolerance": Real(
        0.02, "largest extra age of a sample [s] (robot backends with their own clock)", gt=0
    ),
    "deadline_tolerance": Real(0.01, "a cycle later than this [s] is a fault", gt=0),
    "action": Choice(ACTIONS, "damped_stop", "the safe action on a fault"),
    "estop_action": Choice(ACTIONS, "zero_torque", "the safe action of the e-stop command"),
    "hold_kp": Numbers(
        None,
        "K_p of the hold law: a number or n numbers (default: M_ii ω² with ω = hold_bandwidth)",
        gt=0,
    ),
    "hold_kv": Numbers(None, "K_v of the hold law (default: 2 M_ii ω)", gt=0),
    "hold_bandwidth": Real(20.0, "ω of the default hold gains [rad/s]", gt=0),
    "hold_time": Real(0.5, "how long the hold lasts before the brakes [s]", ge=0),
    "damping": Numbers(
        None,
        "K_d of the damped stop [N m s/rad]: a number or n numbers "
        "(default: M_ii ω with ω = stop_bandwidth)",
        gt=0,
    ),
    "stop_bandwidth": Real(20.0, "ω of the default damping [1/s]: q̇ decays as e^(−ωt)", gt=0),
    "stop_speed": Real(0.05, "the damped stop ends below this |q̇_i| [rad/s]", gt=0),
    "stop_timeout": Real(2.0, "the damped stop ends after this long at most [s]", gt=0),
}


def _per_joint(value, n: int, name: str, issues: Issues, path: str, default=np.inf):
    if value is None:
        return np.full(n, default)
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        issues.add(f"{path}.{name}", value, f"must be a number or {n} numbers (one per joint)")
        return np.full(n, default)
    return a


def _optional(value, n: int, name: str, issues: Issues, path: str):
    return None if value is None else _per_joint(value, n, name, issues, path)


@dataclass
class SafetyConfig:
    """The checked ``safety`` table of one manipulator, as arrays for its n joints."""

    n: int
    q_min: np.ndarray
    q_max: np.ndarray
    qd_max: np.ndarray
    tau_max: np.ndarray
    saturate: bool
    box_min: np.ndarray | None
    box_max: np.ndarray | None
    walls: np.ndarray  # (k, 4): n, d0
    stuck_cycles: int
    stuck_speed: float
    max_dropped: int
    watchdog: float
    late_tolerance: float
    deadline_tolerance: float
    action: str
    estop_action: str
    hold_kp: np.ndarray | None
    hold_kv: np.ndarray | None
    hold_time: float
    damping: np.ndarray | None
    stop_speed: float
    stop_timeout: float
    hold_bandwidth: float = 20.0
    stop_bandwidth: float = 20.0

    def safe_gains(self, inertia_diag: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(K_p, K_v of the hold, K_d of the damped stop): the configured ones, else scaled by
        the arm's inertia M_ii at the fault (so that a light wrist joint is not given a gain
        that the sample period makes unstable: K_v·T/M_ii = 2ωT ≪ 2)."""
        m = np.maximum(np.asarray(inertia_diag, dtype=float), 1e-9)
        w, ws = self.hold_bandwidth, self.stop_bandwidth
        kp = self.hold_kp if self.hold_kp is not None else m * w * w
        kv = self.hold_kv if self.hold_kv is not None else 2.0 * m * w
        kd = self.damping if self.damping is not None else m * ws
        return kp, kv, kd

    @classmethod
    def build(cls, table: dict, robot, issues: Issues, path: str = "safety") -> SafetyConfig:
        """From a checked :data:`SAFETY` table and the arm (its limits are the defaults)."""
        n = robot.n
        t = dict(table)
        own_tau = np.array([link.taulim for link in robot.links], dtype=float)
        own_qd = np.array([link.qdlim for link in robot.links], dtype=float)
        tau = _per_joint(t.get("torque_limit"), n, "torque_limit", issues, path)
        qd = _per_joint(t.get("velocity_limit"), n, "velocity_limit", issues, path)
        if t.get("torque_limit") is None:
            tau = own_tau
        if t.get("velocity_limit") is None:
            qd = own_qd
        qlim = np.array(robot.qlim, dtype=float)
        margin = float(t.get("position_margin", 0.0))
        if t.get("position_limits", True):
            q_min, q_max = qlim[:, 0] + margin, qlim[:, 1] - margin
        else:
            q_min, q_max = np.full(n, -np.inf), np.full(n, np.inf)
        box = t.get("workspace")
        box_min = box_max = None
        if box:
            if "min" not in box or "max" not in box:
                issues.add(f"{path}.workspace", box, "needs both min and max corners")
            else:
                box_min = np.asarray(box["min"], dtype=float)
                box_max = np.asarray(box["max"], dtype=float)
                if np.any(box_min >= box_max):
                    issues.add(f"{path}.workspace", box, "min must be below max on every axis")
        walls = np.array(
            [w["normal"] + [w["offset"]] for w in t.get("walls") or []], dtype=float
        ).reshape(-1, 4)
        return cls(
            n=n,
            q_min=q_min,
            q_max=q_max,
            qd_max=qd,
            tau_max=tau,
            saturate=t.get("torque_action", "fault") == "saturate",
            box_min=box_min,
            box_max=box_max,
            walls=walls,
            stuck_cycles=int(t.get("stuck_cycles", 20)),
            stuck_speed=float(t.get("stuck_speed", 0.05)),
            max_dropped=int(t.get("max_dropped", 5)),
            watchdog=float(t.get("watchdog", 0.05)),
            late_tolerance=float(t.get("late_tolerance", 0.02)),
            deadline_tolerance=float(t.get("deadline_tolerance", 0.01)),
            action=t.get("action", "damped_stop"),
            estop_action=t.get("estop_action", "zero_torque"),
            hold_kp=_optional(t.get("hold_kp"), n, "hold_kp", issues, path),
            hold_kv=_optional(t.get("hold_kv"), n, "hold_kv", issues, path),
            hold_time=float(t.get("hold_time", 0.5)),
            damping=_optional(t.get("damping"), n, "damping", issues, path),
            stop_speed=float(t.get("stop_speed", 0.05)),
            stop_timeout=float(t.get("stop_timeout", 2.0)),
            hold_bandwidth=float(t.get("hold_bandwidth", 20.0)),
            stop_bandwidth=float(t.get("stop_bandwidth", 20.0)),
        )

    @classmethod
    def default(cls, robot, **table) -> SafetyConfig:
        """The defaults of :data:`SAFETY` (with ``table``'s overrides) for ``robot``."""
        issues = Issues()
        checked = check_table(table, SAFETY, "safety", issues)
        out = cls.build(checked if checked is not INVALID else {}, robot, issues)
        if issues:
            raise ConfigError(list(issues))
        return out

    # --- the array the compiled cycle reads ------------------------------------------------
    def limits_array(self) -> np.ndarray:
        """The flat limits array of the cycle kernel (layout: :func:`limit_offsets`)."""
        n = self.n
        k = self.walls.shape[0]
        head = np.array(
            [
                self.stuck_speed,
                float(self.stuck_cycles),
                1.0 if self.box_min is not None else 0.0,
                float(k),
                1.0 if self.saturate else 0.0,
                0.0,
                0.0,
                0.0,
            ]
        )
        box = (
            np.concatenate([self.box_min, self.box_max])
            if self.box_min is not None
            else np.zeros(6)
        )
        out = np.concatenate(
            [head, self.q_min, self.q_max, self.qd_max, self.tau_max, box, self.walls.ravel()]
        )
        assert out.size == LIMIT_HEAD + 4 * n + 6 + 4 * k
        return np.ascontiguousarray(out)

    @property
    def checks_workspace(self) -> bool:
        return self.box_min is not None or self.walls.shape[0] > 0


#: Entries before the per-joint arrays in the limits array: stuck_speed, stuck_cycles, use_box,
#: n_walls, saturate, (3 spare).
LIMIT_HEAD = 8


# --- compiled checks ------------------------------------------------------------------------
@kernel
def tool_position(chain, q, out):
    """out ← the tool's world position p(q) (3,) (the forward kinematics of app. A)."""
    n = chain.shape[0] - 1
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    mk.frames_world(chain, q, Rw, pw)
    for a in range(3):
        s = pw[n - 1, a]
        for k in range(3):
            s += Rw[n - 1, a, k] * chain[n, mk.TOOL + 4 * k + 3]
        out[a] = s


@kernel(inline="always")
def workspace_violation(lim, n, p):
    """-1 if the tool position p is allowed, else the index of the violated constraint (0 the
    box, 1 + j wall j)."""
    o = LIMIT_HEAD + 4 * n
    if lim[2] > 0.0:
        for a in range(3):
            if p[a] < lim[o + a] or p[a] > lim[o + 3 + a]:
                return 0
    o += 6
    k = int(lim[3])
    for j in range(k):
        d = lim[o + 4 * j + 3]
        for a in range(3):
            d += lim[o + 4 * j + a] * p[a]
        if d < 0.0:
            return 1 + j
    return -1


# --- the safe laws ----------------------------------------------------------------------------
def hold_params(model, kp, kv) -> np.ndarray:
    return pack(np.diag(kp), np.diag(kv), model.kin.chain)


def damped_stop_params(model, damping) -> np.ndarray:
    return pack(np.zeros((model.n, model.n)), np.diag(damping), model.kin.chain)


def hold_law(model, kp, kv) -> Law:
    """τ = K_p(q_h − q) − K_v q̇ + Ĝ(q): the PD-gravity kernel with q_d = q_h, q̇_d = 0."""
    return Law(pd_gravity_law, hold_params(model, kp, kv), work_size=model.n, name="hold")


def damped_stop_law(model, damping) -> Law:
    """τ = −K_d q̇ + Ĝ(q): the PD-gravity kernel with K_p = 0 and q̇_d = 0."""
    return Law(
        pd_gravity_law, damped_stop_params(model, damping), work_size=model.n, name="damped stop"
    )


@dataclass(frozen=True)
class Fault:
    """A fault: its code and kind, a message, and where it happened (servo time t, cycle)."""

    code: int
    message: str
    t: float
    cycle: int
    joint: int = -1
    value: float = math.nan

    @property
    def kind(self) -> str:
        return KINDS.get(self.code, "error")

    @property
    def servoable(self) -> bool:
        return self.code not in UNSERVOABLE


def fault_message(code: int, joint: int, value: float, cfg: SafetyConfig | None) -> str:
    """A clear message for a fault found by the compiled cycle."""
    j = f"joint {joint + 1}" if joint >= 0 else "a joint"
    if code == NAN:
        return f"the measurement of {j} is NaN or infinite ({value!r})"
    if code == STUCK:
        return (
            f"the encoder of {j} is stuck: q unchanged for {cfg.stuck_cycles if cfg else '?'} "
            f"new samples while moving"
        )
    if code == POSITION:
        lo = cfg.q_min[joint] if cfg else math.nan
        hi = cfg.q_max[joint] if cfg else math.nan
        return f"{j} left its position limits: q = {value:.6g}, allowed [{lo:.6g}, {hi:.6g}]"
    if code == VELOCITY:
        lim = cfg.qd_max[joint] if cfg else math.nan
        return f"{j} is too fast: |q̇| = {abs(value):.6g} > {lim:.6g}"
    if code == WORKSPACE:
        where = "the workspace box" if joint == 0 else f"virtual wall {joint}"
        return f"the tool left {where} (signed distance {value:.6g} m)"
    if code == TORQUE_NOT_FINITE:
        return f"the controller's torque on {j} is not finite ({value!r})"
    if code == TORQUE_LIMIT:
        lim = cfg.tau_max[joint] if cfg else math.nan
        return f"the torque on {j} is over its limit: |τ| = {abs(value):.6g} > {lim:.6g} N m"
    if code == BAD_SHAPE:
        return "the controller's law returned a torque or state of the wrong length"
    return KINDS.get(code, "fault")


__all__ = [
    "ACTIONS",
    "KINDS",
    "SAFETY",
    "Fault",
    "SafetyConfig",
    "damped_stop_law",
    "fault_message",
    "hold_law",
    "tool_position",
    "workspace_violation",
]
