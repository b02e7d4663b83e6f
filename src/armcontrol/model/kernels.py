"""Compiled kernels (numba) for kinematics and dynamics of a serial chain in joint frames.

Chain (see ``Robot.kin``): joint frame i = joint frame i−1 · X_i · Z_i(q_i), X_i = (xrot_i, xpos_i),
Z_i a rotation about z (revolute) or translation along z (prismatic). Spatial vectors are split
into 3-vectors (angular, linear), expressed in the body's joint frame at its origin (Featherstone,
*Rigid Body Dynamics Algorithms*, 2008, ch. 5). Inertial parameters per body:
φ = [m, h_x, h_y, h_z, Ixx, Ixy, Ixz, Iyy, Iyz, Izz], h = m·c, inertia about the frame origin.

Everything here is written by hand because no library offers it in a form that can be called
inside a compiled simulation loop: Pinocchio's algorithms are C++ behind Python bindings, and
none of them computes the Christoffel-consistent two-velocity form M(q)a + V_m(q, q̇)v + G(q)
or its regressor, which the passivity-based adaptive controllers (ch. 6) need.

All kernels take the chain arrays explicitly (no Python objects), cache their machine code on
disk and are compiled on first call, not at import.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_JIT = dict(cache=True, fastmath=False, nogil=True)


@njit(inline="always")
def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(**_JIT)
def joint_rotation(xrot, jtype, i, q):
    """E = rotation of joint frame i in frame i−1: xrot_i · Rz(q_i) (revolute) or xrot_i."""
    E = np.empty((3, 3))
    if jtype[i] == 0:
        c, s = np.cos(q), np.sin(q)
        for r in range(3):
            E[r, 0] = xrot[i, r, 0] * c + xrot[i, r, 1] * s
            E[r, 1] = -xrot[i, r, 0] * s + xrot[i, r, 1] * c
            E[r, 2] = xrot[i, r, 2]
    else:
        for r in range(3):
            for k in range(3):
                E[r, k] = xrot[i, r, k]
    return E


@njit(**_JIT)
def _chain_local(jtype, xrot, xpos, q, E, r):
    """Fill E (n,3,3) and r (n,3): each joint frame's rotation and origin in its parent."""
    n = jtype.shape[0]
    for i in range(n):
        if jtype[i] == 0:
            c, s = np.cos(q[i]), np.sin(q[i])
            for a in range(3):
                x0 = xrot[i, a, 0]
                x1 = xrot[i, a, 1]
                E[i, a, 0] = x0 * c + x1 * s
                E[i, a, 1] = -x0 * s + x1 * c
                E[i, a, 2] = xrot[i, a, 2]
                r[i, a] = xpos[i, a]
        else:
            for a in range(3):
                for b in range(3):
                    E[i, a, b] = xrot[i, a, b]
                r[i, a] = xpos[i, a] + xrot[i, a, 2] * q[i]


@njit(**_JIT)
def frames_world(jtype, xrot, xpos, q, Rw, pw):
    """World rotation Rw (n,3,3) and origin pw (n,3) of every joint frame."""
    n = jtype.shape[0]
    E = np.empty((n, 3, 3))
    r = np.empty((n, 3))
    _chain_local(jtype, xrot, xpos, q, E, r)
    for i in range(n):
        if i == 0:
            for a in range(3):
                for b in range(3):
                    Rw[0, a, b] = E[0, a, b]
                pw[0, a] = r[0, a]
        else:
            for a in range(3):
                acc = pw[i - 1, a]
                for k in range(3):
                    acc += Rw[i - 1, a, k] * r[i, k]
                pw[i, a] = acc
                for b in range(3):
                    s = 0.0
                    for k in range(3):
                        s += Rw[i - 1, a, k] * E[i, k, b]
                    Rw[i, a, b] = s


