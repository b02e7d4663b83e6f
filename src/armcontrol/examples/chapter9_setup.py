"""Shared set-up of the chapter-9 examples (force control; ``notes-ch9-10-app.md`` §1–2).

The Cartesian PP arm of fig. 9.2.5 / 9.2.6 / 9.3.1 (:func:`~armcontrol.model.arms.cartesian_pp`:
joint 1 vertical, joint 2 horizontal, tool at (q₂, q₁, 0), M = diag(m₁, m₂), G = [m₁g, 0]); the
incline's task frame x = (u, v) = (1/√2)(q₁ − q₂, q₁ + q₂) (9.20); the two-link planar arm
against a wall for the hybrid examples; smooth task references (value + sinusoid + cosine
ramps) whose derivatives the hybrid laws read; a constant-torque controller for static checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from ..control.force import TaskFrame
from ..control.law_controller import LawController
from ..jit import kernel
from ..model.arms.cartesian_pp import cartesian_pp
from ..model.arms.two_link import two_link_planar
from ..sim.plants.arm_in_contact import ContactLog
from ..sim.result import Result
from ..trajectory.reference import Trajectory
from .chapter4_setup import fmt

__all__ = ["ContactRun", "contact_figures", "contact_run", "fmt", "mujoco_run"]


@dataclass(eq=False)
class ContactRun(Result):
    """A run's :class:`~armcontrol.sim.result.Result` with its contact log (``contact``: the
    true force, the reading, δ, the tool point at every sample), what every chapter-9 claim
    reads; a MuJoCo run also keeps its scene's ``contact_mass`` [kg] and ``cpu_seconds``."""

    contact: ContactLog | None = None
    contact_mass: float = math.nan
    cpu_seconds: float = math.nan


def contact_run(result: Result, log: ContactLog, contact_mass=math.nan, cpu_seconds=math.nan):
    """``result`` with its contact ``log`` (and a MuJoCo scene's numbers) as a
    :class:`ContactRun`."""
    base = {f.name: getattr(result, f.name) for f in fields(Result)}
    return ContactRun(**base, contact=log, contact_mass=float(contact_mass),
                      cpu_seconds=float(cpu_seconds))  # fmt: skip


def contact_figures(m, folder, directions: dict) -> list:
    """A contact figure per run of ``m`` (runs that are :class:`ContactRun`),
    ``folder/contact_<slug of the run's label>.png``, forces along ``directions``."""
    from ..sim.environments.figures import contact_figure
    from .run_figures import slug

    files = []
    for key, r in m.runs.items():
        path = folder / f"contact_{slug(m.labels[key])}.png"
        contact_figure(r.contact, path, directions=directions, title=m.labels[key])
        files.append(path)
    return files


def mujoco_run(run) -> ContactRun:
    """A :class:`~armcontrol.sim.environments.mujoco_scene.MujocoRun` as a :class:`ContactRun`."""
    return contact_run(run.result, run.contact, run.scene.contact_mass, run.cpu_seconds)


SQRT2 = math.sqrt(2.0)
#: The incline of ex. 9.2-1: u = u_e = 1/√2 (ex. 9.5-1's ψ = (q₁ − q₂ − 1)/√2).
U_E = 1.0 / SQRT2
#: Ex. 9.2-3: k_e = 1000 N/m, k_p = k_v = 10, f_d1 = 2 N, v_d = 3 m.
K_E, KP_923, KV_923, F_D1, V_D = 1000.0, 10.0, 10.0, 2.0, 3.0


def cartesian_arm(friction: bool = False):
    """The Cartesian arm with unit masses (ex. 9.2-3); ``friction``: F = [q̇₁, q̇₂] (ex. 9.2-1)."""
    return cartesian_pp(v1=1.0, v2=1.0) if friction else cartesian_pp()


def incline_task() -> TaskFrame:
    """x = (u, v): u along (−1, 1)/√2 (into the incline), v along (1, 1)/√2 (9.18)–(9.21)."""
    return TaskFrame.create([(-1.0, 1.0, 0.0), (1.0, 1.0, 0.0)], rows=(0, 1))


