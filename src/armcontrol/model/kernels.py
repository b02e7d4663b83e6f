"""Compiled kernels (numba) for kinematics and dynamics of a serial chain in joint frames.

Chain (see ``Robot.kin``): joint frame i = joint frame i−1 · X_i · Z_i(q_i), X_i fixed, Z_i a
rotation about z (revolute) or translation along z (prismatic). Spatial vectors are split into
3-vectors (angular, linear), expressed in the body's joint frame at its origin (Featherstone,
*Rigid Body Dynamics Algorithms*, 2008, ch. 5). Inertial parameters per body:
φ = [m, h_x, h_y, h_z, Ixx, Ixy, Ixz, Iyy, Iyz, Izz], h = m·c, inertia about the frame origin.

The whole model is one float array ``chain`` of shape (n+1, 26), so a call from Python unboxes
few arguments. Row i < n (joint i): [type (0 R, 1 P), X_i rotation (9, row-major), X_i origin
(3), φ_i (10), armature, viscous, Coulomb]; row n: [gravity (3), tool in joint frame n (16)].

Everything here is written by hand because no library offers it in a form that can be called
inside a compiled simulation loop: Pinocchio's algorithms are C++ behind Python bindings, and
none of them computes the Christoffel-consistent two-velocity form M(q)a + V_m(q, q̇)v + G(q)
or its regressor, which the passivity-based adaptive controllers (ch. 6) need.

Kernels cache their machine code on disk and compile on first call, not at import.
"""

from __future__ import annotations

import numpy as np

from ..jit import kernel

_JIT = dict(cache=True, fastmath=False, nogil=True)
# for the regressor: reassociation and FMA contraction, NaN/Inf semantics kept
_JIT_REGRESSOR = dict(cache=True, fastmath={"contract", "reassoc", "nsz", "arcp"}, nogil=True)

CHAIN_WIDTH = 26
TYPE, ROT, POS, PHI, ARMATURE, VISCOUS, COULOMB = 0, 1, 10, 13, 23, 24, 25


def chain_array(jtype, xrot, xpos, phi, armature, viscous, coulomb, gravity, tool) -> np.ndarray:
    """The (n+1, 26) model array the kernels read (built once per Robot)."""
    n = len(jtype)
    chain = np.zeros((n + 1, CHAIN_WIDTH))
    chain[:n, TYPE] = jtype
    chain[:n, ROT : ROT + 9] = np.reshape(xrot, (n, 9))
    chain[:n, POS : POS + 3] = xpos
    chain[:n, PHI : PHI + 10] = phi
    chain[:n, ARMATURE] = armature
    chain[:n, VISCOUS] = viscous
    chain[:n, COULOMB] = coulomb
    chain[n, 0:3] = gravity
    chain[n, 3:19] = np.reshape(tool, 16)
    return chain


@kernel(**_JIT)
def _check(chain, x):
    if x.shape[0] != chain.shape[0] - 1:
        raise ValueError("joint-space vector has the wrong length for this robot")


@kernel(inline="always")
def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@kernel(inline="always")
def _force_to_parent(W, i):
    """W[i−1, 12:18] += ⁱX_{i−1}* applied to body i's force W[i, 12:18] = (n, f):
    f_p = E f,  n_p = E n + r × (E f)  (E = W[i, 0:9], r = W[i, 9:12])."""
    g0 = W[i, 0] * W[i, 15] + W[i, 1] * W[i, 16] + W[i, 2] * W[i, 17]
    g1 = W[i, 3] * W[i, 15] + W[i, 4] * W[i, 16] + W[i, 5] * W[i, 17]
    g2 = W[i, 6] * W[i, 15] + W[i, 7] * W[i, 16] + W[i, 8] * W[i, 17]
    cx, cy, cz = _cross(W[i, 9], W[i, 10], W[i, 11], g0, g1, g2)
    W[i - 1, 12] += W[i, 0] * W[i, 12] + W[i, 1] * W[i, 13] + W[i, 2] * W[i, 14] + cx
    W[i - 1, 13] += W[i, 3] * W[i, 12] + W[i, 4] * W[i, 13] + W[i, 5] * W[i, 14] + cy
    W[i - 1, 14] += W[i, 6] * W[i, 12] + W[i, 7] * W[i, 13] + W[i, 8] * W[i, 14] + cz
    W[i - 1, 15] += g0
    W[i - 1, 16] += g1
    W[i - 1, 17] += g2


@kernel(**_JIT)
def _chain_local(chain, q, W):
    """W[i, 0:9] ← rotation E_i (row-major) and W[i, 9:12] ← origin r_i of joint frame i.

    E_i = X_i,rot · Rz(q_i), r_i = X_i,pos for a revolute joint; E_i = X_i,rot,
    r_i = X_i,pos + q_i · (X_i,rot e_z) for a prismatic one.
    """
    n = chain.shape[0] - 1
    for i in range(n):
        if chain[i, 0] == 0.0:
            c, s = np.cos(q[i]), np.sin(q[i])
            for a in range(3):
                x0 = chain[i, 1 + 3 * a]
                x1 = chain[i, 2 + 3 * a]
                W[i, 3 * a] = x0 * c + x1 * s
                W[i, 3 * a + 1] = -x0 * s + x1 * c
                W[i, 3 * a + 2] = chain[i, 3 + 3 * a]
                W[i, 9 + a] = chain[i, 10 + a]
        else:
            for a in range(3):
                for b in range(3):
                    W[i, 3 * a + b] = chain[i, 1 + 3 * a + b]
                W[i, 9 + a] = chain[i, 10 + a] + chain[i, 3 + 3 * a] * q[i]


