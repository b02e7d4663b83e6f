"""Forward dynamics in O(n): Featherstone's articulated-body algorithm (compiled, numba).

q̈ = M(q)⁻¹(τ − V_m(q, q̇)q̇ − G(q) − F(q̇))   (book (3.211)), computed without forming M.
The algorithm is *Rigid Body Dynamics Algorithms* (Featherstone 2008), table 7.1, on the model
array ``chain`` of :mod:`armcontrol.model.kernels` (joint frames, spatial vectors split as
(angular, linear), each expressed in its body's joint frame at the frame origin):

1. outward, i = 1 … n:  v_i = ⁱX_λ v_λ + S_i q̇_i,  c_i = v_i ×ₘ S_i q̇_i,
   p_i = v_i ×f I_i v_i;
2. inward, i = n … 1:  I^A_i = I_i + ⁱ⁺¹X_iᵀ I^a_{i+1} ⁱ⁺¹X_i,
   p^A_i = p_i + ⁱ⁺¹X_iᵀ p^a_{i+1},  U_i = I^A_i S_i,  D_i = S_iᵀ U_i + armature_i,
   u_i = τ_i − F_i(q̇_i) − S_iᵀ p^A_i,  I^a_i = I^A_i − U_i U_iᵀ / D_i,
   p^a_i = p^A_i + I^a_i c_i + U_i u_i / D_i;
3. outward:  a'_i = ⁱX_λ a_λ + c_i (a_0 = (0, −g): gravity as a base acceleration),
   q̈_i = (u_i − U_iᵀ a'_i) / D_i,  a_i = a'_i + S_i q̈_i.

The armature (a joint-level inertia added to M_ii by :func:`kernels.crba`) enters as the extra
term of D_i: it is the inertia of a rotor turning with q̇_i about the joint axis, reacting on
joint i alone, which is how Pinocchio's ``aba`` treats ``model.armature``. Friction is a joint
torque and is subtracted from τ_i before step 2, as in :func:`kernels.forward_dynamics`.

The chain is serial (body i's parent is body i − 1), so step 2 carries the child's
contribution ⁱ⁺¹X_iᵀ I^a ⁱ⁺¹X_i (symmetric: 21 numbers) and ⁱ⁺¹X_iᵀ p^a in local scalars from
one body to the next instead of accumulating 6×6 matrices in memory; only what step 3 reads
(U_i, 1/D_i, u_i) and what step 2 reads from step 1 (c_i, p_i) is stored. c_i has zero third
and sixth entries for both joint types (ω × z and v × z have no z component), so I^a c uses
four columns. The steps are three functions (:func:`outward_velocities`,
:func:`inward_inertias`, :func:`outward_accelerations`; see :func:`aba_in` for why), and step 1
reads cos q_i, sin q_i from the workspace: :func:`aba_in` fills them by libm
(:func:`joint_trig`), the integrator by angle addition from the step's start where that is
as accurate (:func:`joint_trig_near`).

Written by hand (see :mod:`armcontrol.model.kernels` for why): it runs inside the compiled
simulation loop, where a call into Pinocchio's Python bindings is not possible.
"""

from __future__ import annotations

import numpy as np

from ..jit import kernel
from . import kernels as _k
from .kernels import (
    ARMATURE,
    COULOMB,
    GRAVITY,
    PHI,
    POS,
    REVOLUTE,
    ROT,
    TYPE,
    VISCOUS,
    E,
    R,
    _force_cross,
    _force_to_parent,
    _frame,
    _inertia_times,
    _mat3,
    _motion_to_child,
    _phi,
    _rot,
    _vec3,
)

# Reassociation and contraction (FMA) allowed, NaN/Inf semantics kept (no 'nnan'/'ninf'):
# a diverging state still turns the result NaN, which the simulator detects.
_JIT = dict(cache=True, fastmath={"contract", "reassoc", "nsz", "arcp"}, nogil=True)

