"""Compiled kernels (numba) for kinematics and dynamics of a serial chain in joint frames.

Chain (see ``Robot.kin``): joint frame i = joint frame i−1 · X_i · Z_i(q_i), X_i fixed, Z_i a
rotation about z (revolute) or translation along z (prismatic). Spatial vectors are split into
3-vectors (angular, linear), expressed in the body's joint frame at its origin (Featherstone,
*Rigid Body Dynamics Algorithms*, 2008, ch. 5). Inertial parameters per body:
φ = [m, h_x, h_y, h_z, Ixx, Ixy, Ixz, Iyy, Iyz, Izz], h = m·c, inertia about the frame origin.

The whole model is one float array ``chain`` of shape (n+1, 26), so a call from Python unboxes
few arguments. Row i < n (joint i): [type (0 R, 1 P), X_i rotation (9, row-major), X_i origin
(3), φ_i (10), armature, viscous, Coulomb]; row n: [gravity (3), tool in joint frame n (16)].
The column layouts of ``chain`` and of the kernels' workspaces are the tables below; every
kernel indexes through their names.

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

# --- column layouts -------------------------------------------------------------------------
# numba reads module-level integers as compile-time constants: indexing through these names
# costs nothing. Conventions for every table:
#   * a 3×3 matrix block at column X is row-major: entry (a, b) is column X + 3a + b;
#   * a spatial 6-vector (block, array of 6 or 6 scalars) is (angular, linear): offsets 0–2
#     hold ω (motion) or the moment n (force), 3–5 hold v or the force f, all in the body's
#     joint frame at its origin. S_iᵀ picks offset 2 (revolute: n_z) or 5 (prismatic: f_z).

# The model ``chain`` (n + 1, CHAIN_WIDTH).
#   name      columns holds
# Rows i < n, joint/body i:
#   TYPE      0       joint type, REVOLUTE (0.0) or PRISMATIC (1.0)
#   ROT       1–9     rotation of X_i: the fixed frame before joint i in joint frame i−1
#                     (joint frame −1 = world), 3×3
#   POS       10–12   origin of X_i, in joint frame i−1
#   PHI       13–22   φ_i in joint frame i, offsets MASS … IZZ below (chain[i, PHI + HX] = h_x)
#   ARMATURE  23      rotor inertia reflected to joint i, added to M_ii
#   VISCOUS   24      viscous friction coefficient F_v,i
#   COULOMB   25      Coulomb friction coefficient F_d,i
# Row n:
#   GRAVITY   0–2     gravitational acceleration g in the world frame (e.g. (0, 0, −9.81))
#   TOOL      3–18    tool frame in joint frame n, 4×4 homogeneous, row-major: entry (a, b) is
#                     column TOOL + 4a + b (its origin: TOOL + 4a + 3, a < 3)
CHAIN_WIDTH = 26
TYPE, ROT, POS, PHI, ARMATURE, VISCOUS, COULOMB = 0, 1, 10, 13, 23, 24, 25
GRAVITY, TOOL = 0, 3
REVOLUTE, PRISMATIC = 0.0, 1.0  # values of chain[i, TYPE]

# Offsets in a 10-vector of inertial parameters φ = [m, h (3), Ī (6)] (h = m·c, Ī about the
# frame origin): chain[i, PHI:PHI+10], crba's composite inertia W[i, IC:IC+10], the columns of
# the regressor's body matrices K (6×10).
MASS, HX, HY, HZ, IXX, IXY, IXZ, IYY, IYZ, IZZ = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9

# Workspaces W of the kernels below, one row per body i; every one starts with joint frame i
# relative to its parent, as :func:`_chain_local` fills it (x_{i−1} = E_i x_i + r_i):
#   E    0–8     rotation E_i of joint frame i in joint frame i−1, 3×3
#   R    9–11    origin r_i of joint frame i, in joint frame i−1
# then, by kernel:
#   frames_world, _regressor_inertial      width FRAME_WIDTH (nothing more)
#   rnea_two_velocity, coriolis_matrix,    width RNEA_WIDTH:
#   gravity_torque                           F   12–17  spatial force on body i from body i−1
#                                                       (frame i): its own I a + v ×f I v, then
#                                                       its children's added by the inward pass
#   crba                                   width CRBA_WIDTH:
#                                            IC  12–21  composite inertia of bodies i … n−1 as
#                                                       φ in frame i (offsets MASS … IZZ)
E, R = 0, 9
FRAME_WIDTH = 12
F = 12
RNEA_WIDTH = 18
IC = 12
CRBA_WIDTH = 22

# The regressor Y (n, LINK_COLUMNS·n) of :func:`regressor_link_frames`: link i's columns start
# at LINK_COLUMNS·i; Y_PHI … Y_PHI+9 its φ in link frame i (offsets MASS … IZZ), then its
# armature, viscous and Coulomb coefficients.
LINK_COLUMNS = 13
Y_PHI, Y_ARMATURE, Y_VISCOUS, Y_COULOMB = 0, 10, 11, 12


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
    chain[n, GRAVITY : GRAVITY + 3] = gravity
    chain[n, TOOL : TOOL + 16] = np.reshape(tool, 16)
    return chain


@kernel(**_JIT)
def _check(chain, x):
    if x.shape[0] != chain.shape[0] - 1:
        raise ValueError("joint-space vector has the wrong length for this robot")


# --- spatial algebra ------------------------------------------------------------------------
# Small compiled functions that LLVM inlines into their callers. They are not inlined at
# numba's level (inline="always"): that multiplied the first-run compile time of a simulation
# (22 s → 18 s for the demo's kernels without it) and did not make the runs faster (measured).
# A rotation ``e`` is a 9-tuple (row-major), an origin ``r`` and φ are tuples; vectors go in
# and come out as scalars.
@kernel
def _mat3(A, i, c):
    """The 3×3 block of row i of A at column c, as a row-major 9-tuple."""
    return (
        A[i, c], A[i, c + 1], A[i, c + 2],
        A[i, c + 3], A[i, c + 4], A[i, c + 5],
        A[i, c + 6], A[i, c + 7], A[i, c + 8],
    )  # fmt: skip


@kernel
def _vec3(A, i, c):
    """A[i, c:c+3] as a 3-tuple."""
    return A[i, c], A[i, c + 1], A[i, c + 2]


@kernel
def _phi(A, i, c):
    """The inertial parameters φ (10-tuple, offsets MASS … IZZ) in row i of A at column c."""
    return (
        A[i, c], A[i, c + 1], A[i, c + 2], A[i, c + 3], A[i, c + 4],
        A[i, c + 5], A[i, c + 6], A[i, c + 7], A[i, c + 8], A[i, c + 9],
    )  # fmt: skip


@kernel
def _frame(W, i):
    """(E_i, r_i) of joint frame i from workspace row i (columns E, R)."""
    return _mat3(W, i, E), _vec3(W, i, R)


@kernel
def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@kernel
def _rot(e, x, y, z):
    """E x (a child-frame 3-vector in the parent frame)."""
    return (
        e[0] * x + e[1] * y + e[2] * z,
        e[3] * x + e[4] * y + e[5] * z,
        e[6] * x + e[7] * y + e[8] * z,
    )


@kernel
def _rot_t(e, x, y, z):
    """Eᵀ x (a parent-frame 3-vector in the child frame)."""
    return (
        e[0] * x + e[3] * y + e[6] * z,
        e[1] * x + e[4] * y + e[7] * z,
        e[2] * x + e[5] * y + e[8] * z,
    )


@kernel
def _motion_to_child(e, r, w0, w1, w2, v0, v1, v2):
    """ⁱX_{i−1} (ω, v): a parent motion vector in the child frame, (Eᵀω, Eᵀ(v + ω × r))."""
    cx, cy, cz = _cross(w0, w1, w2, r[0], r[1], r[2])
    o0, o1, o2 = _rot_t(e, w0, w1, w2)
    l0, l1, l2 = _rot_t(e, v0 + cx, v1 + cy, v2 + cz)
    return o0, o1, o2, l0, l1, l2


@kernel
def _force_to_parent(e, r, n0, n1, n2, f0, f1, f2):
    """ⁱX_{i−1}ᵀ (n, f): a child force vector in the parent frame, (E n + r × E f, E f)."""
    g0, g1, g2 = _rot(e, f0, f1, f2)
    cx, cy, cz = _cross(r[0], r[1], r[2], g0, g1, g2)
    m0, m1, m2 = _rot(e, n0, n1, n2)
    return m0 + cx, m1 + cy, m2 + cz, g0, g1, g2


@kernel
def _inertia_times(phi, w0, w1, w2, v0, v1, v2):
    """I(φ) (ω, v) = (Ī ω + h × v, m v − h × ω), the body inertia applied to a motion vector."""
    m, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz = phi
    cx, cy, cz = _cross(hx, hy, hz, v0, v1, v2)
    n0 = ixx * w0 + ixy * w1 + ixz * w2 + cx
    n1 = ixy * w0 + iyy * w1 + iyz * w2 + cy
    n2 = ixz * w0 + iyz * w1 + izz * w2 + cz
    cx, cy, cz = _cross(hx, hy, hz, w0, w1, w2)
    return n0, n1, n2, m * v0 - cx, m * v1 - cy, m * v2 - cz


@kernel
def _force_cross(w0, w1, w2, v0, v1, v2, n0, n1, n2, f0, f1, f2):
    """(ω, v) ×f (n, f) = (ω × n + v × f, ω × f)."""
    ax, ay, az = _cross(w0, w1, w2, n0, n1, n2)
    bx, by, bz = _cross(v0, v1, v2, f0, f1, f2)
    cx, cy, cz = _cross(w0, w1, w2, f0, f1, f2)
    return ax + bx, ay + by, az + bz, cx, cy, cz


@kernel
def _motion_to_child_vec(e, r, v):
    """v ← ⁱX_{i−1} v in place (v: array of 6)."""
    v[0], v[1], v[2], v[3], v[4], v[5] = _motion_to_child(e, r, v[0], v[1], v[2], v[3], v[4], v[5])


@kernel
def _inertia_times_vec(phi, v, out):
    """out ← I(φ) v (arrays of 6)."""
    out[0], out[1], out[2], out[3], out[4], out[5] = _inertia_times(
        phi, v[0], v[1], v[2], v[3], v[4], v[5]
    )


@kernel
def _add_force_to_parent(W, i):
    """W[i−1, F:F+6] += body i's force W[i, F:F+6] in frame i−1 (:func:`_force_to_parent`)."""
    e, r = _frame(W, i)
    n0, n1, n2, f0, f1, f2 = _force_to_parent(
        e, r, W[i, F], W[i, F + 1], W[i, F + 2], W[i, F + 3], W[i, F + 4], W[i, F + 5]
    )
    W[i - 1, F] += n0
    W[i - 1, F + 1] += n1
    W[i - 1, F + 2] += n2
    W[i - 1, F + 3] += f0
    W[i - 1, F + 4] += f1
    W[i - 1, F + 5] += f2


