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
from ..sim.environments.figures import series_figure
from ..sim.environments.mujoco_scene import simulate_mujoco
from ..sim.force_sensor import ForceSensor
from ..sim.plants.arm_in_contact import ArmInContact
from . import chapter9_setup as setup
from .declaration import Claim, Example, Metric, Run
from .run_figures import slug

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
    return setup.contact_run(r, plant.contact_log(r))


def run_mujoco(controller, duration: float, *, leave=False, impedance_d: float = 0.01,
               friction=MU):  # fmt: skip
    return setup.mujoco_run(simulate_mujoco(setup.two_link_arm(), (wall(friction),), controller,
                                            reference(leave), duration, q0=start(),
                                            period=PERIOD, impedance=impedance_d))  # fmt: skip


def windows(t, duration: float):
    """The steady windows of the force reference: [1.5, 2.9] s and [4.0, end]."""
    w = (t >= 1.5) & (t <= 2.9)
    if duration > 4.5:
        w |= t >= 4.0
    return w


def _duration(quick: bool) -> float:
    return 4.0 if quick else 6.0


def _sensor_run(quick: bool):
    """Pressing f_d = 10 N at y = 0 (a static check) through the biased, noisy 100 Hz sensor."""
    sensor = ForceSensor(bandwidth=100.0, noise=0.05, bias=BIAS, saturation=100.0, seed=9)
    return run_armcontrol(hybrid(), 3.0, sensor=sensor, ref=setup.TaskProfile.create([10.0, 0.0]))


#: The runs, in the order of the table: (key, label, simulate(quick)).
RUNS = (
    ("pf", "hybrid P/F, armcontrol", lambda quick: run_armcontrol(hybrid(), _duration(quick))),
    ("impedance", "hybrid impedance, armcontrol",
     lambda quick: run_armcontrol(impedance(), _duration(quick))),
    ("pf_leave", "hybrid P/F leaving the wall, armcontrol",
     lambda quick: run_armcontrol(hybrid(), 4.0, leave=True)),
    ("pf_sensor", "hybrid P/F, 100 Hz sensor with bias, armcontrol", _sensor_run),
    ("pf_frictionless", "hybrid P/F frictionless, armcontrol",
     lambda quick: run_armcontrol(hybrid(), 1.5, friction=0.0)),
    ("mj_pf_frictionless", "hybrid P/F frictionless, MuJoCo",
     lambda quick: run_mujoco(hybrid(), 1.5, friction=0.0)),
    ("mj_pf", "hybrid P/F, MuJoCo", lambda quick: run_mujoco(hybrid(), _duration(quick))),
    ("mj_impedance", "hybrid impedance, MuJoCo",
     lambda quick: run_mujoco(impedance(), _duration(quick))),
    ("mj_pf_leave", "hybrid P/F leaving the wall, MuJoCo",
     lambda quick: run_mujoco(hybrid(), 4.0, leave=True)),
    ("mj_pf_d09", "hybrid P/F, MuJoCo d = 0.9",
     lambda quick: run_mujoco(hybrid(), _duration(quick), impedance_d=0.9)),
)  # fmt: skip
#: Runs whose force is not regulated in the steady windows (they leave the wall there, or
#: press through the biased sensor: their own claims).
NO_STEADY_FORCE = ("pf_leave", "pf_sensor", "mj_pf_leave")


def _summary(r, duration: float) -> dict:
    """max |f_d − f| in the steady windows, max |y_d − y| for t ≥ 1 s, first contact, peak."""
    log, t = r.contact, r.t
    w = windows(t, min(duration, t[-1]))
    ef = np.abs(r.q_ref[:, 0] - log.force[:, 0])
    ey = np.abs(r.q_ref[:, 1] - log.tool[:, 1])
    return dict(ef=float(ef[w].max()), ey=float(ey[t >= 1.0].max()),
                first=float(t[np.argmax(log.in_contact[:, 0])]),
                peak=float(log.force[:, 0].max()))  # fmt: skip


def _approach(r, first: float) -> dict:
    """The approach before contact: ẋ = K_Np f_d/(K_Nv k_e)."""
    before = (r.t > 0.1) & (r.t < first - 0.01)
    speed = np.gradient(r.contact.tool[:, 0], r.t)[before]
    return dict(any_before=bool(before.any()), speed=float(np.median(speed)))