# The workspace W (n + 1, WORKSPACE_WIDTH) of :func:`aba_in`, one row per body i (row n is
# unused; kept so callers' buffers keep their shape). Spatial 6-vectors are (angular 0–2,
# linear 3–5) in joint frame i, 3×3 blocks row-major (the conventions of
# :mod:`armcontrol.model.kernels`, whose names E and R are these columns).
#   name  columns  written by  holds
#   E     0–8      pass 1      rotation E_i of joint frame i in joint frame i−1
#   R     9–11     pass 1      origin r_i of joint frame i, in joint frame i−1
#   C     12–17    pass 1      c_i = v_i ×ₘ S_i q̇_i (offsets 2 and 5 are zero, never written)
#   P     18–23    pass 1      p_i = v_i ×f I_i v_i, the velocity-product bias force
#   U     24–29    pass 2      U_i = I^A_i S_i
#   DINV  30       pass 2      1/D_i = 1/(S_iᵀ U_i + armature_i)
#   UU    31       pass 2      u_i = τ_i − F_i(q̇_i) − S_iᵀ p^A_i
#   COS   32       joint_trig  cos q_i, revolute joints only (or joint_trig_near); read by pass 1
#   SIN   33       joint_trig  sin q_i
WORKSPACE_WIDTH = 34
C, P, U, DINV, UU, COS, SIN = 12, 18, 24, 30, 31, 32, 33


def workspace(n: int) -> np.ndarray:
    """The one buffer :func:`aba_in` needs for an n-joint chain, shape (n + 1, 34)."""
    return np.empty((n + 1, WORKSPACE_WIDTH))


@kernel(**_JIT)
def aba_in(chain, q, qd, tau, qdd, W):
    """qdd ← M⁻¹(τ − V_m q̇ − G − F) by the articulated-body algorithm, in workspace ``W``.

    ``W`` is :func:`workspace` (n + 1, 34); nothing is allocated. Lengths are not checked
    (the caller's loop has checked them once); see :func:`aba`. The algorithm's three passes
    are three functions: numba increments an array argument's reference count on entry and
    decrements it on exit (atomic operations) unless its pruning pass removes the pair, which
    it does in small functions but not in one of the whole algorithm's size; called from a
    loop that owns the arrays, the three cost nothing of the kind. The integrator
    (:func:`armcontrol.sim.plants.rigid_arm.rk4_steps`) calls them directly for that reason
    (measured on the PUMA 560's closed-loop job: ~10 % of the run).
    """
    joint_trig(chain, q, 0, W)
    outward_velocities(chain, q, 0, qd, 0, W)
    inward_inertias(chain, qd, 0, tau, W)
    outward_accelerations(chain, qdd, W)


@kernel(**_JIT)
def joint_trig(chain, q, q0, W):
    """W[i, COS], W[i, SIN] ← (cos q_i, sin q_i) for the revolute joints, q_i = q[q0 + i] (libm)."""
    for i in range(chain.shape[0] - 1):
        if chain[i, TYPE] == REVOLUTE:
            W[i, COS] = np.cos(q[q0 + i])
            W[i, SIN] = np.sin(q[q0 + i])


#: |δ| up to which :func:`joint_trig_near` uses the angle-addition formula
NEAR = 1.0 / 32.0


@kernel(**_JIT)
def joint_trig_near(chain, q, cs, W):
    """W[i, COS], W[i, SIN] ← (cos q_i, sin q_i) from cs[:, i] = (cos b_i, sin b_i, b_i) at a nearby
    angle b_i: with δ = q_i − b_i, cos q = cos b cos δ − sin b sin δ,
    sin q = sin b cos δ + cos b sin δ, cos δ and sin δ by their Taylor polynomials through
    δ¹⁰ and δ⁹. For |δ| ≤ 1/32 the first omitted terms (δ¹²/12!, δ¹¹/11!) are below 1e-25,
    so the result is as accurate as libm's up to rounding (a few ulp); beyond, and for NaN or
    Inf, libm is called. The integrator takes b = q at the start of its call (one sample
    period) for all the RK4 stages after the first, which lie within T·|q̇| of it."""
    for i in range(chain.shape[0] - 1):
        if chain[i, TYPE] == REVOLUTE:
            d = q[i] - cs[2, i]
            if abs(d) <= NEAR:
                d2 = d * d
                sd = d - d * d2 * (
                    1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 * (1.0 / 362880.0)))
                )
                cd = 1.0 - d2 * (
                    0.5
                    - d2
                    * (
                        1.0 / 24.0
                        - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0 - d2 * (1.0 / 3628800.0)))
                    )
                )
                cb, sb = cs[0, i], cs[1, i]
                W[i, COS] = cb * cd - sb * sd
                W[i, SIN] = sb * cd + cb * sd
            else:
                W[i, COS] = np.cos(q[i])
                W[i, SIN] = np.sin(q[i])


