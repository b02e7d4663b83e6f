"""Time derivatives of the rigid-arm dynamics along a motion: Newton–Euler in Taylor arithmetic.

The corrective controllers of §7.4 need u̇_L (RLED, (7.123)) and ü_L (RLFJ, (7.152)–(7.155))
of the computed-torque signal u_L = M(q)a + V_m(q, q̇)q̇ + G(q) + F(q̇) (7.108) along the arm's
motion, without measuring q̈ or q⃛ (the book eliminates them with the model). This module
computes those derivatives exactly (to round-off), not by finite differences: the
Newton–Euler recursion of :func:`armcontrol.model.kernels.rnea_two_velocity` is evaluated on
truncated Taylor polynomials (Taylor-mode automatic differentiation; Griewank & Walther,
*Evaluating Derivatives*, 2nd ed., 2008, ch. 13). Each scalar x(t₀ + s) of the recursion is
carried as its coefficients x₀ … x_K of s⁰ … s^K; sums are coefficientwise, products are
Cauchy products (xy)_k = Σ_j x_j y_{k−j}, and cos/sin of a joint angle follow the recurrences

    k s_k = Σ_{j=1..k} j q_j c_{k−j},   k c_k = −Σ_{j=1..k} j q_j s_{k−j}   (s = sin q, c = cos q).

Given the coefficients of q(t), q̇(t) and a(t) (the caller makes them consistent:
q-jet [q, q̇, q̈/2], q̇-jet [q̇, q̈, q⃛/2]), the output coefficients are τ₀ = τ, τ₁ = τ̇,
τ₂ = τ̈/2 of τ(t) = M(q)a + V_m(q, q̇)q̇ + G(q) (+ armature·a, + F(q̇)). Viscous friction is
linear and differentiated exactly; a Coulomb term F_c sgn(q̇) is constant between velocity
reversals, so only its value enters (its derivative is 0 there and undefined at a reversal).

Written by hand: no library offers a Taylor-mode Newton–Euler callable inside a numba kernel
(Pinocchio's ``computeRNEADerivatives`` gives partial derivatives, in C++ behind Python).
"""

from __future__ import annotations

import numpy as np

from ...jit import kernel
from ...model import kernels as mk


@kernel
def _cauchy(x, y, k):
    """(x y)_k = Σ_{j ≤ k} x_j y_{k−j}: coefficient k of the product of two jets."""
    s = 0.0
    for j in range(k + 1):
        s += x[j] * y[k - j]
    return s


@kernel
def _cross_jet(a, b, out):
    """out ← a × b for 3-vectors of jets (arrays (3, K+1))."""
    for k in range(out.shape[1]):
        out[0, k] = _cauchy(a[1], b[2], k) - _cauchy(a[2], b[1], k)
        out[1, k] = _cauchy(a[2], b[0], k) - _cauchy(a[0], b[2], k)
        out[2, k] = _cauchy(a[0], b[1], k) - _cauchy(a[1], b[0], k)


@kernel
def _rot_t_jet(e, x, out):
    """out ← Eᵀ x: E a rotation jet (9, K+1), row-major; x, out (3, K+1)."""
    for c in range(3):
        for k in range(out.shape[1]):
            s = 0.0
            for m in range(3):
                s += _cauchy(e[3 * m + c], x[m], k)
            out[c, k] = s


@kernel
def _rot_jet(e, x, out):
    """out ← E x (see :func:`_rot_t_jet`)."""
    for c in range(3):
        for k in range(out.shape[1]):
            s = 0.0
            for m in range(3):
                s += _cauchy(e[3 * c + m], x[m], k)
            out[c, k] = s


@kernel
def _inertia_times_jet(chain, i, w, v, n_out, f_out):
    """(n, f) ← I(φ_i)(ω, v) = (Ī ω + h × v, m v − h × ω); φ_i constant, so coefficientwise."""
    p = mk.PHI
    m = chain[i, p + mk.MASS]
    hx, hy, hz = chain[i, p + mk.HX], chain[i, p + mk.HY], chain[i, p + mk.HZ]
    ixx, ixy, ixz = chain[i, p + mk.IXX], chain[i, p + mk.IXY], chain[i, p + mk.IXZ]
    iyy, iyz, izz = chain[i, p + mk.IYY], chain[i, p + mk.IYZ], chain[i, p + mk.IZZ]
    for k in range(w.shape[1]):
        w0, w1, w2 = w[0, k], w[1, k], w[2, k]
        v0, v1, v2 = v[0, k], v[1, k], v[2, k]
        n_out[0, k] = ixx * w0 + ixy * w1 + ixz * w2 + hy * v2 - hz * v1
        n_out[1, k] = ixy * w0 + iyy * w1 + iyz * w2 + hz * v0 - hx * v2
        n_out[2, k] = ixz * w0 + iyz * w1 + izz * w2 + hx * v1 - hy * v0
        f_out[0, k] = m * v0 - (hy * w2 - hz * w1)
        f_out[1, k] = m * v1 - (hz * w0 - hx * w2)
        f_out[2, k] = m * v2 - (hx * w1 - hy * w0)


