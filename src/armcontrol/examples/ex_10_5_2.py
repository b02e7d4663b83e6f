"""Example 10.5.2: the virtual wall of listing 10.5 on the PUMA 560, run by the platform.

Book set-up (§10.5, listing 10.5): a custom servo control holds the tool in front of a plane
nᵀx + d₀ = 0 (10.1): with d = nᵀx_EE + d₀ (10.2), the force F = −K_d ẋ − K_p n d acts only
when d < 0 (the tool inside the wall) and the joint torque is τ = Jᵀ F (10.3), with gravity
compensation on so that the arm can be pushed by hand (here the PUMA with its viscous joint
friction but without its Coulomb friction, whose 26 N m on the waist alone would hold a hand's
push: a friction-compensated arm, as hand guiding needs). Listing values: n = (1, 0, 0),
d₀ = 0.5 (the plane x = −0.5 m), K_p = 100 N/m, K_d = 10 N s/m.

Corrected (notes-ch9-10-app.md §2, L10.5): the listing multiplies a 6×6 Jacobian by the
3-vector F; the torque is J_vᵀF with J_v the first three (linear) rows of the 6×n tool Jacobian
(A.3.34), plus Ĝ(q). The listing's ``if (d < 0)`` is the intended behaviour, not the
unconditional (10.3).

The hand: the book gives none. Here the operator pushes the tool towards the wall with a force
of ``PUSH`` N along −n, ramped in over 0.5 s: the robot of backend (a) adds J_v(q)ᵀF_hand to the
torque the servo writes, at every sample (:class:`HandPushedRobot`). The tool starts 0.15 m in
front of the wall; the wall must stop it and hold it there up to the spring's give,
|d| = PUSH/K_p (the listing's spring: 5 cm for 5 N). The same run without the wall shows the push
carries the tool through the plane. Both run on the platform's backend (a) at 1 kHz. Duration
6 s (quick: 4 s). The runs' logs (MCAP) are written beside the figure.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control.base import Controller
from ..control.law import Law, pack, take_matrix
from ..jit import kernel
from ..model import Robot
from ..model import kernels as mk
from ..platform.manipulator import Manipulator
from ..platform.safety import tool_position
from .declaration import Claim, Example, Metric, Run

TITLE = "The virtual wall of listing 10.5 (PUMA 560, platform backend a)"
NORMAL = (1.0, 0.0, 0.0)
D0 = 0.5
KP = 100.0
KD = 10.0
#: The operator's push on the tool [N], along −n.
PUSH = 5.0
#: Where the waist starts [rad]: the tool 0.15 m in front of the wall.
WAIST0 = -1.93


@kernel
def virtual_wall_law(t, period, measured, reference, state, params, work):
    """τ = Ĝ(q) + J_v(q)ᵀ F, F = −K_d ẋ − K_p n d if d = nᵀx + d₀ < 0 else 0 (10.1)–(10.3),
    J_v the linear rows of the tool Jacobian; params (n (3), d₀, K_p, K_d, model)."""
    n = measured.q.shape[0]
    chain, _ = take_matrix(params, 6, n + 1, mk.CHAIN_WIDTH)
    tau = work[:n]
    J = np.empty((6, n))
    p = np.empty(3)
    mk.gravity_torque(chain, measured.q, tau)
    mk.jacobian_world(chain, measured.q, J)
    tool_position(chain, measured.q, p)
    d = params[3]
    for a in range(3):
        d += params[a] * p[a]
    if d < 0.0:
        for a in range(3):
            xd = 0.0
            for j in range(n):
                xd += J[a, j] * measured.qd[j]
            f = -params[5] * xd - params[4] * params[a] * d
            for j in range(n):
                tau[j] += J[a, j] * f
    return tau, state


@dataclass(frozen=True, eq=False)
class VirtualWall(Controller):
    """Listing 10.5's servo control: a spring-damper wall nᵀx + d₀ = 0 plus gravity
    compensation, with the Jacobian's dimensions corrected (module docstring)."""

    model: Robot
    normal: tuple = NORMAL
    offset: float = D0
    kp: float = KP
    kd: float = KD

    def compiled_law(self) -> Law:
        nvec = np.asarray(self.normal, dtype=float)
        nvec = nvec / np.linalg.norm(nvec)
        params = pack(nvec, self.offset, self.kp, self.kd, self.model.kin.chain)
        return Law(virtual_wall_law, params, work_size=self.model.n, name="VirtualWall")