@kernel(**_JIT)
def frames_world(chain, q, Rw, pw):
    """World rotation Rw (n,3,3) and origin pw (n,3) of every joint frame."""
    _check(chain, q)
    n = chain.shape[0] - 1
    W = np.empty((n, 12))  # per joint: E (9), r (3)
    _chain_local(chain, q, W)
    for i in range(n):
        if i == 0:
            for a in range(3):
                for b in range(3):
                    Rw[0, a, b] = W[0, 3 * a + b]
                pw[0, a] = W[0, 9 + a]
        else:
            for a in range(3):
                acc = pw[i - 1, a]
                for k in range(3):
                    acc += Rw[i - 1, a, k] * W[i, 9 + k]
                pw[i, a] = acc
                for b in range(3):
                    s = 0.0
                    for k in range(3):
                        s += Rw[i - 1, a, k] * W[i, 3 * k + b]
                    Rw[i, a, b] = s


@kernel(**_JIT)
def rnea_two_velocity(chain, q, u, w, acc, gscale, tau):
    """tau ← M(q)·acc + V_m(q, u)·w + gscale·G(q)   (no friction; armature included in M).

    V_m is the Christoffel-form matrix (book (3.142)–(3.144)). The recursion is the Newton–Euler
    algorithm with every velocity product replaced by its symmetric bilinear part
    (polarisation): a_i = X_i a_{i−1} + S_i acc_i + ½(v_i(u) ×ₘ S_i w_i + v_i(w) ×ₘ S_i u_i),
    f_i = I_i a_i + ½(v_i(u) ×f I_i v_i(w) + v_i(w) ×f I_i v_i(u)). Since h(x) = V_m(q, x)x is a
    quadratic form, its polarisation ½[h(u+w) − h(u) − h(w)] = Σ_ij Γ_ijk u_i w_j is exactly
    V_m(q, u)w with Christoffel symbols Γ, which this computes in one pass. With u = w = q̇ it is
    the ordinary inverse dynamics.
    """
    n = chain.shape[0] - 1
    W = np.empty((n, 18))  # per joint: E (9), r (3), body force (6)
    _chain_local(chain, q, W)
    # parent (world): zero velocity, acceleration −gscale·g (gravity as a base acceleration)
    wu0 = wu1 = wu2 = 0.0
    vu0 = vu1 = vu2 = 0.0
    ww0 = ww1 = ww2 = 0.0
    vw0 = vw1 = vw2 = 0.0
    al0 = al1 = al2 = 0.0
    a0 = -gscale * chain[n, 0]
    a1 = -gscale * chain[n, 1]
    a2 = -gscale * chain[n, 2]
    for i in range(n):
        # transform parent motion vectors into frame i: ω' = Eᵀω, v' = Eᵀ(v + ω × r)
        rx, ry, rz = W[i, 9], W[i, 10], W[i, 11]
        cx, cy, cz = _cross(wu0, wu1, wu2, rx, ry, rz)
        tu0, tu1, tu2 = vu0 + cx, vu1 + cy, vu2 + cz
        cx, cy, cz = _cross(ww0, ww1, ww2, rx, ry, rz)
        tw0, tw1, tw2 = vw0 + cx, vw1 + cy, vw2 + cz
        cx, cy, cz = _cross(al0, al1, al2, rx, ry, rz)
        ta0, ta1, ta2 = a0 + cx, a1 + cy, a2 + cz
        nwu0 = W[i, 0] * wu0 + W[i, 3] * wu1 + W[i, 6] * wu2
        nwu1 = W[i, 1] * wu0 + W[i, 4] * wu1 + W[i, 7] * wu2
        nwu2 = W[i, 2] * wu0 + W[i, 5] * wu1 + W[i, 8] * wu2
        nvu0 = W[i, 0] * tu0 + W[i, 3] * tu1 + W[i, 6] * tu2
        nvu1 = W[i, 1] * tu0 + W[i, 4] * tu1 + W[i, 7] * tu2
        nvu2 = W[i, 2] * tu0 + W[i, 5] * tu1 + W[i, 8] * tu2
        nww0 = W[i, 0] * ww0 + W[i, 3] * ww1 + W[i, 6] * ww2
        nww1 = W[i, 1] * ww0 + W[i, 4] * ww1 + W[i, 7] * ww2
        nww2 = W[i, 2] * ww0 + W[i, 5] * ww1 + W[i, 8] * ww2
        nvw0 = W[i, 0] * tw0 + W[i, 3] * tw1 + W[i, 6] * tw2
        nvw1 = W[i, 1] * tw0 + W[i, 4] * tw1 + W[i, 7] * tw2
        nvw2 = W[i, 2] * tw0 + W[i, 5] * tw1 + W[i, 8] * tw2
        nal0 = W[i, 0] * al0 + W[i, 3] * al1 + W[i, 6] * al2
        nal1 = W[i, 1] * al0 + W[i, 4] * al1 + W[i, 7] * al2
        nal2 = W[i, 2] * al0 + W[i, 5] * al1 + W[i, 8] * al2
        na0 = W[i, 0] * ta0 + W[i, 3] * ta1 + W[i, 6] * ta2
        na1 = W[i, 1] * ta0 + W[i, 4] * ta1 + W[i, 7] * ta2
        na2 = W[i, 2] * ta0 + W[i, 5] * ta1 + W[i, 8] * ta2
        ui, wi = u[i], w[i]
        if chain[i, 0] == 0.0:
            # S = (z, 0): ω += z·q̇; a += S·acc + ½(v(u) ×ₘ z w + v(w) ×ₘ z u)
            nwu2 += ui
            nww2 += wi
            nal2 += acc[i]
            # (ω, v) ×ₘ (z s, 0) = (ω × z s, v × z s);  ω × z = (ω_y, −ω_x, 0)
            nal0 += 0.5 * (nwu1 * wi + nww1 * ui)
            nal1 += 0.5 * (-nwu0 * wi - nww0 * ui)
            na0 += 0.5 * (nvu1 * wi + nvw1 * ui)
            na1 += 0.5 * (-nvu0 * wi - nvw0 * ui)
        else:
            # S = (0, z): v += z·q̇; a += S·acc + ½(ω(u) × z w + ω(w) × z u) (linear part)
            nvu2 += ui
            nvw2 += wi
            na2 += acc[i]
            na0 += 0.5 * (nwu1 * wi + nww1 * ui)
            na1 += 0.5 * (-nwu0 * wi - nww0 * ui)
        # body force f = I a + ½(v(u) ×f I v(w) + v(w) ×f I v(u))
        m = chain[i, 13]
        hx, hy, hz = chain[i, 14], chain[i, 15], chain[i, 16]
        ixx, ixy, ixz = chain[i, 17], chain[i, 18], chain[i, 19]
        iyy, iyz, izz = chain[i, 20], chain[i, 21], chain[i, 22]
        # I·(α, a) = (Ī α + h × a, m a − h × α)
        cx, cy, cz = _cross(hx, hy, hz, na0, na1, na2)
        fn0 = ixx * nal0 + ixy * nal1 + ixz * nal2 + cx
        fn1 = ixy * nal0 + iyy * nal1 + iyz * nal2 + cy
        fn2 = ixz * nal0 + iyz * nal1 + izz * nal2 + cz
        cx, cy, cz = _cross(hx, hy, hz, nal0, nal1, nal2)
        ff0 = m * na0 - cx
        ff1 = m * na1 - cy
        ff2 = m * na2 - cz
        # momenta of the two velocities
        cx, cy, cz = _cross(hx, hy, hz, nvw0, nvw1, nvw2)
        pwn0 = ixx * nww0 + ixy * nww1 + ixz * nww2 + cx
        pwn1 = ixy * nww0 + iyy * nww1 + iyz * nww2 + cy
        pwn2 = ixz * nww0 + iyz * nww1 + izz * nww2 + cz
        cx, cy, cz = _cross(hx, hy, hz, nww0, nww1, nww2)
        pwf0 = m * nvw0 - cx
        pwf1 = m * nvw1 - cy
        pwf2 = m * nvw2 - cz
        cx, cy, cz = _cross(hx, hy, hz, nvu0, nvu1, nvu2)
        pun0 = ixx * nwu0 + ixy * nwu1 + ixz * nwu2 + cx
        pun1 = ixy * nwu0 + iyy * nwu1 + iyz * nwu2 + cy
        pun2 = ixz * nwu0 + iyz * nwu1 + izz * nwu2 + cz
        cx, cy, cz = _cross(hx, hy, hz, nwu0, nwu1, nwu2)
        puf0 = m * nvu0 - cx
        puf1 = m * nvu1 - cy
        puf2 = m * nvu2 - cz
        # (ω, v) ×f (n, f) = (ω × n + v × f, ω × f)
        c1x, c1y, c1z = _cross(nwu0, nwu1, nwu2, pwn0, pwn1, pwn2)
        c2x, c2y, c2z = _cross(nvu0, nvu1, nvu2, pwf0, pwf1, pwf2)
        c3x, c3y, c3z = _cross(nww0, nww1, nww2, pun0, pun1, pun2)
        c4x, c4y, c4z = _cross(nvw0, nvw1, nvw2, puf0, puf1, puf2)
        fn0 += 0.5 * (c1x + c2x + c3x + c4x)
        fn1 += 0.5 * (c1y + c2y + c3y + c4y)
        fn2 += 0.5 * (c1z + c2z + c3z + c4z)
        c1x, c1y, c1z = _cross(nwu0, nwu1, nwu2, pwf0, pwf1, pwf2)
        c3x, c3y, c3z = _cross(nww0, nww1, nww2, puf0, puf1, puf2)
        ff0 += 0.5 * (c1x + c3x)
        ff1 += 0.5 * (c1y + c3y)
        ff2 += 0.5 * (c1z + c3z)
        W[i, 12], W[i, 13], W[i, 14] = fn0, fn1, fn2
        W[i, 15], W[i, 16], W[i, 17] = ff0, ff1, ff2
        wu0, wu1, wu2 = nwu0, nwu1, nwu2
        vu0, vu1, vu2 = nvu0, nvu1, nvu2
        ww0, ww1, ww2 = nww0, nww1, nww2
        vw0, vw1, vw2 = nvw0, nvw1, nvw2
        al0, al1, al2 = nal0, nal1, nal2
        a0, a1, a2 = na0, na1, na2
    for i in range(n - 1, -1, -1):
        if chain[i, 0] == 0.0:
            tau[i] = W[i, 14] + chain[i, 23] * acc[i]
        else:
            tau[i] = W[i, 17] + chain[i, 23] * acc[i]
        if i > 0:
            _force_to_parent(W, i)