@kernel(**_JIT)
def outward_velocities(chain, q, q0, qd, qd0, W):
    """Pass 1 of :func:`aba_in`: E_i, r_i, c_i, p_i into W, with cos q_i, sin q_i read from
    W[i, COS], W[i, SIN] (q_i = q[q0 + i], q̇_i = qd[qd0 + i])."""
    n = chain.shape[0] - 1
    # --- pass 1: joint frames, velocities, velocity-product accelerations c_i, bias forces p_i
    w0 = w1 = w2 = 0.0
    v0 = v1 = v2 = 0.0
    for i in range(n):
        # E_i = X_i,rot Rz(q_i), r_i = X_i,pos (revolute); E_i = X_i,rot,
        # r_i = X_i,pos + q_i X_i,rot e_z (prismatic)   (as kernels._chain_local)
        x00, x01, x02, x10, x11, x12, x20, x21, x22 = _mat3(chain, i, ROT)
        rx, ry, rz = _vec3(chain, i, POS)
        if chain[i, TYPE] == REVOLUTE:
            cq, sq = W[i, COS], W[i, SIN]
            e00, e01, e02 = x00 * cq + x01 * sq, x01 * cq - x00 * sq, x02
            e10, e11, e12 = x10 * cq + x11 * sq, x11 * cq - x10 * sq, x12
            e20, e21, e22 = x20 * cq + x21 * sq, x21 * cq - x20 * sq, x22
        else:
            e00, e01, e02 = x00, x01, x02
            e10, e11, e12 = x10, x11, x12
            e20, e21, e22 = x20, x21, x22
            rx += x02 * q[q0 + i]
            ry += x12 * q[q0 + i]
            rz += x22 * q[q0 + i]
        W[i, E], W[i, E + 1], W[i, E + 2] = e00, e01, e02
        W[i, E + 3], W[i, E + 4], W[i, E + 5] = e10, e11, e12
        W[i, E + 6], W[i, E + 7], W[i, E + 8] = e20, e21, e22
        W[i, R], W[i, R + 1], W[i, R + 2] = rx, ry, rz
        e = (e00, e01, e02, e10, e11, e12, e20, e21, e22)
        nw0, nw1, nw2, nv0, nv1, nv2 = _motion_to_child(e, (rx, ry, rz), w0, w1, w2, v0, v1, v2)
        s = qd[qd0 + i]
        if chain[i, TYPE] == REVOLUTE:
            # S = (z, 0): c = (ω × z s, v × z s), ω × z = (ω_y, −ω_x, 0)
            nw2 += s
            W[i, C], W[i, C + 1] = nw1 * s, -nw0 * s
            W[i, C + 3], W[i, C + 4] = nv1 * s, -nv0 * s
        else:
            # S = (0, z): c = (0, ω × z s)
            nv2 += s
            W[i, C], W[i, C + 1] = 0.0, 0.0
            W[i, C + 3], W[i, C + 4] = nw1 * s, -nw0 * s
        # momentum I v = (Ī ω + h × v, m v − h × ω); p = v ×f I v = (ω × n + v × f, ω × f)
        pn0, pn1, pn2, pf0, pf1, pf2 = _inertia_times(
            _phi(chain, i, PHI), nw0, nw1, nw2, nv0, nv1, nv2
        )
        p0, p1, p2, p3, p4, p5 = _force_cross(
            nw0, nw1, nw2, nv0, nv1, nv2, pn0, pn1, pn2, pf0, pf1, pf2
        )
        W[i, P], W[i, P + 1], W[i, P + 2] = p0, p1, p2
        W[i, P + 3], W[i, P + 4], W[i, P + 5] = p3, p4, p5
        w0, w1, w2 = nw0, nw1, nw2
        v0, v1, v2 = nv0, nv1, nv2