class _GravityOnly(VirtualWall):
    """The same law with the wall removed (d₀ so large that d never turns negative)."""


def _arm():
    """The PUMA 560 with its viscous joint friction but no Coulomb friction."""
    from ..model.arms import get

    robot = get("puma560")
    for i in range(robot.n):
        robot = robot.replace_link(i, coulomb=0.0)
    return robot


def _q0(robot) -> np.ndarray:
    from ..model.arms.puma560 import nominal_configuration

    q0 = nominal_configuration()
    q0[0] = WAIST0
    return q0


class HandPushedRobot:
    """Backend (a) with an operator's hand on the tool: each write applies the servo's torque
    plus J_v(q_k)ᵀF_hand(t_k), held over the period (the hand sampled at the servo rate)."""

    def __new__(cls, robot, q0, period: float, force, ramp: float = 0.5):
        from ..model.kinematics import jacobian
        from ..platform.hardware.simulated import SimulatedRobot
        from ..sim.plants import RigidArm

        class _Pushed(SimulatedRobot):
            def write(self, command) -> None:
                u = np.asarray(command, dtype=float)
                J = jacobian(robot, self.x[: robot.n])
                f = np.asarray(force, dtype=float) * min(1.0, self.t / ramp)
                super().write(u + J[:3].T @ f)

        return _Pushed(RigidArm(robot), q0, period)


def run_platform(controller, duration: float, log_path=None, stop_below: float = -np.inf):
    """The controller on the platform's backend (a) with the operator's push; returns the
    (log data, fault) of the run. The run ends early once the tool is ``stop_below`` metres
    behind the wall (a pushed arm with no wall would otherwise fly out to its reach)."""
    from ..platform.config import build_platform
    from ..platform.log import read_log

    robot = controller.model
    q0 = _q0(robot)
    data = {
        "platform": {"log": str(log_path)} if log_path else {},
        "puma": {
            "class": "Puma560",
            "q0": q0.tolist(),
            # the waist may turn all the way round here; the wall, not a limit, must stop it
            "safety": {
                "position_limits": False,
                "deadline_tolerance": 1.0,
                "action": "zero_torque",
            },
        },
    }
    plat = build_platform(data)
    arm = plat.manager.get("puma")
    assert isinstance(arm, Manipulator)  # the configuration above names a Puma560
    arm.set_servo_control(controller)
    push = -PUSH * np.asarray(NORMAL, dtype=float)
    arm.use_hardware(HandPushedRobot(robot, q0, 1e-3, push))
    import time

    nvec = np.asarray(NORMAL, dtype=float)
    with plat:
        end = time.monotonic() + duration * 20 + 30  # wall-clock bound
        loop = arm.loop
        assert loop is not None  # started by `with plat`
        while loop.cycle_index * loop.T < duration and time.monotonic() < end:
            if loop.done.is_set():
                break
            last = loop.last
            if last is not None and tool_x(robot, last.q[None])[0] @ nvec + D0 < stop_below:
                break
            time.sleep(0.01)
    fault = plat.fault
    log = read_log(log_path) if log_path else None
    return log, fault


def tool_x(robot, q: np.ndarray) -> np.ndarray:
    from ..model.kinematics import fkine_path

    return fkine_path(robot, q)[:, :3, 3]


def _duration(quick: bool) -> float:
    return 4.0 if quick else 6.0


#: The spring's give |d| = F/K_p at rest against the wall [m] (the listing's spring, the push).
GIVE = PUSH / KP
#: The run without the wall ends once the tool is this far behind the plane [m].
THROUGH = -3.0 * GIVE


def _simulate(key: str):
    """The run ``key``: with the wall, or the same push without it (to ``THROUGH``); its
    Result (from the platform's log) carries the log's path, completeness and the fault."""

    def simulate(quick: bool):
        from ..platform.log import log_result

        robot = _arm()
        if key == "virtual_wall":
            controller, stop = VirtualWall(robot), -np.inf
        else:
            controller, stop = _GravityOnly(robot, offset=1e6), THROUGH
        path = Path(tempfile.mkdtemp(prefix="ex10.5-2-")) / f"{key}.mcap"
        log, fault = run_platform(controller, _duration(quick), path, stop_below=stop)
        result = log_result(log)
        result.info["fault"] = fault
        return result

    return simulate