def _impedance_rows(r) -> dict:
    """The residuals of M_p ë + B_p ė + K_p e = f_t and M_f ẍ + B_f ẋ = f_d − f along the run
    (derivatives by central differences of the 1 ms samples), away from the friction's
    reversals (its sign flips within a sample there)."""
    li, ti = r.contact, r.t
    e_y = r.q_ref[:, 1] - li.tool[:, 1]
    ed = np.gradient(e_y, ti)
    zp, zf = Z_POSITION, Z_FORCE
    res_p = zp.mass * np.gradient(ed, ti) + zp.damping * ed + zp.stiffness * e_y - li.force[:, 1]
    xd = np.gradient(li.tool[:, 0], ti)
    res_f = zf.mass * np.gradient(xd, ti) + zf.damping * xd - (r.q_ref[:, 0] - li.force[:, 0])
    calm = (ti > 1.0) & (ti < ti[-1] - 0.01)
    for tr in (1.0, 3.0, 5.0):
        calm &= np.abs(ti - tr) > 0.02
    return dict(res_p=float(np.abs(res_p[calm]).max()), res_f=float(np.abs(res_f[calm]).max()),
                ft_max=float(np.abs(li.force[:, 1]).max()))  # fmt: skip


def _leaving(r, r_mujoco) -> dict:
    ll = r.contact
    lost_t = r.t[~ll.in_contact[:, 0] & (r.t > 1.0)]
    back = r.t > 3.5
    lost_m = r.t[~r_mujoco.contact.in_contact[:, 0] & (r.t > 1.0)]
    return dict(lost_t=lost_t, lost_m=lost_m, gap=float(-ll.penetration[:, 0].min()),
                ef_back=float(np.abs(r.q_ref[back, 0] - ll.force[back, 0]).max()))  # fmt: skip


def _bias(r) -> dict:
    """The force loop regulates the reading, and the feedforward J_pᵀf_meas adds J M⁻¹J_pᵀ b
    to ẍ, so at rest in x: f = f_d − b_x + k_e (Λ⁻¹b)_x / K_Np, over the last second."""
    ws = np.nonzero(r.t >= 2.0)[0][::10]
    arm, task = setup.two_link_arm(), setup.wall_task()
    bias_vec = np.array([BIAS, BIAS])
    pred = np.empty(ws.size)
    for i, k in enumerate(ws):
        J = task.state(arm, r.q[k])["J"]
        lam_inv = J @ np.linalg.solve(inertia(arm, r.q[k]), J.T)
        pred[i] = r.q_ref[k, 0] - BIAS + K_E * (lam_inv @ bias_vec)[0] / KNP
    true_f = r.contact.force[ws, 0]
    return dict(
        mean=float(np.mean(true_f - pred)),  # signed: where it settles (noise averages out)
        naive=float(np.abs(true_f - (r.q_ref[ws, 0] - BIAS)).mean()),
        spread=float(np.std(true_f - pred)),
    )


def measure(m) -> dict:
    duration = _duration(m.quick)
    runs = m.runs
    summary = {key: _summary(r, duration) for key, r in runs.items()}
    first = summary["pf"]["first"]
    t = runs["pf"].t
    fa = runs["pf"].contact.force[:, 0]
    f1 = runs["mj_pf"].contact.force[:, 0]
    f9 = runs["mj_pf_d09"].contact.force[:, 0]
    onset = (t >= first) & (t < first + 0.005)
    k0 = int(np.argmax(onset))
    after = (t > first + 0.05) & (t < first + 0.5)
    fr_a = runs["pf_frictionless"].contact.force[:, 0]
    fr_m = runs["mj_pf_frictionless"].contact.force[:, 0]
    return {
        "summary": summary,
        "v_pred": KNP * 10.0 / (KNV * K_E),
        "approach": _approach(runs["pf"], first),
        "rows": _impedance_rows(runs["impedance"]),
        "leaving": _leaving(runs["pf_leave"], runs["mj_pf_leave"]),
        "bias": _bias(runs["pf_sensor"]),
        "dev0": float(np.abs(fr_a - fr_m).max()),
        "dev_onset": float(np.abs(f1[onset] - fa[onset]).max()),
        "fa_onset": float(fa[k0]),
        "fm_onset": float(f1[k0]),
        "slide_onset": float(np.gradient(runs["mj_pf"].contact.tool[:, 1], t)[k0]),
        "dev9": float(np.abs(f9[after] - fa[after]).max()),
        "mass1": runs["mj_pf"].contact_mass,
        "mass9": runs["mj_pf_d09"].contact_mass,
        "zero_error": step_error(Impedance(damping=B_E, stiffness=K_E), Z_FORCE, "force"),
    }


def _position(m):
    a, am = m.summary["pf"], m.summary["mj_pf"]
    return a["ey"] < 1e-4 and am["ey"] < 1e-4, (
        f"max |y_d − y| for t ≥ 1 s: {a['ey']:.2g} m (armcontrol), {am['ey']:.2g} m (MuJoCo)"
    )


def _force(m):
    a, am = m.summary["pf"], m.summary["mj_pf"]
    return a["ef"] < 0.05 and am["ef"] < 0.25, (
        f"max |f_d − f| in the steady windows: {a['ef']:.3g} N (armcontrol), "
        f"{am['ef']:.3g} N (MuJoCo)"
    )