@kernel(**_JIT)
def inward_inertias(chain, qd, qd0, tau, W):
    """Pass 2 of :func:`aba_in`: U_i, 1/D_i, u_i into W (q̇_i = qd[qd0 + i])."""
    n = chain.shape[0] - 1
    # --- pass 2, inward: the child's ⁱ⁺¹X_iᵀ I^a ⁱ⁺¹X_i (A, B, C blocks) and ⁱ⁺¹X_iᵀ p^a
    ka00 = ka01 = ka02 = ka11 = ka12 = ka22 = 0.0
    kb00 = kb01 = kb02 = kb10 = kb11 = kb12 = kb20 = kb21 = kb22 = 0.0
    kc00 = kc01 = kc02 = kc11 = kc12 = kc22 = 0.0
    kp0 = kp1 = kp2 = kp3 = kp4 = kp5 = 0.0
    for i in range(n - 1, -1, -1):
        # I^A = I + child's, I = [[Ī, h×], [−h×, m 1]]
        m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz = _phi(chain, i, PHI)
        a00 = ixx + ka00
        a01 = ixy + ka01
        a02 = ixz + ka02
        a11 = iyy + ka11
        a12 = iyz + ka12
        a22 = izz + ka22
        b00 = kb00
        b01 = kb01 - hz
        b02 = kb02 + hy
        b10 = kb10 + hz
        b11 = kb11
        b12 = kb12 - hx
        b20 = kb20 - hy
        b21 = kb21 + hx
        b22 = kb22
        c00 = kc00 + m
        c01 = kc01
        c02 = kc02
        c11 = kc11 + m
        c12 = kc12
        c22 = kc22 + m
        p0 = W[i, P] + kp0
        p1 = W[i, P + 1] + kp1
        p2 = W[i, P + 2] + kp2
        p3 = W[i, P + 3] + kp3
        p4 = W[i, P + 4] + kp4
        p5 = W[i, P + 5] + kp5
        qdi = qd[qd0 + i]
        s = 0.0
        if qdi > 0.0:
            s = 1.0
        elif qdi < 0.0:
            s = -1.0
        friction = chain[i, VISCOUS] * qdi + chain[i, COULOMB] * s
        if chain[i, TYPE] == REVOLUTE:  # U = I^A S = column 2
            u0, u1, u2, u3, u4, u5 = a02, a12, a22, b20, b21, b22
            dinv = 1.0 / (a22 + chain[i, ARMATURE])
            uu = tau[i] - friction - p2
        else:  # column 5
            u0, u1, u2, u3, u4, u5 = b02, b12, b22, c02, c12, c22
            dinv = 1.0 / (c22 + chain[i, ARMATURE])
            uu = tau[i] - friction - p5
        W[i, U], W[i, U + 1], W[i, U + 2] = u0, u1, u2
        W[i, U + 3], W[i, U + 4], W[i, U + 5] = u3, u4, u5
        W[i, DINV] = dinv
        W[i, UU] = uu
        if i == 0:
            break
        # I^a = I^A − U Uᵀ/D
        d0, d1, d2, d3, d4, d5 = u0 * dinv, u1 * dinv, u2 * dinv, u3 * dinv, u4 * dinv, u5 * dinv
        a00 -= d0 * u0
        a01 -= d0 * u1
        a02 -= d0 * u2
        a11 -= d1 * u1
        a12 -= d1 * u2
        a22 -= d2 * u2
        b00 -= d0 * u3
        b01 -= d0 * u4
        b02 -= d0 * u5
        b10 -= d1 * u3
        b11 -= d1 * u4
        b12 -= d1 * u5
        b20 -= d2 * u3
        b21 -= d2 * u4
        b22 -= d2 * u5
        c00 -= d3 * u3
        c01 -= d3 * u4
        c02 -= d3 * u5
        c11 -= d4 * u4
        c12 -= d4 * u5
        c22 -= d5 * u5
        # p^a = p^A + I^a c + U u/D, c = (c0, c1, 0, c3, c4, 0)
        x0, x1 = W[i, C], W[i, C + 1]
        y0, y1 = W[i, C + 3], W[i, C + 4]
        p0 += a00 * x0 + a01 * x1 + b00 * y0 + b01 * y1 + d0 * uu
        p1 += a01 * x0 + a11 * x1 + b10 * y0 + b11 * y1 + d1 * uu
        p2 += a02 * x0 + a12 * x1 + b20 * y0 + b21 * y1 + d2 * uu
        p3 += b00 * x0 + b10 * x1 + c00 * y0 + c01 * y1 + d3 * uu
        p4 += b01 * x0 + b11 * x1 + c01 * y0 + c11 * y1 + d4 * uu
        p5 += b02 * x0 + b12 * x1 + c02 * y0 + c12 * y1 + d5 * uu
        e, r = _frame(W, i)
        rx, ry, rz = r
        # to the parent:  f_p = E f,  n_p = E n + r × (E f)
        kp0, kp1, kp2, kp3, kp4, kp5 = _force_to_parent(e, r, p0, p1, p2, p3, p4, p5)
        # E A Eᵀ, E B Eᵀ, E C Eᵀ: columns of E·X, then rows of (E·X)·Eᵀ (A, C symmetric)
        ea00, ea10, ea20 = _rot(e, a00, a01, a02)
        ea01, ea11, ea21 = _rot(e, a01, a11, a12)
        ea02, ea12, ea22 = _rot(e, a02, a12, a22)
        ec00, ec10, ec20 = _rot(e, c00, c01, c02)
        ec01, ec11, ec21 = _rot(e, c01, c11, c12)
        ec02, ec12, ec22 = _rot(e, c02, c12, c22)
        eb00, eb10, eb20 = _rot(e, b00, b10, b20)
        eb01, eb11, eb21 = _rot(e, b01, b11, b21)
        eb02, eb12, eb22 = _rot(e, b02, b12, b22)
        ar00, ar01, ar02 = _rot(e, ea00, ea01, ea02)
        _, ar11, ar12 = _rot(e, ea10, ea11, ea12)
        _, _, ar22 = _rot(e, ea20, ea21, ea22)
        cr00, cr01, cr02 = _rot(e, ec00, ec01, ec02)
        _, cr11, cr12 = _rot(e, ec10, ec11, ec12)
        _, _, cr22 = _rot(e, ec20, ec21, ec22)
        br00, br01, br02 = _rot(e, eb00, eb01, eb02)
        br10, br11, br12 = _rot(e, eb10, eb11, eb12)
        br20, br21, br22 = _rot(e, eb20, eb21, eb22)
        bp00 = br00 - rz * cr01 + ry * cr02
        bp01 = br01 - rz * cr11 + ry * cr12
        bp02 = br02 - rz * cr12 + ry * cr22
        bp10 = br10 + rz * cr00 - rx * cr02
        bp11 = br11 + rz * cr01 - rx * cr12
        bp12 = br12 + rz * cr02 - rx * cr22
        bp20 = br20 - ry * cr00 + rx * cr01
        bp21 = br21 - ry * cr01 + rx * cr11
        bp22 = br22 - ry * cr02 + rx * cr12
        ap00 = ar00 - rz * br01 + ry * br02 - bp01 * rz + bp02 * ry
        ap01 = ar01 - rz * br11 + ry * br12 + bp00 * rz - bp02 * rx
        ap02 = ar02 - rz * br21 + ry * br22 - bp00 * ry + bp01 * rx
        ap11 = ar11 + rz * br10 - rx * br12 + bp10 * rz - bp12 * rx
        ap12 = ar12 + rz * br20 - rx * br22 - bp10 * ry + bp11 * rx
        ap22 = ar22 - ry * br20 + rx * br21 - bp20 * ry + bp21 * rx
        ka00, ka01, ka02, ka11, ka12, ka22 = ap00, ap01, ap02, ap11, ap12, ap22
        kb00, kb01, kb02, kb10, kb11, kb12 = bp00, bp01, bp02, bp10, bp11, bp12
        kb20, kb21, kb22 = bp20, bp21, bp22
        kc00, kc01, kc02, kc11, kc12, kc22 = cr00, cr01, cr02, cr11, cr12, cr22


