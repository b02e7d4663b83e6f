"""Example 9.2-2: task-space formulation for the elliptical surface (book §9.2.2, fig. 9.2.6).

Book set-up: the Cartesian arm of ex. 9.2-1 against the ellipse ¼q₁² + q₂² = 1 (9.27),
parametrised q₁ = 2√(1 − q₂²) (9.28); a rotating frame (u normal, v tangent) with
h = [u·q, v·q] (9.25) ("u·q₁, v·q₂" as printed), the tangent v from ∂(9.28)/∂q₂ (9.29), its
simplification (9.30), the normal u (9.31), h (9.32), J (9.33), and the model (9.34) as (9.22).

Corrected (``notes-ch9-10-app.md`` §2, re-derived here): (9.29) is right, but its
"simplification" (9.30) v = (−q₁, 2q₂)/√(1 + 3q₂²) is not a unit vector (norm 2/√(1 + 3q₂²));
the correct form is v = (−2q₂, q₁/2)/√(1 + 3q₂²). (9.31) u = (2q₂, q₁/2)/√(1 + 3q₂²) is unit but
neither orthogonal to v nor normal to the ellipse; the normal is u = ∇ψ/|∇ψ| =
(q₁/2, 2q₂)/√(1 + 3q₂²) (|∇ψ|² = q₁²/4 + 4q₂² = 1 + 3q₂² on the ellipse). (9.33) is not the
Jacobian of (9.32) (nor of the corrected h), and at q₂ = 0 its rows (1, 0), (0, 2) are not even
unit. What the force decomposition needs is the frame itself, J_nt(q) = [uᵀ; vᵀ] (orthonormal),
so that J_ntᵀ(f_n, f_t) is the joint force of (9.34).

Checked against the plant: the force of the ellipse environment (K_e = 1000 N/m, damping
50 N s/m, Coulomb μ = 0.2) decomposed by the corrected frame is exactly the contact law's
(f_n = K_eδ + B_eδ̇, f_t = μ f_n against the sliding), and by the printed one it is not. A run
under the constant torque τ = G + J_ntᵀ(q*)(2, 0) N (joint friction F = q̇, q₂* = 0.5) slides the
tool along the inside of the (frictionless, for this run: with μ = 0.2 friction holds it where
it lands) ellipse to q*, where the normal matches the pushed direction, and holds f_n = 2 N
there. Not printed, chosen: unit masses, g = 9.8; continuous time, RK4 0.5 ms,
30 s (quick 20 s: the slide along the surface is slow, the unit joint friction against a
tangential restoring force of ~2 N/m).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..model import gravity
from ..sim import simulate
from ..sim.environments.contact import elliptical_surface
from ..sim.environments.figures import contact_figure, path_figure
from ..sim.plants.arm_in_contact import ArmInContact
from ..trajectory import Sinusoid
from . import chapter9_setup as setup
from .declaration import Claim, Example, Metric, Run

TITLE = "Task-space formulation for the elliptical surface (Cartesian arm)"
MU, DAMPING = 0.2, 50.0
Q2_STAR = 0.5
PRESS_LABEL = "press at q₂* = 0.5"
#: The frames are checked at 37 points of the ellipse.
Q2S = np.linspace(-0.9, 0.9, 37)


def on_ellipse(q2) -> np.ndarray:
    """q = (2√(1 − q₂²), q₂) (9.28)."""
    q2 = np.asarray(q2, dtype=float)
    return np.stack([2.0 * np.sqrt(1.0 - q2**2), q2], axis=-1)


def tangent_929(q2):
    """(9.29): ∂(9.28)/∂q₂ normalised."""
    q2 = np.asarray(q2, dtype=float)
    d = np.stack([-2.0 * q2 / np.sqrt(1.0 - q2**2), np.ones_like(q2)], axis=-1)
    return d / np.sqrt(1.0 + 4.0 * q2**2 / (1.0 - q2**2))[..., None]


def printed(q):
    """(v (9.30), u (9.31), J (9.33)) as printed, at q on the ellipse."""
    q1, q2 = q[..., 0], q[..., 1]
    s = np.sqrt(1.0 + 3.0 * q2**2)[..., None]
    v = np.stack([-q1, 2.0 * q2], axis=-1) / s
    u = np.stack([2.0 * q2, q1 / 2.0], axis=-1) / s
    row1 = np.stack([1.0 + 3.0 * q2**2, 2.0 * q2], -1)
    row2 = np.stack([1.5 * q1 * q2, 2.0 - 3.0 * q2**2], -1)
    J = np.stack([row1, row2], -2) / s[..., None]
    return v, u, J


def corrected(q):
    """(u, v): u = ∇ψ/|∇ψ| = (q₁/2, 2q₂)/|∇ψ|, v = (−2q₂, q₁/2)/|∇ψ|; on the ellipse
    |∇ψ| = √(1 + 3q₂²) (the book's normalisation); off it the exact one."""
    q1, q2 = q[..., 0], q[..., 1]
    s = np.sqrt(q1**2 / 4.0 + 4.0 * q2**2)[..., None]
    return np.stack([q1 / 2.0, 2.0 * q2], -1) / s, np.stack([-2.0 * q2, q1 / 2.0], -1) / s


def h_printed(q):
    """(9.32): (1/√(1 + 3q₂²))[[2q₂, q₁/2], [−q₁, 2q₂]] q, q₁ and q₂ independent."""
    q1, q2 = q
    s = np.sqrt(1.0 + 3.0 * q2**2)
    return np.array([[2 * q2, q1 / 2], [-q1, 2 * q2]]) @ np.array([q1, q2]) / s


def jacobian_fd(h, q, eps: float = 1e-6) -> np.ndarray:
    J = np.empty((2, 2))
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = eps
        J[:, j] = (h(q + dq) - h(q - dq)) / (2 * eps)
    return J


def plant(friction: float = MU) -> ArmInContact:
    env = elliptical_surface(setup.K_E, damping=DAMPING, friction=friction)
    return ArmInContact(setup.cartesian_arm(friction=True), (env,))


def decomposition_check(samples: int = 20, seed: int = 0) -> dict:
    """The plant's contact force in q-coordinates (f_q = (f_Y, f_X): the tool is at (q₂, q₁))
    decomposed by the corrected and by the printed frames, against the contact law."""
    rng = np.random.default_rng(seed)
    p = plant()
    env = p.environments[0]
    worst_n = worst_t = worst_printed = 0.0
    for _ in range(samples):
        q2 = rng.uniform(-0.8, 0.8)
        base = on_ellipse(q2)
        u, v = corrected(base)
        q = base + rng.uniform(0.0, 0.01) * u  # into the environment along the normal
        qd = rng.uniform(-0.5, 0.5, 2)
        x = p.initial_state(q, qd)
        fw = p.contact_force(x)
        fq = np.array([fw[1], fw[0]])
        # the contact law at the tool point (world p = (q₂, q₁, 0))
        pw = np.array([q[1], q[0], 0.0])
        pdw = np.array([qd[1], qd[0], 0.0])
        delta = env.surface.penetration(pw)
        nw = env.surface.normal(pw)
        dn = float(nw @ pdw)
        fn_law = max(0.0, env.stiffness * delta + env.damping * dn)  # no adhesion
        vt = pdw - dn * nw
        ft_law = MU * fn_law * np.tanh(np.linalg.norm(vt) / env.slip_speed)
        un, vn = corrected(q)  # the frame at the (penetrated) tool point
        fn, ft = float(un @ fq), float(vn @ fq)
        worst_n = max(worst_n, abs(fn - fn_law))
        worst_t = max(worst_t, abs(abs(ft) - ft_law))
        pv, pu, _ = printed(q)
        worst_printed = max(worst_printed, abs(float(pu @ fq) - fn_law))
    return dict(normal=worst_n, tangential=worst_t, printed=worst_printed, samples=samples)


def simulate_press(quick: bool) -> setup.ContactRun:
    """τ = G + J_ntᵀ(q*)(2, 0) on the frictionless ellipse from q(0) = (1.75, 0.3) (inside it,
    ψ = −0.14, left of q*), RK4 0.5 ms, logged every 1 ms."""
    q_star = on_ellipse(Q2_STAR)
    Jnt = np.vstack(corrected(q_star[None]))
    tau = gravity(setup.cartesian_arm(friction=True), q_star) + Jnt.T @ np.array([2.0, 0.0])
    r = simulate(plant(0.0), setup.constant_torque(tau), Sinusoid.create([0.0, 0.0], 0.0, 1.0),
                 20.0 if quick else 30.0, q0=np.array([1.75, 0.3]), output_interval=1e-3,
                 substeps=2)  # fmt: skip
    return setup.contact_run(r, plant(0.0).contact_log(r))


def _cross(a, b):
    return np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).max()


