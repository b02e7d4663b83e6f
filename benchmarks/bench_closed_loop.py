"""Closed-loop benchmark (issue 3, "Speed"): armcontrol against Pinocchio, RTB and MuJoCo, one run.

The job: PUMA 560 (``puma560(friction=False)``), computed torque with an exact model,

    τ = M(q)(q̈_d + K_v ė + K_p e) + V_m(q, q̇)q̇ + G(q),  e = q_d − q,  K_p = 100, K_v = 20

(book (4.32)–(4.37)), reference q_d = q_n + 0.5 sin(2πt/5) per joint (q_n the nominal pose),
digital control at T = 1 ms with the torque held over each period, plant integrated by classical
RK4 with 5 sub-steps (T_R = 0.2 ms), 10 s from q(0) = q_d(0), q̇(0) = 0. Rows:

(a) ``armcontrol.sim.simulate`` with the built-in ``ComputedTorquePD``;
(b) ``simulate`` with the same law written as a plain-Python ``Controller`` subclass (numpy on
    ``armcontrol.model.inertia / coriolis / gravity``);
(c) Pinocchio in a Python RK4 loop (``pin.rnea`` for the control law, ``pin.aba`` at each stage);
(d) the Robotics Toolbox (``rne`` for the law, ``accel`` at each stage), on a shorter duration;
(e) MuJoCo's own RK4 (``mjINT_RK4``, timestep T_R, 5 ``mj_step`` per sample), the law from
    MuJoCo itself (``mj_inverse`` with q̈ set to the commanded acceleration);
(f) a batch of runs of 2 s with random sinusoid phases, against Pinocchio's loop run serially;
(g) issue 5's adaptive job: the same arm, reference, T and RK4 for 10 s, the plant carrying a
    2 kg payload the controller's model lacks, Slotine–Li (表 6.2) estimating the payload mass
    (θ̂(0) = 0), timed beside row (a)'s compiled computed-torque job (target: ≤ 2× its CPU time);
(h) issue 10's rows: one controller per family (CT-PID, sliding mode with saturation, Spong's
    saturation type, passivity-based adaptive, Slotine–Li, the triple-step controller's literal
    parts), PD + gravity built in and as a user's numba kernel, and the arm with DC motors
    (:mod:`families`), each timed beside row (a)'s job (targets: every family ≥ 0.6× the
    computed-torque job's RTF, the user's kernel within 1.2× of the same law built in).

Every row must reach the same tracking error (max |e| over the last half of its run, 5 s of
10 s); the run aborts with exit code 1 if any differs from row (a) by more than 1e-6 rad.
Real-time factor = simulated s / CPU s of this process (``time.process_time``); the batch row
uses wall time (it runs on several processes). See benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import inspect
import os
import resource
import statistics
import sys
import time
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

import armcontrol.model as am
from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.control.base import Controller, Measurement, tracking_error
from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Reference, Sinusoid

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
sys.path.insert(0, str(HERE))
from bench_model import machine, puma_mjcf, table, try_rtb  # noqa: E402

from oracles import to_pinocchio  # noqa: E402

KP, KV = 100.0, 20.0
PERIOD, SUBSTEPS = 1e-3, 5
AMPLITUDE, SINE_PERIOD = 0.5, 5.0
TOLERANCE = 1e-6  # rad: largest admissible difference of the tracking error between rows
AGREE_DYNAMICS = 1e-9  # relative: a peer's model must equal ours this closely before it is timed
# issue 3 targets
TARGET_BUILTIN_VS_PIN = 5.0
TARGET_BUILTIN_VS_MUJOCO = 2.5
TARGET_PLAIN_VS_PIN = 1.0
TARGET_BATCH_VS_PIN = 15.0
# issue 5 target: the Slotine–Li job costs at most this many times the computed-torque job
TARGET_ADAPTIVE_VS_CT = 2.0
# issue 10 targets: every family's RTF at least this fraction of the computed-torque job's; a
# user's kernel at most this many times the same law built in
TARGET_USER_VS_BUILTIN = 1.2
PAYLOAD = 2.0  # kg, at the tool-frame origin of the plant, unknown to the adaptive controller
LAM_SL, KV_SL_SCALE, GAMMA_SL = 10.0, 10.0, 2.0


# ---------------------------------------------------------------------------- the job ----
@dataclass(frozen=True)
class Job:
    robot: am.Robot
    reference: Sinusoid
    duration: float

    @property
    def samples(self) -> int:
        return int(round(self.duration / PERIOD))


def make_job(duration: float) -> Job:
    robot = puma560(friction=False)
    ref = Sinusoid.create(nominal_configuration(), AMPLITUDE, SINE_PERIOD)
    return Job(robot, ref, duration)


@dataclass
class Run:
    """One row's outcome: joint positions and errors at the sample instants, and its timing."""

    name: str
    t: np.ndarray
    q: np.ndarray
    e: np.ndarray
    cpu: float  # median CPU seconds of one run
    duration: float

    @property
    def rtf(self) -> float:
        return self.duration / self.cpu

    def window_error(self) -> float:
        return window_error(self.t, self.e, self.duration)