@kernel(**_JIT)
def friction(chain, qd, out):
    """out += F(q̇) = F_v q̇ + F_d sgn(q̇)   (3.150)–(3.152), sgn(0) = 0."""
    _check(chain, qd)
    _check(chain, out)
    for i in range(qd.shape[0]):
        s = 0.0
        if qd[i] > 0.0:
            s = 1.0
        elif qd[i] < 0.0:
            s = -1.0
        out[i] += chain[i, 24] * qd[i] + chain[i, 25] * s


@kernel(**_JIT)
def crba(chain, q, M):
    """Joint-space inertia M(q) by the composite-rigid-body algorithm (Featherstone table 6.2).

    Composite inertias are accumulated as 10-parameter vectors transformed to the parent frame;
    column j of M is S_iᵀ (ᵢX_j* I^c_j S_j) walked from j down to the base.
    """
    _check(chain, q)
    n = chain.shape[0] - 1
    W = np.empty((n, 22))  # per joint: E (9), r (3), composite inertia I^c (10)
    _chain_local(chain, q, W)
    for i in range(n):
        for c in range(10):
            W[i, 12 + c] = chain[i, 13 + c]
    # accumulate composite inertia: I^c_parent += transform(I^c_i)
    for i in range(n - 1, 0, -1):
        _add_transformed_inertia(W, i, i - 1)
    for j in range(n):
        # spatial force F = I^c_j S_j in frame j
        m = W[j, 12]
        hx, hy = W[j, 13], W[j, 14]
        if chain[j, 0] == 0.0:
            # S = (z, 0): F = (Ī z, −h × z) ; h × z = (h_y, −h_x, 0)
            f0, f1, f2 = W[j, 18], W[j, 20], W[j, 21]
            g0, g1, g2 = -hy, hx, 0.0
        else:
            # S = (0, z): F = (h × z, m z)
            f0, f1, f2 = hy, -hx, 0.0
            g0, g1, g2 = 0.0, 0.0, m
        M[j, j] = (f2 if chain[j, 0] == 0.0 else g2) + chain[j, 23]
        k = j
        while k > 0:
            t0 = W[k, 0] * g0 + W[k, 1] * g1 + W[k, 2] * g2
            t1 = W[k, 3] * g0 + W[k, 4] * g1 + W[k, 5] * g2
            t2 = W[k, 6] * g0 + W[k, 7] * g1 + W[k, 8] * g2
            cx, cy, cz = _cross(W[k, 9], W[k, 10], W[k, 11], t0, t1, t2)
            n0 = W[k, 0] * f0 + W[k, 1] * f1 + W[k, 2] * f2 + cx
            n1 = W[k, 3] * f0 + W[k, 4] * f1 + W[k, 5] * f2 + cy
            n2 = W[k, 6] * f0 + W[k, 7] * f1 + W[k, 8] * f2 + cz
            f0, f1, f2 = n0, n1, n2
            g0, g1, g2 = t0, t1, t2
            k -= 1
            val = f2 if chain[k, 0] == 0.0 else g2
            M[k, j] = val
            M[j, k] = val


