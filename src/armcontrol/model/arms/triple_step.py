"""The 3-DOF arm of the triple-step paper (Yu et al. 2020, eq. (1), (3), table 1), corrected.

Geometry (paper fig. 1, ``notes-triple-step.md`` §1): joint 1 turns about the vertical z axis,
joints 2 and 3 pitch; q2 is measured from the horizontal (z up), q3 relative to link 2; the
origin sits on the shoulder axis. As standard DH (app. A)::

    link  θ    d   a    α
    1     q1   0   0    π/2
    2     q2   0   l2   0
    3     q3   0   l3   0

so the tip is (corrected eq. (3); the printed x and y misplace a bracket, notes row 6)
x = cos q1 (l2 cos q2 + l3 cos(q2+q3)), y = sin q1 (…), z = l2 sin q2 + l3 sin(q2+q3).

Dynamics: point masses m2, m3 at r2, r3 from joints 2, 3, plus joint-level inertias I1, I2, I3
(``Link.armature``). Lagrange then gives exactly the paper's eq. (1) with four misprints fixed
(notes rows 1–3 and 5; each is proven against the engine in
``tests/model/arms/test_triple_step.py``):

* m11 = I1 + a1 cos²q2 + a2 **cos²**(q2+q3) + 2a3 cos q2 cos(q2+q3)   (printed: a2 cos(q2+q3));
* c13 = −a3 q̇1 cos q2 sin(q2+q3) − ½ **a2** q̇1 sin(2q2+2q3)           (printed: ½ a1);
* c32 = **+**a3 q̇2 sin q3   (printed: −; with it Ṁ − 2C is not skew-symmetric);
* a3 = m3 r3 **l2**           (printed: m3 r3 l3; the same number when l2 = l3).

The printed friction f_i = c_i arctan(100 q_i) is a function of position; eq. (1) writes F(θ̇),
so it is f_i = c_i arctan(100 q̇_i) (notes row 4). The engine's friction is F_v q̇ + F_c sgn(q̇)
(3.150)–(3.151), which cannot represent arctan, so the Robot carries **no** friction; the
paper's smooth friction is :func:`triple_step_friction`, to be added as a plant term.

Parameter readings (notes §1 and §3, table 1: m2 = m3 = 10 kg, l2 = l3 = 0.5 m, g = 9.8):

* ``"P0"``: joint-level reading, as the printed M (I2 only in m22, I3 only in m33): point-mass
  links, r = l/2, I2 = I3 = m l²/12, I1 = I2 + I3 (no base data; the notes' defaults).
* ``"P2"``: rigid-rod reading: links are thin rods, inertia diag(0, m l²/12, m l²/12) about the
  COM in the DH link frame (x along the rod), I2 = I3 = 0, and the same base inertia as P0,
  I1 = m2 l2²/12 + m3 l3²/12 = 0.4167 kg m² (it must be > 0: with the arm straight up,
  m11 = I1). Its closed form is the same formula
  with A1 = a1 + m2 l2²/12, A2 = a2 + m3 l3²/12.

A point payload at the tip keeps the structure: a1 += mp l2², a2 += mp l3², a3 += mp l2 l3,
b1 += mp l2 g, b2 += mp l3 g. So every variant is the one closed form
:func:`triple_step_closed_form` in the lumped parameters (A1, A2, A3, B1, B2, I1, I2, I3),
given by :func:`triple_step_parameters`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass

import numpy as np

from ..inverse_kinematics.triple_step import check_link_lengths
from ..link import Link, ModelError
from ..robot import Robot
from ..smooth_friction import SmoothFriction

VARIANTS = ("P0", "P2")
PAPER_FRICTION = (0.2, 0.25, 0.15)


@dataclass(frozen=True)
class TripleStepParameters:
    """Lumped parameters of the closed form of eq. (1).

    A1 = a1, A2 = a2, A3 = a3 (kg m²), B1 = b1, B2 = b2 (N m) and the joint-level inertias
    I1, I2, I3 (kg m²), after the reading (P0 / P2) and the payload have been folded in.
    """

    A1: float
    A2: float
    A3: float
    B1: float
    B2: float
    I1: float
    I2: float
    I3: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


@dataclass(frozen=True)
class _Physical:
    m2: float
    m3: float
    l2: float
    l3: float
    r2: float
    r3: float
    I1: float
    I2: float
    I3: float
    g: float
    payload: float


def _physical(variant, m2, m3, l2, l3, r2, r3, I1, I2, I3, g, payload) -> _Physical:
    if variant not in VARIANTS:
        raise ModelError(f"triple_step: variant must be one of {VARIANTS}, got {variant!r}")
    values = {"m2": m2, "m3": m3, "l2": l2, "l3": l3, "g": g, "payload": payload}
    for name, value in values.items():
        value = float(value)
        if not math.isfinite(value) or value < 0.0 or (name in ("l2", "l3") and value == 0.0):
            bound = "> 0" if name in ("l2", "l3") else ">= 0"
            raise ModelError(f"triple_step: {name} must be finite and {bound}, got {value!r}")
        values[name] = value
    m2, m3, l2, l3 = values["m2"], values["m3"], values["l2"], values["l3"]
    r2 = 0.5 * l2 if r2 is None else float(r2)
    r3 = 0.5 * l3 if r3 is None else float(r3)
    rod2, rod3 = m2 * l2**2 / 12.0, m3 * l3**2 / 12.0
    if variant == "P0":
        I2 = rod2 if I2 is None else I2
        I3 = rod3 if I3 is None else I3
        I1 = I2 + I3 if I1 is None else I1
    else:
        I2 = 0.0 if I2 is None else I2
        I3 = 0.0 if I3 is None else I3
        I1 = rod2 + rod3 if I1 is None else I1
    out = {"r2": r2, "r3": r3, "I1": float(I1), "I2": float(I2), "I3": float(I3)}
    for name, value in out.items():
        if not math.isfinite(value) or value < 0.0:
            raise ModelError(f"triple_step: {name} must be finite and >= 0, got {value!r}")
    return _Physical(m2=m2, m3=m3, l2=l2, l3=l3, g=values["g"], payload=values["payload"], **out)


def triple_step_arm(
    variant: str = "P0",
    *,
    m2: float = 10.0,
    m3: float = 10.0,
    l2: float = 0.5,
    l3: float = 0.5,
    r2: float | None = None,
    r3: float | None = None,
    I1: float | None = None,
    I2: float | None = None,
    I3: float | None = None,
    g: float = 9.8,
    payload: float = 0.0,
) -> Robot:
    """The paper's 3-DOF arm as a standard-DH :class:`Robot` (eq. (1) corrected, table 1).

    Parameters
    ----------
    variant : {"P0", "P2"}
        Joint-level (P0) or rigid-rod (P2) reading of I1, I2, I3 (module docstring).
    m2, m3, l2, l3 : float
        Link masses (kg) and lengths (m), table 1.
    r2, r3 : float, optional
        COM distance from joints 2 and 3 (m); default l/2.
    I1, I2, I3 : float, optional
        Joint-level inertias (kg m², ``Link.armature``); defaults by ``variant``.
    g : float
        Gravity (m/s², table 1: 9.8), along −z.
    payload : float
        Point mass (kg) at the tip, added with :meth:`Robot.with_payload` (paper §4: 10 kg).

    Notes
    -----
    The Robot has zero friction: add :func:`triple_step_friction` (the paper's
    f_i = c_i arctan(100 q̇_i)) as a plant term; the engine's F_v q̇ + F_c sgn(q̇) cannot express it.
    """
    p = _physical(variant, m2, m3, l2, l3, r2, r3, I1, I2, I3, g, payload)
    if variant == "P0":
        J2 = J3 = np.zeros((3, 3))
    else:  # thin rods along the DH x axis
        J2 = np.diag([0.0, 1.0, 1.0]) * p.m2 * p.l2**2 / 12.0
        J3 = np.diag([0.0, 1.0, 1.0]) * p.m3 * p.l3**2 / 12.0
    links = (
        Link(joint="R", alpha=math.pi / 2, armature=p.I1, name="base"),
        Link(
            joint="R",
            a=p.l2,
            mass=p.m2,
            com=(p.r2 - p.l2, 0.0, 0.0),
            inertia=J2,
            armature=p.I2,
            name="link2",
        ),
        Link(
            joint="R",
            a=p.l3,
            mass=p.m3,
            com=(p.r3 - p.l3, 0.0, 0.0),
            inertia=J3,
            armature=p.I3,
            name="link3",
        ),
    )
    robot = Robot(
        links=links,
        convention="standard",
        gravity=np.array([0.0, 0.0, -p.g]),
        name="triple_step",
        source=f"Yu et al. 2020 eq. (1), (3), table 1, corrected; reading {variant}",
    )
    if p.payload:
        robot = robot.with_payload(p.payload)
        robot = robot.replace(
            name="triple_step", source=robot.source + f"; tip payload {p.payload:g} kg"
        )
    return robot


def triple_step_parameters(
    variant: str = "P0",
    *,
    m2: float = 10.0,
    m3: float = 10.0,
    l2: float = 0.5,
    l3: float = 0.5,
    r2: float | None = None,
    r3: float | None = None,
    I1: float | None = None,
    I2: float | None = None,
    I3: float | None = None,
    g: float = 9.8,
    payload: float = 0.0,
) -> TripleStepParameters:
    """Lumped parameters of eq. (1) for the same options as :func:`triple_step_arm`.

    a1 = m2 r2² + m3 l2², a2 = m3 r3², a3 = m3 r3 l2 (printed: m3 r3 l3), b1 = (m2 r2 + m3 l2) g,
    b2 = m3 r3 g (eq. (1)); P2 adds the rods' m l²/12 to a1 and a2; a tip payload mp adds
    mp l2², mp l3², mp l2 l3, mp l2 g, mp l3 g to a1, a2, a3, b1, b2 (notes §1).
    """
    p = _physical(variant, m2, m3, l2, l3, r2, r3, I1, I2, I3, g, payload)
    a1 = p.m2 * p.r2**2 + p.m3 * p.l2**2
    a2 = p.m3 * p.r3**2
    a3 = p.m3 * p.r3 * p.l2
    b1 = (p.m2 * p.r2 + p.m3 * p.l2) * p.g
    b2 = p.m3 * p.r3 * p.g
    if variant == "P2":
        a1 += p.m2 * p.l2**2 / 12.0
        a2 += p.m3 * p.l3**2 / 12.0
    mp = p.payload
    return TripleStepParameters(
        A1=a1 + mp * p.l2**2,
        A2=a2 + mp * p.l3**2,
        A3=a3 + mp * p.l2 * p.l3,
        B1=b1 + mp * p.l2 * p.g,
        B2=b2 + mp * p.l3 * p.g,
        I1=p.I1,
        I2=p.I2,
        I3=p.I3,
    )


def triple_step_closed_form(
    q, qd, params: TripleStepParameters | Mapping[str, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M(q), C(q, q̇), G(q) of the paper's eq. (1), corrected (module docstring).

    With c_k = cos q_k, s_k = sin q_k, c23 = cos(q2+q3), s23 = sin(q2+q3)::

        m11 = I1 + A1 c2² + A2 c23² + 2 A3 c2 c23,   m12 = m13 = 0,
        m22 = I2 + A1 + A2 + 2 A3 c3,   m23 = A2 + A3 c3,   m33 = I3 + A2,
        c11 = −½A1 q̇2 sin 2q2 − A3 q̇2 sin(2q2+q3) − ½A2 (q̇2+q̇3) sin(2q2+2q3) − A3 q̇3 c2 s23,
        c12 = −½A1 q̇1 sin 2q2 − A3 q̇1 sin(2q2+q3) − ½A2 q̇1 sin(2q2+2q3),   c21 = −c12,
        c13 = −A3 q̇1 c2 s23 − ½A2 q̇1 sin(2q2+2q3),   c31 = −c13,
        c22 = −A3 q̇3 s3,   c23 = −A3 (q̇2+q̇3) s3,   c32 = +A3 q̇2 s3,   c33 = 0,
        g1 = 0,   g2 = B1 c2 + B2 c23,   g3 = B2 c23.

    C is the Christoffel form (Ṁ − 2C skew-symmetric), equal to ``model.coriolis``.
    """
    if isinstance(params, Mapping):
        params = TripleStepParameters(**params)
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    if q.shape != (3,) or qd.shape != (3,):
        raise ValueError(f"q and qd must have shape (3,), got {q.shape} and {qd.shape}")
    P = params
    _, q2, q3 = q
    w1, w2, w3 = qd
    c2, s3, c3 = math.cos(q2), math.sin(q3), math.cos(q3)
    c23, s23 = math.cos(q2 + q3), math.sin(q2 + q3)
    sin2q2, sin2q2q3, sin2q23 = math.sin(2 * q2), math.sin(2 * q2 + q3), math.sin(2 * (q2 + q3))

    M = np.zeros((3, 3))
    M[0, 0] = P.I1 + P.A1 * c2**2 + P.A2 * c23**2 + 2 * P.A3 * c2 * c23
    M[1, 1] = P.I2 + P.A1 + P.A2 + 2 * P.A3 * c3
    M[1, 2] = M[2, 1] = P.A2 + P.A3 * c3
    M[2, 2] = P.I3 + P.A2

    C = np.zeros((3, 3))
    C[0, 0] = (
        -0.5 * P.A1 * w2 * sin2q2
        - P.A3 * w2 * sin2q2q3
        - 0.5 * P.A2 * (w2 + w3) * sin2q23
        - P.A3 * w3 * c2 * s23
    )
    C[0, 1] = -0.5 * P.A1 * w1 * sin2q2 - P.A3 * w1 * sin2q2q3 - 0.5 * P.A2 * w1 * sin2q23
    C[0, 2] = -P.A3 * w1 * c2 * s23 - 0.5 * P.A2 * w1 * sin2q23
    C[1, 0] = -C[0, 1]
    C[2, 0] = -C[0, 2]
    C[1, 1] = -P.A3 * w3 * s3
    C[1, 2] = -P.A3 * (w2 + w3) * s3
    C[2, 1] = P.A3 * w2 * s3

    G = np.array([0.0, P.B1 * c2 + P.B2 * c23, P.B2 * c23])
    return M, C, G