def window_error(t: np.ndarray, e: np.ndarray, duration: float) -> float:
    """max |e| over the last half [duration/2, duration] of a run, all joints."""
    w = (t >= 0.5 * duration - 1e-12) & (t <= duration + 1e-12)
    return float(np.max(np.abs(e[w])))


# ----------------------------------------------------------------- (b) a user's controller ----
class PlainComputedTorque(Controller):
    """Computed-torque PD as a user writes it in numpy (book (4.32)).

    τ = M(q)(q̈_d + K_v ė + K_p e) + V_m(q, q̇) q̇ + G(q).
    """

    def __init__(self, model: am.Robot, kp: float, kv: float):
        self.model = model
        self.kp = kp * np.eye(model.n)
        self.kv = kv * np.eye(model.n)

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        q, qd = measurement.q, measurement.qd
        e, ed = tracking_error(measurement, reference)
        M = am.inertia(self.model, q)
        Vm = am.coriolis(self.model, q, qd)
        G = am.gravity(self.model, q)
        return M @ (reference.qdd + self.kv @ ed + self.kp @ e) + Vm @ qd + G


def run_simulate(job: Job, controller: Controller, **kw) -> tuple[np.ndarray, np.ndarray, dict]:
    res = simulate(
        RigidArm(job.robot),
        controller,
        job.reference,
        job.duration,
        period=PERIOD,
        substeps=SUBSTEPS,
        **kw,
    )
    return res.t, res.q, res.error if hasattr(res, "error") else res.q_ref - res.q, res.info


def default_path_note(robot: am.Robot, controller: Controller) -> str:
    """Which loop simulate's default (``compiled=None``) takes for this controller."""
    from armcontrol.sim.simulate import why_not_compiled

    name = type(controller).__name__
    why = why_not_compiled(RigidArm(robot), controller, "rk4", PERIOD)
    if not why:
        return f"by default simulate runs {name} in the compiled loop (sim/digital_loop.py)"
    return f"{name} runs in simulate's Python sample loop ({why}), the plant's RK4 compiled"


# ---------------------------------------------------------------- (c) Pinocchio RK4 loop ----
def pinocchio_loop(model: pin.Model, data: pin.Data, job: Job, q0=None):
    """The closed loop in Python: pin.rnea for the law once per sample, pin.aba at each RK4 stage.

    With M a + C q̇ + G = rnea(q, q̇, a), the law is τ = rnea(q, q̇, q̈_d + K_v ė + K_p e).
    """
    ref = job.reference
    N, h = job.samples, PERIOD / SUBSTEPS
    q = ref.derivative(0.0, 0).copy() if q0 is None else np.array(q0, dtype=float)
    v = np.zeros(model.nv)
    Q = np.empty((N + 1, model.nq))
    E = np.empty((N + 1, model.nq))
    aba, rnea = pin.aba, pin.rnea
    for k in range(N + 1):
        t = k * PERIOD
        r = ref(t)
        e = r.q - q
        Q[k], E[k] = q, e
        if k == N:
            break
        tau = rnea(model, data, q, v, r.qdd + KV * (r.qd - v) + KP * e).copy()
        for _ in range(SUBSTEPS):
            a1 = aba(model, data, q, v, tau)
            v2 = v + 0.5 * h * a1
            a2 = aba(model, data, q + 0.5 * h * v, v2, tau)
            v3 = v + 0.5 * h * a2
            a3 = aba(model, data, q + 0.5 * h * v2, v3, tau)
            v4 = v + h * a3
            a4 = aba(model, data, q + h * v3, v4, tau)
            q = q + (h / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4)
            v = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return PERIOD * np.arange(N + 1), Q, E


# ---------------------------------------------------------------------- (d) RTB RK4 loop ----
def rtb_loop(arm, job: Job):
    """The same loop on the Robotics Toolbox: ``rne`` for the law, ``accel`` at each stage."""
    ref = job.reference
    N, h = job.samples, PERIOD / SUBSTEPS
    q = ref.derivative(0.0, 0).copy()
    v = np.zeros(q.size)
    Q = np.empty((N + 1, q.size))
    E = np.empty((N + 1, q.size))
    for k in range(N + 1):
        t = k * PERIOD
        r = ref(t)
        e = r.q - q
        Q[k], E[k] = q, e
        if k == N:
            break
        tau = np.asarray(arm.rne(q, v, r.qdd + KV * (r.qd - v) + KP * e), dtype=float)
        for _ in range(SUBSTEPS):
            a1 = np.asarray(arm.accel(q, v, tau), dtype=float)
            v2 = v + 0.5 * h * a1
            a2 = np.asarray(arm.accel(q + 0.5 * h * v, v2, tau), dtype=float)
            v3 = v + 0.5 * h * a2
            a3 = np.asarray(arm.accel(q + 0.5 * h * v2, v3, tau), dtype=float)
            v4 = v + h * a3
            a4 = np.asarray(arm.accel(q + h * v3, v4, tau), dtype=float)
            q = q + (h / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4)
            v = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return PERIOD * np.arange(N + 1), Q, E