@kernel(**_JIT)
def _chain_local(chain, q, W):
    """W[i, E:E+9] ← rotation E_i (row-major) and W[i, R:R+3] ← origin r_i of joint frame i.

    E_i = X_i,rot · Rz(q_i), r_i = X_i,pos for a revolute joint; E_i = X_i,rot,
    r_i = X_i,pos + q_i · (X_i,rot e_z) for a prismatic one.
    """
    n = chain.shape[0] - 1
    for i in range(n):
        if chain[i, TYPE] == REVOLUTE:
            c, s = np.cos(q[i]), np.sin(q[i])
            for a in range(3):
                x0 = chain[i, ROT + 3 * a]
                x1 = chain[i, ROT + 3 * a + 1]
                W[i, E + 3 * a] = x0 * c + x1 * s
                W[i, E + 3 * a + 1] = -x0 * s + x1 * c
                W[i, E + 3 * a + 2] = chain[i, ROT + 3 * a + 2]
                W[i, R + a] = chain[i, POS + a]
        else:
            for a in range(3):
                for b in range(3):
                    W[i, E + 3 * a + b] = chain[i, ROT + 3 * a + b]
                W[i, R + a] = chain[i, POS + a] + chain[i, ROT + 3 * a + 2] * q[i]


@kernel(**_JIT)
def frames_world(chain, q, Rw, pw):
    """World rotation Rw (n,3,3) and origin pw (n,3) of every joint frame."""
    _check(chain, q)
    n = chain.shape[0] - 1
    W = np.empty((n, FRAME_WIDTH))
    _chain_local(chain, q, W)
    for i in range(n):
        if i == 0:
            for a in range(3):
                for b in range(3):
                    Rw[0, a, b] = W[0, E + 3 * a + b]
                pw[0, a] = W[0, R + a]
        else:
            for a in range(3):
                acc = pw[i - 1, a]
                for k in range(3):
                    acc += Rw[i - 1, a, k] * W[i, R + k]
                pw[i, a] = acc
                for b in range(3):
                    s = 0.0
                    for k in range(3):
                        s += Rw[i - 1, a, k] * W[i, E + 3 * k + b]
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
    W = np.empty((n, RNEA_WIDTH))
    _chain_local(chain, q, W)
    # parent (world): zero velocity, acceleration −gscale·g (gravity as a base acceleration)
    wu0 = wu1 = wu2 = 0.0
    vu0 = vu1 = vu2 = 0.0
    ww0 = ww1 = ww2 = 0.0
    vw0 = vw1 = vw2 = 0.0
    al0 = al1 = al2 = 0.0
    a0 = -gscale * chain[n, GRAVITY]
    a1 = -gscale * chain[n, GRAVITY + 1]
    a2 = -gscale * chain[n, GRAVITY + 2]
    for i in range(n):
        # the parent's velocities v(u), v(w) and acceleration (α, a) into frame i
        e, r = _frame(W, i)
        nwu0, nwu1, nwu2, nvu0, nvu1, nvu2 = _motion_to_child(e, r, wu0, wu1, wu2, vu0, vu1, vu2)
        nww0, nww1, nww2, nvw0, nvw1, nvw2 = _motion_to_child(e, r, ww0, ww1, ww2, vw0, vw1, vw2)
        nal0, nal1, nal2, na0, na1, na2 = _motion_to_child(e, r, al0, al1, al2, a0, a1, a2)
        ui, wi = u[i], w[i]
        if chain[i, TYPE] == REVOLUTE:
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
        phi = _phi(chain, i, PHI)
        fn0, fn1, fn2, ff0, ff1, ff2 = _inertia_times(phi, nal0, nal1, nal2, na0, na1, na2)
        # momenta of the two velocities
        pwn0, pwn1, pwn2, pwf0, pwf1, pwf2 = _inertia_times(phi, nww0, nww1, nww2, nvw0, nvw1, nvw2)
        pun0, pun1, pun2, puf0, puf1, puf2 = _inertia_times(phi, nwu0, nwu1, nwu2, nvu0, nvu1, nvu2)
        x0, x1, x2, x3, x4, x5 = _force_cross(
            nwu0, nwu1, nwu2, nvu0, nvu1, nvu2, pwn0, pwn1, pwn2, pwf0, pwf1, pwf2
        )
        y0, y1, y2, y3, y4, y5 = _force_cross(
            nww0, nww1, nww2, nvw0, nvw1, nvw2, pun0, pun1, pun2, puf0, puf1, puf2
        )
        W[i, F] = fn0 + 0.5 * (x0 + y0)
        W[i, F + 1] = fn1 + 0.5 * (x1 + y1)
        W[i, F + 2] = fn2 + 0.5 * (x2 + y2)
        W[i, F + 3] = ff0 + 0.5 * (x3 + y3)
        W[i, F + 4] = ff1 + 0.5 * (x4 + y4)
        W[i, F + 5] = ff2 + 0.5 * (x5 + y5)
        wu0, wu1, wu2 = nwu0, nwu1, nwu2
        vu0, vu1, vu2 = nvu0, nvu1, nvu2
        ww0, ww1, ww2 = nww0, nww1, nww2
        vw0, vw1, vw2 = nvw0, nvw1, nvw2
        al0, al1, al2 = nal0, nal1, nal2
        a0, a1, a2 = na0, na1, na2
    for i in range(n - 1, -1, -1):
        if chain[i, TYPE] == REVOLUTE:
            tau[i] = W[i, F + 2] + chain[i, ARMATURE] * acc[i]
        else:
            tau[i] = W[i, F + 5] + chain[i, ARMATURE] * acc[i]
        if i > 0:
            _add_force_to_parent(W, i)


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
        out[i] += chain[i, VISCOUS] * qd[i] + chain[i, COULOMB] * s