@kernel(**_JIT)
def outward_accelerations(chain, qdd, W):
    """Pass 3 of :func:`aba_in`: q̈ from W."""
    n = chain.shape[0] - 1
    # --- pass 3: accelerations, outward (a_0 = −g as the base's linear acceleration)
    al0 = al1 = al2 = 0.0
    a0 = -chain[n, GRAVITY]
    a1 = -chain[n, GRAVITY + 1]
    a2 = -chain[n, GRAVITY + 2]
    for i in range(n):
        e, r = _frame(W, i)
        x0, x1, x2, x3, x4, x5 = _motion_to_child(e, r, al0, al1, al2, a0, a1, a2)
        x0 += W[i, C]
        x1 += W[i, C + 1]
        x3 += W[i, C + 3]
        x4 += W[i, C + 4]
        ua = (
            W[i, U] * x0
            + W[i, U + 1] * x1
            + W[i, U + 2] * x2
            + W[i, U + 3] * x3
            + W[i, U + 4] * x4
            + W[i, U + 5] * x5
        )
        acc = (W[i, UU] - ua) * W[i, DINV]
        qdd[i] = acc
        if chain[i, TYPE] == REVOLUTE:
            x2 += acc
        else:
            x5 += acc
        al0, al1, al2 = x0, x1, x2
        a0, a1, a2 = x3, x4, x5


@kernel(**_JIT)
def aba(chain, q, qd, tau, qdd):
    """qdd ← M⁻¹(τ − V_m q̇ − G − F) by the articulated-body algorithm (checked lengths).

    Allocates its one workspace per call; a loop that calls it often uses :func:`aba_in`.
    """
    _k._check(chain, q)
    _k._check(chain, qd)
    _k._check(chain, tau)
    _k._check(chain, qdd)
    n = chain.shape[0] - 1
    W = np.empty((n + 1, WORKSPACE_WIDTH))
    aba_in(chain, q, qd, tau, qdd, W)