def rtb_peer(robot: am.Robot):
    """RTB's own Puma560 if its dynamics equal ours, else a DHRobot built from our table."""
    try:
        import roboticstoolbox as rtb
    except Exception as exc:  # noqa: BLE001 - any import failure means: skip the peer
        return None, f"roboticstoolbox not available ({type(exc).__name__}: {exc})"
    rng = np.random.default_rng(3)
    states = [rng.uniform(-2, 2, size=(3, robot.n)) for _ in range(5)]

    def worst(arm, ours_robot=robot) -> float:
        rel = 0.0
        for q, qd, qdd in states:
            ours = am.inverse_dynamics(ours_robot, q, qd, qdd, with_friction=False)
            theirs = np.asarray(arm.rne(q, qd, qdd), dtype=float)
            rel = max(rel, float(np.max(np.abs(theirs - ours)) / np.max(np.abs(ours))))
        return rel

    version = importlib.metadata.version("roboticstoolbox-python")
    stock = rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)
    rel = worst(stock)
    if rel <= AGREE_DYNAMICS:
        return stock, f"roboticstoolbox {version}, its models.DH.Puma560 (rne equals ours)"
    # why: with J_m = 0 as well, is it our tabulated inertia set?
    stock = rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)  # fresh: rne caches
    for link in stock.links:
        link.Jm = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the tabulated set warns that it is inconsistent
        tabulated = puma560("tabulated", friction=False)
    rel_jm0 = worst(stock)
    rel_tab = worst(stock, tabulated)
    arm, _ = try_rtb(robot)
    rel_own = worst(arm)
    if rel_own > AGREE_DYNAMICS:
        return None, f"RTB DHRobot from our table disagrees ({rel_own:.1e} relative): skipped"
    return arm, (
        f"roboticstoolbox {version}: its models.DH.Puma560 without friction differs from ours "
        f"by {rel:.2g} relative in rne ({rel_jm0:.1e} with its rotor inertias J_m zeroed; that "
        f"one equals our tabulated inertia set to {rel_tab:.0e}, but the job uses the consistent "
        f"set), so a DHRobot built from our table is used (rne agrees to {rel_own:.0e})"
    )


# ------------------------------------------------------------------------ (e) MuJoCo RK4 ----
def mujoco_peer(robot: am.Robot):
    try:
        import mujoco
    except Exception as exc:  # noqa: BLE001
        return None, f"mujoco not available ({type(exc).__name__}: {exc})"
    model = mujoco.MjModel.from_xml_string(puma_mjcf(robot))
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.timestep = PERIOD / SUBSTEPS
    data = mujoco.MjData(model)
    # its inverse dynamics equals ours before it is timed
    rng = np.random.default_rng(4)
    rel = 0.0
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2, 2, size=(3, robot.n))
        data.qpos[:], data.qvel[:], data.qacc[:] = q, qd, qdd
        mujoco.mj_inverse(model, data)
        ours = am.inverse_dynamics(robot, q, qd, qdd, with_friction=False)
        rel = max(rel, float(np.max(np.abs(data.qfrc_inverse - ours)) / np.max(np.abs(ours))))
    if rel > AGREE_DYNAMICS:
        return None, f"MuJoCo model disagrees with ours ({rel:.1e} relative in mj_inverse): skipped"
    return (mujoco, model, data), (
        f"mujoco {mujoco.__version__} (mj_inverse equals our inverse dynamics to {rel:.0e})"
    )


def mujoco_loop(peer, job: Job):
    """MuJoCo steps its own RK4; the law is τ = mj_inverse(q, q̇, q̈ = q̈_d + K_v ė + K_p e)."""
    mujoco, model, data = peer
    mujoco.mj_resetData(model, data)
    ref = job.reference
    N = job.samples
    data.qpos[:] = ref.derivative(0.0, 0)
    data.qvel[:] = 0.0
    n = model.nq
    Q = np.empty((N + 1, n))
    E = np.empty((N + 1, n))
    step, inverse = mujoco.mj_step, mujoco.mj_inverse
    for k in range(N + 1):
        t = k * PERIOD
        r = ref(t)
        q = data.qpos.copy()
        e = r.q - q
        Q[k], E[k] = q, e
        if k == N:
            break
        data.qacc[:] = r.qdd + KV * (r.qd - data.qvel) + KP * e
        inverse(model, data)
        data.qfrc_applied[:] = data.qfrc_inverse
        for _ in range(SUBSTEPS):
            step(model, data)
    return PERIOD * np.arange(N + 1), Q, E


