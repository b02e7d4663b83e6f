"""Example 4.2-1: mapping a prescribed Cartesian trajectory to joint space (book §4.2.1, notes §2).

Book set-up: the two-link planar arm of Fig. 4.2.1 with a1 = a2 = 2 (units unstated) and the
circle x(t) = 2 + ½ cos t, y(t) = 1 + ½ sin t (4.7)–(4.8), centre (2, 1), radius ½, period 2π s.
The joint angles follow from the inverse kinematics (4.2)–(4.6), corrected (notes §5 #1: ATAN2 is
missing in the translation):

    C = cos θ2 = (x² + y² − a1² − a2²) / (2 a1 a2),   D = ± √(1 − C²),
    θ2 = atan2(D, C),   θ1 = atan2(y, x) − atan2(a2 sin θ2, a1 + a2 cos θ2).

The book computes "elbow down" (Fig. 4.2.3) and says the other sign of D gives "elbow up" and the
same Cartesian path. It prints no numbers.

Lost in the translation (notes §0.1): ex. A.3-5, which would define the elbow-up/down sign
convention, and every number of Fig. 4.2.3.

Documented defaults: elbow down is D = sin θ2 > 0 (with y up the elbow then lies below the
base-to-tip line, which this example checks geometrically); one period, 201 grid samples for the
:class:`~armcontrol.trajectory.JointSpacePath`; the reference is evaluated every 2π/400 s. q̇_d and
q̈_d (the book gives only q_d) are q̇ = J⁻¹ṗ, q̈ = J⁻¹(p̈ − J̇q̇), checked here against finite
differences. There is no simulation, so ``results`` is empty; the figures are the joint
trajectories of both branches and the circle with arm poses.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..model import fkine, jacobian
from ..trajectory import example_4_2_1
from .chapter4_setup import fmt
from .declaration import Claim, Example, Metric

TITLE = "the two-link arm's Cartesian circle mapped to joint space (both elbows)"
LINK_LENGTH = 2.0
CENTER = (2.0, 1.0)
RADIUS = 0.5
PERIOD = 2.0 * math.pi
BRANCHES = ("down", "up")
QUARTERS = [0, 100, 200, 300]  # t = 0, π/2, π, 3π/2 of the 401 samples

#: [computed here] in notes-ch4 §2 (the book prints no numbers): (θ1, θ2) of the elbow-down
#: branch at t = 0, π/2, π, 3π/2.
NOTES_DOWN = np.array(
    [[-0.45184, 1.66468], [-0.25216, 1.79133], [-0.51525, 2.20651], [-0.78436, 2.05867]]
)


def circle(t) -> np.ndarray:
    """(4.7)–(4.8): p(t) = (2 + ½ cos t, 1 + ½ sin t), shape (N, 2)."""
    t = np.asarray(t, dtype=float)
    return np.column_stack([CENTER[0] + RADIUS * np.cos(t), CENTER[1] + RADIUS * np.sin(t)])


def sample(elbow: str, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_d, q̇_d, q̈_d of the ``elbow`` branch at the times ``t`` (each (N, 2))."""
    path = example_4_2_1(elbow)
    refs = [path(ti) for ti in t]
    return (
        np.array([r.q for r in refs]),
        np.array([r.qd for r in refs]),
        np.array([r.qdd for r in refs]),
    )


def elbow_side(q: np.ndarray) -> np.ndarray:
    """Sign of (tip × elbow)_z per sample: < 0 puts the elbow below the base-to-tip line."""
    q = np.atleast_2d(q)
    elbow = LINK_LENGTH * np.column_stack([np.cos(q[:, 0]), np.sin(q[:, 0])])
    tip = elbow + LINK_LENGTH * np.column_stack(
        [np.cos(q[:, 0] + q[:, 1]), np.sin(q[:, 0] + q[:, 1])]
    )
    return np.sign(tip[:, 0] * elbow[:, 1] - tip[:, 1] * elbow[:, 0])