@kernel(**_JIT)
def crba(chain, q, M):
    """Joint-space inertia M(q) by the composite-rigid-body algorithm (Featherstone table 6.2).

    Composite inertias are accumulated as 10-parameter vectors transformed to the parent frame;
    column j of M is S_iᵀ (ᵢX_j* I^c_j S_j) walked from j down to the base.
    """
    _check(chain, q)
    n = chain.shape[0] - 1
    W = np.empty((n, CRBA_WIDTH))
    _chain_local(chain, q, W)
    for i in range(n):
        for c in range(10):
            W[i, IC + c] = chain[i, PHI + c]
    # accumulate composite inertia: I^c_parent += transform(I^c_i)
    for i in range(n - 1, 0, -1):
        _add_transformed_inertia(W, i, i - 1)
    for j in range(n):
        # spatial force (f, g) = I^c_j S_j in frame j
        m = W[j, IC + MASS]
        hx, hy = W[j, IC + HX], W[j, IC + HY]
        if chain[j, TYPE] == REVOLUTE:
            # S = (z, 0): F = (Ī z, −h × z) ; h × z = (h_y, −h_x, 0)
            f0, f1, f2 = W[j, IC + IXZ], W[j, IC + IYZ], W[j, IC + IZZ]
            g0, g1, g2 = -hy, hx, 0.0
        else:
            # S = (0, z): F = (h × z, m z)
            f0, f1, f2 = hy, -hx, 0.0
            g0, g1, g2 = 0.0, 0.0, m
        M[j, j] = (f2 if chain[j, TYPE] == REVOLUTE else g2) + chain[j, ARMATURE]
        k = j
        while k > 0:
            e, r = _frame(W, k)
            f0, f1, f2, g0, g1, g2 = _force_to_parent(e, r, f0, f1, f2, g0, g1, g2)
            k -= 1
            val = f2 if chain[k, TYPE] == REVOLUTE else g2
            M[k, j] = val
            M[j, k] = val