@njit(**_JIT)
def rnea_two_velocity(jtype, xrot, xpos, phi, armature, gravity, q, u, w, acc, gscale, tau):
    """tau ← M(q)·acc + V_m(q, u)·w + gscale·G(q)   (no friction; armature included in M).

    V_m is the Christoffel-form matrix (book (3.142)–(3.144)). The recursion is the Newton–Euler
    algorithm with every velocity product replaced by its symmetric bilinear part
    (polarisation): a_i = X_i a_{i−1} + S_i acc_i + ½(v_i(u) ×ₘ S_i w_i + v_i(w) ×ₘ S_i u_i),
    f_i = I_i a_i + ½(v_i(u) ×f I_i v_i(w) + v_i(w) ×f I_i v_i(u)). Since h(x) = V_m(q, x)x is a
    quadratic form, its polarisation ½[h(u+w) − h(u) − h(w)] = Σ_ij Γ_ijk u_i w_j is exactly
    V_m(q, u)w with Christoffel symbols Γ, which this computes in one pass. With u = w = q̇ it is
    the ordinary inverse dynamics.
    """
    n = jtype.shape[0]
    E = np.empty((n, 3, 3))
    r = np.empty((n, 3))
    F = np.empty((n, 6))
    _chain_local(jtype, xrot, xpos, q, E, r)
    # parent (world): zero velocity, acceleration −gscale·g (gravity as a base acceleration)
    wu0 = wu1 = wu2 = 0.0
    vu0 = vu1 = vu2 = 0.0
    ww0 = ww1 = ww2 = 0.0
    vw0 = vw1 = vw2 = 0.0
    al0 = al1 = al2 = 0.0
    a0 = -gscale * gravity[0]
    a1 = -gscale * gravity[1]
    a2 = -gscale * gravity[2]
    for i in range(n):
        # transform parent motion vectors into frame i: ω' = Eᵀω, v' = Eᵀ(v + ω × r)
        rx, ry, rz = r[i, 0], r[i, 1], r[i, 2]
        cx, cy, cz = _cross(wu0, wu1, wu2, rx, ry, rz)
        tu0, tu1, tu2 = vu0 + cx, vu1 + cy, vu2 + cz
        cx, cy, cz = _cross(ww0, ww1, ww2, rx, ry, rz)
        tw0, tw1, tw2 = vw0 + cx, vw1 + cy, vw2 + cz
        cx, cy, cz = _cross(al0, al1, al2, rx, ry, rz)
        ta0, ta1, ta2 = a0 + cx, a1 + cy, a2 + cz
        e = E[i]
        nwu0 = e[0, 0] * wu0 + e[1, 0] * wu1 + e[2, 0] * wu2
        nwu1 = e[0, 1] * wu0 + e[1, 1] * wu1 + e[2, 1] * wu2
        nwu2 = e[0, 2] * wu0 + e[1, 2] * wu1 + e[2, 2] * wu2
        nvu0 = e[0, 0] * tu0 + e[1, 0] * tu1 + e[2, 0] * tu2
        nvu1 = e[0, 1] * tu0 + e[1, 1] * tu1 + e[2, 1] * tu2
        nvu2 = e[0, 2] * tu0 + e[1, 2] * tu1 + e[2, 2] * tu2
        nww0 = e[0, 0] * ww0 + e[1, 0] * ww1 + e[2, 0] * ww2
        nww1 = e[0, 1] * ww0 + e[1, 1] * ww1 + e[2, 1] * ww2
        nww2 = e[0, 2] * ww0 + e[1, 2] * ww1 + e[2, 2] * ww2
        nvw0 = e[0, 0] * tw0 + e[1, 0] * tw1 + e[2, 0] * tw2
        nvw1 = e[0, 1] * tw0 + e[1, 1] * tw1 + e[2, 1] * tw2
        nvw2 = e[0, 2] * tw0 + e[1, 2] * tw1 + e[2, 2] * tw2
        nal0 = e[0, 0] * al0 + e[1, 0] * al1 + e[2, 0] * al2
        nal1 = e[0, 1] * al0 + e[1, 1] * al1 + e[2, 1] * al2
        nal2 = e[0, 2] * al0 + e[1, 2] * al1 + e[2, 2] * al2
        na0 = e[0, 0] * ta0 + e[1, 0] * ta1 + e[2, 0] * ta2
        na1 = e[0, 1] * ta0 + e[1, 1] * ta1 + e[2, 1] * ta2
        na2 = e[0, 2] * ta0 + e[1, 2] * ta1 + e[2, 2] * ta2
        ui, wi = u[i], w[i]
        if jtype[i] == 0:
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
        m = phi[i, 0]
        hx, hy, hz = phi[i, 1], phi[i, 2], phi[i, 3]
        ixx, ixy, ixz = phi[i, 4], phi[i, 5], phi[i, 6]
        iyy, iyz, izz = phi[i, 7], phi[i, 8], phi[i, 9]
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
        F[i, 0], F[i, 1], F[i, 2] = fn0, fn1, fn2
        F[i, 3], F[i, 4], F[i, 5] = ff0, ff1, ff2
        wu0, wu1, wu2 = nwu0, nwu1, nwu2
        vu0, vu1, vu2 = nvu0, nvu1, nvu2
        ww0, ww1, ww2 = nww0, nww1, nww2
        vw0, vw1, vw2 = nvw0, nvw1, nvw2
        al0, al1, al2 = nal0, nal1, nal2
        a0, a1, a2 = na0, na1, na2
    for i in range(n - 1, -1, -1):
        if jtype[i] == 0:
            tau[i] = F[i, 2] + armature[i] * acc[i]
        else:
            tau[i] = F[i, 5] + armature[i] * acc[i]
        if i > 0:
            e = E[i]
            # f_parent += E f; n_parent += E n + r × (E f)
            g0 = e[0, 0] * F[i, 3] + e[0, 1] * F[i, 4] + e[0, 2] * F[i, 5]
            g1 = e[1, 0] * F[i, 3] + e[1, 1] * F[i, 4] + e[1, 2] * F[i, 5]
            g2 = e[2, 0] * F[i, 3] + e[2, 1] * F[i, 4] + e[2, 2] * F[i, 5]
            cx, cy, cz = _cross(r[i, 0], r[i, 1], r[i, 2], g0, g1, g2)
            F[i - 1, 0] += e[0, 0] * F[i, 0] + e[0, 1] * F[i, 1] + e[0, 2] * F[i, 2] + cx
            F[i - 1, 1] += e[1, 0] * F[i, 0] + e[1, 1] * F[i, 1] + e[1, 2] * F[i, 2] + cy
            F[i - 1, 2] += e[2, 0] * F[i, 0] + e[2, 1] * F[i, 1] + e[2, 2] * F[i, 2] + cz
            F[i - 1, 3] += g0
            F[i - 1, 4] += g1
            F[i - 1, 5] += g2