def measure(m) -> dict:
    robot = _arm()
    nvec = np.array(NORMAL)
    wall, free = m.runs["virtual_wall"], m.runs["no_wall"]
    dw = tool_x(robot, wall.q) @ nvec + D0
    df = tool_x(robot, free.q) @ nvec + D0
    settle = wall.t >= wall.t[-1] - 1.0
    return {"dw": dw, "df": df, "d_end": float(np.mean(dw[settle]))}


def _holds(m):
    dw, fault = m.dw, m.runs["virtual_wall"].info["fault"]
    holds = fault is None and dw.min() > -2.0 * GIVE and abs(m.d_end + GIVE) < 0.2 * GIVE
    return holds, (
        f"min d = {dw.min():.4f} m; mean d over the last second {m.d_end:.4f} m; "
        f"spring give F/K_p = {GIVE:.4f} m (F = {PUSH:g} N)"
    )


def _passes(m):
    return bool(np.nanmin(m.df) < -2.0 * GIVE), (
        f"min d without the wall = {np.nanmin(m.df):.4f} m (the run ends at d < {THROUGH:.2f} m)"
    )


def _clean(m):
    w, f = m.runs["virtual_wall"], m.runs["no_wall"]
    complete = (w.info["complete"], f.info["complete"])
    faults = (w.info["fault"], f.info["fault"])
    return all(x is None for x in faults) and all(complete), (
        f"{len(w.t)} and {len(f.t)} cycles; complete: {complete[0]}, {complete[1]}; "
        f"faults: {faults[0]}, {faults[1]}"
    )


CLAIMS = (
    Claim(
        "wall_holds",
        "the virtual wall n = (1,0,0), d₀ = 0.5, K_p = 100, K_d = 10 stops the pushed tool at the "
        "plane x = −0.5 m and holds it there, inside by the spring's give F/K_p only",
        "book",
        _holds,
    ),
    Claim(
        "no_wall_passes",
        "without the wall the same push carries the tool through the plane",
        "derived",
        _passes,
    ),
    Claim(
        "no_fault",
        "the runs ended without a fault and both platform logs are complete",
        "own",
        _clean,
    ),
)


def figures(m, folder: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    wall, free = m.runs["virtual_wall"], m.runs["no_wall"]
    dw, df = m.dw, m.df
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax = axes[0]
    ax.plot(wall.t, dw, label="with the wall")
    ax.plot(free.t, df, label="without", ls="--")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.axhline(-GIVE, color="r", lw=0.6, ls=":", label="spring give −F/K_p")
    ax.set_ylabel("d = nᵀx + d₀ [m]")
    ax.set_ylim(max(-0.3, min(df.min(), dw.min()) - 0.02), max(dw.max(), df.max()) + 0.02)
    ax.legend(fontsize=8)
    ax.set_title("Listing 10.5: virtual wall x = −0.5 m, the PUMA 560's tool pushed along −x")
    ax = axes[1]
    ax.plot(wall.t, wall.torque[:, :3], lw=0.8)
    ax.set_ylabel("τ₁…₃ with the wall [N m]")
    ax.set_xlabel("t [s]")
    fig.tight_layout()
    path = folder / "virtual_wall.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    logs = [Path(shutil.copy(r.info["source"], folder)) for r in (wall, free)]
    return [path, *logs]


EXAMPLE = Example(
    id="10.5-2",
    title=TITLE,
    runs=(
        Run("virtual_wall", _simulate("virtual_wall"), "wall"),
        Run("no_wall", _simulate("no_wall"), "no wall"),
    ),
    measure=measure,
    claims=CLAIMS,
    metrics=(
        Metric("wall", "min d [m]", lambda m: f"{m.dw.min():.4f}"),
        Metric("wall", "mean d, last 1 s [m]", lambda m: f"{m.d_end:.4f}"),
        Metric("wall", "spring give F/K_p [m]", lambda m: f"{GIVE:.4f}"),
        Metric("no wall", "min d [m]", lambda m: f"{np.nanmin(m.df):.4f}"),
    ),
    notes=(
        lambda m: (
            f"logs: {m.runs['virtual_wall'].info['source']}, {m.runs['no_wall'].info['source']}"
        ),
        f"the operator's push is {PUSH:g} N on the tool along −n (the book gives none)",
    ),
    figures=figures,
)
