"""Example "9-hybrid": hybrid position/force and hybrid impedance control of the two-link arm
against a wall, on armcontrol's environment and on MuJoCo's contact (book §9.3–9.4).

The book has no simulation for §9.3.2 or §9.4 (and its ex. 9.4-1 is lost, ``notes`` §0); this
example is the library's own, built on the rebuilt tables 9.3.1 and 9.4.1.

Set-up (chosen): the two-link planar arm of ex. 3.2-2 (m = a = 1, g = 9.8 along −y), a wall
x = 1.2 m (environment x > 1.2: K_e = 5000 N/m, B_e = 20 N s/m, Coulomb μ = 0.1), the task
frame = the world axes (row 0 normal to the wall: force; row 1 along it: position),
S = diag(0, 1). Reference: f_d = 10 N rising to 15 N at t = 3 s (cosine ramp 0.5 s),
y_d = 0.3 sin(2πt/4) m. The tool starts at rest 5 mm off the wall (elbow up). Digital control,
T = 1 ms, RK4 0.2 ms, 6 s (quick 4 s).

* Hybrid position/force (9.71), (9.75), (9.82): K_Tp = 100, K_Tv = 20 (ω = 10 rad/s, ζ = 1),
  K_Np = 400, K_Nv = 40 (ω = 20, ζ = 1), the model k_e = 5000 N/m.
* Hybrid impedance (§9.4.3): the wall is capacitive (Z_e = B_e + K_e/s), so by the duality
  principle the normal row is force-controlled with a non-capacitive Z_fm = 1·s + 100
  (ζ ≈ 0.7 against K_e); the tangential row position-controlled with a capacitive
  Z_pm = 1·s + 20 + 100/s, so the tool yields to the friction force by e = f_t/K_p
  (the target impedance, not an error of the law).

Also: a hybrid run whose f_d drops to −2 N for 1 s (the tool leaves the wall, drifts away at
K_Np f_d/(K_Nv k_e), comes back and hits it again); a run pressing at y = 0 through a wrist
sensor with 100 Hz bandwidth, 0.3 N bias and 0.05 N noise (the force loop regulates the
reading, and the law's feedforward J_pᵀf_meas turns the bias into an acceleration: the true
force settles at f_d − b_x + k_e(JM⁻¹Jᵀb)_x/K_Np, the bias amplified by k_e/K_Np); a
frictionless pair of runs (the two engines agree); and the hybrid run against MuJoCo with its
usual impedance d = 0.9 (a contact mass of d/(1 − d) of the tool's inverse weight joins the arm
along the normal).
``benchmarks/bench_contact.py`` times the hybrid job beside the free-motion job.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..control.force import HybridImpedance, HybridPositionForce, Impedance, plane, step_error
from ..model import inertia
from ..sim import simulate
from ..sim.environments.contact import CompliantSurface
from ..sim.environments.figures import contact_figure, series_figure
from ..sim.environments.mujoco_scene import simulate_mujoco
from ..sim.force_sensor import ForceSensor
from ..sim.plants.arm_in_contact import ArmInContact
from . import chapter9_setup as setup
from .result import ExampleResult, Statement

TITLE = "Hybrid position/force and hybrid impedance control against a wall (two engines)"
K_E, B_E, MU = setup.K_WALL, 20.0, 0.1
KTP, KTV, KNP, KNV = 100.0, 20.0, 400.0, 40.0
Z_FORCE = Impedance(mass=1.0, damping=100.0)
Z_POSITION = Impedance(mass=1.0, damping=20.0, stiffness=100.0)
PERIOD = 1e-3
BIAS = 0.3


def wall(friction: float = MU) -> CompliantSurface:
    return CompliantSurface(plane((setup.X_WALL, 0.0, 0.0), (1.0, 0.0, 0.0)), K_E,
                            damping=B_E, friction=friction, name="wall")  # fmt: skip


def hybrid() -> HybridPositionForce:
    arm = setup.two_link_arm()
    return HybridPositionForce.create(arm, setup.wall_task(), [0, 1], KTP, KTV, KNP, KNV, [K_E, 0])


def impedance() -> HybridImpedance:
    return HybridImpedance.create(setup.two_link_arm(), setup.wall_task(), [0, 1],
                                  [Z_FORCE, Z_POSITION])  # fmt: skip


def reference(leave: bool = False) -> setup.TaskProfile:
    """Rows (f_d, y_d); ``leave``: f_d = 10 N, down to −2 N at t = 1.5 s, back at 2.5 s."""
    steps = ((1.5, 0.2, -12.0), (2.5, 0.2, 12.0)) if leave else ((3.0, 0.5, 5.0),)
    return setup.TaskProfile.create([10.0, 0.0], [0.0, 0.3], period=4.0, steps=[steps, ()])


def start() -> np.ndarray:
    return setup.two_link_ik(setup.X_WALL - 0.005, 0.0)


def run_armcontrol(controller, duration: float, *, leave=False, sensor=None, friction=MU,
                   ref=None):  # fmt: skip
    plant = ArmInContact(setup.two_link_arm(), (wall(friction),), sensor=sensor or ForceSensor())
    ref = reference(leave) if ref is None else ref
    r = simulate(plant, controller, ref, duration, q0=start(), period=PERIOD)
    return r, plant.contact_log(r)


def run_mujoco(controller, duration: float, *, leave=False, impedance_d: float = 0.01,
               friction=MU):  # fmt: skip
    return simulate_mujoco(setup.two_link_arm(), (wall(friction),), controller, reference(leave),
                           duration, q0=start(), period=PERIOD, impedance=impedance_d)  # fmt: skip


def windows(t, duration: float):
    """The steady windows of the force reference: [1.5, 2.9] s and [4.0, end]."""
    w = (t >= 1.5) & (t <= 2.9)
    if duration > 4.5:
        w |= t >= 4.0
    return w


def run(out_dir=None, quick: bool = False) -> ExampleResult:
    duration = 4.0 if quick else 6.0
    runs, logs = {}, {}

    def keep(name, result, log):
        runs[name], logs[name] = result, log

    keep("hybrid P/F, armcontrol", *run_armcontrol(hybrid(), duration))
    keep("hybrid impedance, armcontrol", *run_armcontrol(impedance(), duration))
    keep("hybrid P/F leaving the wall, armcontrol", *run_armcontrol(hybrid(), 4.0, leave=True))
    sensor = ForceSensor(bandwidth=100.0, noise=0.05, bias=BIAS, saturation=100.0, seed=9)
    pressing = setup.TaskProfile.create([10.0, 0.0])  # f_d = 10 N at y = 0: a static check
    keep("hybrid P/F, 100 Hz sensor with bias, armcontrol",
         *run_armcontrol(hybrid(), 3.0, sensor=sensor, ref=pressing))  # fmt: skip
    keep("hybrid P/F frictionless, armcontrol", *run_armcontrol(hybrid(), 1.5, friction=0.0))
    mj = {
        "hybrid P/F frictionless, MuJoCo": run_mujoco(hybrid(), 1.5, friction=0.0),
        "hybrid P/F, MuJoCo": run_mujoco(hybrid(), duration),
        "hybrid impedance, MuJoCo": run_mujoco(impedance(), duration),
        "hybrid P/F leaving the wall, MuJoCo": run_mujoco(hybrid(), 4.0, leave=True),
        "hybrid P/F, MuJoCo d = 0.9": run_mujoco(hybrid(), duration, impedance_d=0.9),
    }
    for name, m in mj.items():
        keep(name, m.result, m.contact)

    def errors(name):
        r, log = runs[name], logs[name]
        t = r.t
        w = windows(t, min(duration, t[-1]))
        ef = np.abs(r.q_ref[:, 0] - log.force[:, 0])
        ey = np.abs(r.q_ref[:, 1] - log.tool[:, 1])
        return t, ef, ey, w

    summary = {}
    for name in runs:
        t, ef, ey, w = errors(name)
        first = float(t[np.argmax(logs[name].in_contact[:, 0])])
        summary[name] = dict(ef=float(ef[w].max()), ey=float(ey[t >= 1.0].max()), first=first,
                             peak=float(logs[name].force[:, 0].max()))  # fmt: skip
    a, am = summary["hybrid P/F, armcontrol"], summary["hybrid P/F, MuJoCo"]
    b, bm = summary["hybrid impedance, armcontrol"], summary["hybrid impedance, MuJoCo"]
    # the approach before contact: ẋ = K_Np f_d/(K_Nv k_e)
    r, log = runs["hybrid P/F, armcontrol"], logs["hybrid P/F, armcontrol"]
    before = (r.t > 0.1) & (r.t < a["first"] - 0.01)
    speed = np.gradient(log.tool[:, 0], r.t)[before]
    v_pred = KNP * 10.0 / (KNV * K_E)
    # the impedance rows: M_p ë + B_p ė + K_p e = f_t and M_f ẍ + B_f ẋ = f_d − f along the
    # run (derivatives by central differences of the 1 ms samples), away from the friction's
    # reversals (its sign flips within a sample there)
    ri, li = runs["hybrid impedance, armcontrol"], logs["hybrid impedance, armcontrol"]
    ti = ri.t
    e_y = ri.q_ref[:, 1] - li.tool[:, 1]
    ed = np.gradient(e_y, ti)
    zp, zf = Z_POSITION, Z_FORCE
    res_p = zp.mass * np.gradient(ed, ti) + zp.damping * ed + zp.stiffness * e_y - li.force[:, 1]
    xd = np.gradient(li.tool[:, 0], ti)
    res_f = zf.mass * np.gradient(xd, ti) + zf.damping * xd - (ri.q_ref[:, 0] - li.force[:, 0])
    calm = (ti > 1.0) & (ti < ti[-1] - 0.01)
    for tr in (1.0, 3.0, 5.0):
        calm &= np.abs(ti - tr) > 0.02
    res_p_max = float(np.abs(res_p[calm]).max())
    res_f_max = float(np.abs(res_f[calm]).max())
    ft_max = float(np.abs(li.force[:, 1]).max())
    # leaving the wall
    rl, ll = runs["hybrid P/F leaving the wall, armcontrol"], logs[
        "hybrid P/F leaving the wall, armcontrol"]  # fmt: skip
    lost = ~ll.in_contact[:, 0] & (rl.t > 1.0)
    lost_t = rl.t[lost]
    gap = float(-ll.penetration[:, 0].min())
    back = rl.t > 3.5
    ef_back = float(np.abs(rl.q_ref[back, 0] - ll.force[back, 0]).max())
    llm = logs["hybrid P/F leaving the wall, MuJoCo"]
    lost_m = rl.t[~llm.in_contact[:, 0] & (rl.t > 1.0)]
    # the sensor run: the force loop regulates the reading, and the feedforward J_pᵀf_meas
    # adds J M⁻¹J_pᵀ b to ẍ, so at rest in x: f = f_d − b_x + k_e (Λ⁻¹b)_x / K_Np
    rs, ls = runs["hybrid P/F, 100 Hz sensor with bias, armcontrol"], logs[
        "hybrid P/F, 100 Hz sensor with bias, armcontrol"]  # fmt: skip
    ws = np.nonzero(rs.t >= 2.0)[0][::10]  # the last second of pressing
    arm, task = setup.two_link_arm(), setup.wall_task()
    bias_vec = np.array([BIAS, BIAS])
    pred = np.empty(ws.size)
    for i, k in enumerate(ws):
        J = task.state(arm, rs.q[k])["J"]
        lam_inv = J @ np.linalg.solve(inertia(arm, rs.q[k]), J.T)
        pred[i] = rs.q_ref[k, 0] - BIAS + K_E * (lam_inv @ bias_vec)[0] / KNP
    true_f = ls.force[ws, 0]
    bias_pred = float(np.mean(true_f - pred))  # signed: where it settles (noise averages out)
    bias_naive = float(np.abs(true_f - (rs.q_ref[ws, 0] - BIAS)).mean())
    noise_out = float(np.std(true_f - pred))
    # MuJoCo: frictionless, with friction, and d = 0.9
    fr_a = logs["hybrid P/F frictionless, armcontrol"].force[:, 0]
    fr_m = logs["hybrid P/F frictionless, MuJoCo"].force[:, 0]
    dev0 = float(np.abs(fr_a - fr_m).max())
    d9 = summary["hybrid P/F, MuJoCo d = 0.9"]
    mass9 = mj["hybrid P/F, MuJoCo d = 0.9"].scene.contact_mass
    mass1 = mj["hybrid P/F, MuJoCo"].scene.contact_mass
    fa = logs["hybrid P/F, armcontrol"].force[:, 0]
    f9 = logs["hybrid P/F, MuJoCo d = 0.9"].force[:, 0]
    f1 = logs["hybrid P/F, MuJoCo"].force[:, 0]
    onset = (r.t >= a["first"]) & (r.t < a["first"] + 0.005)
    dev_onset = float(np.abs(f1[onset] - fa[onset]).max())
    k0 = int(np.argmax(onset))
    after = (r.t > a["first"] + 0.05) & (r.t < a["first"] + 0.5)
    dev9 = float(np.abs(f9[after] - fa[after]).max())
    fa_onset, fm_onset = float(fa[k0]), float(f1[k0])
    zero_error = step_error(Impedance(damping=B_E, stiffness=K_E), Z_FORCE, "force")
    statements = [
        Statement(
            "hybrid position/force control tracks the position in the free direction "
            "(ë_T + K_Tv ė_T + K_Tp e_T = 0, (9.76)) on both engines",
            "book",
            bool(a["ey"] < 1e-4 and am["ey"] < 1e-4),
            f"max |y_d − y| for t ≥ 1 s: {a['ey']:.2g} m (armcontrol), {am['ey']:.2g} m (MuJoCo)",
        ),
        Statement(
            "… and the force in the constrained direction (ë_f + K_Nv ė_f + K_Np e_f = 0, "
            "(9.83)) on both engines",
            "book",
            bool(a["ef"] < 0.05 and am["ef"] < 0.25),
            f"max |f_d − f| in the steady windows: {a['ef']:.3g} N (armcontrol), "
            f"{am['ef']:.3g} N (MuJoCo)",
        ),
        Statement(
            "out of contact the force loop is a velocity command (problem 9.3-3): the tool "
            f"approaches the wall at K_Np f_d/(K_Nv k_e) = {v_pred:.3g} m/s",
            "derived",
            bool(before.any() and abs(float(np.median(speed)) - v_pred) < 2e-3),
            f"median approach speed {float(np.median(speed)):.4f} m/s; first contact at "
            f"{a['first']:.3f} s (MuJoCo {am['first']:.3f} s)",
        ),
        Statement(
            "duality principle: the capacitive wall force-controlled with the non-capacitive "
            "Z_fm = s + 100 has zero step-force error (9.93), on both engines",
            "book",
            bool(zero_error == 0.0 and b["ef"] < 0.05 and bm["ef"] < 0.25),
            f"lim Z_m/(Z_e + Z_m) = {zero_error:g}; max |f_d − f|: {b['ef']:.3g} N "
            f"(armcontrol), {bm['ef']:.3g} N (MuJoCo)",
        ),
        Statement(
            "the closed loop realises the target impedances: M_p ë + B_p ė + K_p e = f_t "
            "(Z_pm = s + 20 + 100/s, (9.99)) and M_f ẍ + B_f ẋ = f_d − f (Z_fm = s + 100, "
            "(9.104)); the tool yields to friction by e ≈ f_t/K_p",
            "derived",
            bool(
                res_p_max < 0.02 * ft_max
                and res_f_max < 0.02 * ft_max
                and 0.005 < b["ey"] < 0.02
                and 0.005 < bm["ey"] < 0.02
            ),
            f"max residuals {res_p_max:.2g} N (position row), {res_f_max:.2g} N (force row) "
            f"of |f_t| ≤ {ft_max:.3g} N; max |e| {b['ey']:.3g} m (armcontrol), "
            f"{bm['ey']:.3g} m (MuJoCo)",
        ),  # fmt: skip
        Statement(
            "with f_d < 0 the tool leaves the wall (f = 0) and drifts away; with f_d back at "
            "10 N it returns, hits the wall and regains the force, on both engines",
            "own",
            bool(lost_t.size > 0 and lost_m.size > 0 and gap > 0 and ef_back < 0.5),
            f"off the wall from {lost_t.min():.3f} to {lost_t.max():.3f} s (MuJoCo "
            f"{lost_m.min():.3f}–{lost_m.max():.3f} s), largest gap {1e3 * gap:.2f} mm; "
            f"max |f_d − f| after 3.5 s = {ef_back:.3g} N",
        ),
        Statement(
            "pressing through a sensor with a bias b (0.3 N per component) the true force does "
            "not settle "
            "at f_d − b_x but at f_d − b_x + k_e(JM⁻¹Jᵀb)_x/K_Np: the feedforward J_pᵀf of "
            "(9.71) cancels a force that is not there and the force loop answers it "
            "k_e/K_Np-amplified",
            "derived",
            bool(abs(bias_pred) < 0.03 and bias_naive > 1.0),
            f"mean (f − prediction) = {bias_pred:.3g} N, mean |f − (f_d − b)| = "
            f"{bias_naive:.3g} N; spread of f about the prediction {noise_out:.3g} N "
            f"(sensor noise 0.05 N)",
        ),
        Statement(
            "on a frictionless wall MuJoCo (solref tuned to K_e, B_e; impedance 0.01) gives "
            "armcontrol's contact force through the whole transient",
            "own",
            bool(dev0 < 0.02),
            f"max |f_MuJoCo − f_armcontrol| = {dev0:.3g} N over 1.5 s (contact mass "
            f"{mass1:.3g} kg)",
        ),
        Statement(
            "with friction MuJoCo's elliptic soft cone adds normal force while the tool slides: "
            "at first contact (sliding at ẏ ≈ 0.46 m/s) it reports more than the spring-damper's "
            "K_eδ + B_eδ̇",
            "own",
            bool(fm_onset > fa_onset + 0.5),
            f"first contact sample: {fm_onset:.3g} N (MuJoCo) vs {fa_onset:.3g} N "
            f"(armcontrol = K_eδ + B_eδ̇); largest difference in the first 5 ms {dev_onset:.3g} N",
        ),
        Statement(
            "with MuJoCo's usual impedance 0.9 the soft contact adds a contact mass the law's "
            "model lacks, and the force regulation degrades",
            "own",
            bool(mass9 > 100 * mass1 and d9["ef"] > 3 * am["ef"]),
            f"contact mass {mass9:.3g} kg (d = 0.9) vs {mass1:.3g} kg (d = 0.01); steady "
            f"max |f_d − f| {d9['ef']:.3g} N vs {am['ef']:.3g} N; after contact it departs "
            f"from armcontrol's force by up to {dev9:.3g} N",
        ),
    ]
    metrics = []
    for name, s in summary.items():
        # the steady force windows mean nothing for the run that leaves the wall in them, nor
        # for the one pressing through the biased sensor (its own statement)
        if "leaving" not in name and "sensor" not in name:
            metrics.append((name, "max |f_d − f|, steady [N]", f"{s['ef']:.3g}"))
        metrics += [
            (name, "max |y_d − y|, t ≥ 1 s [m]", f"{s['ey']:.3g}"),
            (name, "first contact [s]", f"{s['first']:.3f}"),
            (name, "peak force [N]", f"{s['peak']:.4g}"),
        ]
    for name, m in mj.items():
        metrics.append((name, "MuJoCo CPU [s]", f"{m.cpu_seconds:.3g}"))
    out = ExampleResult("9-hybrid", TITLE, runs, metrics, statements)
    if out_dir is not None:
        out.files = _figures(runs, logs, Path(out_dir))
    return out


def _figures(runs, logs, out_dir: Path) -> list[Path]:
    from .run_figures import slug

    files = []
    for law in ("hybrid P/F", "hybrid impedance"):
        a, m = f"{law}, armcontrol", f"{law}, MuJoCo"
        ra = runs[a]
        panels = [
            ("f_x on the wall [N]", {
                "f_d": (ra.t, ra.q_ref[:, 0], "k--"),
                "armcontrol": (ra.t, logs[a].force[:, 0]),
                "MuJoCo": (runs[m].t, logs[m].force[:, 0]),
                **({"MuJoCo d = 0.9": (runs[m + " d = 0.9"].t, logs[m + " d = 0.9"].force[:, 0])}
                   if law == "hybrid P/F" else {}),
            }),
            ("y_d − y [m]", {
                "armcontrol": (ra.t, ra.q_ref[:, 1] - logs[a].tool[:, 1]),
                "MuJoCo": (runs[m].t, runs[m].q_ref[:, 1] - logs[m].tool[:, 1]),
            }),
            ("f_y (friction) [N]", {
                "armcontrol": (ra.t, logs[a].force[:, 1]),
                "MuJoCo": (runs[m].t, logs[m].force[:, 1]),
            }),
        ]  # fmt: skip
        path = out_dir / f"{slug(law)}_two_engines.png"
        series_figure(panels, path, title=f"{law}: two-link arm against the wall")
        files.append(path)
    for name, log in logs.items():
        path = out_dir / f"contact_{slug(name)}.png"
        contact_figure(log, path, directions={"x (normal)": (1, 0, 0), "y": (0, 1, 0)},
                       title=name)  # fmt: skip
        files.append(path)
    return files