@kernel
def rnea_taylor(chain, qj, vj, aj, gscale, with_friction, out):
    """out[i, k] ← coefficient k of τ_i(t) = [M(q)a + V_m(q, q̇)q̇ + gscale·G(q) (+ F(q̇))]_i.

    ``qj``, ``vj``, ``aj`` (n, K+1): the Taylor coefficients of q(t), q̇(t), a(t) about the
    current instant (armature included in M, as :func:`~armcontrol.model.kernels.crba`).
    Coefficient 0 is :func:`~armcontrol.model.kernels.rnea_two_velocity` with u = w = q̇;
    coefficient k is τ⁽ᵏ⁾/k!. The recursion is Featherstone's RNEA in joint frames
    (``model/kernels.py``), every scalar a jet.
    """
    n = chain.shape[0] - 1
    kk = qj.shape[1]
    E = np.zeros((n, 9, kk))
    R = np.zeros((n, 3, kk))
    c = np.zeros(kk)
    s = np.zeros(kk)
    # joint transforms as jets: E_i = X_rot Rz(q_i), r_i = X_pos (revolute); E_i = X_rot,
    # r_i = X_pos + q_i X_rot e_z (prismatic)
    for i in range(n):
        if chain[i, mk.TYPE] == mk.REVOLUTE:
            c[0], s[0] = np.cos(qj[i, 0]), np.sin(qj[i, 0])
            for k in range(1, kk):
                sc, ss = 0.0, 0.0
                for j in range(1, k + 1):
                    sc += j * qj[i, j] * s[k - j]
                    ss += j * qj[i, j] * c[k - j]
                c[k], s[k] = -sc / k, ss / k
            for a in range(3):
                x0 = chain[i, mk.ROT + 3 * a]
                x1 = chain[i, mk.ROT + 3 * a + 1]
                for k in range(kk):
                    E[i, 3 * a, k] = x0 * c[k] + x1 * s[k]
                    E[i, 3 * a + 1, k] = -x0 * s[k] + x1 * c[k]
                E[i, 3 * a + 2, 0] = chain[i, mk.ROT + 3 * a + 2]
                R[i, a, 0] = chain[i, mk.POS + a]
        else:
            for a in range(3):
                for b in range(3):
                    E[i, 3 * a + b, 0] = chain[i, mk.ROT + 3 * a + b]
                R[i, a, 0] = chain[i, mk.POS + a]
                for k in range(kk):
                    R[i, a, k] += chain[i, mk.ROT + 3 * a + 2] * qj[i, k]
    # forward pass: velocity (ω, v) and acceleration (α, a) of every body, in its frame
    w = np.zeros((3, kk))
    v = np.zeros((3, kk))
    al = np.zeros((3, kk))
    ac = np.zeros((3, kk))
    for a in range(3):
        ac[a, 0] = -gscale * chain[n, mk.GRAVITY + a]  # gravity as a base acceleration
    tmp = np.zeros((3, kk))
    cr = np.zeros((3, kk))
    nw = np.zeros((3, kk))
    nv = np.zeros((3, kk))
    nal = np.zeros((3, kk))
    nac = np.zeros((3, kk))
    pn = np.zeros((3, kk))
    pf = np.zeros((3, kk))
    fn = np.zeros((3, kk))
    ff = np.zeros((3, kk))
    F = np.zeros((n, 6, kk))
    for i in range(n):
        e, r = E[i], R[i]
        # ⁱX_{i−1}: (ω, v) → (Eᵀω, Eᵀ(v + ω × r)), the same for (α, a)
        _rot_t_jet(e, w, nw)
        _cross_jet(w, r, cr)
        tmp[:, :] = v + cr
        _rot_t_jet(e, tmp, nv)
        _rot_t_jet(e, al, nal)
        _cross_jet(al, r, cr)
        tmp[:, :] = ac + cr
        _rot_t_jet(e, tmp, nac)
        qd = vj[i]
        for k in range(kk):
            if chain[i, mk.TYPE] == mk.REVOLUTE:
                # S = (z, 0): ω += z q̇, α += z a_i + ω × z q̇, a += v × z q̇
                nw[2, k] += qd[k]
                nal[2, k] += aj[i, k]
                nal[0, k] += _cauchy(nw[1], qd, k)
                nal[1, k] -= _cauchy(nw[0], qd, k)
                nac[0, k] += _cauchy(nv[1], qd, k)
                nac[1, k] -= _cauchy(nv[0], qd, k)
            else:
                # S = (0, z): v += z q̇, a += z a_i + ω × z q̇
                nv[2, k] += qd[k]
                nac[2, k] += aj[i, k]
                nac[0, k] += _cauchy(nw[1], qd, k)
                nac[1, k] -= _cauchy(nw[0], qd, k)
        # f = I (α, a) + (ω, v) ×f I (ω, v),  (ω, v) ×f (n, f) = (ω × n + v × f, ω × f)
        _inertia_times_jet(chain, i, nal, nac, fn, ff)
        _inertia_times_jet(chain, i, nw, nv, pn, pf)
        _cross_jet(nw, pn, cr)
        fn += cr
        _cross_jet(nv, pf, cr)
        fn += cr
        _cross_jet(nw, pf, cr)
        ff += cr
        F[i, 0:3, :] = fn
        F[i, 3:6, :] = ff
        w[:, :] = nw
        v[:, :] = nv
        al[:, :] = nal
        ac[:, :] = nac
    # backward pass: τ_i = S_iᵀ f_i (+ armature a_i), f_{i−1} += ⁱX_{i−1}ᵀ f_i
    for i in range(n - 1, -1, -1):
        col = 2 if chain[i, mk.TYPE] == mk.REVOLUTE else 5
        for k in range(kk):
            out[i, k] = F[i, col, k] + chain[i, mk.ARMATURE] * aj[i, k]
        if with_friction:
            for k in range(kk):
                out[i, k] += chain[i, mk.VISCOUS] * vj[i, k]
            sgn = 1.0 if vj[i, 0] > 0.0 else (-1.0 if vj[i, 0] < 0.0 else 0.0)
            out[i, 0] += chain[i, mk.COULOMB] * sgn
        if i > 0:
            # (n, f) → (E n + r × E f, E f) in frame i−1
            _rot_jet(E[i], F[i, 3:6, :], pf)
            _rot_jet(E[i], F[i, 0:3, :], pn)
            _cross_jet(R[i], pf, cr)
            for a in range(3):
                for k in range(kk):
                    F[i - 1, a, k] += pn[a, k] + cr[a, k]
                    F[i - 1, 3 + a, k] += pf[a, k]