#: The paper's friction with its printed coefficients, f = (0.2, 0.25, 0.15)·arctan(100 q̇).
PAPER_FRICTION_LAW = SmoothFriction(np.array(PAPER_FRICTION))


def triple_step_friction(qd, c=PAPER_FRICTION, sharpness: float = 100.0) -> np.ndarray:
    """The paper's smooth friction f_i = c_i arctan(100 q̇_i), eq. (1) corrected.

    The paper prints arctan(100 q_i) (a function of position, i.e. a spring); eq. (1) writes
    F(θ̇), so the argument is the joint velocity (notes row 4). c = (0.2, 0.25, 0.15) N m.

    This is **not** part of the Robot returned by :func:`triple_step_arm` (whose friction is
    zero), because the engine's friction F_v q̇ + F_c sgn(q̇) cannot represent arctan. The
    simulator adds it as a plant term; a controller that "knows" the friction adds it to u_s.
    In a loop, call :data:`PAPER_FRICTION_LAW` (validated once) instead.
    """
    qd = np.asarray(qd, dtype=float)
    if qd.shape[-1:] != (3,):
        raise ValueError(f"qd must have length 3 (last axis), got shape {qd.shape}")
    c = np.asarray(c, dtype=float)
    if c.shape != (3,):
        raise ValueError(f"c must be three finite coefficients >= 0, got {c.tolist()}")
    return SmoothFriction(c, sharpness)(qd)