@njit(**_JIT)
def friction(viscous, coulomb, qd, out):
    """out += F(q̇) = F_v q̇ + F_d sgn(q̇)   (3.150)–(3.152), sgn(0) = 0."""
    for i in range(qd.shape[0]):
        s = 0.0
        if qd[i] > 0.0:
            s = 1.0
        elif qd[i] < 0.0:
            s = -1.0
        out[i] += viscous[i] * qd[i] + coulomb[i] * s


@njit(**_JIT)
def crba(jtype, xrot, xpos, phi, armature, q, M):
    """Joint-space inertia M(q) by the composite-rigid-body algorithm (Featherstone table 6.2).

    Composite inertias are accumulated as 10-parameter vectors transformed to the parent frame;
    column j of M is S_iᵀ (ᵢX_j* I^c_j S_j) walked from j down to the base.
    """
    n = jtype.shape[0]
    E = np.empty((n, 3, 3))
    r = np.empty((n, 3))
    _chain_local(jtype, xrot, xpos, q, E, r)
    Ic = phi.copy()
    # accumulate composite inertia: Ic[parent] += transform(Ic[i])
    for i in range(n - 1, 0, -1):
        _add_transformed_inertia(Ic, i, E[i], r[i], i - 1)
    for j in range(n):
        # spatial force F = I^c_j S_j in frame j
        m = Ic[j, 0]
        hx, hy = Ic[j, 1], Ic[j, 2]
        if jtype[j] == 0:
            # S = (z, 0): F = (Ī z, −h × z) ; h × z = (h_y, −h_x, 0)
            f0, f1, f2 = Ic[j, 6], Ic[j, 8], Ic[j, 9]
            g0, g1, g2 = -hy, hx, 0.0
        else:
            # S = (0, z): F = (h × z, m z)
            f0, f1, f2 = hy, -hx, 0.0
            g0, g1, g2 = 0.0, 0.0, m
        M[j, j] = (f2 if jtype[j] == 0 else g2) + armature[j]
        k = j
        while k > 0:
            e = E[k]
            t0 = e[0, 0] * g0 + e[0, 1] * g1 + e[0, 2] * g2
            t1 = e[1, 0] * g0 + e[1, 1] * g1 + e[1, 2] * g2
            t2 = e[2, 0] * g0 + e[2, 1] * g1 + e[2, 2] * g2
            cx, cy, cz = _cross(r[k, 0], r[k, 1], r[k, 2], t0, t1, t2)
            n0 = e[0, 0] * f0 + e[0, 1] * f1 + e[0, 2] * f2 + cx
            n1 = e[1, 0] * f0 + e[1, 1] * f1 + e[1, 2] * f2 + cy
            n2 = e[2, 0] * f0 + e[2, 1] * f1 + e[2, 2] * f2 + cz
            f0, f1, f2 = n0, n1, n2
            g0, g1, g2 = t0, t1, t2
            k -= 1
            val = f2 if jtype[k] == 0 else g2
            M[k, j] = val
            M[j, k] = val


