"""Shared set-up of the single-link examples of §6.5–6.6 (ex. 6.5-1, 6.5-2, 6.6-1 – 6.6-3).

Plant τ = m q̈ + b q̇ (6.114) with m = 1 kg, b = 1 N·m·s (6.125): :func:`single_link` (horizontal
plane, point mass at 1 m, viscous friction). Estimated parameters θ = (m, b): a
:class:`LinearParametrisation` built from its fields (``mass_and_viscous``), so
Y_θ(q, q̇, v, a) = [a, q̇] — the book's Y = [q̈_r, q̇] of (6.116)–(6.118) with v = q̇_r, a = q̈_r,
and Y_d = [q̈_d, q̇_d] on the desired trajectory. Gains of ex. 6.5-2 (6.125): k_v = 10, λ = 5,
γ1 = γ2 = 10; m̂(0) = b̂(0) = 0 (6.126). The three desired trajectories of the section:
1 − e^{−2t} (ex. 6.5-1), sin t (ex. 6.5-2a), sin t + cos 3t (ex. 6.5-2b). Initial state
q(0) = q̇(0) = 0 (not printed; notes-ch5-6 §2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.adaptive.parametrisation import LinearParametrisation
from ..model import Robot, parameters
from ..model.arms.single_link import single_link
from ..trajectory import Sinusoid
from ..trajectory.reference import Trajectory

TRUE_THETA = np.array([1.0, 1.0])
LAM, KV, GAMMA = 5.0, 10.0, 10.0
THETA0 = np.zeros(2)


def arm(mass: float = 1.0, viscous: float = 1.0) -> Robot:
    """The single-link plant τ = m q̈ + b q̇ (6.114)."""
    return single_link(mass=mass, viscous=viscous)


def mass_and_viscous(model: Robot) -> LinearParametrisation:
    """θ = (m_i, f_v,i) per link: each link's inertial parameters scaled by its mass (mass
    distribution fixed, as :meth:`LinearParametrisation.link_masses`) and its viscous friction
    coefficient; armature and Coulomb friction stay known in φ₀."""
    phi = parameters(model)
    p = 2 * model.n
    basis = np.zeros((phi.size, p))
    offset = phi.copy()
    names = []
    for i, link in enumerate(model.links):
        block = slice(13 * i, 13 * i + 10)
        basis[block, 2 * i] = phi[block] / link.mass
        basis[13 * i + 11, 2 * i + 1] = 1.0
        offset[block] = 0.0
        offset[13 * i + 11] = 0.0
        names += [f"m_{i + 1}", f"b_{i + 1}"]
    return LinearParametrisation(model, basis, offset, tuple(names))


@dataclass(frozen=True, eq=False)
class SumOfHarmonics(Trajectory):
    """q_d = Σ_j c_j cos(ω_j t) + s_j sin(ω_j t) (one joint); closed-form derivatives."""

    cos: tuple[tuple[float, float], ...] = ()
    sin: tuple[tuple[float, float], ...] = ()
    n: int = 1

    def derivative(self, t: float, k: int) -> np.ndarray:
        value = 0.0
        for amp, w in self.cos:
            value += amp * w**k * math.cos(w * t + 0.5 * k * math.pi)
        for amp, w in self.sin:
            value += amp * w**k * math.sin(w * t + 0.5 * k * math.pi)
        return np.array([value])


@dataclass(frozen=True, eq=False)
class ExponentialRise(Trajectory):
    """q_d = 1 − e^{−ct} (ex. 6.5-1, c = 2): d^k/dt^k = −(−c)^k e^{−ct} for k ≥ 1."""

    rate: float = 2.0
    n: int = 1

    def derivative(self, t: float, k: int) -> np.ndarray:
        decay = math.exp(-self.rate * t)
        return np.array([1.0 - decay if k == 0 else -((-self.rate) ** k) * decay])


def references() -> dict[str, Trajectory]:
    """The three desired trajectories of §6.5 by name."""
    return {
        "1 - exp(-2t)": ExponentialRise(2.0),
        "sin t": Sinusoid.create([0.0], amplitude=1.0, period=2.0 * math.pi),
        "sin t + cos 3t": SumOfHarmonics(cos=((1.0, 3.0),), sin=((1.0, 1.0),)),
    }


def slotine_li(parametrisation: LinearParametrisation):
    """The law of ex. 6.5-1/6.5-2: τ = Y θ̂ + k_v r, θ̂̇ = Γ Yᵀ r (6.115)–(6.121)."""
    from ..control.adaptive.slotine_li import SlotineLi

    return SlotineLi.create(parametrisation, LAM, KV, GAMMA, THETA0)


def fmt(values, digits: int = 4) -> str:
    return "(" + ", ".join(f"{v:.{digits}f}" for v in np.atleast_1d(values)) + ")"


#: Integration of every run: RK4, 0.5 ms steps (2 per 1 ms output sample), law at every stage.
OUTPUT_INTERVAL, SUBSTEPS = 1e-3, 2


def run(controller, reference, duration: float, robot: Robot | None = None, q0=0.0, qd0=0.0):
    """Continuous simulation of ``controller`` on the single-link plant from q(0), q̇(0)."""
    from ..sim import RigidArm, simulate

    return simulate(
        RigidArm(robot or arm()),
        controller,
        reference,
        duration,
        q0=[q0],
        qd0=[qd0],
        output_interval=OUTPUT_INTERVAL,
        substeps=SUBSTEPS,
    )


def value_at(result, t: float, columns=slice(0, 2)) -> np.ndarray:
    """The controller state (default θ̂) at the logged sample nearest to t."""
    k = int(np.argmin(np.abs(result.t - t)))
    return result.controller_state[k, columns]


def excitation_figure(reports: dict, path, title: str):
    """λ_min and λ_max of ∫_t^{t+ρ} Y_dᵀY_d dσ against the window start t (log scale)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 3.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for name, rep in reports.items():
        floor = 1e-16 * max(rep.beta, 1e-300)
        (line,) = ax.semilogy(rep.starts, np.maximum(rep.lambda_max, floor), label=f"{name}: λmax")
        ax.semilogy(
            rep.starts,
            np.maximum(rep.lambda_min, floor),
            "--",
            color=line.get_color(),
            label=f"{name}: λmin",
        )
    ax.set_xlabel("window start t [s]")
    ax.set_ylabel("eigenvalues of ∫ Y_dᵀY_d over [t, t+ρ]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path, dpi=120)
    return path


def figures(result, folder, robot: Robot, estimate_names) -> list:
    """errors.png, torques.png and estimates.png (the parameter estimates) in ``folder``."""
    from pathlib import Path

    from ..sim.figures import controller_states, torques, tracking_errors

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / "errors.png", folder / "torques.png", folder / "estimates.png"]
    tracking_errors(result, robot, path=paths[0])
    torques(result, robot, path=paths[1])
    controller_states(result, names=list(estimate_names), path=paths[2])
    return paths