@kernel(**_JIT)
def _add_transformed_inertia(W, i, parent):
    """W[parent, IC:IC+10] += composite parameters of body i (W[i, IC:IC+10]) in the parent frame.

    x_p = E x + r with E = W[i, E:E+9], r = W[i, R:R+3]:  m' = m, h' = E h + m r,
    Ī' = E Ī Eᵀ + 2(r·Eh)1 − (Eh)rᵀ − r(Eh)ᵀ + m(|r|²1 − r rᵀ)
    (the transform of :func:`spatial.transform_parameters`), written out in scalars.
    """
    e, r = _frame(W, i)
    e00, e01, e02, e10, e11, e12, e20, e21, e22 = e
    p0, p1, p2 = r
    m, h0, h1, h2, ixx, ixy, ixz, iyy, iyz, izz = _phi(W, i, IC)
    rh0, rh1, rh2 = _rot(e, h0, h1, h2)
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
    W[parent, IC + MASS] += m
    W[parent, IC + HX] += rh0 + m * p0
    W[parent, IC + HY] += rh1 + m * p1
    W[parent, IC + HZ] += rh2 + m * p2
    W[parent, IC + IXX] += (
        e00 * t00 + e01 * t10 + e02 * t20 + pdh2 - 2.0 * rh0 * p0 + m * (pp - p0 * p0)
    )
    W[parent, IC + IXY] += e00 * t01 + e01 * t11 + e02 * t21 - rh0 * p1 - p0 * rh1 - m * p0 * p1
    W[parent, IC + IXZ] += e00 * t02 + e01 * t12 + e02 * t22 - rh0 * p2 - p0 * rh2 - m * p0 * p2
    W[parent, IC + IYY] += (
        e10 * t01 + e11 * t11 + e12 * t21 + pdh2 - 2.0 * rh1 * p1 + m * (pp - p1 * p1)
    )
    W[parent, IC + IYZ] += e10 * t02 + e11 * t12 + e12 * t22 - rh1 * p2 - p1 * rh2 - m * p1 * p2
    W[parent, IC + IZZ] += (
        e20 * t02 + e21 * t12 + e22 * t22 + pdh2 - 2.0 * rh2 * p2 + m * (pp - p2 * p2)
    )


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
    W = np.empty((n, RNEA_WIDTH))
    _chain_local(chain, q, W)
    VU = np.empty((n, 6))  # v_i(q̇), spatial motion vectors in frame i
    PU = np.empty((n, 6))  # I_i v_i(q̇), spatial force vectors in frame i
    v = np.zeros(6)
    for i in range(n):
        e, r = _frame(W, i)
        _motion_to_child_vec(e, r, v)
        if chain[i, TYPE] == REVOLUTE:
            v[2] += qd[i]
        else:
            v[5] += qd[i]
        for c in range(6):
            VU[i, c] = v[c]
        _inertia_times_vec(_phi(chain, i, PHI), v, PU[i])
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
                W[i, F + c] = 0.0
        for i in range(j, n):
            if i > j:
                e, r = _frame(W, i)
                _motion_to_child_vec(e, r, vw)
                _motion_to_child_vec(e, r, ac)
            else:
                if chain[j, TYPE] == REVOLUTE:
                    vw[2] = 1.0
                else:
                    vw[5] = 1.0
            vu = VU[i]
            ui = qd[i]
            wi = 1.0 if i == j else 0.0
            if chain[i, TYPE] == REVOLUTE:
                ac[0] += 0.5 * (vu[1] * wi + vw[1] * ui)
                ac[1] += 0.5 * (-vu[0] * wi - vw[0] * ui)
                ac[3] += 0.5 * (vu[4] * wi + vw[4] * ui)
                ac[4] += 0.5 * (-vu[3] * wi - vw[3] * ui)
            else:
                ac[3] += 0.5 * (vu[1] * wi + vw[1] * ui)
                ac[4] += 0.5 * (-vu[0] * wi - vw[0] * ui)
            phi = _phi(chain, i, PHI)
            _inertia_times_vec(phi, ac, f)
            _inertia_times_vec(phi, vw, pw)
            pu = PU[i]
            # ½(v(u) ×f I v(w) + v(w) ×f I v(u))
            x0, x1, x2, x3, x4, x5 = _force_cross(
                vu[0], vu[1], vu[2], vu[3], vu[4], vu[5], pw[0], pw[1], pw[2], pw[3], pw[4], pw[5]
            )
            y0, y1, y2, y3, y4, y5 = _force_cross(
                vw[0], vw[1], vw[2], vw[3], vw[4], vw[5], pu[0], pu[1], pu[2], pu[3], pu[4], pu[5]
            )
            W[i, F] = f[0] + 0.5 * (x0 + y0)
            W[i, F + 1] = f[1] + 0.5 * (x1 + y1)
            W[i, F + 2] = f[2] + 0.5 * (x2 + y2)
            W[i, F + 3] = f[3] + 0.5 * (x3 + y3)
            W[i, F + 4] = f[4] + 0.5 * (x4 + y4)
            W[i, F + 5] = f[5] + 0.5 * (x5 + y5)
        for i in range(n - 1, -1, -1):
            C[i, j] = W[i, F + 2] if chain[i, TYPE] == REVOLUTE else W[i, F + 5]
            if i > 0:
                _add_force_to_parent(W, i)