@njit(**_JIT)
def _add_transformed_inertia(Ic, i, e, r, parent):
    """Ic[parent] += parameters of body i expressed in the parent frame (x_p = E x + r)."""
    m = Ic[i, 0]
    h0, h1, h2 = Ic[i, 1], Ic[i, 2], Ic[i, 3]
    I = np.empty((3, 3))
    I[0, 0], I[0, 1], I[0, 2] = Ic[i, 4], Ic[i, 5], Ic[i, 6]
    I[1, 0], I[1, 1], I[1, 2] = Ic[i, 5], Ic[i, 7], Ic[i, 8]
    I[2, 0], I[2, 1], I[2, 2] = Ic[i, 6], Ic[i, 8], Ic[i, 9]
    # rotated h and I
    rh0 = e[0, 0] * h0 + e[0, 1] * h1 + e[0, 2] * h2
    rh1 = e[1, 0] * h0 + e[1, 1] * h1 + e[1, 2] * h2
    rh2 = e[2, 0] * h0 + e[2, 1] * h1 + e[2, 2] * h2
    EI = np.empty((3, 3))
    for a in range(3):
        for b in range(3):
            s = 0.0
            for k in range(3):
                s += e[a, k] * I[k, b]
            EI[a, b] = s
    RIR = np.empty((3, 3))
    for a in range(3):
        for b in range(3):
            s = 0.0
            for k in range(3):
                s += EI[a, k] * e[b, k]
            RIR[a, b] = s
    p0, p1, p2 = r[0], r[1], r[2]
    pdh = p0 * rh0 + p1 * rh1 + p2 * rh2
    pp = p0 * p0 + p1 * p1 + p2 * p2
    pv = (p0, p1, p2)
    hv = (rh0, rh1, rh2)
    out = np.empty((3, 3))
    for a in range(3):
        for b in range(3):
            d = 1.0 if a == b else 0.0
            out[a, b] = (
                RIR[a, b]
                + 2.0 * pdh * d
                - hv[a] * pv[b]
                - pv[a] * hv[b]
                + m * (pp * d - pv[a] * pv[b])
            )
    Ic[parent, 0] += m
    Ic[parent, 1] += rh0 + m * p0
    Ic[parent, 2] += rh1 + m * p1
    Ic[parent, 3] += rh2 + m * p2
    Ic[parent, 4] += out[0, 0]
    Ic[parent, 5] += out[0, 1]
    Ic[parent, 6] += out[0, 2]
    Ic[parent, 7] += out[1, 1]
    Ic[parent, 8] += out[1, 2]
    Ic[parent, 9] += out[2, 2]


@njit(**_JIT)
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


@njit(**_JIT)
def forward_dynamics(jtype, xrot, xpos, phi, armature, gravity, viscous, coulomb, q, qd, tau, qdd):
    """qdd ← M⁻¹(τ − V_m q̇ − G − F)   (3.211) via CRBA and Cholesky."""
    n = jtype.shape[0]
    M = np.empty((n, n))
    crba(jtype, xrot, xpos, phi, armature, q, M)
    h = np.zeros(n)
    zero = np.zeros(n)
    rnea_two_velocity(jtype, xrot, xpos, phi, armature, gravity, q, qd, qd, zero, 1.0, h)
    friction(viscous, coulomb, qd, h)
    rhs = np.empty(n)
    for i in range(n):
        rhs[i] = tau[i] - h[i]
    cholesky_solve(M, rhs, qdd)