def measure(m) -> dict:
    """Both branches sampled over one period, with the gaps the claims read."""
    t = np.linspace(0.0, PERIOD, 401)
    h = t[1] - t[0]
    p = circle(t)
    robot = example_4_2_1("down").robot
    data = {elbow: sample(elbow, t) for elbow in BRANCHES}
    fk_gap, vel_gap, fd_gap, closure = {}, {}, {}, {}
    for elbow, (q, qd, qdd) in data.items():
        tips = np.array([fkine(robot, qi)[:2, 3] for qi in q])
        fk_gap[elbow] = float(np.max(np.abs(tips - p)))
        pd = RADIUS * np.column_stack([-np.sin(t), np.cos(t)])
        jq = np.array([jacobian(robot, qi)[:2] @ qdi for qi, qdi in zip(q, qd, strict=True)])
        vel_gap[elbow] = float(np.max(np.abs(jq - pd)))
        # central differences of q and q̇ against q̇ and q̈ (O(h²) ≈ 2e-4 · |q'''|)
        d_q = (q[2:] - q[:-2]) / (2 * h) - qd[1:-1]
        d_qd = (qd[2:] - qd[:-2]) / (2 * h) - qdd[1:-1]
        fd_gap[elbow] = float(max(np.max(np.abs(d_q)), np.max(np.abs(d_qd))))
        closure[elbow] = float(np.max(np.abs(q[-1] - q[0])))
    q_down, q_up = data["down"][0], data["up"][0]
    return {
        "t": t,
        "h": h,
        "p": p,
        "data": data,
        "fk_gap": fk_gap,
        "vel_gap": max(vel_gap.values()),
        "fd_gap": max(fd_gap.values()),
        "closure": max(closure.values()),
        "side_down": elbow_side(q_down),
        "side_up": elbow_side(q_up),
        "mirror": float(np.max(np.abs(q_up[:, 1] + q_down[:, 1]))),
        "at_quarters": q_down[QUARTERS],
        "lo": q_down.min(axis=0),
        "hi": q_down.max(axis=0),
    }


def _elbow_down_convention(m):
    q_down = m.data["down"][0]
    holds = np.all(q_down[:, 1] > 0) and np.all(m.side_down < 0) and np.all(m.side_up > 0)
    return holds, (
        f"θ2 ∈ [{m.lo[1]:.4f}, {m.hi[1]:.4f}] > 0; (tip × elbow)_z < 0 at every sample "
        f"(elbow down), > 0 for the other branch"
    )


def _own_values(m):
    holds = np.allclose(m.at_quarters, NOTES_DOWN, atol=1e-5) and np.allclose(
        [m.lo, m.hi], [[-0.7946, 1.6351], [-0.2520, 2.2437]], atol=2e-4
    )
    return holds, (
        "; ".join(fmt(v, 6) for v in m.at_quarters)
        + f"; θ1 ∈ [{m.lo[0]:.4f}, {m.hi[0]:.4f}], θ2 ∈ [{m.lo[1]:.4f}, {m.hi[1]:.4f}]"
    )


def _branch_metrics(elbow: str) -> list[Metric]:
    name = f"elbow {elbow}"

    def q(m, i=0):
        return m.data[elbow][i]

    def span(m, j):
        return f"{q(m)[:, j].min():.4f}…{q(m)[:, j].max():.4f}"

    return [
        Metric(name, "q_d(0) [rad]", lambda m: fmt(q(m)[0], 6)),
        Metric(name, "θ1 range [rad]", lambda m: span(m, 0)),
        Metric(name, "θ2 range [rad]", lambda m: span(m, 1)),
        Metric(name, "max |q̇_d| [rad/s]", lambda m: fmt(np.abs(q(m, 1)).max(axis=0))),
        Metric(name, "max |q̈_d| [rad/s²]", lambda m: fmt(np.abs(q(m, 2)).max(axis=0))),
        Metric(name, "max |FK(q_d) − p| [m]", lambda m: f"{m.fk_gap[elbow]:.1e}"),
    ]