def torque_derivatives(chain, motion, acc, with_friction: bool = True) -> np.ndarray:
    """[τ, τ̇, …, τ⁽ᴷ⁾] of τ(t) = M(q)a + V_m(q, q̇)q̇ + G(q) (+ F(q̇)) along a motion.

    ``motion`` = (q, q̇, …, q⁽ᴷ⁺¹⁾) and ``acc`` = (a, ȧ, …, a⁽ᴷ⁾) at the instant (each (n,));
    returns the (K + 1, n) time derivatives (not Taylor coefficients). The Python entry point
    of :func:`rnea_taylor`.
    """
    from math import factorial

    chain = np.ascontiguousarray(chain, dtype=float)
    order = len(acc) - 1
    if order < 0 or len(motion) < order + 2:
        raise ValueError(
            f"derivatives up to order {order} need q … q^({order + 1}), got {len(motion)} "
            "arrays of the motion"
        )
    n = chain.shape[0] - 1
    qj = np.zeros((n, order + 1))
    vj = np.zeros((n, order + 1))
    aj = np.zeros((n, order + 1))
    for k in range(order + 1):
        qj[:, k] = np.asarray(motion[k], dtype=float) / factorial(k)
        vj[:, k] = np.asarray(motion[k + 1], dtype=float) / factorial(k)
        aj[:, k] = np.asarray(acc[k], dtype=float) / factorial(k)
    out = np.zeros((n, order + 1))
    rnea_taylor(chain, qj, vj, aj, 1.0, bool(with_friction), out)
    return np.array([out[:, k] * factorial(k) for k in range(order + 1)])


__all__ = ["rnea_taylor", "torque_derivatives"]
