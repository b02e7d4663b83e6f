"""Forward dynamics in O(n): Featherstone's articulated-body algorithm (compiled, numba).

q̈ = M(q)⁻¹(τ − V_m(q, q̇)q̇ − G(q) − F(q̇))   (book (3.211)), computed without forming M.
The algorithm is *Rigid Body Dynamics Algorithms* (Featherstone 2008), table 7.1, on the model
array ``chain`` of :mod:`armcontrol.model.kernels` (joint frames, spatial vectors split as
(angular, linear), each expressed in its body's joint frame at the frame origin):

1. outward, i = 1 … n:  v_i = ⁱX_λ v_λ + S_i q̇_i,  c_i = v_i ×ₘ S_i q̇_i,  I^A_i = I_i,
   p^A_i = v_i ×f I_i v_i;
2. inward, i = n … 1:  U_i = I^A_i S_i,  D_i = S_iᵀ U_i + armature_i,
   u_i = τ_i − F_i(q̇_i) − S_iᵀ p^A_i;  for the parent λ:
   I^a = I^A_i − U_i U_iᵀ / D_i,  p^a = p^A_i + I^a c_i + U_i u_i / D_i,
   I^A_λ += ⁱX_λᵀ I^a ⁱX_λ,  p^A_λ += ⁱX_λᵀ p^a;
3. outward:  a'_i = ⁱX_λ a_λ + c_i (a_0 = (0, −g): gravity as a base acceleration),
   q̈_i = (u_i − U_iᵀ a'_i) / D_i,  a_i = a'_i + S_i q̈_i.

The armature (a joint-level inertia added to M_ii by :func:`kernels.crba`) enters as the extra
term of D_i: it is the inertia of a rotor turning with q̇_i about the joint axis, reacting on
joint i alone, which is how Pinocchio's ``aba`` treats ``model.armature``. Friction is a joint
torque and is subtracted from τ_i before step 2, as in :func:`kernels.forward_dynamics`.

Written by hand (see :mod:`armcontrol.model.kernels` for why): it runs inside the compiled
simulation loop, where a call into Pinocchio's Python bindings is not possible.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import kernels as _k
from .kernels import _cross

# Reassociation and contraction (FMA) allowed, NaN/Inf semantics kept (no 'nnan'/'ninf'):
# a diverging state still turns the result NaN, which the simulator detects. Measured on the
# PUMA 560 in a compiled loop: 0.63 → 0.55 µs a call.
_JIT = dict(cache=True, fastmath={"contract", "reassoc", "nsz", "arcp"}, nogil=True)

#: Columns of one workspace row (body i): E (9), r (3), v (6), c (6), I^A (36, 6×6 row-major),
#: p^A (6), U (6), 1/D, u, a (6); row n is scratch for the 6×6 transform.
WORKSPACE_WIDTH = 80
_V, _C, _IA, _PA, _U, _DINV, _UU, _A = 12, 18, 24, 60, 66, 72, 73, 74


def workspace(n: int) -> np.ndarray:
    """The one buffer :func:`aba_in` needs for an n-joint chain, shape (n + 1, 80)."""
    return np.empty((n + 1, WORKSPACE_WIDTH))


@njit(**_JIT)
def _articulated_to_parent(W, i, p, scratch):
    """W[p, I^A] += F I^a Fᵀ, F = [[E, K E], [0, E]] (force transform child → parent, K = r×),
    with I^a = [[A, B], [Bᵀ, C]] the 6×6 block in W[i, I^A]:  A_r = E A Eᵀ, B_r = E B Eᵀ,
    C_r = E C Eᵀ;  C' = C_r, B' = B_r + K C_r, A' = A_r + K B_rᵀ − B' K.  Written out in
    scalars (generated; the loop form cost twice as much in numba)."""
    e00 = W[i, 0]
    e01 = W[i, 1]
    e02 = W[i, 2]
    e10 = W[i, 3]
    e11 = W[i, 4]
    e12 = W[i, 5]
    e20 = W[i, 6]
    e21 = W[i, 7]
    e22 = W[i, 8]
    rx, ry, rz = W[i, 9], W[i, 10], W[i, 11]
    a00 = W[i, _IA + 0]
    c00 = W[i, _IA + 21]
    a01 = W[i, _IA + 1]
    c01 = W[i, _IA + 22]
    a02 = W[i, _IA + 2]
    c02 = W[i, _IA + 23]
    a11 = W[i, _IA + 7]
    c11 = W[i, _IA + 28]
    a12 = W[i, _IA + 8]
    c12 = W[i, _IA + 29]
    a22 = W[i, _IA + 14]
    c22 = W[i, _IA + 35]
    b00 = W[i, _IA + 3]
    b01 = W[i, _IA + 4]
    b02 = W[i, _IA + 5]
    b10 = W[i, _IA + 9]
    b11 = W[i, _IA + 10]
    b12 = W[i, _IA + 11]
    b20 = W[i, _IA + 15]
    b21 = W[i, _IA + 16]
    b22 = W[i, _IA + 17]
    ea00 = e00 * a00 + e01 * a01 + e02 * a02
    ea01 = e00 * a01 + e01 * a11 + e02 * a12
    ea02 = e00 * a02 + e01 * a12 + e02 * a22
    ea10 = e10 * a00 + e11 * a01 + e12 * a02
    ea11 = e10 * a01 + e11 * a11 + e12 * a12
    ea12 = e10 * a02 + e11 * a12 + e12 * a22
    ea20 = e20 * a00 + e21 * a01 + e22 * a02
    ea21 = e20 * a01 + e21 * a11 + e22 * a12
    ea22 = e20 * a02 + e21 * a12 + e22 * a22
    ec00 = e00 * c00 + e01 * c01 + e02 * c02
    ec01 = e00 * c01 + e01 * c11 + e02 * c12
    ec02 = e00 * c02 + e01 * c12 + e02 * c22
    ec10 = e10 * c00 + e11 * c01 + e12 * c02
    ec11 = e10 * c01 + e11 * c11 + e12 * c12
    ec12 = e10 * c02 + e11 * c12 + e12 * c22
    ec20 = e20 * c00 + e21 * c01 + e22 * c02
    ec21 = e20 * c01 + e21 * c11 + e22 * c12
    ec22 = e20 * c02 + e21 * c12 + e22 * c22
    eb00 = e00 * b00 + e01 * b10 + e02 * b20
    eb01 = e00 * b01 + e01 * b11 + e02 * b21
    eb02 = e00 * b02 + e01 * b12 + e02 * b22
    eb10 = e10 * b00 + e11 * b10 + e12 * b20
    eb11 = e10 * b01 + e11 * b11 + e12 * b21
    eb12 = e10 * b02 + e11 * b12 + e12 * b22
    eb20 = e20 * b00 + e21 * b10 + e22 * b20
    eb21 = e20 * b01 + e21 * b11 + e22 * b21
    eb22 = e20 * b02 + e21 * b12 + e22 * b22
    ar00 = ea00 * e00 + ea01 * e01 + ea02 * e02
    ar01 = ea00 * e10 + ea01 * e11 + ea02 * e12
    ar02 = ea00 * e20 + ea01 * e21 + ea02 * e22
    ar11 = ea10 * e10 + ea11 * e11 + ea12 * e12
    ar12 = ea10 * e20 + ea11 * e21 + ea12 * e22
    ar22 = ea20 * e20 + ea21 * e21 + ea22 * e22
    cr00 = ec00 * e00 + ec01 * e01 + ec02 * e02
    cr01 = ec00 * e10 + ec01 * e11 + ec02 * e12
    cr02 = ec00 * e20 + ec01 * e21 + ec02 * e22
    cr11 = ec10 * e10 + ec11 * e11 + ec12 * e12
    cr12 = ec10 * e20 + ec11 * e21 + ec12 * e22
    cr22 = ec20 * e20 + ec21 * e21 + ec22 * e22
    br00 = eb00 * e00 + eb01 * e01 + eb02 * e02
    br01 = eb00 * e10 + eb01 * e11 + eb02 * e12
    br02 = eb00 * e20 + eb01 * e21 + eb02 * e22
    br10 = eb10 * e00 + eb11 * e01 + eb12 * e02
    br11 = eb10 * e10 + eb11 * e11 + eb12 * e12
    br12 = eb10 * e20 + eb11 * e21 + eb12 * e22
    br20 = eb20 * e00 + eb21 * e01 + eb22 * e02
    br21 = eb20 * e10 + eb21 * e11 + eb22 * e12
    br22 = eb20 * e20 + eb21 * e21 + eb22 * e22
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
    W[p, _IA + 0] += ap00
    W[p, _IA + 3] += bp00
    W[p, _IA + 18] += bp00
    W[p, _IA + 21] += cr00
    W[p, _IA + 1] += ap01
    W[p, _IA + 4] += bp01
    W[p, _IA + 24] += bp01
    W[p, _IA + 22] += cr01
    W[p, _IA + 2] += ap02
    W[p, _IA + 5] += bp02
    W[p, _IA + 30] += bp02
    W[p, _IA + 23] += cr02
    W[p, _IA + 6] += ap01
    W[p, _IA + 9] += bp10
    W[p, _IA + 19] += bp10
    W[p, _IA + 27] += cr01
    W[p, _IA + 7] += ap11
    W[p, _IA + 10] += bp11
    W[p, _IA + 25] += bp11
    W[p, _IA + 28] += cr11
    W[p, _IA + 8] += ap12
    W[p, _IA + 11] += bp12
    W[p, _IA + 31] += bp12
    W[p, _IA + 29] += cr12
    W[p, _IA + 12] += ap02
    W[p, _IA + 15] += bp20
    W[p, _IA + 20] += bp20
    W[p, _IA + 33] += cr02
    W[p, _IA + 13] += ap12
    W[p, _IA + 16] += bp21
    W[p, _IA + 26] += bp21
    W[p, _IA + 34] += cr12
    W[p, _IA + 14] += ap22
    W[p, _IA + 17] += bp22
    W[p, _IA + 32] += bp22
    W[p, _IA + 35] += cr22


@njit(**_JIT)
def aba_in(chain, q, qd, tau, qdd, W):
    """qdd ← M⁻¹(τ − V_m q̇ − G − F) by the articulated-body algorithm, in workspace ``W``.

    ``W`` is :func:`workspace` (n + 1, 80); nothing is allocated. Lengths are not checked
    (the caller's loop has checked them once); see :func:`aba`.
    """
    n = chain.shape[0] - 1
    _k._chain_local(chain, q, W)
    scratch = W[n]
    # --- pass 1: velocities, velocity-product accelerations, rigid-body inertias, bias forces
    w0 = w1 = w2 = 0.0
    v0 = v1 = v2 = 0.0
    for i in range(n):
        rx, ry, rz = W[i, 9], W[i, 10], W[i, 11]
        cx, cy, cz = _cross(w0, w1, w2, rx, ry, rz)
        t0, t1, t2 = v0 + cx, v1 + cy, v2 + cz
        nw0 = W[i, 0] * w0 + W[i, 3] * w1 + W[i, 6] * w2
        nw1 = W[i, 1] * w0 + W[i, 4] * w1 + W[i, 7] * w2
        nw2 = W[i, 2] * w0 + W[i, 5] * w1 + W[i, 8] * w2
        nv0 = W[i, 0] * t0 + W[i, 3] * t1 + W[i, 6] * t2
        nv1 = W[i, 1] * t0 + W[i, 4] * t1 + W[i, 7] * t2
        nv2 = W[i, 2] * t0 + W[i, 5] * t1 + W[i, 8] * t2
        s = qd[i]
        if chain[i, 0] == 0.0:
            # S = (z, 0): c = (ω × z s, v × z s), ω × z = (ω_y, −ω_x, 0)
            nw2 += s
            c0, c1, c2 = nw1 * s, -nw0 * s, 0.0
            c3, c4, c5 = nv1 * s, -nv0 * s, 0.0
        else:
            # S = (0, z): c = (0, ω × z s)
            nv2 += s
            c0, c1, c2 = 0.0, 0.0, 0.0
            c3, c4, c5 = nw1 * s, -nw0 * s, 0.0
        W[i, _V], W[i, _V + 1], W[i, _V + 2] = nw0, nw1, nw2
        W[i, _V + 3], W[i, _V + 4], W[i, _V + 5] = nv0, nv1, nv2
        W[i, _C], W[i, _C + 1], W[i, _C + 2] = c0, c1, c2
        W[i, _C + 3], W[i, _C + 4], W[i, _C + 5] = c3, c4, c5
        # I = [[Ī, h×], [−h×, m 1]]
        m = chain[i, 13]
        hx, hy, hz = chain[i, 14], chain[i, 15], chain[i, 16]
        ixx, ixy, ixz = chain[i, 17], chain[i, 18], chain[i, 19]
        iyy, iyz, izz = chain[i, 20], chain[i, 21], chain[i, 22]
        b = _IA
        W[i, b + 0], W[i, b + 1], W[i, b + 2] = ixx, ixy, ixz
        W[i, b + 3], W[i, b + 4], W[i, b + 5] = 0.0, -hz, hy
        W[i, b + 6], W[i, b + 7], W[i, b + 8] = ixy, iyy, iyz
        W[i, b + 9], W[i, b + 10], W[i, b + 11] = hz, 0.0, -hx
        W[i, b + 12], W[i, b + 13], W[i, b + 14] = ixz, iyz, izz
        W[i, b + 15], W[i, b + 16], W[i, b + 17] = -hy, hx, 0.0
        W[i, b + 18], W[i, b + 19], W[i, b + 20] = 0.0, hz, -hy
        W[i, b + 21], W[i, b + 22], W[i, b + 23] = m, 0.0, 0.0
        W[i, b + 24], W[i, b + 25], W[i, b + 26] = -hz, 0.0, hx
        W[i, b + 27], W[i, b + 28], W[i, b + 29] = 0.0, m, 0.0
        W[i, b + 30], W[i, b + 31], W[i, b + 32] = hy, -hx, 0.0
        W[i, b + 33], W[i, b + 34], W[i, b + 35] = 0.0, 0.0, m
        # momentum I v = (Ī ω + h × v, m v − h × ω); p^A = v ×f I v = (ω × n + v × f, ω × f)
        cx, cy, cz = _cross(hx, hy, hz, nv0, nv1, nv2)
        pn0 = ixx * nw0 + ixy * nw1 + ixz * nw2 + cx
        pn1 = ixy * nw0 + iyy * nw1 + iyz * nw2 + cy
        pn2 = ixz * nw0 + iyz * nw1 + izz * nw2 + cz
        cx, cy, cz = _cross(hx, hy, hz, nw0, nw1, nw2)
        pf0, pf1, pf2 = m * nv0 - cx, m * nv1 - cy, m * nv2 - cz
        ax, ay, az = _cross(nw0, nw1, nw2, pn0, pn1, pn2)
        bx, by, bz = _cross(nv0, nv1, nv2, pf0, pf1, pf2)
        W[i, _PA], W[i, _PA + 1], W[i, _PA + 2] = ax + bx, ay + by, az + bz
        ax, ay, az = _cross(nw0, nw1, nw2, pf0, pf1, pf2)
        W[i, _PA + 3], W[i, _PA + 4], W[i, _PA + 5] = ax, ay, az
        w0, w1, w2 = nw0, nw1, nw2
        v0, v1, v2 = nv0, nv1, nv2
    # --- pass 2: articulated inertias and bias forces, inward
    for i in range(n - 1, -1, -1):
        sc = 2 if chain[i, 0] == 0.0 else 5  # S_i picks column sc
        for a in range(6):
            W[i, _U + a] = W[i, _IA + 6 * a + sc]
        s = 0.0
        if qd[i] > 0.0:
            s = 1.0
        elif qd[i] < 0.0:
            s = -1.0
        friction = chain[i, 24] * qd[i] + chain[i, 25] * s
        dinv = 1.0 / (W[i, _U + sc] + chain[i, 23])
        u = tau[i] - friction - W[i, _PA + sc]
        W[i, _DINV] = dinv
        W[i, _UU] = u
        if i == 0:
            break
        # I^a = I^A − U Uᵀ/D (in place);  p^a = p^A + I^a c + U u/D
        for a in range(6):
            ua = W[i, _U + a] * dinv
            for b in range(a, 6):
                x = W[i, _IA + 6 * a + b] - ua * W[i, _U + b]
                W[i, _IA + 6 * a + b] = x
                W[i, _IA + 6 * b + a] = x
        for a in range(6):
            acc = W[i, _PA + a] + W[i, _U + a] * dinv * u
            for b in range(6):
                acc += W[i, _IA + 6 * a + b] * W[i, _C + b]
            scratch[a] = acc
        p = i - 1
        # p^A_p += ⁱX_pᵀ p^a:  n_p = E n + r × (E f),  f_p = E f
        g0 = W[i, 0] * scratch[3] + W[i, 1] * scratch[4] + W[i, 2] * scratch[5]
        g1 = W[i, 3] * scratch[3] + W[i, 4] * scratch[4] + W[i, 5] * scratch[5]
        g2 = W[i, 6] * scratch[3] + W[i, 7] * scratch[4] + W[i, 8] * scratch[5]
        cx, cy, cz = _cross(W[i, 9], W[i, 10], W[i, 11], g0, g1, g2)
        W[p, _PA] += W[i, 0] * scratch[0] + W[i, 1] * scratch[1] + W[i, 2] * scratch[2] + cx
        W[p, _PA + 1] += W[i, 3] * scratch[0] + W[i, 4] * scratch[1] + W[i, 5] * scratch[2] + cy
        W[p, _PA + 2] += W[i, 6] * scratch[0] + W[i, 7] * scratch[1] + W[i, 8] * scratch[2] + cz
        W[p, _PA + 3] += g0
        W[p, _PA + 4] += g1
        W[p, _PA + 5] += g2
        _articulated_to_parent(W, i, p, scratch)
    # --- pass 3: accelerations, outward (a_0 = −g as the base's linear acceleration)
    al0 = al1 = al2 = 0.0
    a0 = -chain[n, 0]
    a1 = -chain[n, 1]
    a2 = -chain[n, 2]
    for i in range(n):
        rx, ry, rz = W[i, 9], W[i, 10], W[i, 11]
        cx, cy, cz = _cross(al0, al1, al2, rx, ry, rz)
        t0, t1, t2 = a0 + cx, a1 + cy, a2 + cz
        x0 = W[i, 0] * al0 + W[i, 3] * al1 + W[i, 6] * al2 + W[i, _C]
        x1 = W[i, 1] * al0 + W[i, 4] * al1 + W[i, 7] * al2 + W[i, _C + 1]
        x2 = W[i, 2] * al0 + W[i, 5] * al1 + W[i, 8] * al2 + W[i, _C + 2]
        x3 = W[i, 0] * t0 + W[i, 3] * t1 + W[i, 6] * t2 + W[i, _C + 3]
        x4 = W[i, 1] * t0 + W[i, 4] * t1 + W[i, 7] * t2 + W[i, _C + 4]
        x5 = W[i, 2] * t0 + W[i, 5] * t1 + W[i, 8] * t2 + W[i, _C + 5]
        ua = (
            W[i, _U] * x0
            + W[i, _U + 1] * x1
            + W[i, _U + 2] * x2
            + W[i, _U + 3] * x3
            + W[i, _U + 4] * x4
            + W[i, _U + 5] * x5
        )
        acc = (W[i, _UU] - ua) * W[i, _DINV]
        qdd[i] = acc
        if chain[i, 0] == 0.0:
            x2 += acc
        else:
            x5 += acc
        al0, al1, al2 = x0, x1, x2
        a0, a1, a2 = x3, x4, x5


@njit(**_JIT)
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