@kernel(**_JIT_REGRESSOR)
def _body_regressor_apply(m0, m1, m2, m3, m4, m5, K):
    """K (6×10): the map φ ↦ I(φ)·(m_ang, m_lin) = (Ī m_ang + h × m_lin, m m_lin − h × m_ang).

    Rows are a spatial force (angular 0–2, linear 3–5), columns the offsets MASS … IZZ of φ.
    """
    for a in range(6):
        for b in range(10):
            K[a, b] = 0.0
    # angular rows: Ī α
    K[0, IXX] = m0
    K[0, IXY] = m1
    K[0, IXZ] = m2
    K[1, IXY] = m0
    K[1, IYY] = m1
    K[1, IYZ] = m2
    K[2, IXZ] = m0
    K[2, IYZ] = m1
    K[2, IZZ] = m2
    # + h × a : (h_y a_z − h_z a_y, h_z a_x − h_x a_z, h_x a_y − h_y a_x)
    K[0, HY] += m5
    K[0, HZ] += -m4
    K[1, HZ] += m3
    K[1, HX] += -m5
    K[2, HX] += m4
    K[2, HY] += -m3
    # linear rows: m a − h × α = m a + α × h
    K[3, MASS] = m3
    K[4, MASS] = m4
    K[5, MASS] = m5
    # α × h = (α_y h_z − α_z h_y, α_z h_x − α_x h_z, α_x h_y − α_y h_x)
    K[3, HZ] += m1
    K[3, HY] += -m2
    K[4, HX] += m2
    K[4, HZ] += -m0
    K[5, HY] += m0
    K[5, HX] += -m1