# ------------------------------------------------------------------------------ (f) batch ----
BATCH_SEED = 2024
BATCH_OFFSET = 0.05  # rad: q_i(0) − q_d,i(0) uniform in ±0.05 per joint


def batch_offsets(runs: int, n: int) -> np.ndarray:
    """Per-run initial offsets q(0) − q_d(0): those of ``monte_carlo`` when the batch API
    exists (so both paths run the same scenarios), else drawn here the same way."""
    try:
        from armcontrol.sim.batch import monte_carlo
    except ImportError:
        rng = np.random.default_rng(BATCH_SEED)
        return rng.uniform(-BATCH_OFFSET, BATCH_OFFSET, size=(runs, n))
    scenarios = monte_carlo(runs, BATCH_SEED, initial_offset=BATCH_OFFSET, joints=n)
    return np.array([s.initial_offset for s in scenarios])


def batch_metrics(result) -> dict[str, float]:
    """What the benchmark keeps of a batch run: max |e| over the last half, and e(t_N)."""
    duration = float(result.t[-1])
    e = result.error
    out = {"window_error": window_error(result.t, e, duration)}
    out.update({f"final_e_{i}": float(v) for i, v in enumerate(e[-1])})
    return out


_WORKER: dict = {}


def batch_one(offset: np.ndarray, duration: float) -> dict[str, float]:
    """One scenario through ``simulate`` (fallback process pool without the batch API)."""
    if "job" not in _WORKER or _WORKER["job"].duration != duration:
        _WORKER["job"] = make_job(duration)
        _WORKER["controller"] = ComputedTorquePD.create(_WORKER["job"].robot, KP, KV)
    job = _WORKER["job"]
    q0 = job.reference.derivative(0.0, 0) + offset
    res = simulate(
        RigidArm(job.robot),
        _WORKER["controller"],
        job.reference,
        duration,
        q0=q0,
        period=PERIOD,
        substeps=SUBSTEPS,
    )
    return batch_metrics(res)


