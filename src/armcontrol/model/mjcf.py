"""The MuJoCo model (MJCF) of a :class:`~armcontrol.model.robot.Robot`, from its compiled chain.

MuJoCo is the project's independent physics engine (DESIGN.md): the platform's backend (b) and
chapter 9's contact oracle. The chain (``robot.kin.chain``, columns named in
:mod:`armcontrol.model.kernels`) already holds, per joint i, the fixed frame X_i before the
joint in joint frame i − 1 and the link's inertial parameters φ_i = [m, h = m c, Ī about the
frame origin] in joint frame i; so one MJCF body per joint, placed at X_i, with a hinge (or
slide) about its z axis, reproduces the arm whatever its source (standard or modified DH,
URDF). The body's inertia about its centre of mass is Ī − m(‖c‖² 1 − c cᵀ) (parallel axes).
Armature, viscous friction (``damping``) and Coulomb friction (``frictionloss``, MuJoCo's soft
form of it) come from the chain too. A site ``tool`` marks the tool frame; with
``tool_radius`` > 0 a sphere geom there (the only geom of the arm) can touch the world.
"""

from __future__ import annotations

import numpy as np

from . import kernels as mk

#: The compiler settings of every generated model: inertials as given (no geom inertia), and
#: massless bodies (the book's idealised links) bounded away from zero.
COMPILER = (
    '<compiler angle="radian" boundmass="1e-9" boundinertia="1e-12" inertiafromgeom="false" '
    'autolimits="true"/>'
)


def _fmt(values) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.ravel(values))


def quaternion(R: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix (Shepperd's method, stable for every R)."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q: list | np.ndarray = [
            0.25 * s,
            (R[2, 1] - R[1, 2]) / s,
            (R[0, 2] - R[2, 0]) / s,
            (R[1, 0] - R[0, 1]) / s,
        ]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.zeros(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q)


def physical_inertia(Ic: np.ndarray) -> np.ndarray:
    """Ic with its principal moments raised, where needed, to the least values that satisfy
    the triangle inequality λ_a + λ_b ≥ λ_c MuJoCo enforces.

    The book's idealised links (a point mass, a rod with I_zz alone) violate it; the moments
    added act about axes perpendicular to the largest one, which the joints of such arms (SCARA,
    cylindrical: every axis along z) never turn about, so M(q) is unchanged there (the test
    compares M on every named arm).
    """
    lam, V = np.linalg.eigh(0.5 * (Ic + Ic.T))
    lam = np.maximum(lam, 0.0)
    deficit = lam[2] - lam[0] - lam[1]
    if deficit <= 0:
        return Ic
    lam = lam + np.array([0.5 * deficit, 0.5 * deficit, 0.0])
    return (V * lam) @ V.T


def bodies(
    robot, *, tool_radius: float = 0.0, friction: bool = True, coulomb: bool = True,
    tool_geom: str = "",
) -> str:  # fmt: skip
    """The nested MJCF bodies of ``robot`` (module docstring), with the site ``tool`` and, for
    ``tool_radius`` > 0, the sphere geom ``tool`` (further attributes: ``tool_geom``).
    ``friction``: the viscous friction as joint damping, and with ``coulomb`` the Coulomb
    friction as ``frictionloss``."""
    chain = np.asarray(robot.kin.chain)
    n = robot.n
    opened = []
    for i in range(n):
        row = chain[i]
        R = row[mk.ROT : mk.ROT + 9].reshape(3, 3)
        p = row[mk.POS : mk.POS + 3]
        phi = row[mk.PHI : mk.PHI + 10]
        m = phi[mk.MASS]
        h = phi[[mk.HX, mk.HY, mk.HZ]]
        Ibar = np.array([
            [phi[mk.IXX], phi[mk.IXY], phi[mk.IXZ]],
            [phi[mk.IXY], phi[mk.IYY], phi[mk.IYZ]],
            [phi[mk.IXZ], phi[mk.IYZ], phi[mk.IZZ]],
        ])  # fmt: skip
        c = h / m if m > 0 else np.zeros(3)
        Ic = physical_inertia(Ibar - m * (np.dot(c, c) * np.eye(3) - np.outer(c, c)))
        full = [Ic[0, 0], Ic[1, 1], Ic[2, 2], Ic[0, 1], Ic[0, 2], Ic[1, 2]]
        kind = "slide" if row[mk.TYPE] == mk.PRISMATIC else "hinge"
        joint = f'<joint name="j{i + 1}" type="{kind}" axis="0 0 1"'
        joint += f' armature="{row[mk.ARMATURE]:.17g}"'
        if friction:
            joint += f' damping="{row[mk.VISCOUS]:.17g}"'
            if coulomb:
                joint += f' frictionloss="{row[mk.COULOMB]:.17g}"'
        inertial = f'<inertial pos="{_fmt(c)}" mass="{max(m, 0.0):.17g}"'
        inertial += f' fullinertia="{_fmt(full)}"/>'
        opened.append(
            f'<body name="link{i + 1}" pos="{_fmt(p)}" quat="{_fmt(quaternion(R))}">'
            f"{joint}/>{inertial}"
        )
    tool = chain[n, mk.TOOL : mk.TOOL + 16].reshape(4, 4)
    site = f'<site name="tool" pos="{_fmt(tool[:3, 3])}" quat="{_fmt(quaternion(tool[:3, :3]))}"/>'
    geom = (
        f'<geom name="tool" type="sphere" size="{tool_radius:.17g}" pos="{_fmt(tool[:3, 3])}" '
        f'contype="1" conaffinity="1" {tool_geom}/>'
        if tool_radius > 0
        else ""
    )
    opened[-1] += site + geom
    return "".join(opened) + "</body>" * n


def mjcf(
    robot,
    *,
    timestep: float = 1e-3,
    integrator: str = "RK4",
    contact: bool = False,
    tool_radius: float = 0.0,
    worldbody: str = "",
    friction: bool = True,
) -> str:
    """The MJCF text of ``robot``.

    Parameters
    ----------
    timestep, integrator : MuJoCo's ``<option>`` (s; "Euler", "RK4", "implicit", …).
    contact : enable MuJoCo's contact and constraint solver (off: the free arm, as armcontrol's
        RigidArm).
    tool_radius : radius [m] of a sphere geom at the tool origin (0: no geom).
    worldbody : further MJCF placed in ``<worldbody>`` (surfaces, walls).
    friction : include the chain's viscous and Coulomb joint friction.
    """
    chain = np.asarray(robot.kin.chain)
    n = robot.n
    flags = "" if contact else '<flag contact="disable" constraint="disable"/>'
    if friction and np.any(chain[:n, mk.COULOMB] != 0) and not contact:
        flags = '<flag contact="disable"/>'  # frictionloss is a constraint: keep the solver
    body = bodies(robot, tool_radius=tool_radius, friction=friction)
    return (
        f'<mujoco model="{robot.name}">'
        f"{COMPILER}"
        f'<option timestep="{timestep:.17g}" integrator="{integrator}" '
        f'gravity="{_fmt(chain[n, mk.GRAVITY : mk.GRAVITY + 3])}">{flags}</option>'
        f"<worldbody>{worldbody}{body}</worldbody></mujoco>"
    )


def mujoco_model(robot, **options):
    """``mujoco.MjModel`` of :func:`mjcf` (MuJoCo imported here: it is needed only here)."""
    import mujoco

    return mujoco.MjModel.from_xml_string(mjcf(robot, **options))