@kernel(**_JIT_REGRESSOR)
def _regressor_inertial(chain, param_map, q, u, w, acc, Y):
    """Y[:, LINK_COLUMNS·i + Y_PHI …+10] ← the regressor of link i's inertial parameters (link
    frame), 0 elsewhere.

    Same recursion as :func:`rnea_two_velocity` (gravity included); the body force is linear in
    φ_i, f_i = A_i φ_i with A_i = K(a_i) + ½(v_i(u) ×f K(v_i(w)) + v_i(w) ×f K(v_i(u))).
    With link-frame parameters φ_joint = L_i φ_link, joint j's row block for body i ≥ j is
    S_jᵀ (ⱼX_i* A_i L_i).
    """
    n = chain.shape[0] - 1
    W = np.empty((n, FRAME_WIDTH))
    _chain_local(chain, q, W)
    vu = np.zeros(6)
    vw = np.zeros(6)
    ac = np.zeros(6)
    ac[3] = -chain[n, GRAVITY]
    ac[4] = -chain[n, GRAVITY + 1]
    ac[5] = -chain[n, GRAVITY + 2]
    Ka = np.empty((6, 10))
    Ku = np.empty((6, 10))
    Kw = np.empty((6, 10))
    A = np.empty((6, 10))
    for col in range(Y.shape[1]):
        for row in range(n):
            Y[row, col] = 0.0
    for i in range(n):
        e, r = _frame(W, i)
        _motion_to_child_vec(e, r, vu)
        _motion_to_child_vec(e, r, vw)
        _motion_to_child_vec(e, r, ac)
        ui, wi = u[i], w[i]
        if chain[i, TYPE] == REVOLUTE:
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
            x0, x1, x2, x3, x4, x5 = _force_cross(
                vu[0], vu[1], vu[2], vu[3], vu[4], vu[5],
                Kw[0, b], Kw[1, b], Kw[2, b], Kw[3, b], Kw[4, b], Kw[5, b],
            )  # fmt: skip
            y0, y1, y2, y3, y4, y5 = _force_cross(
                vw[0], vw[1], vw[2], vw[3], vw[4], vw[5],
                Ku[0, b], Ku[1, b], Ku[2, b], Ku[3, b], Ku[4, b], Ku[5, b],
            )  # fmt: skip
            A[0, b] = Ka[0, b] + 0.5 * (x0 + y0)
            A[1, b] = Ka[1, b] + 0.5 * (x1 + y1)
            A[2, b] = Ka[2, b] + 0.5 * (x2 + y2)
            A[3, b] = Ka[3, b] + 0.5 * (x3 + y3)
            A[4, b] = Ka[4, b] + 0.5 * (x4 + y4)
            A[5, b] = Ka[5, b] + 0.5 * (x5 + y5)
        # walk the body's force regressor down to the base
        T = A  # transformed in place as it walks towards the base
        j = i
        while True:
            row = 2 if chain[j, TYPE] == REVOLUTE else 5  # S_jᵀ: n_z or f_z
            for b in range(10):  # joint j's row, mapped to link-frame parameters
                acc_b = 0.0
                for c in range(10):
                    acc_b += T[row, c] * param_map[i, c, b]
                Y[j, LINK_COLUMNS * i + Y_PHI + b] = acc_b
            if j == 0:
                break
            e, r = _frame(W, j)
            for b in range(10):
                T[0, b], T[1, b], T[2, b], T[3, b], T[4, b], T[5, b] = _force_to_parent(
                    e, r, T[0, b], T[1, b], T[2, b], T[3, b], T[4, b], T[5, b]
                )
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
            s += Rw[n - 1, a, k] * chain[n, TOOL + 4 * k + 3]
        p[a] = s
    for i in range(n):
        zx, zy, zz = Rw[i, 0, 2], Rw[i, 1, 2], Rw[i, 2, 2]
        if chain[i, TYPE] == REVOLUTE:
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
            s += Rw[n - 1, a, k] * chain[n, TOOL + 4 * k + 3]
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
            if chain[j, TYPE] == REVOLUTE:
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
        if chain[i, TYPE] == REVOLUTE:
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

    Link i's columns start at LINK_COLUMNS·i = 13i: + Y_PHI … + Y_PHI + 9 its inertial
    parameters in the link frame, + Y_ARMATURE its armature (acc_i in row i), + Y_VISCOUS its
    viscous and + Y_COULOMB its Coulomb coefficient (u_i and sgn(u_i) in row i).
    """
    n = chain.shape[0] - 1
    for x in (q, u, w, acc):
        _check(chain, x)
    if Y.shape[0] != n or Y.shape[1] != LINK_COLUMNS * n:
        raise ValueError("regressor output has the wrong shape")
    _regressor_inertial(chain, param_map, q, u, w, acc, Y)
    for i in range(n):
        Y[i, LINK_COLUMNS * i + Y_ARMATURE] = acc[i]
        Y[i, LINK_COLUMNS * i + Y_VISCOUS] = u[i]
        Y[i, LINK_COLUMNS * i + Y_COULOMB] = 1.0 if u[i] > 0.0 else (-1.0 if u[i] < 0.0 else 0.0)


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
    W = np.empty((n, RNEA_WIDTH))
    _chain_local(chain, q, W)
    a0, a1, a2 = -chain[n, GRAVITY], -chain[n, GRAVITY + 1], -chain[n, GRAVITY + 2]
    for i in range(n):
        a0, a1, a2 = _rot_t(_mat3(W, i, E), a0, a1, a2)
        m = chain[i, PHI + MASS]
        hx, hy, hz = _vec3(chain, i, PHI + HX)
        cx, cy, cz = _cross(hx, hy, hz, a0, a1, a2)
        W[i, F], W[i, F + 1], W[i, F + 2] = cx, cy, cz
        W[i, F + 3], W[i, F + 4], W[i, F + 5] = m * a0, m * a1, m * a2
    for i in range(n - 1, -1, -1):
        tau[i] = W[i, F + 2] if chain[i, TYPE] == REVOLUTE else W[i, F + 5]
        if i > 0:
            _add_force_to_parent(W, i)


@kernel(**_JIT)
def coriolis_torque(chain, q, qd, tau):
    """tau ← V_m(q, q̇) q̇, checked lengths."""
    _check(chain, q)
    _check(chain, qd)
    _check(chain, tau)
    z = np.zeros(q.shape[0])
    rnea_two_velocity(chain, q, qd, qd, z, 0.0, tau)
