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

_JIT = dict(cache=True, fastmath=False, nogil=True)

#: Columns of one workspace row (body i): E (9), r (3), v (6), c (6), I^A (36, 6×6 row-major),
#: p^A (6), U (6), 1/D, u, a (6); row n is scratch for the 6×6 transform.
WORKSPACE_WIDTH = 80
_V, _C, _IA, _PA, _U, _DINV, _UU, _A = 12, 18, 24, 60, 66, 72, 73, 74


def workspace(n: int) -> np.ndarray:
    """The one buffer :func:`aba_in` needs for an n-joint chain, shape (n + 1, 80)."""
    return np.empty((n + 1, WORKSPACE_WIDTH))


@njit(**_JIT)
def _articulated_to_parent(W, i, p, scratch):
    """W[p, I^A] += ⁱX_pᵀ I^a ⁱX_p, with I^a the 6×6 block stored in W[i, I^A].

    ⁱX_pᵀ = [[E, r×E], [0, E]] (the force transform child → parent). With I^a = [[A, B],
    [Bᵀ, C]] rotated blockwise, A_r = E A Eᵀ, B_r = E B Eᵀ, C_r = E C Eᵀ, and K = r×:
    C' = C_r, B' = B_r + K C_r, A' = A_r − (B_r K)ᵀ − B' K.
    """
    # rotate the three distinct blocks into scratch (6×6 row-major); A and C are symmetric
    for P, Q in ((0, 0), (0, 3), (3, 3)):
        for a in range(3):
            # T[a, b] = Σ_c block[a, c] E[b, c]   (block · Eᵀ), kept in scratch[36 + 3a + b]
            for b in range(3):
                s = 0.0
                for c in range(3):
                    s += W[i, _IA + 6 * (P + a) + Q + c] * W[i, 3 * b + c]
                scratch[36 + 3 * a + b] = s
        if P == Q:
            for a in range(3):
                for b in range(a, 3):
                    s = 0.0
                    for c in range(3):
                        s += W[i, 3 * a + c] * scratch[36 + 3 * c + b]
                    scratch[6 * (P + a) + Q + b] = s
                    scratch[6 * (P + b) + Q + a] = s
        else:
            for a in range(3):
                for b in range(3):
                    s = 0.0
                    for c in range(3):
                        s += W[i, 3 * a + c] * scratch[36 + 3 * c + b]
                    scratch[6 * (P + a) + Q + b] = s
    rx, ry, rz = W[i, 9], W[i, 10], W[i, 11]
    # C' = C_r
    for a in range(3):
        for b in range(3):
            W[p, _IA + 6 * (3 + a) + 3 + b] += scratch[6 * (3 + a) + 3 + b]
    # B_r K (rows: m × r), stored in scratch[36:45]
    for a in range(3):
        x, y, z = _cross(scratch[6 * a + 3], scratch[6 * a + 4], scratch[6 * a + 5], rx, ry, rz)
        scratch[36 + 3 * a] = x
        scratch[36 + 3 * a + 1] = y
        scratch[36 + 3 * a + 2] = z
    # B' = B_r + K C_r (columns: r × column), overwrite B_r in scratch
    for b in range(3):
        x, y, z = _cross(
            rx,
            ry,
            rz,
            scratch[6 * 3 + 3 + b],
            scratch[6 * 4 + 3 + b],
            scratch[6 * 5 + 3 + b],
        )
        scratch[3 + b] += x
        scratch[6 + 3 + b] += y
        scratch[12 + 3 + b] += z
    # A' = A_r − (B_r K)ᵀ − B' K
    for a in range(3):
        x, y, z = _cross(scratch[6 * a + 3], scratch[6 * a + 4], scratch[6 * a + 5], rx, ry, rz)
        scratch[45 + 3 * a] = x
        scratch[45 + 3 * a + 1] = y
        scratch[45 + 3 * a + 2] = z
    for a in range(3):
        for b in range(3):
            v = scratch[6 * a + b] - scratch[36 + 3 * b + a] - scratch[45 + 3 * a + b]
            W[p, _IA + 6 * a + b] += v
    for a in range(3):
        for b in range(3):
            W[p, _IA + 6 * a + 3 + b] += scratch[6 * a + 3 + b]
            W[p, _IA + 6 * (3 + b) + a] += scratch[6 * a + 3 + b]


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
