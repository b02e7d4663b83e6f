"""Compiled integration of a rigid arm between samples (numba).

One kernel, :func:`rk4_steps`, integrates ẋ = [q̇; M⁻¹(u − τ_d − V_m q̇ − G − F)] by classical
RK4 with u held; the Python sample loop reaches it through :func:`rk4_rigid` (via
``RigidArm.advance``) and the compiled loop calls it directly, so both loops integrate with
the same machine code. Each stage is the articulated-body algorithm's three passes, called
here directly (see :func:`~armcontrol.model.articulated_body.aba_in` for why), reading q and q̇
from the stage state in place; only the q̈ half of each stage derivative is stored, its q̇
half being the stage state's own velocity.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..model.articulated_body import (
    WORKSPACE_WIDTH,
    inward_inertias,
    joint_trig,
    joint_trig_near,
    outward_accelerations,
    outward_velocities,
)

_JIT = dict(cache=True, nogil=True)
_COS, _SIN = WORKSPACE_WIDTH - 2, WORKSPACE_WIDTH - 1  # cos q_i, sin q_i in the ABA workspace


@njit(**_JIT, inline="always")
def _with_friction(fr, tau, x, n, tf):
    """tau − c arctan(k q̇) at the state x = (q, q̇) into tf, or tau itself without friction."""
    if fr.shape[0] == 0:
        return tau
    for i in range(n):
        tf[i] = tau[i] - fr[i, 0] * np.arctan(fr[i, 1] * x[n + i])
    return tf


@njit(**_JIT)
def rk4_steps(chain, x, u, dist, h, substeps, tau, a1, a2, a3, a4, xs, cs, W, fr, tf):
    """x ← x after ``substeps`` RK4 steps of length h with u held (in place).

    ``fr`` (n, 2) holds rows (c_i, k) of a smooth friction c_i arctan(k q̇_i) subtracted from
    u − τ_d at every stage's velocity (shape (0, 2): none); ``tf`` (n) is its scratch.

    ``dist`` holds τ_d at the stage times t + j·h/2, j = 0 … 2·substeps (one row of zeros when
    there is no disturbance); ``tau`` (3, n), ``a1`` … ``a4`` (n), ``xs`` (2n), ``cs`` (3, n)
    and the ABA workspace ``W`` are scratch. cos q and sin q are evaluated by libm at the
    call's start and carried to every later stage by the angle-addition formula
    (:func:`~armcontrol.model.articulated_body.joint_trig_near`), each from the start. For
    the state x = (q, q̇), the stages are k1 = (q̇, a1(x)), k2 = (q̇ + ½h a1, a2(x + ½h k1)),
    k3 = (q̇ + ½h a2, a3(x + ½h k2)), k4 = (q̇ + h a3, a4(x + h k3)),
    x += h/6 (k1 + 2k2 + 2k3 + k4).
    """
    n = chain.shape[0] - 1
    varying = dist.shape[0] > 1
    # u − τ_d at the step's start, middle and end (one vector when τ_d = 0: no views are
    # made in the loop, each costs a reference count)
    tau_start = tau[0]
    tau_mid = tau[1] if varying else tau_start
    tau_end = tau[2] if varying else tau_start
    if not varying:
        for i in range(n):
            tau_start[i] = u[i] - dist[0, i]
    half = 0.5 * h
    sixth = h / 6.0
    # cos q, sin q by libm at the call's start; every later stage from there (angle addition)
    joint_trig(chain, x, 0, W)
    for i in range(n):
        cs[0, i] = W[i, _COS]
        cs[1, i] = W[i, _SIN]
        cs[2, i] = x[i]
    for s in range(substeps):
        if varying:
            for i in range(n):
                tau_start[i] = u[i] - dist[2 * s, i]
                tau_mid[i] = u[i] - dist[2 * s + 1, i]
                tau_end[i] = u[i] - dist[2 * s + 2, i]
        if s > 0:
            joint_trig_near(chain, x, cs, W)
        outward_velocities(chain, x, 0, x, n, W)
        inward_inertias(chain, x, n, _with_friction(fr, tau_start, x, n, tf), W)
        outward_accelerations(chain, a1, W)
        for i in range(n):
            xs[i] = x[i] + half * x[n + i]
            xs[n + i] = x[n + i] + half * a1[i]
        joint_trig_near(chain, xs, cs, W)
        outward_velocities(chain, xs, 0, xs, n, W)
        inward_inertias(chain, xs, n, _with_friction(fr, tau_mid, xs, n, tf), W)
        outward_accelerations(chain, a2, W)
        for i in range(n):
            xs[i] = x[i] + half * (x[n + i] + half * a1[i])
            xs[n + i] = x[n + i] + half * a2[i]
        joint_trig_near(chain, xs, cs, W)
        outward_velocities(chain, xs, 0, xs, n, W)
        inward_inertias(chain, xs, n, _with_friction(fr, tau_mid, xs, n, tf), W)
        outward_accelerations(chain, a3, W)
        for i in range(n):
            xs[i] = x[i] + h * (x[n + i] + half * a2[i])
            xs[n + i] = x[n + i] + h * a3[i]
        joint_trig_near(chain, xs, cs, W)
        outward_velocities(chain, xs, 0, xs, n, W)
        inward_inertias(chain, xs, n, _with_friction(fr, tau_end, xs, n, tf), W)
        outward_accelerations(chain, a4, W)
        for i in range(n):
            v1 = x[n + i]
            v2 = v1 + half * a1[i]
            v3 = v1 + half * a2[i]
            v4 = v1 + h * a3[i]
            x[i] += sixth * (v1 + 2.0 * v2 + 2.0 * v3 + v4)
            x[n + i] = v1 + sixth * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])


@njit(**_JIT)
def rk4_rigid(chain, x0, u, dist, h, substeps, fr, out):
    """out ← x after ``substeps`` RK4 steps of ẋ = [q̇; M⁻¹(u − τ_d − V_m q̇ − G − F)].

    ``dist`` holds τ_d at the stage times t + j·h/2, j = 0 … 2·substeps (one row of zeros when
    there is no disturbance); ``fr`` a smooth friction table ((0, 2): none). Forward dynamics
    by the articulated-body algorithm; the arithmetic is :func:`rk4_steps`'.
    """
    m = x0.shape[0]
    n = m // 2
    for i in range(m):
        out[i] = x0[i]
    rk4_steps(
        chain,
        out,
        u,
        dist,
        h,
        substeps,
        np.empty((3, n)),
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty(m),
        np.empty((3, n)),
        np.empty((n + 1, WORKSPACE_WIDTH)),
        fr,
        np.empty(n),
    )