def measure(m) -> dict:
    qs = on_ellipse(Q2S)
    v929 = tangent_929(Q2S)
    pv, pu, pJ = printed(qs)
    cu, cv = corrected(qs)
    grad = np.stack([qs[:, 0] / 2.0, 2.0 * qs[:, 1]], -1)
    _, _, J0 = printed(on_ellipse(0.0)[None])
    # the press: the force in the frame at the end point (world f = (f_Y, f_X): tool at (q₂, q₁))
    r = m.runs["press"]
    fw = r.contact.force[-1]
    fq = np.array([fw[1], fw[0]])
    q_end = r.q[-1]
    un, vn = corrected(q_end[None])
    u_star = corrected(on_ellipse(Q2_STAR)[None])[0][0]
    return {
        "v929_unit": float(np.abs(np.linalg.norm(v929, axis=1) - 1).max()),
        "v929_normal": float(np.abs(np.sum(v929 * grad, axis=1)).max()),
        "norm_pv": np.linalg.norm(pv, axis=1),
        "err_v": float(np.abs(cv - v929).max()),
        "unit": float(
            max(
                np.abs(np.linalg.norm(cu, axis=1) - 1).max(),
                np.abs(np.linalg.norm(cv, axis=1) - 1).max(),
            )
        ),  # fmt: skip
        "orth": float(np.abs(np.sum(cu * cv, axis=1)).max()),
        "par": float(_cross(cu, grad)),
        "pu_dot_v": float(np.abs(np.sum(pu * v929, axis=1)).max()),
        "pu_par": float(_cross(pu, grad)),
        "j_mismatch": float(np.abs(np.array([jacobian_fd(h_printed, q) for q in qs]) - pJ).max()),
        "J0": J0[0],
        "Jnt0": np.vstack(corrected(on_ellipse(0.0)[None])),
        "check": decomposition_check(),
        "fn_end": float(un[0] @ fq),
        "ft_end": float(vn[0] @ fq),
        "q_end": q_end,
        "delta_end": float(r.contact.penetration[-1, 0]),
        "offset": q_end - on_ellipse(Q2_STAR),
        # the angle between the environment's normal at the tool point and u(q*)
        "angle": float(np.arccos(np.clip(un[0] @ u_star, -1.0, 1.0))),
    }