@njit(**_JIT)
def coriolis_matrix(jtype, xrot, xpos, phi, armature, gravity, q, qd, C):
    """C[:, j] ← V_m(q, q̇) e_j, the Christoffel-form Coriolis/centripetal matrix (3.144)."""
    n = jtype.shape[0]
    zero = np.zeros(n)
    ej = np.zeros(n)
    col = np.empty(n)
    for j in range(n):
        ej[j] = 1.0
        rnea_two_velocity(jtype, xrot, xpos, phi, armature, gravity, q, qd, ej, zero, 0.0, col)
        for i in range(n):
            C[i, j] = col[i]
        ej[j] = 0.0


@njit(**_JIT)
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


@njit(**_JIT)
def regressor_two_velocity(jtype, xrot, xpos, gravity, q, u, w, acc, gscale, Y):
    """Y (n, 10n) with Y φ_joint = M(q)acc + V_m(q, u)w + gscale·G(q), φ in joint frames.

    Same recursion as :func:`rnea_two_velocity`; the body force is linear in φ_i,
    f_i = A_i φ_i with A_i = K(a_i) + ½(v_i(u) ×f K(v_i(w)) + v_i(w) ×f K(v_i(u))), and joint j's
    row block for body i ≥ j is S_jᵀ (ⱼX_i* A_i).
    """
    n = jtype.shape[0]
    E = np.empty((n, 3, 3))
    r = np.empty((n, 3))
    _chain_local(jtype, xrot, xpos, q, E, r)
    vu = np.zeros(6)
    vw = np.zeros(6)
    ac = np.zeros(6)
    ac[3] = -gscale * gravity[0]
    ac[4] = -gscale * gravity[1]
    ac[5] = -gscale * gravity[2]
    Ka = np.empty((6, 10))
    Ku = np.empty((6, 10))
    Kw = np.empty((6, 10))
    A = np.empty((6, 10))
    T = np.empty((6, 10))
    for col in range(Y.shape[1]):
        for row in range(n):
            Y[row, col] = 0.0
    for i in range(n):
        e = E[i]
        rx, ry, rz = r[i, 0], r[i, 1], r[i, 2]
        for vec in (vu, vw, ac):
            cx, cy, cz = _cross(vec[0], vec[1], vec[2], rx, ry, rz)
            t0, t1, t2 = vec[3] + cx, vec[4] + cy, vec[5] + cz
            o0 = e[0, 0] * vec[0] + e[1, 0] * vec[1] + e[2, 0] * vec[2]
            o1 = e[0, 1] * vec[0] + e[1, 1] * vec[1] + e[2, 1] * vec[2]
            o2 = e[0, 2] * vec[0] + e[1, 2] * vec[1] + e[2, 2] * vec[2]
            vec[0], vec[1], vec[2] = o0, o1, o2
            vec[3] = e[0, 0] * t0 + e[1, 0] * t1 + e[2, 0] * t2
            vec[4] = e[0, 1] * t0 + e[1, 1] * t1 + e[2, 1] * t2
            vec[5] = e[0, 2] * t0 + e[1, 2] * t1 + e[2, 2] * t2
        ui, wi = u[i], w[i]
        if jtype[i] == 0:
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
        for a in range(6):
            for b in range(10):
                T[a, b] = A[a, b]
        j = i
        while True:
            row = 2 if jtype[j] == 0 else 5
            for b in range(10):
                Y[j, 10 * i + b] = T[row, b]
            if j == 0:
                break
            ej = E[j]
            for b in range(10):
                g0 = ej[0, 0] * T[3, b] + ej[0, 1] * T[4, b] + ej[0, 2] * T[5, b]
                g1 = ej[1, 0] * T[3, b] + ej[1, 1] * T[4, b] + ej[1, 2] * T[5, b]
                g2 = ej[2, 0] * T[3, b] + ej[2, 1] * T[4, b] + ej[2, 2] * T[5, b]
                cx, cy, cz = _cross(r[j, 0], r[j, 1], r[j, 2], g0, g1, g2)
                n0 = ej[0, 0] * T[0, b] + ej[0, 1] * T[1, b] + ej[0, 2] * T[2, b] + cx
                n1 = ej[1, 0] * T[0, b] + ej[1, 1] * T[1, b] + ej[1, 2] * T[2, b] + cy
                n2 = ej[2, 0] * T[0, b] + ej[2, 1] * T[1, b] + ej[2, 2] * T[2, b] + cz
                T[0, b], T[1, b], T[2, b] = n0, n1, n2
                T[3, b], T[4, b], T[5, b] = g0, g1, g2
            j -= 1