def _approach_speed(m):
    a, am, ap = m.summary["pf"], m.summary["mj_pf"], m.approach
    return ap["any_before"] and abs(ap["speed"] - m.v_pred) < 2e-3, (
        f"median approach speed {ap['speed']:.4f} m/s; first contact at {a['first']:.3f} s "
        f"(MuJoCo {am['first']:.3f} s)"
    )


def _duality(m):
    b, bm = m.summary["impedance"], m.summary["mj_impedance"]
    return m.zero_error == 0.0 and b["ef"] < 0.05 and bm["ef"] < 0.25, (
        f"lim Z_m/(Z_e + Z_m) = {m.zero_error:g}; max |f_d − f|: {b['ef']:.3g} N "
        f"(armcontrol), {bm['ef']:.3g} N (MuJoCo)"
    )


def _target_impedance(m):
    b, bm, w = m.summary["impedance"], m.summary["mj_impedance"], m.rows
    holds = (
        w["res_p"] < 0.02 * w["ft_max"]
        and w["res_f"] < 0.02 * w["ft_max"]
        and 0.005 < b["ey"] < 0.02
        and 0.005 < bm["ey"] < 0.02
    )
    return holds, (
        f"max residuals {w['res_p']:.2g} N (position row), {w['res_f']:.2g} N (force row) of "
        f"|f_t| ≤ {w['ft_max']:.3g} N; max |e| {b['ey']:.3g} m (armcontrol), {bm['ey']:.3g} m "
        "(MuJoCo)"
    )


def _leave_and_return(m):
    w = m.leaving
    lost_t, lost_m = w["lost_t"], w["lost_m"]
    holds = lost_t.size > 0 and lost_m.size > 0 and w["gap"] > 0 and w["ef_back"] < 0.5
    return holds, (
        f"off the wall from {lost_t.min():.3f} to {lost_t.max():.3f} s (MuJoCo "
        f"{lost_m.min():.3f}–{lost_m.max():.3f} s), largest gap {1e3 * w['gap']:.2f} mm; "
        f"max |f_d − f| after 3.5 s = {w['ef_back']:.3g} N"
    )


def _sensor_bias(m):
    b = m.bias
    return abs(b["mean"]) < 0.03 and b["naive"] > 1.0, (
        f"mean (f − prediction) = {b['mean']:.3g} N, mean |f − (f_d − b)| = {b['naive']:.3g} N; "
        f"spread of f about the prediction {b['spread']:.3g} N (sensor noise 0.05 N)"
    )


def _soft_mass(m):
    d9, am = m.summary["mj_pf_d09"], m.summary["mj_pf"]
    return m.mass9 > 100 * m.mass1 and d9["ef"] > 3 * am["ef"], (
        f"contact mass {m.mass9:.3g} kg (d = 0.9) vs {m.mass1:.3g} kg (d = 0.01); steady "
        f"max |f_d − f| {d9['ef']:.3g} N vs {am['ef']:.3g} N; after contact it departs "
        f"from armcontrol's force by up to {m.dev9:.3g} N"
    )