def _tangent(m):
    return m.v929_unit < 1e-12 and m.v929_normal < 1e-12, (
        f"|v| − 1 ≤ {m.v929_unit:.1g}, v·∇ψ ≤ {m.v929_normal:.1g} ({Q2S.size} points)"
    )


def _simplification(m):
    holds = np.abs(m.norm_pv - 2 / np.sqrt(1 + 3 * Q2S**2)).max() < 1e-12 and m.err_v < 1e-12
    return holds, (
        f"|(9.30)| from {m.norm_pv.min():.3f} to {m.norm_pv.max():.3f}; corrected v vs (9.29): "
        f"{m.err_v:.1g}"
    )


def _normal(m):
    holds = m.pu_dot_v > 0.1 and m.pu_par > 0.1 and max(m.unit, m.orth, m.par) < 1e-12
    return holds, (
        f"(9.31): max |u·v| = {m.pu_dot_v:.3f}, max |u × ∇ψ| = {m.pu_par:.3f}; corrected: "
        f"unit {m.unit:.1g}, u·v {m.orth:.1g}, u × ∇ψ {m.par:.1g}"
    )


def _jacobian(m):
    holds = (
        m.j_mismatch > 0.1
        and np.allclose(m.J0, [[1, 0], [0, 2]])
        and np.allclose(m.Jnt0, np.eye(2))
    )
    return holds, (
        f"max |∂(9.32)/∂q − (9.33)| = {m.j_mismatch:.3f}; (9.33) at q₂ = 0: "
        f"{m.J0.round(3).tolist()}, J_nt: {m.Jnt0.round(3).tolist()}"
    )