@kernel(**_JIT)
def _add_transformed_inertia(W, i, parent):
    """W[parent, 12:22] += composite parameters of body i (W[i, 12:22]) in the parent frame.

    x_p = E x + r with E = W[i, 0:9], r = W[i, 9:12]:  m' = m, h' = E h + m r,
    Ī' = E Ī Eᵀ + 2(r·Eh)1 − (Eh)rᵀ − r(Eh)ᵀ + m(|r|²1 − r rᵀ)
    (the transform of :func:`spatial.transform_parameters`), written out in scalars.
    """
    e00, e01, e02 = W[i, 0], W[i, 1], W[i, 2]
    e10, e11, e12 = W[i, 3], W[i, 4], W[i, 5]
    e20, e21, e22 = W[i, 6], W[i, 7], W[i, 8]
    p0, p1, p2 = W[i, 9], W[i, 10], W[i, 11]
    m = W[i, 12]
    h0, h1, h2 = W[i, 13], W[i, 14], W[i, 15]
    ixx, ixy, ixz, iyy, iyz, izz = W[i, 16], W[i, 17], W[i, 18], W[i, 19], W[i, 20], W[i, 21]
    rh0 = e00 * h0 + e01 * h1 + e02 * h2
    rh1 = e10 * h0 + e11 * h1 + e12 * h2
    rh2 = e20 * h0 + e21 * h1 + e22 * h2
    # T = Ī Eᵀ (column c of T = Ī · row c of E)
    t00 = ixx * e00 + ixy * e01 + ixz * e02
    t10 = ixy * e00 + iyy * e01 + iyz * e02
    t20 = ixz * e00 + iyz * e01 + izz * e02
    t01 = ixx * e10 + ixy * e11 + ixz * e12
    t11 = ixy * e10 + iyy * e11 + iyz * e12
    t21 = ixz * e10 + iyz * e11 + izz * e12
    t02 = ixx * e20 + ixy * e21 + ixz * e22
    t12 = ixy * e20 + iyy * e21 + iyz * e22
    t22 = ixz * e20 + iyz * e21 + izz * e22
    pdh2 = 2.0 * (p0 * rh0 + p1 * rh1 + p2 * rh2)
    pp = p0 * p0 + p1 * p1 + p2 * p2
    W[parent, 12] += m
    W[parent, 13] += rh0 + m * p0
    W[parent, 14] += rh1 + m * p1
    W[parent, 15] += rh2 + m * p2
    W[parent, 16] += e00 * t00 + e01 * t10 + e02 * t20 + pdh2 - 2.0 * rh0 * p0 + m * (pp - p0 * p0)
    W[parent, 17] += e00 * t01 + e01 * t11 + e02 * t21 - rh0 * p1 - p0 * rh1 - m * p0 * p1
    W[parent, 18] += e00 * t02 + e01 * t12 + e02 * t22 - rh0 * p2 - p0 * rh2 - m * p0 * p2
    W[parent, 19] += e10 * t01 + e11 * t11 + e12 * t21 + pdh2 - 2.0 * rh1 * p1 + m * (pp - p1 * p1)
    W[parent, 20] += e10 * t02 + e11 * t12 + e12 * t22 - rh1 * p2 - p1 * rh2 - m * p1 * p2
    W[parent, 21] += e20 * t02 + e21 * t12 + e22 * t22 + pdh2 - 2.0 * rh2 * p2 + m * (pp - p2 * p2)