def u_v(q) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) of joint positions q (one q: floats; rows: arrays), (9.20)."""
    q = np.asarray(q, dtype=float)
    return (q[..., 0] - q[..., 1]) / SQRT2, (q[..., 0] + q[..., 1]) / SQRT2


def q_of(u: float, v: float) -> np.ndarray:
    """q of task coordinates (u, v): h⁻¹ (J is orthonormal, so q = Jᵀx)."""
    return np.array([(u + v) / SQRT2, (v - u) / SQRT2])


# --- the two-link arm against a wall (the hybrid examples) ---------------------------------
#: The wall x = X_WALL (the environment at x > X_WALL), its stiffness, the tangential path.
X_WALL, K_WALL = 1.2, 5000.0


def two_link_arm():
    """The two-link planar arm of ex. 3.2-2 (m = a = 1, g = 9.8)."""
    return two_link_planar()


def wall_task() -> TaskFrame:
    """x = (x, y) of the tool in the world: row 0 normal to the wall, row 1 along it."""
    return TaskFrame.create(None, rows=(0, 1))


def two_link_ik(x: float, y: float, elbow: float = 1.0) -> np.ndarray:
    """Joint angles putting the two-link tool at (x, y) (a₁ = a₂ = 1), elbow sign ``elbow``."""
    c2 = (x * x + y * y - 2.0) / 2.0
    if abs(c2) > 1.0:
        raise ValueError(f"({x}, {y}) is out of the two-link arm's reach")
    q2 = elbow * math.acos(c2)
    q1 = math.atan2(y, x) - math.atan2(math.sin(q2), 1.0 + math.cos(q2))
    return np.array([q1, q2])


@dataclass(frozen=True, eq=False)
class TaskProfile(Trajectory):
    """Per task row: r(t) = value + A sin(ωt + φ) + Σ_k Δ_k s((t − t_k)/T_k), with the cosine
    ramp s(τ) = ½(1 − cos πτ) on [0, 1] (0 before, 1 after); every derivative in closed form.

    ``steps`` is a tuple per row of (t_k, T_k, Δ_k). A hybrid law reads row values as positions
    or forces by its selection matrix.
    """

    value: np.ndarray
    amplitude: np.ndarray
    omega: float = 0.0
    phase: np.ndarray | float = 0.0  # per row, or one for all rows
    steps: tuple = field(default_factory=tuple)

    @classmethod
    def create(cls, value, amplitude=0.0, period=None, phase=0.0, steps=None) -> TaskProfile:
        v = np.asarray(value, dtype=float).reshape(-1)
        n = v.size
        a = np.broadcast_to(np.asarray(amplitude, dtype=float), (n,)).copy()
        ph = np.broadcast_to(np.asarray(phase, dtype=float), (n,)).copy()
        w = 0.0 if period is None else 2.0 * math.pi / float(period)
        st = tuple(tuple(tuple(map(float, s)) for s in row) for row in (steps or [()] * n))
        if len(st) != n:
            raise ValueError(f"steps must have one tuple per row ({n}), got {len(st)}")
        for row in st:
            for step in row:
                if len(step) != 3 or not step[1] > 0:
                    raise ValueError(f"a step is (t_k, T_k > 0, Δ_k), got {step}")
        return cls(v, a, w, ph, st)

    @property
    def n(self) -> int:
        return self.value.size

    def derivative(self, t: float, k: int) -> np.ndarray:
        w = self.omega
        out = self.amplitude * w**k * np.sin(w * t + self.phase + 0.5 * k * math.pi)
        if k == 0:
            out = out + self.value
        for i, row in enumerate(self.steps):
            for t0, T, delta in row:
                tau = (t - t0) / T
                if tau <= 0.0:
                    continue
                if tau >= 1.0:
                    out[i] += delta if k == 0 else 0.0
                    continue
                c = math.pi / T
                if k == 0:
                    out[i] += delta * 0.5 * (1.0 - math.cos(math.pi * tau))
                else:  # d^k/dt^k of −½Δ cos(c(t − t0)) = −½Δ c^k cos(c(t − t0) + kπ/2)
                    out[i] += -0.5 * delta * c**k * math.cos(math.pi * tau + 0.5 * k * math.pi)
        return out


@kernel
def constant_torque_law(t, period, measured, reference, state, params, work):
    """τ = τ₀ = params (a test load)."""
    n = measured.q.shape[0]
    tau = work[:n]
    for i in range(n):
        tau[i] = params[i]
    return tau, state


def constant_torque(tau) -> LawController:
    """τ = τ₀ (e.g. τ₀ = G + Jᵀf for a static check of (9.13)–(9.15)), a compiled user law."""
    tau = np.asarray(tau, dtype=float)
    return LawController.create(constant_torque_law, tau, n=tau.size, work_size=tau.size,
                                name="constant torque")  # fmt: skip


def settle_time(t, y, final, band: float) -> float:
    """The last time |y − final| exceeds ``band`` (0 if never)."""
    out = np.abs(np.asarray(y) - final) > band
    return float(t[np.nonzero(out)[0][-1]]) if out.any() else 0.0


def sinusoid_fit(t, y, omega: float) -> tuple[float, float, float]:
    """(amplitude, phase, offset) of the least-squares fit y ≈ c + A sin(ωt + φ)."""
    t = np.asarray(t, dtype=float)
    X = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    a, b, c = np.linalg.lstsq(X, np.asarray(y, dtype=float), rcond=None)[0]
    return float(math.hypot(a, b)), float(math.atan2(b, a)), float(c)