EXAMPLE = Example(
    id="4.2-1",
    title=TITLE,
    runs=(),  # no simulation: the reference is sampled (``quick`` changes nothing)
    measure=measure,
    claims=(
        Claim(
            "circle_elbow_down",
            "(4.2)–(4.6) map the circle x = 2 + ½cos t, y = 1 + ½sin t to joint angles "
            "(elbow down): the arm's tip traces the circle",
            "book",
            lambda m: (
                m.fk_gap["down"] < 1e-12,
                f"max |FK(q_d(t)) − p(t)| = {m.fk_gap['down']:.1e} over one period (401 samples)",
            ),
        ),
        Claim(
            "elbow_up_same_path",
            "the opposite sign of D gives elbow up and the same Cartesian path",
            "book",
            lambda m: (
                m.fk_gap["up"] < 1e-12 and m.mirror < 1e-12,
                f"elbow up: max |FK − p| = {m.fk_gap['up']:.1e}; "
                f"max |θ2_up + θ2_down| = {m.mirror:.1e}",
            ),
        ),
        Claim(
            "elbow_down_convention",
            "D = sin θ2 > 0 is elbow down: the elbow lies below the base-to-tip line "
            "(the convention of ex. A.3-5 is lost; this is the documented default)",
            "derived",
            _elbow_down_convention,
        ),
        Claim(
            "derivatives",
            "q̇_d = J⁻¹ṗ and q̈_d = J⁻¹(p̈ − J̇q̇) are the derivatives of q_d (not in the book)",
            "derived",
            lambda m: (
                m.vel_gap < 1e-12 and m.fd_gap < 1e-3,
                f"max |J q̇_d − ṗ| = {m.vel_gap:.1e}; central differences of q_d, q̇_d "
                f"against q̇_d, q̈_d: max gap {m.fd_gap:.1e} (h = {m.h:.4f} s)",
            ),
        ),
        Claim(
            "path_closes",
            "the joint path closes after one period (no 2π jump), for both branches",
            "derived",
            lambda m: (m.closure < 1e-9, f"max |q_d(2π) − q_d(0)| = {m.closure:.1e} rad"),
        ),
        Claim(
            "elbow_down_values",
            "elbow down at t = 0, π/2, π, 3π/2: (θ1, θ2) = (−0.45184, 1.66468), "
            "(−0.25216, 1.79133), (−0.51525, 2.20651), (−0.78436, 2.05867); "
            "θ1 ∈ [−0.7946, −0.2520], θ2 ∈ [1.6351, 2.2437]",
            "own",
            _own_values,
        ),
    ),
    metrics=tuple(row for elbow in BRANCHES for row in _branch_metrics(elbow)),
    notes=(
        "the book prints no numbers for this example; the 'own' values are this "
        "implementation's (they agree with notes-ch4 §2 [computed here])",
        "elbow down = D > 0 is a documented default (ex. A.3-5 is not in the translation)",
    ),
    figures=lambda m, folder: write_figures(folder, m.t, m.p, m.data, QUARTERS),
)


def write_figures(folder: Path, t, p, data, quarter) -> list[Path]:
    """joint_trajectories.png (θ1, θ2 of both branches, Fig. 4.2.3) and circle.png (Fig. 4.2.2
    with the arm drawn at t = 0, π/2, π, 3π/2 for both branches)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    folder.mkdir(parents=True, exist_ok=True)
    paths = []

    fig = Figure(figsize=(8.0, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 1, sharex=True)
    for j, ax in enumerate(axes):
        for elbow, style in zip(BRANCHES, ("-", "--"), strict=True):
            ax.plot(t, data[elbow][0][:, j], style, label=f"elbow {elbow}")
        ax.set_ylabel(f"θ{j + 1} [rad]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Ex. 4.2-1: joint trajectories of the circle (4.7)–(4.8)")
    paths.append(folder / "joint_trajectories.png")
    fig.savefig(paths[-1], dpi=120)

    fig = Figure(figsize=(6.0, 6.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot(p[:, 0], p[:, 1], "k-", lw=2, label="desired circle")
    for elbow, color in zip(BRANCHES, ("C0", "C1"), strict=True):
        for n, k in enumerate(quarter):
            q1, q2 = data[elbow][0][k]
            xe, ye = LINK_LENGTH * math.cos(q1), LINK_LENGTH * math.sin(q1)
            xt, yt = xe + LINK_LENGTH * math.cos(q1 + q2), ye + LINK_LENGTH * math.sin(q1 + q2)
            ax.plot([0, xe, xt], [0, ye, yt], "o-", color=color, alpha=0.7,
                    label=f"elbow {elbow}" if n == 0 else None)  # fmt: skip
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title("Ex. 4.2-1: the circle and the arm at t = 0, π/2, π, 3π/2")
    paths.append(folder / "circle.png")
    fig.savefig(paths[-1], dpi=120)
    return paths