def _decomposition(m):
    c = m.check
    return c["normal"] < 1e-9 and c["tangential"] < 1e-9 and c["printed"] > 0.1, (
        f"max |f_n − law| = {c['normal']:.2g} N, ||f_t| − μf_n| = {c['tangential']:.2g} N; "
        f"with (9.31): {c['printed']:.3f} N off"
    )


def _press(m):
    holds = (
        abs(m.fn_end - 2.0) < 1e-6
        and abs(m.ft_end) < 1e-6
        and m.angle < 1e-5
        and abs(m.delta_end - 2.0 / setup.K_E) < 1e-8
        and np.abs(m.offset).max() < 5e-3
    )
    return holds, (
        f"angle(normal, u*) = {m.angle:.2g} rad, δ = {1e3 * m.delta_end:.6f} mm, q_end − q* = "
        f"{setup.fmt(m.offset, 3)} m; f = ({m.fn_end:.6f}, {m.ft_end:.2g}) N"
    )


CLAIMS = (
    Claim(
        "tangent",
        "the tangent (9.29), ∂(9.28)/∂q₂ normalised, is a unit tangent of the ellipse",
        "book",
        _tangent,
    ),
    Claim(
        "printed_tangent",
        "the printed simplification (9.30) v = (−q₁, 2q₂)/√(1 + 3q₂²) is wrong: its norm is "
        "2/√(1 + 3q₂²); v = (−2q₂, q₁/2)/√(1 + 3q₂²) equals (9.29)",
        "derived",
        _simplification,
    ),
    Claim(
        "printed_normal",
        "the printed normal (9.31) is neither orthogonal to v nor normal to the ellipse; "
        "u = ∇ψ/|∇ψ| = (q₁/2, 2q₂)/√(1 + 3q₂²) is unit, ⊥ v and ∥ ∇ψ",
        "derived",
        _normal,
    ),
    Claim(
        "printed_jacobian",
        "the printed J (9.33) is not the Jacobian of (9.32), and at q₂ = 0 its rows (1, 0), "
        "(0, 2) are not the frame's unit rows (1, 0), (0, 1)",
        "derived",
        _jacobian,
    ),
    Claim(
        "decomposition",
        "with J_nt = [uᵀ; vᵀ] the plant's contact force decomposes into the contact law's "
        "normal force K_eδ + B_eδ̇ and friction μf_n (the printed u does not)",
        "derived",
        _decomposition,
    ),
    Claim(
        "press",
        "under τ = G + J_ntᵀ(q*)(2, 0) the tool slides along the inside of the frictionless "
        "ellipse to where the normal is u(q*), 2 mm deep (f_n/K_e), and holds f_n = 2 N, "
        "f_t = 0 there",
        "own",
        _press,
    ),
)


def figures(m, folder: Path) -> list[Path]:
    log = m.runs["press"].contact
    t = np.linspace(-1, 1, 400)
    ell = np.stack([t, 2 * np.sqrt(1 - t**2)], -1)  # world (x, y) = (q₂, q₁)
    f1 = folder / "path.png"
    path_figure({"tool": log.tool}, {"¼q₁² + q₂² = 1": ell}, f1,
                title="Ex. 9.2-2: pressing on the ellipse")  # fmt: skip
    f2 = folder / "contact.png"
    contact_figure(log, f2, title="Ex. 9.2-2: contact force (world x = q₂, y = q₁)")
    return [f1, f2]


EXAMPLE = Example(
    id="9.2-2",
    title=TITLE,
    runs=(Run("press", simulate_press, PRESS_LABEL),),
    measure=measure,
    claims=CLAIMS,
    metrics=(
        Metric(PRESS_LABEL, "f_n, f_t final [N]", lambda m: setup.fmt([m.fn_end, m.ft_end], 6)),
        Metric(PRESS_LABEL, "q final", lambda m: setup.fmt(m.q_end, 6)),
        Metric("frames", "max |(9.30)|", lambda m: f"{m.norm_pv.max():.4f}"),
        Metric("frames", "max |∂(9.32)/∂q − (9.33)|", lambda m: f"{m.j_mismatch:.4f}"),
    ),
    figures=figures,
)