def triple_step_position(q, l2: float = 0.5, l3: float = 0.5) -> np.ndarray:
    """Tip position of eq. (3), corrected bracket: x = cos q1 (l2 c2 + l3 c23), y = sin q1 (…),
    z = l2 s2 + l3 s23. ``q`` has shape (..., 3)."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (3,):
        raise ValueError(f"q must have length 3 (last axis), got shape {q.shape}")
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    r = l2 * np.cos(q2) + l3 * np.cos(q2 + q3)
    return np.stack(
        [np.cos(q1) * r, np.sin(q1) * r, l2 * np.sin(q2) + l3 * np.sin(q2 + q3)], axis=-1
    )


def triple_step_jacobian(q, l2: float = 0.5, l3: float = 0.5) -> np.ndarray:
    """∂p/∂q of :func:`triple_step_position`, shape (..., 3, 3), in closed form.

    With r = l2 c2 + l3 c23 (horizontal reach), h = l2 s2 + l3 s23 (= z), w = l3 s23,
    v = l3 c23: J = [[−s1 r, −c1 h, −c1 w], [c1 r, −s1 h, −s1 w], [0, r, v]].
    """
    l2, l3 = check_link_lengths(l2, l3)
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (3,):
        raise ValueError(f"q must have length 3 (last axis), got shape {q.shape}")
    s1, c1 = np.sin(q[..., 0]), np.cos(q[..., 0])
    q23 = q[..., 1] + q[..., 2]
    v, w = l3 * np.cos(q23), l3 * np.sin(q23)
    r = l2 * np.cos(q[..., 1]) + v
    h = l2 * np.sin(q[..., 1]) + w
    zero = np.zeros_like(r)
    rows = [[-s1 * r, -c1 * h, -c1 * w], [c1 * r, -s1 * h, -s1 * w], [zero, r, v]]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def triple_step_jacobian_dot(q, qd, l2: float = 0.5, l3: float = 0.5) -> np.ndarray:
    """dJ/dt of :func:`triple_step_jacobian` along q̇, shape (..., 3, 3), in closed form.

    ṙ = −h q̇2 − w q̇3, ḣ = r q̇2 + v q̇3, ẇ = v (q̇2 + q̇3), v̇ = −w (q̇2 + q̇3), and
    d(s1)/dt = c1 q̇1, d(c1)/dt = −s1 q̇1 applied entry by entry.
    """
    l2, l3 = check_link_lengths(l2, l3)
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    if q.shape[-1:] != (3,) or qd.shape != q.shape:
        raise ValueError(f"q and qd must have the same shape (..., 3), got {q.shape}, {qd.shape}")
    s1, c1 = np.sin(q[..., 0]), np.cos(q[..., 0])
    q23 = q[..., 1] + q[..., 2]
    v, w = l3 * np.cos(q23), l3 * np.sin(q23)
    r = l2 * np.cos(q[..., 1]) + v
    h = l2 * np.sin(q[..., 1]) + w
    w1, w2, w3 = qd[..., 0], qd[..., 1], qd[..., 2]
    rd = -h * w2 - w * w3
    hd = r * w2 + v * w3
    wd = v * (w2 + w3)
    vd = -w * (w2 + w3)
    zero = np.zeros_like(r)
    rows = [
        [-c1 * w1 * r - s1 * rd, s1 * w1 * h - c1 * hd, s1 * w1 * w - c1 * wd],
        [-s1 * w1 * r + c1 * rd, -c1 * w1 * h - s1 * hd, -c1 * w1 * w - s1 * wd],
        [zero, rd, vd],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


__all__ = [
    "TripleStepParameters",
    "triple_step_jacobian",
    "triple_step_jacobian_dot",
    "triple_step_arm",
    "triple_step_parameters",
    "triple_step_closed_form",
    "triple_step_friction",
    "SmoothFriction",
    "PAPER_FRICTION_LAW",
    "triple_step_position",
    "VARIANTS",
    "PAPER_FRICTION",
]
