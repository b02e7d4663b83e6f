"""A serial arm: links, convention, gravity, base and tool; immutable.

A ``Robot`` is a value. Every algorithm reads its compiled form, :attr:`Robot.kin`, which is
the chain re-expressed in *joint frames* (z along each joint axis, the motion last), the form
Pinocchio uses: joint frame i = joint frame i−1 · X_i · Z_i(q_i), with X_i fixed and Z_i a
rotation about / translation along z. Link frames (DH or URDF) hang off joint frames by a fixed
transform, so kinematics and dynamics are one code for every convention.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..ranges import number_problem
from .kernels import chain_array
from .link import Link, ModelError
from .spatial import (
    body_from_parameters,
    homogeneous,
    parameter_transform_matrix,
    parameters_from_body,
    rotx,
    rotz,
    transform_parameters,
)

CONVENTIONS = ("standard", "modified", "urdf")
PARAMETERS_PER_LINK = 13  # 10 inertial + armature + viscous + Coulomb


class CompiledChain(NamedTuple):
    """Arrays the numeric kernels read (all float64 / int64, C-contiguous)."""

    jtype: np.ndarray  # (n,) 0 revolute, 1 prismatic
    xrot: np.ndarray  # (n,3,3) rotation of joint frame i (at q_i = 0) in joint frame i−1
    xpos: np.ndarray  # (n,3) origin of joint frame i in joint frame i−1 (i = 0: in the world)
    phi: np.ndarray  # (n,10) inertial parameters in joint frames
    gravity: np.ndarray  # (3,) in the world frame
    armature: np.ndarray  # (n,)
    viscous: np.ndarray  # (n,)
    coulomb: np.ndarray  # (n,)
    post: np.ndarray  # (n,4,4) link frame i in joint frame i
    tool: np.ndarray  # (4,4) tool frame in joint frame n
    param_map: np.ndarray  # (n,10,10): φ_joint_i = param_map[i] @ φ_link_i
    chain: np.ndarray  # (n+1, 26): what the kernels read (layout in kernels.py)


def _axis_alignment(axis: np.ndarray) -> np.ndarray:
    """A rotation Ra with Ra e_z = axis (used to put a URDF axis on a joint frame's z)."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, axis)
    s, c = np.linalg.norm(v), float(z @ axis)
    if s < 1e-12:
        return np.eye(3) if c > 0 else rotx(math.pi)
    k = v / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial manipulator.

    Parameters
    ----------
    links : sequence of Link
        From the base outwards.
    convention : {"standard", "modified", "urdf"}
        How each link's kinematic fields are read (see :class:`Link`).
    gravity : (3,) array
        Gravity acceleration in the world frame, m/s² (book (3.81): g = [0, 0, −9.8]).
    base, tool : (4,4) arrays
        World → frame 0, and last link frame → tool frame.
    name, source : str
        A short name and where the model comes from.
    """

    links: tuple[Link, ...]
    convention: str = "standard"
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -9.81]))
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    name: str = "robot"
    source: str = ""
    n: int = field(init=False, repr=False)

    def __post_init__(self):
        links = tuple(self.links)
        if not links:
            raise ModelError("robot: links must hold at least one Link, got none")
        for i, link in enumerate(links):
            if not isinstance(link, Link):
                raise ModelError(f"link {i + 1}: must be a Link, got {type(link).__name__}")
        object.__setattr__(self, "links", links)
        object.__setattr__(self, "n", len(links))  # plain attribute: read on every call
        if self.convention not in CONVENTIONS:
            raise ModelError(
                f"robot: convention must be one of {CONVENTIONS}, got {self.convention!r}"
            )
        for name, shape in (("gravity", (3,)), ("base", (4, 4)), ("tool", (4, 4))):
            arr = np.array(getattr(self, name), dtype=float)
            if arr.shape != shape or not np.all(np.isfinite(arr)):
                raise ModelError(
                    f"robot: {name} must be a finite array of shape {shape}, "
                    f"got {getattr(self, name)!r}"
                )
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @classmethod
    def from_dicts(cls, rows, **robot_fields) -> Robot:
        """A robot from a list of per-link field dicts (a DH table, a TOML file's ``[[link]]``).

        Errors name the link by its 1-based position: ``link 3: mass must be >= 0, got -1.0``.
        """
        links = []
        for i, row in enumerate(rows, 1):
            if not isinstance(row, dict):
                raise ModelError(f"link {i}: must be a table of link fields, got {row!r}")
            unknown = set(row) - set(Link.__dataclass_fields__)
            if unknown:
                raise ModelError(
                    f"link {i}: unknown field(s) {sorted(unknown)}; allowed: "
                    f"{sorted(Link.__dataclass_fields__)}"
                )
            try:
                links.append(Link(**row))
            except ModelError as exc:
                msg = str(exc)
                raise ModelError(
                    f"link {i}{msg[4:] if msg.startswith('link') else ': ' + msg}"
                ) from None
        return cls(links=tuple(links), **robot_fields)

    # --- shape -------------------------------------------------------------------------------
    @property
    def joint_types(self) -> str:
        """E.g. ``"RRP"``."""
        return "".join(link.joint for link in self.links)

    @property
    def qlim(self) -> np.ndarray:
        """(n,2) joint position limits."""
        return np.array([link.qlim for link in self.links])

    @property
    def viscous(self) -> np.ndarray:
        return np.array([link.viscous for link in self.links])

    @property
    def coulomb(self) -> np.ndarray:
        return np.array([link.coulomb for link in self.links])

    @property
    def gear_ratio(self) -> np.ndarray:
        return np.array([link.gear_ratio for link in self.links])

    @property
    def motor_inertia(self) -> np.ndarray:
        return np.array([link.motor_inertia for link in self.links])

    def dynamics_problem(self) -> str:
        """Why this arm cannot be simulated, or "" when it can (a kinematic model may lack it).

        A joint that moves no mass and no inertia (every link beyond it massless, the joint
        without armature) gives M(q) a zero row for every q: no torque turns into acceleration
        (a URDF without ``<inertial>`` tags). :class:`~armcontrol.sim.RigidArm` refuses such an
        arm with this message, the job files and the command line too.
        """
        moved = False
        for i in range(self.n - 1, -1, -1):
            link = self.links[i]
            moved = moved or link.mass > 0.0 or bool(np.any(link.inertia != 0.0))
            if not moved and link.armature <= 0.0:
                name = f" ({link.name})" if link.name else ""
                beyond = f"link {i + 1} has" if i == self.n - 1 else f"links {i + 1}–{self.n} have"
                return (
                    f"link {i + 1}{name}: joint {i + 1} moves no mass: {beyond} zero mass and "
                    "inertia and the joint no armature, so M(q) is singular (no torque "
                    "accelerates the joint); give the links a mass and inertia (a URDF "
                    "<inertial>)"
                )
        return ""

    def check_q(self, q: ArrayLike, name: str = "q") -> np.ndarray:
        """q as a float array of shape (n,) or (batch, n); a clear error otherwise."""
        arr = np.asarray(q, dtype=float)
        if arr.shape[-1:] != (self.n,):
            raise ValueError(
                f"{name} must have length n = {self.n} for {self.name}, got shape {arr.shape}"
            )
        return arr

    # --- compiled form -------------------------------------------------------------------------
    @cached_property
    def kin(self) -> CompiledChain:
        """The chain in joint frames, for the kernels (computed once per Robot)."""
        n = self.n
        pre = np.empty((n, 4, 4))
        post = np.empty((n, 4, 4))
        for i, L in enumerate(self.links):
            if self.convention == "standard":
                pre[i] = homogeneous(rotz(L.theta), [0.0, 0.0, L.d])
                post[i] = homogeneous(rotx(L.alpha), [L.a, 0.0, 0.0])
            elif self.convention == "modified":
                pre[i] = homogeneous(rotx(L.alpha), [L.a, 0.0, 0.0]) @ homogeneous(
                    rotz(L.theta), [0.0, 0.0, L.d]
                )
                post[i] = np.eye(4)
            else:
                Ra = _axis_alignment(L.axis)
                pre[i] = L.placement @ homogeneous(Ra, np.zeros(3))
                post[i] = homogeneous(Ra.T, np.zeros(3))
        X = np.empty((n, 4, 4))
        X[0] = self.base @ pre[0]
        for i in range(1, n):
            X[i] = post[i - 1] @ pre[i]
        phi = np.empty((n, 10))
        pmap = np.empty((n, 10, 10))
        for i, L in enumerate(self.links):
            R, p = post[i][:3, :3], post[i][:3, 3]
            pmap[i] = parameter_transform_matrix(R, p)
            phi[i] = pmap[i] @ parameters_from_body(L.mass, L.com, L.inertia)
        jtype = np.array([0 if L.joint == "R" else 1 for L in self.links], dtype=np.int64)
        armature = np.array([L.armature for L in self.links])
        gravity = np.array(self.gravity, dtype=float)
        tool = post[-1] @ self.tool
        xrot = np.ascontiguousarray(X[:, :3, :3])
        xpos = np.ascontiguousarray(X[:, :3, 3])
        arrays = CompiledChain(
            jtype=jtype,
            xrot=xrot,
            xpos=xpos,
            phi=phi,
            gravity=gravity,
            armature=armature,
            viscous=self.viscous,
            coulomb=self.coulomb,
            post=post,
            tool=tool,
            param_map=pmap,
            chain=chain_array(
                jtype, xrot, xpos, phi, armature, self.viscous, self.coulomb, gravity, tool
            ),
        )
        for a in arrays:
            # ``chain`` stays writable: numba dispatches a writable array faster (~0.1 µs a
            # call, measured in benchmarks/bench_model.py); like the rest, it is not to be changed.
            if a is not arrays.chain:
                a.setflags(write=False)
        return arrays

    # --- copies --------------------------------------------------------------------------------
    def replace(self, **changes) -> Robot:
        """A copy with some fields changed."""
        return replace(self, **changes)

    def replace_link(self, index: int, **changes) -> Robot:
        """A copy with link ``index`` (0-based) changed."""
        links = list(self.links)
        links[index] = links[index].replace(**changes)
        return self.replace(links=tuple(links))

    def with_payload(self, mass: float, com: ArrayLike = (0.0, 0.0, 0.0), inertia=None) -> Robot:
        """The arm carrying a rigid payload fixed to the tool.

        ``com`` is the payload's centre of mass in the tool frame and ``inertia`` its inertia
        about that point (default: a point mass). The payload's parameters are added to the
        last link's (dynamics are linear in them, (3.158)).
        """
        why = number_problem(mass, ge=0)  # the words of a job file's robot.payload.mass
        if why:
            raise ModelError(f"payload.mass = {mass!r}: {why}")
        mass = float(mass)
        probe = Link(mass=mass, com=com, inertia=np.zeros((3, 3)) if inertia is None else inertia)
        phi_tool = parameters_from_body(probe.mass, probe.com, probe.inertia)
        phi_link = transform_parameters(phi_tool, self.tool[:3, :3], self.tool[:3, 3])
        last = self.links[-1]
        total = parameters_from_body(last.mass, last.com, last.inertia) + phi_link
        m, c, I = body_from_parameters(total)
        return self.replace_link(self.n - 1, mass=m, com=c, inertia=0.5 * (I + I.T))

    def perturbed(self, relative: float = 0.1, seed: int | None = None, *, rng=None) -> Robot:
        """A copy with parameter errors, for robustness studies.

        Each link's mass, inertia, centre of mass and friction coefficients are scaled by an
        independent factor drawn uniformly from [1 − relative, 1 + relative]. Scaling keeps every
        link physically valid for relative < 1.
        """
        if not 0.0 <= relative < 1.0:
            raise ModelError(f"perturbed: relative must lie in [0, 1), got {relative!r}")
        rng = np.random.default_rng(seed) if rng is None else rng
        links = []
        for L in self.links:
            f = 1.0 + relative * rng.uniform(-1.0, 1.0, size=5)
            links.append(
                L.replace(
                    mass=L.mass * f[0],
                    inertia=L.inertia * f[1],
                    com=L.com * f[2],
                    viscous=L.viscous * f[3],
                    coulomb=L.coulomb * f[4],
                )
            )
        return self.replace(links=tuple(links), name=f"{self.name} (perturbed ±{relative:g})")

    def describe(self) -> str:
        """A DH / parameter table as text."""
        rows = [f"{self.name}: {self.n} joints ({self.joint_types}), {self.convention} convention"]
        if self.source:
            rows.append(f"source: {self.source}")
        rows.append(f"gravity: {np.array2string(self.gravity, precision=4)}")
        if self.convention != "urdf":
            rows.append(
                f"{'j':>2} {'type':>4} {'theta':>9} {'d':>9} {'a':>9} {'alpha':>9}"
                f" {'mass':>8} {'com':>26} {'Ixx,Iyy,Izz':>26} {'Fv':>7} {'Fc':>7}"
            )
            for i, L in enumerate(self.links, 1):
                theta = "q" if L.joint == "R" else f"{L.theta:.4f}"
                d = "q" if L.joint == "P" else f"{L.d:.4f}"
                if L.joint == "R" and L.theta:
                    theta = f"q{L.theta:+.3f}"
                if L.joint == "P" and L.d:
                    d = f"q{L.d:+.3f}"
                com = ",".join(f"{v:.4f}" for v in L.com)
                inr = ",".join(f"{v:.4g}" for v in np.diag(L.inertia))
                rows.append(
                    f"{i:>2} {L.joint:>4} {theta:>9} {d:>9} {L.a:>9.4f} {L.alpha:>9.4f}"
                    f" {L.mass:>8.3f} {com:>26} {inr:>26} {L.viscous:>7.3g} {L.coulomb:>7.3g}"
                )
        else:
            for i, L in enumerate(self.links, 1):
                rows.append(
                    f"{i:>2} {L.joint} {L.name}: xyz {L.placement[:3, 3].round(4).tolist()}"
                    f" axis {L.axis.round(4).tolist()} mass {L.mass:.4g}"
                )
        return "\n".join(rows)

    def __repr__(self) -> str:
        return (
            f"Robot(name={self.name!r}, n={self.n}, joints={self.joint_types!r}, "
            f"convention={self.convention!r})"
        )