@njit(**_JIT)
def jacobian_world(jtype, xrot, xpos, tool, q, J):
    """Geometric Jacobian (6×n) of the tool frame in the world, app. A (A.3.34)–(A.3.36).

    Rows 0–2 linear (J_p), 3–5 angular (J_o). Column i: revolute [z_i × (p − o_i); z_i],
    prismatic [z_i; 0], with z_i, o_i the world axis and origin of joint i.
    """
    n = jtype.shape[0]
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    frames_world(jtype, xrot, xpos, q, Rw, pw)
    p = np.empty(3)
    for a in range(3):
        s = pw[n - 1, a]
        for k in range(3):
            s += Rw[n - 1, a, k] * tool[k, 3]
        p[a] = s
    for i in range(n):
        zx, zy, zz = Rw[i, 0, 2], Rw[i, 1, 2], Rw[i, 2, 2]
        if jtype[i] == 0:
            cx, cy, cz = _cross(zx, zy, zz, p[0] - pw[i, 0], p[1] - pw[i, 1], p[2] - pw[i, 2])
            J[0, i], J[1, i], J[2, i] = cx, cy, cz
            J[3, i], J[4, i], J[5, i] = zx, zy, zz
        else:
            J[0, i], J[1, i], J[2, i] = zx, zy, zz
            J[3, i], J[4, i], J[5, i] = 0.0, 0.0, 0.0


@njit(**_JIT)
def jacobian_dot_world(jtype, xrot, xpos, tool, q, qd, Jd):
    """J̇(q, q̇) (6×n) of :func:`jacobian_world`.

    ż_i = ω_{i−1} × z_i (the axis is fixed in the link before joint i); ȯ_i and ṗ are point
    velocities J_p q̇ of the joints before i; d/dt[z × (p − o)] = ż × (p − o) + z × (ṗ − ȯ).
    """
    n = jtype.shape[0]
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    frames_world(jtype, xrot, xpos, q, Rw, pw)
    J = np.empty((6, n))
    jacobian_world(jtype, xrot, xpos, tool, q, J)
    p = np.empty(3)
    for a in range(3):
        s = pw[n - 1, a]
        for k in range(3):
            s += Rw[n - 1, a, k] * tool[k, 3]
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
            if jtype[j] == 0:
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
        if jtype[i] == 0:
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


@njit(**_JIT)
def regressor_link_frames(jtype, xrot, xpos, gravity, param_map, q, u, w, acc, gscale, Y):
    """Y (n, 13n): Y φ = M(q)acc + V_m(q, u)w + gscale·G(q) + F(u), φ per link in its own frame.

    Columns 13i … 13i+9 are link i's inertial parameters in the link frame (the joint-frame
    regressor times the constant map ``param_map[i]``), 13i+10 its armature (acc_i in row i),
    13i+11 its viscous and 13i+12 its Coulomb coefficient (u_i and sgn(u_i) in row i).
    """
    n = jtype.shape[0]
    Yj = np.empty((n, 10 * n))
    regressor_two_velocity(jtype, xrot, xpos, gravity, q, u, w, acc, gscale, Yj)
    for row in range(n):
        for i in range(n):
            base = 13 * i
            if row > i:  # body i exerts no torque on joints beyond it
                for b in range(13):
                    Y[row, base + b] = 0.0
                continue
            for b in range(10):
                s = 0.0
                for c in range(10):
                    s += Yj[row, 10 * i + c] * param_map[i, c, b]
                Y[row, base + b] = s
            Y[row, base + 10] = 0.0
            Y[row, base + 11] = 0.0
            Y[row, base + 12] = 0.0
    for i in range(n):
        Y[i, 13 * i + 10] = acc[i]
        Y[i, 13 * i + 11] = u[i]
        Y[i, 13 * i + 12] = 1.0 if u[i] > 0.0 else (-1.0 if u[i] < 0.0 else 0.0)