@kernel(**_JIT)
def cholesky_solve(M, b, x):
    """x ← M⁻¹ b for symmetric positive definite M (in-place Cholesky of a copy)."""
    n = M.shape[0]
    L = np.empty((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if s <= 0.0:
                    raise ValueError("inertia matrix is not positive definite")
                L[i, i] = np.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]


@kernel(**_JIT)
def forward_dynamics(chain, q, qd, tau, qdd):
    """qdd ← M⁻¹(τ − V_m q̇ − G − F)   (3.211) via CRBA and Cholesky."""
    _check(chain, q)
    _check(chain, qd)
    _check(chain, tau)
    _check(chain, qdd)
    n = chain.shape[0] - 1
    M = np.empty((n, n))
    crba(chain, q, M)
    h = np.zeros(n)
    zero = np.zeros(n)
    rnea_two_velocity(chain, q, qd, qd, zero, 1.0, h)
    friction(chain, qd, h)
    rhs = np.empty(n)
    for i in range(n):
        rhs[i] = tau[i] - h[i]
    cholesky_solve(M, rhs, qdd)


@kernel(inline="always")
def _motion_to_child(W, i, v, out):
    """out ← X_i v: a motion vector (ω, v) of the parent expressed in joint frame i."""
    cx, cy, cz = _cross(v[0], v[1], v[2], W[i, 9], W[i, 10], W[i, 11])
    t0, t1, t2 = v[3] + cx, v[4] + cy, v[5] + cz
    o0 = W[i, 0] * v[0] + W[i, 3] * v[1] + W[i, 6] * v[2]
    o1 = W[i, 1] * v[0] + W[i, 4] * v[1] + W[i, 7] * v[2]
    o2 = W[i, 2] * v[0] + W[i, 5] * v[1] + W[i, 8] * v[2]
    out[3] = W[i, 0] * t0 + W[i, 3] * t1 + W[i, 6] * t2
    out[4] = W[i, 1] * t0 + W[i, 4] * t1 + W[i, 7] * t2
    out[5] = W[i, 2] * t0 + W[i, 5] * t1 + W[i, 8] * t2
    out[0], out[1], out[2] = o0, o1, o2


@kernel(inline="always")
def _inertia_times(chain, i, v, out):
    """out ← I_i (ω, v) = (Ī ω + h × v, m v − h × ω)."""
    m = chain[i, 13]
    hx, hy, hz = chain[i, 14], chain[i, 15], chain[i, 16]
    cx, cy, cz = _cross(hx, hy, hz, v[3], v[4], v[5])
    out[0] = chain[i, 17] * v[0] + chain[i, 18] * v[1] + chain[i, 19] * v[2] + cx
    out[1] = chain[i, 18] * v[0] + chain[i, 20] * v[1] + chain[i, 21] * v[2] + cy
    out[2] = chain[i, 19] * v[0] + chain[i, 21] * v[1] + chain[i, 22] * v[2] + cz
    cx, cy, cz = _cross(hx, hy, hz, v[0], v[1], v[2])
    out[3] = m * v[3] - cx
    out[4] = m * v[4] - cy
    out[5] = m * v[5] - cz


@kernel(**_JIT)
def coriolis_matrix(chain, q, qd, C):
    """C[:, j] ← V_m(q, q̇) e_j, the Christoffel-form Coriolis/centripetal matrix (3.144).

    Column j is the two-velocity recursion of :func:`rnea_two_velocity` with u = q̇, w = e_j,
    no acceleration or gravity. The joint transforms, the q̇-velocities v_i(u) and momenta
    I_i v_i(u) are computed once and shared by all columns; bodies before joint j carry no
    v(e_j) and no force in column j, so its forward pass starts at body j.
    """
    _check(chain, q)
    _check(chain, qd)
    n = chain.shape[0] - 1
    W = np.empty((n, 18))
    _chain_local(chain, q, W)
    VU = np.empty((n, 6))  # v_i(q̇)
    PU = np.empty((n, 6))  # I_i v_i(q̇)
    v = np.zeros(6)
    for i in range(n):
        _motion_to_child(W, i, v, v)
        if chain[i, 0] == 0.0:
            v[2] += qd[i]
        else:
            v[5] += qd[i]
        for c in range(6):
            VU[i, c] = v[c]
        _inertia_times(chain, i, v, PU[i])
    vw = np.empty(6)
    ac = np.empty(6)
    pw = np.empty(6)
    f = np.empty(6)
    for j in range(n):
        for c in range(6):
            vw[c] = 0.0
            ac[c] = 0.0
        for i in range(n):
            for c in range(6):
                W[i, 12 + c] = 0.0
        for i in range(j, n):
            if i > j:
                _motion_to_child(W, i, vw, vw)
                _motion_to_child(W, i, ac, ac)
            else:
                if chain[j, 0] == 0.0:
                    vw[2] = 1.0
                else:
                    vw[5] = 1.0
            vu = VU[i]
            ui = qd[i]
            wi = 1.0 if i == j else 0.0
            if chain[i, 0] == 0.0:
                ac[0] += 0.5 * (vu[1] * wi + vw[1] * ui)
                ac[1] += 0.5 * (-vu[0] * wi - vw[0] * ui)
                ac[3] += 0.5 * (vu[4] * wi + vw[4] * ui)
                ac[4] += 0.5 * (-vu[3] * wi - vw[3] * ui)
            else:
                ac[3] += 0.5 * (vu[1] * wi + vw[1] * ui)
                ac[4] += 0.5 * (-vu[0] * wi - vw[0] * ui)
            _inertia_times(chain, i, ac, f)
            _inertia_times(chain, i, vw, pw)
            pu = PU[i]
            # ½(v(u) ×f I v(w) + v(w) ×f I v(u)),  (ω, v) ×f (n, f) = (ω × n + v × f, ω × f)
            x1, y1, z1 = _cross(vu[0], vu[1], vu[2], pw[0], pw[1], pw[2])
            x2, y2, z2 = _cross(vu[3], vu[4], vu[5], pw[3], pw[4], pw[5])
            x3, y3, z3 = _cross(vw[0], vw[1], vw[2], pu[0], pu[1], pu[2])
            x4, y4, z4 = _cross(vw[3], vw[4], vw[5], pu[3], pu[4], pu[5])
            W[i, 12] = f[0] + 0.5 * (x1 + x2 + x3 + x4)
            W[i, 13] = f[1] + 0.5 * (y1 + y2 + y3 + y4)
            W[i, 14] = f[2] + 0.5 * (z1 + z2 + z3 + z4)
            x1, y1, z1 = _cross(vu[0], vu[1], vu[2], pw[3], pw[4], pw[5])
            x3, y3, z3 = _cross(vw[0], vw[1], vw[2], pu[3], pu[4], pu[5])
            W[i, 15] = f[3] + 0.5 * (x1 + x3)
            W[i, 16] = f[4] + 0.5 * (y1 + y3)
            W[i, 17] = f[5] + 0.5 * (z1 + z3)
        for i in range(n - 1, -1, -1):
            C[i, j] = W[i, 14] if chain[i, 0] == 0.0 else W[i, 17]
            if i > 0:
                _force_to_parent(W, i)


@kernel(**_JIT_REGRESSOR)
def _body_regressor_apply(m0, m1, m2, m3, m4, m5, K):
    """K (6×10): the map φ ↦ I(φ)·(m_ang, m_lin) = (Ī m_ang + h × m_lin, m m_lin − h × m_ang)."""
    for a in range(6):
        for b in range(10):
            K[a, b] = 0.0
    # angular rows: Ī α  (Ixx, Ixy, Ixz, Iyy, Iyz, Izz at columns 4..9)
    K[0, 4] = m0
    K[0, 5] = m1
    K[0, 6] = m2
    K[1, 5] = m0
    K[1, 7] = m1
    K[1, 8] = m2
    K[2, 6] = m0
    K[2, 8] = m1
    K[2, 9] = m2
    # + h × a : (h_y a_z − h_z a_y, h_z a_x − h_x a_z, h_x a_y − h_y a_x)
    K[0, 2] += m5
    K[0, 3] += -m4
    K[1, 3] += m3
    K[1, 1] += -m5
    K[2, 1] += m4
    K[2, 2] += -m3
    # linear rows: m a − h × α = m a + α × h
    K[3, 0] = m3
    K[4, 0] = m4
    K[5, 0] = m5
    # α × h = (α_y h_z − α_z h_y, α_z h_x − α_x h_z, α_x h_y − α_y h_x)
    K[3, 3] += m1
    K[3, 2] += -m2
    K[4, 1] += m2
    K[4, 3] += -m0
    K[5, 2] += m0
    K[5, 1] += -m1


@kernel(**_JIT_REGRESSOR)
def _regressor_inertial(chain, param_map, q, u, w, acc, Y):
    """Y[:, 13i:13i+10] ← the regressor of link i's inertial parameters (link frame), 0 elsewhere.

    Same recursion as :func:`rnea_two_velocity` (gravity included); the body force is linear in
    φ_i, f_i = A_i φ_i with A_i = K(a_i) + ½(v_i(u) ×f K(v_i(w)) + v_i(w) ×f K(v_i(u))).
    With link-frame parameters φ_joint = L_i φ_link, joint j's row block for body i ≥ j is
    S_jᵀ (ⱼX_i* A_i L_i).
    """
    n = chain.shape[0] - 1
    W = np.empty((n, 12))  # per joint: E (9), r (3)
    _chain_local(chain, q, W)
    vu = np.zeros(6)
    vw = np.zeros(6)
    ac = np.zeros(6)
    ac[3] = -chain[n, 0]
    ac[4] = -chain[n, 1]
    ac[5] = -chain[n, 2]
    Ka = np.empty((6, 10))
    Ku = np.empty((6, 10))
    Kw = np.empty((6, 10))
    A = np.empty((6, 10))
    for col in range(Y.shape[1]):
        for row in range(n):
            Y[row, col] = 0.0
    for i in range(n):
        _motion_to_child(W, i, vu, vu)
        _motion_to_child(W, i, vw, vw)
        _motion_to_child(W, i, ac, ac)
        ui, wi = u[i], w[i]
        if chain[i, 0] == 0.0:
            vu[2] += ui
            vw[2] += wi
            ac[2] += acc[i]
            ac[0] += 0.5 * (vu[1] * wi + vw[1] * ui)
            ac[1] += 0.5 * (-vu[0] * wi - vw[0] * ui)
            ac[3] += 0.5 * (vu[4] * wi + vw[4] * ui)
            ac[4] += 0.5 * (-vu[3] * wi - vw[3] * ui)
        else:
            vu[5] += ui
            vw[5] += wi
            ac[5] += acc[i]
            ac[3] += 0.5 * (vu[1] * wi + vw[1] * ui)
            ac[4] += 0.5 * (-vu[0] * wi - vw[0] * ui)
        _body_regressor_apply(ac[0], ac[1], ac[2], ac[3], ac[4], ac[5], Ka)
        _body_regressor_apply(vu[0], vu[1], vu[2], vu[3], vu[4], vu[5], Ku)
        _body_regressor_apply(vw[0], vw[1], vw[2], vw[3], vw[4], vw[5], Kw)
        for b in range(10):
            # v ×f p = (ω × p_n + v × p_f, ω × p_f)
            x1, y1, z1 = _cross(vu[0], vu[1], vu[2], Kw[0, b], Kw[1, b], Kw[2, b])
            x2, y2, z2 = _cross(vu[3], vu[4], vu[5], Kw[3, b], Kw[4, b], Kw[5, b])
            x3, y3, z3 = _cross(vw[0], vw[1], vw[2], Ku[0, b], Ku[1, b], Ku[2, b])
            x4, y4, z4 = _cross(vw[3], vw[4], vw[5], Ku[3, b], Ku[4, b], Ku[5, b])
            A[0, b] = Ka[0, b] + 0.5 * (x1 + x2 + x3 + x4)
            A[1, b] = Ka[1, b] + 0.5 * (y1 + y2 + y3 + y4)
            A[2, b] = Ka[2, b] + 0.5 * (z1 + z2 + z3 + z4)
            x1, y1, z1 = _cross(vu[0], vu[1], vu[2], Kw[3, b], Kw[4, b], Kw[5, b])
            x3, y3, z3 = _cross(vw[0], vw[1], vw[2], Ku[3, b], Ku[4, b], Ku[5, b])
            A[3, b] = Ka[3, b] + 0.5 * (x1 + x3)
            A[4, b] = Ka[4, b] + 0.5 * (y1 + y3)
            A[5, b] = Ka[5, b] + 0.5 * (z1 + z3)
        # walk the body's force regressor down to the base
        T = A  # transformed in place as it walks towards the base
        j = i
        while True:
            row = 2 if chain[j, 0] == 0.0 else 5
            for b in range(10):  # joint j's row, mapped to link-frame parameters
                acc_b = 0.0
                for c in range(10):
                    acc_b += T[row, c] * param_map[i, c, b]
                Y[j, 13 * i + b] = acc_b
            if j == 0:
                break
            for b in range(10):
                g0 = W[j, 0] * T[3, b] + W[j, 1] * T[4, b] + W[j, 2] * T[5, b]
                g1 = W[j, 3] * T[3, b] + W[j, 4] * T[4, b] + W[j, 5] * T[5, b]
                g2 = W[j, 6] * T[3, b] + W[j, 7] * T[4, b] + W[j, 8] * T[5, b]
                cx, cy, cz = _cross(W[j, 9], W[j, 10], W[j, 11], g0, g1, g2)
                n0 = W[j, 0] * T[0, b] + W[j, 1] * T[1, b] + W[j, 2] * T[2, b] + cx
                n1 = W[j, 3] * T[0, b] + W[j, 4] * T[1, b] + W[j, 5] * T[2, b] + cy
                n2 = W[j, 6] * T[0, b] + W[j, 7] * T[1, b] + W[j, 8] * T[2, b] + cz
                T[0, b], T[1, b], T[2, b] = n0, n1, n2
                T[3, b], T[4, b], T[5, b] = g0, g1, g2
            j -= 1


@kernel(**_JIT)
def jacobian_world(chain, q, J):
    """Geometric Jacobian (6×n) of the tool frame in the world, app. A (A.3.34)–(A.3.36).

    Rows 0–2 linear (J_p), 3–5 angular (J_o). Column i: revolute [z_i × (p − o_i); z_i],
    prismatic [z_i; 0], with z_i, o_i the world axis and origin of joint i.
    """
    _check(chain, q)
    n = chain.shape[0] - 1
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    frames_world(chain, q, Rw, pw)
    p = np.empty(3)
    for a in range(3):
        s = pw[n - 1, a]
        for k in range(3):
            s += Rw[n - 1, a, k] * chain[n, 6 + 4 * k]
        p[a] = s
    for i in range(n):
        zx, zy, zz = Rw[i, 0, 2], Rw[i, 1, 2], Rw[i, 2, 2]
        if chain[i, 0] == 0.0:
            cx, cy, cz = _cross(zx, zy, zz, p[0] - pw[i, 0], p[1] - pw[i, 1], p[2] - pw[i, 2])
            J[0, i], J[1, i], J[2, i] = cx, cy, cz
            J[3, i], J[4, i], J[5, i] = zx, zy, zz
        else:
            J[0, i], J[1, i], J[2, i] = zx, zy, zz
            J[3, i], J[4, i], J[5, i] = 0.0, 0.0, 0.0


@kernel(**_JIT)
def jacobian_dot_world(chain, q, qd, Jd):
    """J̇(q, q̇) (6×n) of :func:`jacobian_world`.

    ż_i = ω_{i−1} × z_i (the axis is fixed in the link before joint i); ȯ_i and ṗ are point
    velocities J_p q̇ of the joints before i; d/dt[z × (p − o)] = ż × (p − o) + z × (ṗ − ȯ).
    """
    _check(chain, q)
    _check(chain, qd)
    n = chain.shape[0] - 1
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    frames_world(chain, q, Rw, pw)
    J = np.empty((6, n))
    jacobian_world(chain, q, J)
    p = np.empty(3)
    for a in range(3):
        s = pw[n - 1, a]
        for k in range(3):
            s += Rw[n - 1, a, k] * chain[n, 6 + 4 * k]
        p[a] = s
    pdot = np.zeros(3)
    for k in range(n):
        for a in range(3):
            pdot[a] += J[a, k] * qd[k]
    om = np.zeros(3)  # angular velocity of the link carrying joint i's axis
    od = np.zeros(3)  # velocity of the point o_i (joint i origin), from joints before i
    for i in range(n):
        # velocity of o_i: sum over j < i of column_j evaluated at point o_i
        for a in range(3):
            od[a] = 0.0
        for j in range(i):
            zx, zy, zz = Rw[j, 0, 2], Rw[j, 1, 2], Rw[j, 2, 2]
            if chain[j, 0] == 0.0:
                cx, cy, cz = _cross(
                    zx, zy, zz, pw[i, 0] - pw[j, 0], pw[i, 1] - pw[j, 1], pw[i, 2] - pw[j, 2]
                )
                od[0] += cx * qd[j]
                od[1] += cy * qd[j]
                od[2] += cz * qd[j]
            else:
                od[0] += zx * qd[j]
                od[1] += zy * qd[j]
                od[2] += zz * qd[j]
        zx, zy, zz = Rw[i, 0, 2], Rw[i, 1, 2], Rw[i, 2, 2]
        dzx, dzy, dzz = _cross(om[0], om[1], om[2], zx, zy, zz)
        if chain[i, 0] == 0.0:
            c1x, c1y, c1z = _cross(dzx, dzy, dzz, p[0] - pw[i, 0], p[1] - pw[i, 1], p[2] - pw[i, 2])
            c2x, c2y, c2z = _cross(zx, zy, zz, pdot[0] - od[0], pdot[1] - od[1], pdot[2] - od[2])
            Jd[0, i], Jd[1, i], Jd[2, i] = c1x + c2x, c1y + c2y, c1z + c2z
            Jd[3, i], Jd[4, i], Jd[5, i] = dzx, dzy, dzz
            om[0] += zx * qd[i]
            om[1] += zy * qd[i]
            om[2] += zz * qd[i]
        else:
            Jd[0, i], Jd[1, i], Jd[2, i] = dzx, dzy, dzz
            Jd[3, i], Jd[4, i], Jd[5, i] = 0.0, 0.0, 0.0


@kernel(**_JIT_REGRESSOR)
def regressor_link_frames(chain, param_map, q, u, w, acc, Y):
    """Y (n, 13n): Y φ = M(q)acc + V_m(q, u)w + G(q) + F(u), φ per link in its own frame.

    Columns 13i … 13i+9 are link i's inertial parameters in the link frame, 13i+10 its
    armature (acc_i in row i), 13i+11 its viscous and 13i+12 its Coulomb coefficient (u_i and
    sgn(u_i) in row i).
    """
    n = chain.shape[0] - 1
    for x in (q, u, w, acc):
        _check(chain, x)
    if Y.shape[0] != n or Y.shape[1] != 13 * n:
        raise ValueError("regressor output has the wrong shape")
    _regressor_inertial(chain, param_map, q, u, w, acc, Y)
    for i in range(n):
        Y[i, 13 * i + 10] = acc[i]
        Y[i, 13 * i + 11] = u[i]
        Y[i, 13 * i + 12] = 1.0 if u[i] > 0.0 else (-1.0 if u[i] < 0.0 else 0.0)


@kernel(**_JIT)
def inverse_dynamics(chain, q, qd, qdd, with_friction, tau):
    """tau ← M q̈ + V_m q̇ + G (+ F(q̇)), checked lengths (the entry point from Python)."""
    _check(chain, q)
    _check(chain, qd)
    _check(chain, qdd)
    _check(chain, tau)
    rnea_two_velocity(chain, q, qd, qd, qdd, 1.0, tau)
    if with_friction:
        friction(chain, qd, tau)


@kernel(**_JIT)
def two_velocity(chain, q, qd, v, a, with_friction, tau):
    """tau ← M a + V_m(q, q̇) v + G (+ F(q̇)), checked lengths."""
    _check(chain, q)
    _check(chain, qd)
    _check(chain, v)
    _check(chain, a)
    _check(chain, tau)
    rnea_two_velocity(chain, q, qd, v, a, 1.0, tau)
    if with_friction:
        friction(chain, qd, tau)


@kernel(**_JIT)
def gravity_torque(chain, q, tau):
    """tau ← G(q), checked lengths.

    Newton–Euler with q̇ = q̈ = 0: every body's spatial acceleration is the base's (0, −g)
    rotated into its frame (no angular part, so no transport term), its force (h × a, m a).
    """
    _check(chain, q)
    _check(chain, tau)
    n = chain.shape[0] - 1
    W = np.empty((n, 18))
    _chain_local(chain, q, W)
    a0, a1, a2 = -chain[n, 0], -chain[n, 1], -chain[n, 2]
    for i in range(n):
        b0 = W[i, 0] * a0 + W[i, 3] * a1 + W[i, 6] * a2
        b1 = W[i, 1] * a0 + W[i, 4] * a1 + W[i, 7] * a2
        b2 = W[i, 2] * a0 + W[i, 5] * a1 + W[i, 8] * a2
        a0, a1, a2 = b0, b1, b2
        m = chain[i, 13]
        cx, cy, cz = _cross(chain[i, 14], chain[i, 15], chain[i, 16], a0, a1, a2)
        W[i, 12], W[i, 13], W[i, 14] = cx, cy, cz
        W[i, 15], W[i, 16], W[i, 17] = m * a0, m * a1, m * a2
    for i in range(n - 1, -1, -1):
        tau[i] = W[i, 14] if chain[i, 0] == 0.0 else W[i, 17]
        if i > 0:
            _force_to_parent(W, i)


@kernel(**_JIT)
def coriolis_torque(chain, q, qd, tau):
    """tau ← V_m(q, q̇) q̇, checked lengths."""
    _check(chain, q)
    _check(chain, qd)
    _check(chain, tau)
    z = np.zeros(q.shape[0])
    rnea_two_velocity(chain, q, qd, qd, z, 0.0, tau)