CLAIMS = (
    Claim(
        "position_tracking",
        "hybrid position/force control tracks the position in the free direction "
        "(ë_T + K_Tv ė_T + K_Tp e_T = 0, (9.76)) on both engines",
        "book",
        _position,
    ),
    Claim(
        "force_regulation",
        "… and the force in the constrained direction (ë_f + K_Nv ė_f + K_Np e_f = 0, "
        "(9.83)) on both engines",
        "book",
        _force,
    ),
    Claim(
        "approach_speed",
        "out of contact the force loop is a velocity command (problem 9.3-3): the tool "
        f"approaches the wall at K_Np f_d/(K_Nv k_e) = {KNP * 10.0 / (KNV * K_E):.3g} m/s",
        "derived",
        _approach_speed,
    ),
    Claim(
        "duality",
        "duality principle: the capacitive wall force-controlled with the non-capacitive "
        "Z_fm = s + 100 has zero step-force error (9.93), on both engines",
        "book",
        _duality,
    ),
    Claim(
        "target_impedance",
        "the closed loop realises the target impedances: M_p ë + B_p ė + K_p e = f_t "
        "(Z_pm = s + 20 + 100/s, (9.99)) and M_f ẍ + B_f ẋ = f_d − f (Z_fm = s + 100, "
        "(9.104)); the tool yields to friction by e ≈ f_t/K_p",
        "derived",
        _target_impedance,
    ),
    Claim(
        "leave_and_return",
        "with f_d < 0 the tool leaves the wall (f = 0) and drifts away; with f_d back at "
        "10 N it returns, hits the wall and regains the force, on both engines",
        "own",
        _leave_and_return,
    ),
    Claim(
        "sensor_bias",
        "pressing through a sensor with a bias b (0.3 N per component) the true force does "
        "not settle at f_d − b_x but at f_d − b_x + k_e(JM⁻¹Jᵀb)_x/K_Np: the feedforward J_pᵀf "
        "of (9.71) cancels a force that is not there and the force loop answers it "
        "k_e/K_Np-amplified",
        "derived",
        _sensor_bias,
    ),
    Claim(
        "engines_frictionless",
        "on a frictionless wall MuJoCo (solref tuned to K_e, B_e; impedance 0.01) gives "
        "armcontrol's contact force through the whole transient",
        "own",
        lambda m: (
            m.dev0 < 0.02,
            f"max |f_MuJoCo − f_armcontrol| = {m.dev0:.3g} N over 1.5 s (contact mass "
            f"{m.mass1:.3g} kg)",
        ),
    ),
    Claim(
        "soft_cone_onset",
        "with friction MuJoCo's elliptic soft cone adds normal force while the tool slides: "
        "at first contact it reports more than the spring-damper's "
        "K_eδ + B_eδ̇",
        "own",
        lambda m: (
            m.fm_onset > m.fa_onset + 0.5,
            f"first contact sample (sliding at ẏ = {m.slide_onset:.3g} m/s): "
            f"{m.fm_onset:.3g} N (MuJoCo) vs {m.fa_onset:.3g} N "
            f"(armcontrol = K_eδ + B_eδ̇); largest difference in the first 5 ms "
            f"{m.dev_onset:.3g} N",
        ),
    ),
    Claim(
        "soft_contact_mass",
        "with MuJoCo's usual impedance 0.9 the soft contact adds a contact mass the law's "
        "model lacks, and the force regulation degrades",
        "own",
        _soft_mass,
    ),
)


def _run_metrics(key: str, label: str) -> list[Metric]:
    def s(m):
        return m.summary[key]

    rows = [] if key in NO_STEADY_FORCE else [
        Metric(label, "max |f_d − f|, steady [N]", lambda m: f"{s(m)['ef']:.3g}")
    ]  # fmt: skip
    return rows + [
        Metric(label, "max |y_d − y|, t ≥ 1 s [m]", lambda m: f"{s(m)['ey']:.3g}"),
        Metric(label, "first contact [s]", lambda m: f"{s(m)['first']:.3f}"),
        Metric(label, "peak force [N]", lambda m: f"{s(m)['peak']:.4g}"),
    ]


def _cpu_metric(key: str, label: str) -> Metric:
    return Metric(label, "MuJoCo CPU [s]", lambda m: f"{m.runs[key].cpu_seconds:.3g}")


METRICS = (
    *(row for key, label, _ in RUNS for row in _run_metrics(key, label)),
    *(_cpu_metric(key, label) for key, label, _ in RUNS if key.startswith("mj_")),
)


def figures(m, folder: Path) -> list[Path]:
    runs = m.runs
    files = []
    for law, a, mj in (("hybrid P/F", "pf", "mj_pf"), ("hybrid impedance", "impedance",
                                                        "mj_impedance")):  # fmt: skip
        ra, rm = runs[a], runs[mj]
        panels = [
            ("f_x on the wall [N]", {
                "f_d": (ra.t, ra.q_ref[:, 0], "k--"),
                "armcontrol": (ra.t, ra.contact.force[:, 0]),
                "MuJoCo": (rm.t, rm.contact.force[:, 0]),
                **({"MuJoCo d = 0.9": (runs["mj_pf_d09"].t, runs["mj_pf_d09"].contact.force[:, 0])}
                   if a == "pf" else {}),
            }),
            ("y_d − y [m]", {
                "armcontrol": (ra.t, ra.q_ref[:, 1] - ra.contact.tool[:, 1]),
                "MuJoCo": (rm.t, rm.q_ref[:, 1] - rm.contact.tool[:, 1]),
            }),
            ("f_y (friction) [N]", {
                "armcontrol": (ra.t, ra.contact.force[:, 1]),
                "MuJoCo": (rm.t, rm.contact.force[:, 1]),
            }),
        ]  # fmt: skip
        path = folder / f"{slug(law)}_two_engines.png"
        series_figure(panels, path, title=f"{law}: two-link arm against the wall")
        files.append(path)
    return files + setup.contact_figures(m, folder, {"x (normal)": (1, 0, 0), "y": (0, 1, 0)})


EXAMPLE = Example(
    id="9-hybrid",
    title=TITLE,
    runs=tuple(Run(key, simulate_run, label) for key, label, simulate_run in RUNS),
    measure=measure,
    claims=CLAIMS,
    metrics=METRICS,
    figures=figures,
)
