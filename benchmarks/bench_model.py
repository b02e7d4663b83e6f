"""Model-core benchmark: armcontrol against Pinocchio (and optionally RTB, MuJoCo), one run.

Run ``python benchmarks/bench_model.py`` (``--quick`` for a short run). See benchmarks/README.md
for what each row measures. The arm is the PUMA 560 without friction
(:func:`armcontrol.model.arms.puma560.puma560`), built in Pinocchio by ``tests/oracles.py``'s
``to_pinocchio``; before anything is timed the outputs are compared on random states and the run
aborts (exit code 1) if any quantity differs from Pinocchio's by more than 1e-9 relative
(max abs difference / max abs value of Pinocchio's output).

Timing: every callable is called once first (numba compiles or loads its cache), then
``timeit`` with a call count chosen so that one repeat lasts about ``--repeat-seconds``; the
median over the repeats, divided by the call count, is the time per call in µs.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import platform
import statistics
import sys
import time
import timeit
from collections.abc import Callable
from pathlib import Path

import numba
import numpy as np
import pinocchio as pin
from numba import njit
from numba.core.registry import CPUDispatcher as Dispatcher

import armcontrol.model as am
from armcontrol.model import articulated_body as ABA
from armcontrol.model import kernels as K
from armcontrol.model.arms.puma560 import puma560

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from oracles import to_pinocchio  # noqa: E402

TOLERANCE = 1e-9
TARGET_PYTHON_RATIO = 1.5  # issue "Speed": each Python call within 1.5x of Pinocchio's
TARGET_BATCH_RATIO = 1.0  # compiled loop no slower than Pinocchio's C++ batch
TARGET_REGRESSOR_US = 10.0  # two-velocity regressor from Python


# --------------------------------------------------------------------------------- timing ----
# The clock: this process's CPU time by default, so that other work on a shared machine (it has
# 2 cores) does not count against whichever side happens to be running; ``--timer wall`` for
# wall-clock time. For single-threaded code on an idle machine the two agree.
TIMERS = {"cpu": time.process_time, "wall": time.perf_counter}
_clock = TIMERS["cpu"]


def _timeit(fn: Callable[[], object], number: int) -> float:
    """Seconds for ``number`` calls of ``fn`` on the chosen clock."""
    return timeit.Timer(fn, timer=_clock).timeit(number)


def per_call_us(fn: Callable[[], object], repeats: int, repeat_seconds: float) -> float:
    """Median over ``repeats`` of the time per call of ``fn`` in µs (after one warm-up call)."""
    fn()
    number = 1
    while True:
        elapsed = _timeit(fn, number)
        if elapsed >= repeat_seconds / 4 or number >= 1 << 24:
            break
        number *= 4
    number = max(1, int(number * repeat_seconds / max(elapsed, 1e-9)))
    times = [_timeit(fn, number) for _ in range(repeats)]
    return statistics.median(times) / number * 1e6


def paired_per_call_us(
    fa: Callable[[], object], fb: Callable[[], object], repeats: int, repeat_seconds: float
) -> tuple[float, float]:
    """:func:`per_call_us` of two callables with their repeats interleaved (a, b, a, b, …).

    Both then see the same machine load, so their ratio is steadier than two separate runs.
    """
    numbers = []
    for fn in (fa, fb):
        fn()
        number = 1
        while True:
            elapsed = _timeit(fn, number)
            if elapsed >= repeat_seconds / 4 or number >= 1 << 24:
                break
            number *= 4
        numbers.append(max(1, int(number * repeat_seconds / max(elapsed, 1e-9))))
    ta, tb = [], []
    for _ in range(repeats):
        ta.append(_timeit(fa, numbers[0]) / numbers[0])
        tb.append(_timeit(fb, numbers[1]) / numbers[1])
    return statistics.median(ta) * 1e6, statistics.median(tb) * 1e6


def paired_batch_us(
    fa: Callable[[], object], fb: Callable[[], object], batch: int, repeats: int
) -> tuple[float, float]:
    """:func:`batch_us` of two whole-batch callables with interleaved repeats."""
    fa()
    fb()
    ta, tb = [], []
    for _ in range(repeats):
        ta.append(_timeit(fa, 1))
        tb.append(_timeit(fb, 1))
    return statistics.median(ta) / batch * 1e6, statistics.median(tb) / batch * 1e6


def batch_us(fn: Callable[[], object], batch: int, repeats: int) -> float:
    """Median over ``repeats`` of one whole-batch call, divided by the batch size, in µs."""
    fn()
    times = [_timeit(fn, 1) for _ in range(repeats)]
    return statistics.median(times) / batch * 1e6


# ------------------------------------------------------------------------------ agreement ----
class Disagreement(Exception):
    pass


def agree(name: str, ours, ref, tol: float = TOLERANCE) -> float:
    """Relative difference max|ours − ref| / max|ref|; raises Disagreement above ``tol``."""
    ours, ref = np.asarray(ours, dtype=float), np.asarray(ref, dtype=float)
    if ours.shape != ref.shape:
        raise Disagreement(f"{name}: shape {ours.shape} against {ref.shape}")
    err = float(np.max(np.abs(ours - ref)))
    scale = float(np.max(np.abs(ref)))
    rel = err / scale if scale > 0 else err
    if not rel <= tol:
        raise Disagreement(
            f"{name}: relative difference {rel:.3e} > {tol:.0e} "
            f"(max abs difference {err:.3e}, scale {scale:.3e})"
        )
    return rel


# ---------------------------------------------------------------------- compiled batches ----
@njit(cache=True)
def rnea_batch(chain, Q, QD, QDD, TAU):
    """TAU[k] = M(Q[k])QDD[k] + V_m(Q[k], QD[k])QD[k] + G(Q[k]) for every state k."""
    for k in range(Q.shape[0]):
        K.rnea_two_velocity(chain, Q[k], QD[k], QD[k], QDD[k], 1.0, TAU[k])


@njit(cache=True)
def forward_dynamics_batch(chain, Q, QD, TAU, QDD):
    """QDD[k] = M⁻¹(τ − V_m q̇ − G − F) at every state k (articulated-body algorithm, one
    workspace for the batch, as the simulator's integrator uses it)."""
    W = np.empty((Q.shape[1] + 1, ABA.WORKSPACE_WIDTH))
    for k in range(Q.shape[0]):
        ABA.aba_in(chain, Q[k], QD[k], TAU[k], QDD[k], W)


@njit(cache=True)
def crba_batch(chain, Q, MS):
    for k in range(Q.shape[0]):
        K.crba(chain, Q[k], MS[k])


@njit(cache=True)
def gravity_batch(chain, Q, GS):
    for k in range(Q.shape[0]):
        K.gravity_torque(chain, Q[k], GS[k])


@njit(cache=True)
def coriolis_batch(chain, Q, QD, CS):
    for k in range(Q.shape[0]):
        K.coriolis_matrix(chain, Q[k], QD[k], CS[k])


@njit(cache=True)
def regressor_batch(chain, param_map, Q, QD, V, A, YS):
    for k in range(Q.shape[0]):
        K.regressor_link_frames(chain, param_map, Q[k], QD[k], V[k], A[k], YS[k])


# ------------------------------------------------------------------------ dispatch cost ----
def kernel_calls_of(call: Callable[[], object]) -> list[tuple]:
    """The argument tuples of every compiled kernel that one wrapper call invokes from Python.

    Found by swapping each numba dispatcher in :mod:`armcontrol.model.kernels` for a recorder
    during one call, so the measurement follows whatever the wrappers pass today.
    """
    call()  # compile first: a kernel compiled while the recorders are in place would see them
    recorded: list[tuple] = []
    originals = {name: obj for name, obj in vars(K).items() if isinstance(obj, Dispatcher)}

    def recorder(fn):
        def record(*a):
            recorded.append(a)
            return fn(*a)

        return record

    try:
        for name, fn in originals.items():
            setattr(K, name, recorder(fn))
        call()
    finally:
        for name, fn in originals.items():
            setattr(K, name, fn)
    return recorded


def empty_like(arity: int) -> Dispatcher:
    """A fresh @njit function of ``arity`` arguments that does nothing (one signature only)."""
    names = ", ".join(f"a{i}" for i in range(arity))
    scope: dict = {}
    exec(f"def empty({names}):\n    pass\n", scope)  # noqa: S102 - fixed, generated source
    return njit(scope["empty"])


# ------------------------------------------------------------------------------- peers ----
def try_rtb(robot):
    """An RTB DHRobot with the same DH and inertial data (motor inertia, friction zero)."""
    try:
        import roboticstoolbox as rtb
    except Exception as exc:  # noqa: BLE001 - any import failure means: skip the peer
        return None, f"roboticstoolbox not available ({type(exc).__name__}: {exc})"
    links = [
        rtb.RevoluteDH(
            d=L.d,
            a=L.a,
            alpha=L.alpha,
            offset=L.theta,
            m=L.mass,
            r=list(L.com),
            I=np.asarray(L.inertia),
            Jm=0.0,
            G=1.0,
            B=0.0,
            Tc=[0.0, 0.0],
        )
        for L in robot.links
    ]
    arm = rtb.DHRobot(links, name="puma560-armcontrol")
    arm.gravity = np.asarray(robot.gravity, dtype=float)
    return arm, f"roboticstoolbox {importlib.metadata.version('roboticstoolbox-python')}"


def puma_mjcf(robot) -> str:
    """MJCF of a standard-DH arm from its description: body i = joint frame i, hinge about z."""

    def se3(R, p):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, p
        return T

    def rz(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def rx(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    def fmt(v):
        return " ".join(f"{x:.17g}" for x in np.ravel(v))

    if robot.convention != "standard" or any(L.joint != "R" for L in robot.links):
        raise ValueError("puma_mjcf handles revolute standard-DH arms only")
    prev_post = np.array(robot.base, dtype=float)
    opened = []
    for i, L in enumerate(robot.links):
        pre = se3(np.eye(3), [0.0, 0.0, L.d]) @ se3(rz(L.theta), np.zeros(3))
        post = se3(np.eye(3), [L.a, 0.0, 0.0]) @ se3(rx(L.alpha), np.zeros(3))
        placement = prev_post @ pre
        R = placement[:3, :3]
        # MuJoCo quaternion (w, x, y, z) of R
        w = np.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2.0
        x = np.copysign(
            np.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2.0, R[2, 1] - R[1, 2]
        )
        y = np.copysign(
            np.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2.0, R[0, 2] - R[2, 0]
        )
        z = np.copysign(
            np.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2.0, R[1, 0] - R[0, 1]
        )
        Rp, pp = post[:3, :3], post[:3, 3]
        com = pp + Rp @ np.asarray(L.com)
        Ic = Rp @ np.asarray(L.inertia) @ Rp.T
        full = [Ic[0, 0], Ic[1, 1], Ic[2, 2], Ic[0, 1], Ic[0, 2], Ic[1, 2]]
        opened.append(
            f'<body name="b{i + 1}" pos="{fmt(placement[:3, 3])}" quat="{fmt([w, x, y, z])}">'
            f'<joint name="j{i + 1}" type="hinge" axis="0 0 1"/>'
            f'<inertial pos="{fmt(com)}" mass="{max(L.mass, 0.0):.17g}" fullinertia="{fmt(full)}"/>'
        )
        prev_post = post
    g = fmt(robot.gravity)
    return (
        f'<mujoco model="{robot.name}"><compiler angle="radian" boundmass="1e-12"/>'
        f'<option gravity="{g}"><flag contact="disable" constraint="disable"/></option>'
        f"<worldbody>{''.join(opened)}{'</body>' * len(opened)}</worldbody></mujoco>"
    )


def full_m(mujoco, model, data, out) -> None:
    """mj_fullM across MuJoCo's two signatures: (m, dst, qM) before 3.3-ish, (m, d, dst) after."""
    if hasattr(data, "qM"):
        mujoco.mj_fullM(model, out, data.qM)
    else:
        mujoco.mj_fullM(model, data, out)


def try_mujoco(robot):
    try:
        import mujoco
    except Exception as exc:  # noqa: BLE001
        return None, f"mujoco not available ({type(exc).__name__}: {exc})"
    model = mujoco.MjModel.from_xml_string(puma_mjcf(robot))
    return (mujoco, model, mujoco.MjData(model)), f"mujoco {mujoco.__version__}"


# ---------------------------------------------------------------------------- reporting ----
def machine() -> str:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import os

    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return (
        f"CPU {cpu} ({os.cpu_count()} logical cores, load average {load}); "
        f"Python {platform.python_version()}; numpy {np.__version__}; numba {numba.__version__}; "
        f"pinocchio {pin.__version__}"
    )


def table(title: str, header: list[str], rows: list[list[str]]) -> None:
    widths = [max(len(h), *(len(r[c]) for r in rows)) for c, h in enumerate(header)]
    print(f"\n{title}")
    print(
        "  ".join(
            h.ljust(w) if c == 0 else h.rjust(w)
            for c, (h, w) in enumerate(zip(header, widths, strict=True))
        )
    )
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print(
            "  ".join(
                x.ljust(w) if c == 0 else x.rjust(w)
                for c, (x, w) in enumerate(zip(r, widths, strict=True))
            )
        )


def us(x: float | None) -> str:
    return "—" if x is None else (f"{x:.3f}" if x < 10 else f"{x:.1f}")


def ratio(a: float, b: float | None) -> str:
    return "—" if b is None else f"{a / b:.2f}"


# --------------------------------------------------------------------------------- main ----
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short run (fewer repeats, smaller batch)")
    ap.add_argument("--batch", type=int, default=None, help="states in the compiled batch (10000)")
    ap.add_argument(
        "--timer",
        choices=sorted(TIMERS),
        default="cpu",
        help="clock: this process's CPU time (default; robust to other load) or wall time",
    )
    ap.add_argument("--no-peers", action="store_true", help="skip RTB and MuJoCo")
    args = ap.parse_args(argv)
    global _clock
    _clock = TIMERS[args.timer]
    repeats, repeat_s = (3, 0.02) if args.quick else (7, 0.1)
    batch = args.batch or (2000 if args.quick else 10000)
    batch_repeats = 3 if args.quick else 7

    print("armcontrol model benchmark: PUMA 560 (friction=False), 6 revolute joints")
    print(machine())
    print(
        f"clock: {'process CPU time' if args.timer == 'cpu' else 'wall time'}; "
        f"{repeats} repeats of ~{repeat_s:g} s per row, median"
    )

    robot = puma560(friction=False)
    k = robot.kin
    n = robot.n
    pmodel = to_pinocchio(robot)
    pdata = pmodel.createData()
    pool = pin.ModelPool(pmodel, 1)

    rng = np.random.default_rng(20250101)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    Q = rng.uniform(lo, hi, size=(batch, n))
    QD = rng.uniform(-2.0, 2.0, size=(batch, n))
    QDD = rng.uniform(-2.0, 2.0, size=(batch, n))
    VR = rng.uniform(-2.0, 2.0, size=(batch, n))  # the second velocity (q̇_r)
    AR = rng.uniform(-2.0, 2.0, size=(batch, n))  # the reference acceleration (q̈_r)
    TAUB = np.empty((batch, n))
    pin.rneaInParallel(1, pool, Q.T, QD.T, QDD.T, TAUB.T)  # torques that make q̈ = QDD

    peers_note = []
    rtb_arm = mj = None
    if not args.no_peers:
        rtb_arm, note = try_rtb(robot)
        peers_note.append(note)
        mj, note = try_mujoco(robot)
        peers_note.append(note)
    print("peers: " + ("; ".join(peers_note) if peers_note else "skipped (--no-peers)"))

    # ---------------------------------------------------------------- agreement first -----
    phi = am.parameters(robot)
    pi_pin = np.concatenate([pmodel.inertias[j].toDynamicParameters() for j in range(1, n + 1)])
    worst: dict[str, float] = {}

    def note_worst(key, rel):
        worst[key] = max(worst.get(key, 0.0), rel)

    try:
        for s in range(min(batch, 5 if args.quick else 25)):
            q, qd, qdd, v, a, tau = Q[s], QD[s], QDD[s], VR[s], AR[s], TAUB[s]
            tau_pin = pin.rnea(pmodel, pdata, q, qd, qdd).copy()
            M_pin = pin.crba(pmodel, pdata, q).copy()
            G_pin = pin.computeGeneralizedGravity(pmodel, pdata, q).copy()
            C_pin = pin.computeCoriolisMatrix(pmodel, pdata, q, qd).copy()
            qdd_pin = pin.aba(pmodel, pdata, q, qd, tau).copy()
            Y_pin = pin.computeJointTorqueRegressor(pmodel, pdata, q, qd, qdd).copy()
            note_worst(
                "inverse dynamics",
                agree(
                    "inverse dynamics",
                    am.inverse_dynamics(robot, q, qd, qdd, with_friction=False),
                    tau_pin,
                ),
            )
            note_worst("M", agree("M", am.inertia(robot, q), M_pin))
            note_worst("G", agree("G", am.gravity(robot, q), G_pin))
            note_worst("V_m", agree("V_m", am.coriolis(robot, q, qd), C_pin))
            note_worst(
                "forward dynamics",
                agree("forward dynamics", am.forward_dynamics(robot, q, qd, tau), qdd_pin),
            )
            note_worst(
                "regressor Y(q,q̇,q̇,q̈)φ",
                agree(
                    "regressor Y(q,q̇,q̇,q̈)φ vs pin.rnea",
                    am.regressor(robot, q, qd, qd, qdd) @ phi,
                    tau_pin,
                ),
            )
            note_worst(
                "pin regressor Yπ", agree("pin regressor Yπ vs pin.rnea", Y_pin @ pi_pin, tau_pin)
            )
            # two velocities: Y(q, q̇, v, a)φ = M a + V_m(q, q̇) v + G, all three from Pinocchio
            C_pin = pin.computeCoriolisMatrix(pmodel, pdata, q, qd).copy()
            note_worst(
                "two-velocity Yφ",
                agree(
                    "two-velocity regressor Y(q,q̇,v,a)φ vs pin M a + C v + G",
                    am.regressor(robot, q, qd, v, a) @ phi,
                    M_pin @ a + C_pin @ v + G_pin,
                ),
            )
        # the compiled batches against Pinocchio's batches
        tau_b = np.empty((batch, n))
        rnea_batch(k.chain, Q, QD, QDD, tau_b)
        note_worst("batch rnea", agree("batch rnea vs rneaInParallel", tau_b, TAUB))
        qdd_b = np.empty((batch, n))
        forward_dynamics_batch(k.chain, Q, QD, TAUB, qdd_b)
        qdd_pb = np.empty((batch, n))
        pin.abaInParallel(1, pool, Q.T, QD.T, TAUB.T, qdd_pb.T)
        note_worst(
            "batch forward dynamics",
            agree("batch forward dynamics vs abaInParallel", qdd_b, qdd_pb),
        )
        note_worst("aba(rnea(q̈)) = q̈", agree("abaInParallel vs sampled q̈", qdd_pb, QDD))
    except Disagreement as exc:
        print(f"\nABORT: armcontrol and Pinocchio disagree: {exc}")
        return 1

    # peers: a disagreeing peer is dropped with a note (only Pinocchio's disagreement aborts)
    q, qd, qdd = Q[0], QD[0], QDD[0]
    peer_worst: dict[str, float] = {}
    if rtb_arm is not None:
        try:
            for s in range(5):
                tau_ref = pin.rnea(pmodel, pdata, Q[s], QD[s], QDD[s]).copy()
                M_ref = pin.crba(pmodel, pdata, Q[s]).copy()
                rel_id = agree("RTB rne", rtb_arm.rne(Q[s], QD[s], QDD[s]), tau_ref)
                rel_m = agree("RTB inertia", rtb_arm.inertia(Q[s]), M_ref)
                peer_worst["RTB rne"] = max(peer_worst.get("RTB rne", 0.0), rel_id)
                peer_worst["RTB inertia"] = max(peer_worst.get("RTB inertia", 0.0), rel_m)
        except Exception as exc:  # noqa: BLE001 - whatever goes wrong, the peer is dropped
            print(f"note: RTB dropped from the table: {exc}")
            rtb_arm = None
    if mj is not None:
        mujoco, mjm, mjd = mj
        Mmj = np.empty((n, n))
        try:
            for s in range(5):
                tau_ref = pin.rnea(pmodel, pdata, Q[s], QD[s], QDD[s]).copy()
                M_ref = pin.crba(pmodel, pdata, Q[s]).copy()
                mjd.qpos[:], mjd.qvel[:], mjd.qacc[:] = Q[s], QD[s], QDD[s]
                mujoco.mj_inverse(mjm, mjd)
                rel_id = agree("MuJoCo mj_inverse", mjd.qfrc_inverse, tau_ref)
                mujoco.mj_kinematics(mjm, mjd)
                mujoco.mj_comPos(mjm, mjd)
                mujoco.mj_crb(mjm, mjd)
                full_m(mujoco, mjm, mjd, Mmj)
                rel_m = agree("MuJoCo mj_fullM", Mmj, M_ref)
                peer_worst["MuJoCo mj_inverse"] = max(
                    peer_worst.get("MuJoCo mj_inverse", 0), rel_id
                )
                peer_worst["MuJoCo M"] = max(peer_worst.get("MuJoCo M", 0.0), rel_m)
        except Exception as exc:  # noqa: BLE001
            print(f"note: MuJoCo dropped from the table: {exc}")
            mj = None

    print(
        f"\nagreement with Pinocchio (max relative difference over the sampled states, "
        f"abort above {TOLERANCE:.0e}):"
    )
    print("  " + "; ".join(f"{key} {val:.1e}" for key, val in worst.items()))
    if peer_worst:
        print("peers against Pinocchio (5 states; a peer above the same bound is dropped):")
        print("  " + "; ".join(f"{key} {val:.1e}" for key, val in peer_worst.items()))

    # ------------------------------------------------------------ 1. calls from Python -----
    def t(fn):
        return per_call_us(fn, repeats, repeat_s)

    v, a = VR[0], AR[0]
    tau = TAUB[0]
    rows_py = []
    misses = []

    def py_row(label, ours_fn, pin_fn, pin_name, extra=()):
        ours, ref = paired_per_call_us(ours_fn, pin_fn, repeats, repeat_s)
        ok = ours / ref <= TARGET_PYTHON_RATIO
        if not ok:
            misses.append(label)
        rows_py.append(
            [label, us(ours), pin_name, us(ref), ratio(ours, ref), "yes" if ok else "NO", *extra]
        )
        return ours

    inverse_dynamics, inertia, gravity = am.inverse_dynamics, am.inertia, am.gravity
    coriolis, forward_dynamics, regressor = am.coriolis, am.forward_dynamics, am.regressor
    py = {}
    py["inverse dynamics"] = py_row(
        "inverse dynamics",
        lambda: inverse_dynamics(robot, q, qd, qdd, with_friction=False),
        lambda: pin.rnea(pmodel, pdata, q, qd, qdd),
        "rnea",
    )
    py["M"] = py_row(
        "M (inertia)", lambda: inertia(robot, q), lambda: pin.crba(pmodel, pdata, q), "crba"
    )
    py["G"] = py_row(
        "G (gravity)",
        lambda: gravity(robot, q),
        lambda: pin.computeGeneralizedGravity(pmodel, pdata, q),
        "computeGeneralizedGravity",
    )
    py["V_m"] = py_row(
        "V_m (coriolis)",
        lambda: coriolis(robot, q, qd),
        lambda: pin.computeCoriolisMatrix(pmodel, pdata, q, qd),
        "computeCoriolisMatrix",
    )
    py["forward dynamics"] = py_row(
        "forward dynamics",
        lambda: forward_dynamics(robot, q, qd, tau),
        lambda: pin.aba(pmodel, pdata, q, qd, tau),
        "aba",
    )
    py["regressor"] = py_row(
        "regressor Y(q,q̇,q̇,q̈)",
        lambda: regressor(robot, q, qd, qd, qdd),
        lambda: pin.computeJointTorqueRegressor(pmodel, pdata, q, qd, qdd),
        "computeJointTorqueRegressor*",
    )
    table(
        "1. one call from Python, µs per call (median); ratio = armcontrol / Pinocchio, target "
        f"≤ {TARGET_PYTHON_RATIO}",
        ["quantity", "armcontrol", "Pinocchio function", "Pinocchio", "ratio", "target met"],
        rows_py,
    )
    print(
        "  * Pinocchio's regressor is the ordinary one, Y(q, q̇, q̈) (n × 10n, joint frames); "
        "armcontrol's is the two-velocity\n    Y(q, q̇, v, a) (n × 13n, link frames + armature"
        " + friction columns), timed here with v = q̇, a = q̈."
    )

    # peers in the same units
    peer_rows = []
    if rtb_arm is not None:
        peer_rows.append(["inverse dynamics", "RTB rne", t(lambda: rtb_arm.rne(q, qd, qdd))])
        peer_rows.append(["M (inertia)", "RTB inertia", t(lambda: rtb_arm.inertia(q))])
    if mj is not None:
        mujoco, mjm, mjd = mj
        Mmj = np.empty((n, n))

        def mj_inv():
            mjd.qpos[:] = q
            mjd.qvel[:] = qd
            mjd.qacc[:] = qdd
            mujoco.mj_inverse(mjm, mjd)
            return mjd.qfrc_inverse

        def mj_M():
            mjd.qpos[:] = q
            mujoco.mj_kinematics(mjm, mjd)
            mujoco.mj_comPos(mjm, mjd)
            mujoco.mj_crb(mjm, mjd)
            full_m(mujoco, mjm, mjd, Mmj)
            return Mmj

        peer_rows.append(["inverse dynamics", "MuJoCo mj_inverse", t(mj_inv)])
        peer_rows.append(["M (inertia)", "MuJoCo kinematics+comPos+crb+fullM", t(mj_M)])
    if peer_rows:
        key = {"inverse dynamics": "inverse dynamics", "M (inertia)": "M"}
        rows = [
            [r[0], r[1], us(r[2]), us(py[key[r[0]]]), ratio(py[key[r[0]]], r[2])] for r in peer_rows
        ]
        table(
            "   other peers (same state, from Python); ratio = armcontrol / peer",
            ["quantity", "peer", "peer µs", "armcontrol µs", "ratio"],
            rows,
        )

    # ------------------------------------------------------ 2. inside a compiled loop ------
    def tb(fn):
        return batch_us(fn, batch, batch_repeats)

    tau_b = np.empty((batch, n))
    qdd_b = np.empty((batch, n))
    ours_rnea, pin_rnea = paired_batch_us(
        lambda: rnea_batch(k.chain, Q, QD, QDD, tau_b),
        lambda: pin.rneaInParallel(1, pool, Q.T, QD.T, QDD.T, tau_b.T),
        batch,
        batch_repeats,
    )
    ours_fd, pin_fd = paired_batch_us(
        lambda: forward_dynamics_batch(k.chain, Q, QD, TAUB, qdd_b),
        lambda: pin.abaInParallel(1, pool, Q.T, QD.T, TAUB.T, qdd_b.T),
        batch,
        batch_repeats,
    )
    rows_b = []
    for label, ours, ref, name in [
        ("inverse dynamics", ours_rnea, pin_rnea, "rneaInParallel(1)"),
        ("forward dynamics", ours_fd, pin_fd, "abaInParallel(1)"),
    ]:
        ok = ours / ref <= TARGET_BATCH_RATIO
        if not ok:
            misses.append(f"batch {label}")
        rows_b.append([label, us(ours), name, us(ref), ratio(ours, ref), "yes" if ok else "NO"])
    table(
        f"2. inside a compiled loop over N = {batch} random states, µs per state (median of "
        f"{batch_repeats}); target ratio ≤ {TARGET_BATCH_RATIO}",
        [
            "quantity",
            "armcontrol njit loop",
            "Pinocchio C++ batch",
            "Pinocchio",
            "ratio",
            "target met",
        ],
        rows_b,
    )
    print(
        "  armcontrol: @njit loop calling kernels.rnea_two_velocity (u = w = q̇) / "
        "articulated_body.aba_in on rows of (N, 6) arrays;\n  Pinocchio: rneaInParallel / "
        "abaInParallel with num_thread = 1 on a ModelPool, (6, N) column views of the same "
        "arrays."
    )

    # ----------------------------------------------------- 3. two-velocity regressor -------
    reg2 = t(lambda: regressor(robot, q, qd, v, a))
    ok = reg2 < TARGET_REGRESSOR_US
    if not ok:
        misses.append("two-velocity regressor")
    print(
        f"\n3. two-velocity regressor Y(q, q̇, v, a) from Python: {us(reg2)} µs per call "
        f"(target < {TARGET_REGRESSOR_US:g} µs: {'yes' if ok else 'NO'})"
    )

    # ------------------------------------------------ where the Python-call time goes ------
    MS = np.empty((batch, n, n))
    GS = np.empty((batch, n))
    CS = np.empty((batch, n, n))
    YS = np.empty((batch, n, 13 * n))
    kern = {
        "inverse dynamics": ours_rnea,
        "M": tb(lambda: crba_batch(k.chain, Q, MS)),
        "G": tb(lambda: gravity_batch(k.chain, Q, GS)),
        "V_m": tb(lambda: coriolis_batch(k.chain, Q, QD, CS)),
        "forward dynamics": ours_fd,
        "regressor": tb(lambda: regressor_batch(k.chain, k.param_map, Q, QD, VR, AR, YS)),
    }
    wrapper_calls = {
        "inverse dynamics": lambda: inverse_dynamics(robot, q, qd, qdd, with_friction=False),
        "M": lambda: inertia(robot, q),
        "G": lambda: gravity(robot, q),
        "V_m": lambda: coriolis(robot, q, qd),
        "forward dynamics": lambda: forward_dynamics(robot, q, qd, tau),
        "regressor": lambda: regressor(robot, q, qd, qd, qdd),
    }
    rows_d = []
    for key, label in [
        ("inverse dynamics", "inverse dynamics"),
        ("M", "M (inertia)"),
        ("G", "G (gravity)"),
        ("V_m", "V_m (coriolis)"),
        ("forward dynamics", "forward dynamics"),
        ("regressor", "regressor"),
    ]:
        d = 0.0
        for fargs in kernel_calls_of(wrapper_calls[key]):
            empty = empty_like(len(fargs))
            d += t(lambda empty=empty, fargs=fargs: empty(*fargs))
        rest = py[key] - kern[key] - d
        rows_d.append(
            [
                label,
                us(py[key]),
                us(kern[key]),
                us(d),
                us(rest),
                f"{100 * (d + rest) / py[key]:.0f}%",
            ]
        )
    table(
        "where the Python-call time goes, µs: call = kernel (from the compiled loop) + numba "
        "dispatch (empty @njit, same arguments) + wrapper rest",
        ["quantity", "Python call", "kernel", "dispatch", "wrapper rest", "overhead share"],
        rows_d,
    )
    ro = k.chain
    rw = np.array(k.chain)
    out = np.empty(n)
    empty_ro, empty_rw = empty_like(5), empty_like(5)
    d_ro = t(lambda: empty_ro(ro, q, qd, qdd, out))
    d_rw = t(lambda: empty_rw(rw, q, qd, qdd, out))
    print(
        f"  dispatch of an empty @njit(chain, q, qd, qdd, out): chain read-only {us(d_ro)} µs, "
        f"writable {us(d_rw)} µs (robot.kin.chain is "
        f"{'read-only' if not k.chain.flags.writeable else 'writable'})"
    )

    print("\ntargets missed: " + (", ".join(misses) if misses else "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