def run_batch_any(robot, offsets: np.ndarray, duration: float, workers: int):
    """The batch through ``armcontrol.sim.batch.run_batch`` if it exists, else a process pool
    over ``simulate``. Returns (per-run metric dicts, description, backend)."""
    try:
        from armcontrol.sim.batch import BatchJob, computed_torque_pd, monte_carlo, run_batch
    except ImportError:
        with ProcessPoolExecutor(max_workers=workers) as ex:
            out = list(
                ex.map(
                    batch_one,
                    list(offsets),
                    [duration] * len(offsets),
                    chunksize=max(1, len(offsets) // (8 * workers)),
                )
            )
        return out, "concurrent.futures.ProcessPoolExecutor over simulate", f"{workers} processes"
    job = BatchJob(
        robot,
        make_job(duration).reference,
        duration,
        controller=computed_torque_pd,
        gains={"kp": KP, "kv": KV},
        options={"period": PERIOD, "substeps": SUBSTEPS},
    )
    scenarios = monte_carlo(len(offsets), BATCH_SEED, initial_offset=BATCH_OFFSET, joints=robot.n)
    res = run_batch(job, scenarios, workers=workers, progress=False, metrics=batch_metrics)
    bad = [r for r in res.runs if not r.completed]
    if bad:
        raise RuntimeError(f"batch run {bad[0].index} did not complete: {bad[0].message}")
    return (
        [r.metrics for r in res.runs],
        "armcontrol.sim.batch.run_batch",
        f"backend {res.backend!r}, {res.workers} workers",
    )


# ------------------------------------------------------------------------------- main ----
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 s runs, 1 repeat, a batch of 100")
    ap.add_argument("--duration", type=float, default=None, help="simulated s per row (10)")
    ap.add_argument("--rtb-duration", type=float, default=None, help="simulated s for RTB (1)")
    ap.add_argument("--repeats", type=int, default=None, help="timed runs per row, median (3)")
    ap.add_argument("--batch-runs", type=int, default=None, help="runs in the batch (1000)")
    ap.add_argument("--batch-duration", type=float, default=2.0, help="s per batch run (2)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="batch processes")
    ap.add_argument("--no-peers", action="store_true", help="skip RTB and MuJoCo")
    ap.add_argument("--no-batch", action="store_true", help="skip the batch row")
    ap.add_argument("--no-adaptive", action="store_true", help="skip the Slotine–Li job (g)")
    ap.add_argument("--no-families", action="store_true", help="skip the family rows (h)")
    args = ap.parse_args(argv)
    duration = args.duration or (2.0 if args.quick else 10.0)
    rtb_duration = args.rtb_duration or (0.2 if args.quick else 1.0)
    repeats = args.repeats or (1 if args.quick else 3)
    batch_runs = args.batch_runs or (100 if args.quick else 1000)

    print("armcontrol closed-loop benchmark: PUMA 560 (friction=False), computed torque")
    print(
        f"K_p = {KP:g}, K_v = {KV:g}; q_d = q_n + {AMPLITUDE} sin(2πt/{SINE_PERIOD:g}); "
        f"T = {PERIOD * 1e3:g} ms, RK4 × {SUBSTEPS} (T_R = {PERIOD / SUBSTEPS * 1e3:g} ms); "
        f"{duration:g} s from q_d(0) at rest"
    )
    print(machine())
    print(
        f"clock: process CPU time (time.process_time), median of {repeats} run(s) per row, "
        "rows timed round-robin; the batch row: wall time"
    )

    job = make_job(duration)
    robot = job.robot
    runs: list[Run] = []
    notes: list[str] = []

    # the rows: (name, call returning (t, q, e), simulated s, repeats); each is called once
    # first (numba compiles or loads its disk cache), then the rows are timed round-robin so
    # that every row sees the same machine conditions
    specs: list[tuple[str, Callable[[], tuple], float, int]] = []
    warm = make_job(0.01)
    builtin = ComputedTorquePD.create(robot, KP, KV)
    plain = PlainComputedTorque(robot, KP, KV)
    paths = [({}, "")]
    if "compiled" in inspect.signature(simulate).parameters:
        paths = [({"compiled": True}, " compiled=True"), ({"compiled": False}, " compiled=False")]
    for kw, label in paths:
        run_simulate(warm, builtin, **kw)
        specs.append(
            (
                f"(a) simulate, ComputedTorquePD{label}",
                lambda kw=kw: run_simulate(job, builtin, **kw),
                duration,
                repeats,
            )
        )
    run_simulate(warm, plain)
    specs.append(
        (
            "(b) simulate, plain-Python Controller",
            lambda: run_simulate(job, plain),
            duration,
            repeats,
        )
    )
    pmodel = to_pinocchio(robot)
    pdata = pmodel.createData()
    pinocchio_loop(pmodel, pdata, warm)
    specs.append(
        (
            f"(c) Pinocchio {pin.__version__}, Python RK4 loop",
            lambda: pinocchio_loop(pmodel, pdata, job),
            duration,
            repeats,
        )
    )
    if args.no_peers:
        notes.append("peers skipped (--no-peers)")
    else:
        arm, note = rtb_peer(robot)
        notes.append(note)
        if arm is not None:
            rjob = make_job(min(rtb_duration, duration))
            specs.append(
                ("(d) RTB, Python RK4 loop", lambda: rtb_loop(arm, rjob), rjob.duration, 1)
            )
        peer, note = mujoco_peer(robot)
        notes.append(note)
        if peer is not None:
            mujoco_loop(peer, warm)
            specs.append(
                (
                    "(e) MuJoCo, mjINT_RK4, mj_inverse law",
                    lambda: mujoco_loop(peer, job),
                    duration,
                    repeats,
                )
            )
    times: dict[str, list[float]] = {name: [] for name, *_ in specs}
    outputs: dict[str, tuple] = {}
    for rep in range(repeats):
        for name, call, _, reps in specs:
            if rep < reps:
                t0 = time.process_time()
                outputs[name] = call()
                times[name].append(time.process_time() - t0)
    path_notes = [
        "(a), (b): " + default_path_note(robot, builtin) + "; " + default_path_note(robot, plain)
    ]
    for name, _, sim_s, _ in specs:
        t, q, e = outputs[name][:3]
        runs.append(Run(name, t, q, e, statistics.median(times[name]), sim_s))
        if name.startswith("(a)"):
            info = outputs[name][3]
            said = {
                k: v
                for k, v in info.items()
                if any(w in f"{k} {v}".lower() for w in ("compil", "loop", "path", "python"))
            }
            path_notes.append(
                f"{name}: result.info says "
                + (
                    ", ".join(f"{k}={v!r}" for k, v in said.items())
                    if said
                    else "nothing of its path"
                )
            )
    notes[:0] = path_notes
    ref_run = runs[0]
    plain_run = next(r for r in runs if r.name.startswith("(b)"))
    pin_run = next(r for r in runs if r.name.startswith("(c)"))
    mj_run = next((r for r in runs if r.name.startswith("(e)")), None)

    # agreement: same tracking error as row (a) over each row's own last half
    failed = []
    rows = []
    for r in runs:
        mine = r.window_error()
        theirs = window_error(ref_run.t, ref_run.e, r.duration)  # (a) over the same window
        diff = abs(mine - theirs)
        m = min(len(r.q), len(ref_run.q))
        dq = float(np.max(np.abs(r.q[:m] - ref_run.q[:m])))
        if diff > TOLERANCE:
            failed.append(f"{r.name}: max|e| {mine:.9e} against {theirs:.9e} (Δ {diff:.1e})")
        rows.append(
            [
                r.name,
                f"{r.duration:g}",
                f"{r.cpu:.3f}",
                f"{r.rtf:.1f}",
                f"{mine:.6e}",
                f"{diff:.1e}",
                f"{dq:.1e}",
                f"{ref_run.rtf / r.rtf:.2f}",
                f"{plain_run.rtf / r.rtf:.2f}",
            ]
        )
    header = [
        "row",
        "sim s",
        "CPU s",
        "RTF",
        "max|e| last half",
        "Δ vs (a)",
        "max|Δq| vs (a)",
        "(a)/row",
        "(b)/row",
    ]
    table("Closed loop, one process (RTF = simulated s / CPU s)", header, rows)
    for note in notes:
        print("  " + note)

    if failed:
        print("\nABORT: tracking errors differ by more than 1e-6 rad:")
        for f in failed:
            print("  " + f)
        return 1

    # (g) the adaptive job beside the computed-torque job
    adaptive_ratio = None
    if not args.no_adaptive:
        adaptive_ratio = run_adaptive_row(job, builtin, repeats)

    # (h) one controller per family beside the computed-torque job
    family = None
    if not args.no_families:
        family = run_families_row(job, builtin, repeats)

    # (f) the batch
    batch_result = None
    if not args.no_batch:
        batch_result = run_batch_row(robot, pmodel, pdata, args, batch_runs)
    if batch_result is not None and batch_result["failed"]:
        print("\nABORT: " + batch_result["failed"])
        return 1

    # targets
    verdict = [
        ("built-in ≥ 5× Pinocchio loop", ref_run.rtf / pin_run.rtf, TARGET_BUILTIN_VS_PIN),
        ("plain-Python ≥ 1× Pinocchio loop", plain_run.rtf / pin_run.rtf, TARGET_PLAIN_VS_PIN),
    ]
    if mj_run is not None:
        verdict.append(
            ("built-in ≥ 2.5× MuJoCo loop", ref_run.rtf / mj_run.rtf, TARGET_BUILTIN_VS_MUJOCO)
        )
    if batch_result is not None:
        verdict.append(("batch ≥ 15× serial Pinocchio", batch_result["ratio"], TARGET_BATCH_VS_PIN))
    if adaptive_ratio is not None:
        verdict.append(
            ("Slotine–Li job ≤ 2× computed-torque job (issue 5)", adaptive_ratio,
             TARGET_ADAPTIVE_VS_CT)
        )  # fmt: skip
    if family is not None:
        import families

        for name, ratio in family["families"].items():
            target, issue = families.target(name)
            verdict.append((f"{name} ≥ {target:g}× CT job's RTF (issue {issue})", ratio, target))
        verdict.append(
            ("user's kernel ≤ 1.2× the built-in PD + gravity (issue 10)", family["user"],
             TARGET_USER_VS_BUILTIN)
        )  # fmt: skip
    print("\nTargets of issues 3, 5 and 10 (best armcontrol path in row (a)):")
    best = max((r for r in runs if r.name.startswith("(a)")), key=lambda r: r.rtf)
    if best is not ref_run:
        verdict[0] = (verdict[0][0], best.rtf / pin_run.rtf, TARGET_BUILTIN_VS_PIN)
        if mj_run is not None:
            verdict[2] = (verdict[2][0], best.rtf / mj_run.rtf, TARGET_BUILTIN_VS_MUJOCO)
    missed = []
    for name, value, target in verdict:
        at_most = "≤" in name
        ok = value <= target if at_most else value >= target
        print(f"  {name}: {value:.2f}× {'met' if ok else 'MISSED'}")
        if not ok:
            missed.append(name)
    print("missed targets: " + (", ".join(missed) if missed else "none"))
    return 0


def slotine_li_job(job: Job):
    """(plant, controller) of row (g): the plant carries ``PAYLOAD`` kg; the controller's model
    is the bare arm, θ = the payload mass (``LinearParametrisation.payload``), θ̂(0) = 0.

    Λ = 10 I, K_v = 10 M̂(q_n), Γ = 2: with the exact model r = ė + Λe decays as e^{−10t} and e
    has the computed-torque job's double pole at −10; K_v scaled by M̂ keeps K_v T / M ≪ 1 on
    the light wrist joints (M_66 ≈ 4e-5 kg m²), where a scalar K_v = 20 would be unstable at
    T = 1 ms.
    """
    from armcontrol.control.adaptive.slotine_li import SlotineLi

    robot = job.robot
    kv = KV_SL_SCALE * am.inertia(robot, nominal_configuration())
    par = LinearParametrisation.payload(robot)
    controller = SlotineLi.create(par, LAM_SL, kv, GAMMA_SL, theta0=[0.0])
    return RigidArm(robot.with_payload(PAYLOAD)), controller


def run_adaptive_row(job: Job, builtin: Controller, repeats: int) -> float:
    """Row (g) timed round-robin with row (a)'s compiled computed-torque job (CPU time, median
    of ``repeats``); returns CPU(g) / CPU(a)."""
    plant, controller = slotine_li_job(job)
    kw = dict(period=PERIOD, substeps=SUBSTEPS)
    if "compiled" in inspect.signature(simulate).parameters:
        kw["compiled"] = True
    warm = make_job(0.01)
    simulate(plant, controller, warm.reference, warm.duration, **kw)
    simulate(RigidArm(job.robot), builtin, warm.reference, warm.duration, **kw)
    times: dict[str, list[float]] = {"ct": [], "sl": []}
    out = {}
    for _ in range(repeats):
        for name, p, c in (("ct", RigidArm(job.robot), builtin), ("sl", plant, controller)):
            t0 = time.process_time()
            out[name] = simulate(p, c, job.reference, job.duration, **kw)
            times[name].append(time.process_time() - t0)
    cpu = {k: statistics.median(v) for k, v in times.items()}
    ratio = cpu["sl"] / cpu["ct"]
    # for context, untimed: computed torque with the bare model on the payload plant
    fixed = simulate(plant, builtin, job.reference, job.duration, **kw)
    sl, ct = out["sl"], out["ct"]
    samples = job.samples + 1
    rows = [
        [
            "(a) ComputedTorquePD, exact model" + (" compiled=True" if "compiled" in kw else ""),
            f"{job.duration:g}",
            f"{cpu['ct']:.3f}",
            f"{job.duration / cpu['ct']:.1f}",
            f"{cpu['ct'] / samples * 1e6:.2f}",
            f"{window_error(ct.t, ct.error, job.duration):.3e}",
            "1.00",
        ],
        [
            f"(g) SlotineLi, {PAYLOAD:g} kg payload unknown, θ = payload mass",
            f"{job.duration:g}",
            f"{cpu['sl']:.3f}",
            f"{job.duration / cpu['sl']:.1f}",
            f"{cpu['sl'] / samples * 1e6:.2f}",
            f"{window_error(sl.t, sl.error, job.duration):.3e}",
            f"{ratio:.2f}",
        ],
    ]
    table(
        "Adaptive job (issue 5) beside the computed-torque job, one process (CPU time)",
        ["row", "sim s", "CPU s", "RTF", "µs/sample", "max|e| last half", "CPU ÷ (a)"],
        rows,
    )
    theta = sl.controller_state[:, 0]
    print(
        f"  (g): Λ = {LAM_SL:g} I, K_v = {KV_SL_SCALE:g} M̂(q_n), Γ = {GAMMA_SL:g}; θ̂ = payload "
        f"mass: 0 → {theta[job.samples // 10]:.4f} kg at t = {job.duration / 10:g} s → "
        f"{theta[-1]:.4f} kg at the end (true {PAYLOAD:g}); loop: {sl.info.get('loop')!r}"
    )
    print(
        f"  for context (untimed): ComputedTorquePD with the bare model on the payload plant "
        f"reaches max|e| = {window_error(fixed.t, fixed.error, job.duration):.3e} rad over the "
        "last half"
    )
    return ratio


def run_families_row(job: Job, builtin: Controller, repeats: int) -> dict:
    """Row (h), timed round-robin with row (a)'s compiled computed-torque job (CPU time, median
    of ``repeats``): {"families": {name: RTF / RTF(a)}, "user": CPU(user) / CPU(built in)}."""
    import families

    kw = dict(period=PERIOD, substeps=SUBSTEPS, compiled=True)
    rows = [("(a) ComputedTorquePD, exact model", RigidArm(job.robot), builtin)]
    rows += [(f"(h) {name}", plant, c) for name, plant, c in families.jobs(job.robot, KP, KV)]
    warm = make_job(0.01)
    for _, plant, c in rows:
        simulate(plant, c, warm.reference, warm.duration, **kw)
    times: dict[str, list[float]] = {name: [] for name, *_ in rows}
    out = {}
    for _ in range(repeats):
        for name, plant, c in rows:
            t0 = time.process_time()
            out[name] = simulate(plant, c, job.reference, job.duration, **kw)
            times[name].append(time.process_time() - t0)
    cpu = {k: statistics.median(v) for k, v in times.items()}
    ct = rows[0][0]
    samples = job.samples + 1
    table_rows = []
    ratios = {}
    for name, _, _ in rows:
        r = out[name]
        rtf = job.duration / cpu[name]
        ratio = cpu[ct] / cpu[name]
        if name.startswith("(h)") and "user" not in name and "built in" not in name:
            ratios[name[4:]] = ratio
        table_rows.append(
            [name, f"{rtf:.1f}", f"{cpu[name] / samples * 1e6:.2f}",
             f"{window_error(r.t, r.error, job.duration):.3e}", f"{ratio:.2f}",
             r.info.get("loop", "?")]
        )  # fmt: skip
    table(
        "One controller per family (issue 10) beside the computed-torque job, one process",
        ["row", "RTF", "µs/sample", "max|e| last half", "RTF ÷ RTF(a)", "loop"],
        table_rows,
    )
    user = next(n for n, *_ in rows if "user" in n)
    built = next(n for n, *_ in rows if "built in" in n)
    print(
        f"  user's PD + gravity kernel / built-in PDGravity: CPU {cpu[user] / cpu[built]:.2f}×; "
        f"max|Δq| between them {np.abs(out[user].q - out[built].q).max():.1e} rad"
    )
    return {"families": ratios, "user": cpu[user] / cpu[built]}


def run_batch_row(robot, pmodel, pdata, args, runs: int) -> dict:
    """Batch throughput (wall time) against Pinocchio's loop run serially (CPU time)."""
    D = args.batch_duration
    offsets = batch_offsets(runs, robot.n)
    serial = 3 if args.quick else 5
    bjob = make_job(D)
    q_start = bjob.reference.derivative(0.0, 0)
    # the serial Pinocchio loop on the first scenarios
    pin_err, pin_cpu = [], []
    for off in offsets[:serial]:
        t0 = time.process_time()
        t, _q, e = pinocchio_loop(pmodel, pdata, bjob, q0=q_start + off)
        pin_cpu.append(time.process_time() - t0)
        pin_err.append(window_error(t, e, D))
    pin_rate = 1.0 / statistics.median(pin_cpu)

    t0 = time.perf_counter()
    own0 = time.process_time()
    children0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    records, how, backend = run_batch_any(robot, offsets, D, args.workers)
    wall = time.perf_counter() - t0
    own = time.process_time() - own0
    children1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    # CPU of the worker processes (counted once they have exited, i.e. after the pool closed);
    # with one worker run_batch runs in this process, whose own CPU time is then the batch's
    worker_cpu = (children1.ru_utime + children1.ru_stime) - (
        children0.ru_utime + children0.ru_stime
    )
    cpu_label = "the workers' CPU time (getrusage of exited children)"
    startup = "process start-up included"
    if worker_cpu <= 0.0:
        worker_cpu, cpu_label = own, "the batch's CPU time (this process: it ran in-process)"
        startup = "no worker start-up"
    rate = runs / wall
    errs = np.array([m["window_error"] for m in records])
    finals = np.array([[m[f"final_e_{i}"] for i in range(robot.n)] for m in records])

    # the batch reproduces single runs, and Pinocchio's tracking error
    failed = ""
    single_ctl = ComputedTorquePD.create(robot, KP, KV)
    for i in range(serial):
        res = simulate(
            RigidArm(robot),
            single_ctl,
            bjob.reference,
            D,
            q0=q_start + offsets[i],
            period=PERIOD,
            substeps=SUBSTEPS,
        )
        if not np.array_equal(res.error[-1], finals[i]):
            failed = (
                f"batch run {i}: final e {finals[i]} differs from a single run's {res.error[-1]}"
            )
        if abs(errs[i] - pin_err[i]) > TOLERANCE:
            failed = f"batch run {i}: max|e| {errs[i]:.9e} vs Pinocchio loop {pin_err[i]:.9e}"
    worst_pin = max(abs(errs[i] - pin_err[i]) for i in range(serial))
    rows = [
        [
            f"(c) Pinocchio loop, serial (median of {serial} runs)",
            f"{D:g}",
            f"{pin_rate:.2f}",
            "CPU",
            "1.00",
        ],
        [f"(f) {how} ({backend})", f"{D:g}", f"{rate:.2f}", "wall", f"{rate / pin_rate:.2f}"],
    ]
    table(
        f"Batch: {runs} runs of {D:g} s, q(0) − q_d(0) uniform in ±{BATCH_OFFSET} rad per joint",
        ["row", "s/run", "runs/s", "clock", "÷ serial Pinocchio"],
        rows,
    )
    print(
        f"  batch wall time {wall:.2f} s (starting the worker processes included); max|e| over "
        f"the last half: median {np.median(errs):.3e}, worst {np.max(errs):.3e} rad; runs 0–"
        f"{serial - 1}: final e bitwise equal to single simulate() runs: "
        f"{'NO' if 'single' in failed else 'yes'}; max|e| against the Pinocchio loop within "
        f"{worst_pin:.1e} rad"
    )
    print(
        f"  {cpu_label}: {worker_cpu:.2f} s, i.e. "
        f"{runs / worker_cpu:.2f} runs per CPU-second ({runs / worker_cpu / pin_rate:.2f}× the "
        f"serial Pinocchio loop per CPU-second; {startup}); load average "
        + ", ".join(f"{x:.2f}" for x in os.getloadavg())
    )
    return {"ratio": rate / pin_rate, "failed": failed}


if __name__ == "__main__":
    sys.exit(main())
