"""Compiled integration of a rigid arm between samples (numba)."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..model.articulated_body import WORKSPACE_WIDTH, aba_in

_JIT = dict(cache=True, nogil=True)


@njit(**_JIT)
def _rigid_rate(chain, x, u, d, xdot, tau, qdd, W):
    n = chain.shape[0] - 1
    for i in range(n):
        tau[i] = u[i] - d[i]
    aba_in(chain, x[:n], x[n:], tau, qdd, W)  # O(n) forward dynamics (articulated body)
    for i in range(n):
        xdot[i] = x[n + i]
        xdot[n + i] = qdd[i]


@njit(**_JIT)
def rk4_rigid(chain, x0, u, dist, h, substeps, out):
    """out ← x after ``substeps`` RK4 steps of ẋ = [q̇; M⁻¹(u − τ_d − V_m q̇ − G − F)].

    ``dist`` holds τ_d at the stage times t + j·h/2, j = 0 … 2·substeps (one row of zeros when
    there is no disturbance). Forward dynamics by the articulated-body algorithm.
    """
    m = x0.shape[0]
    n = m // 2
    tau = np.empty(n)
    qdd = np.empty(n)
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    xs = np.empty(m)
    W = np.empty((n + 1, WORKSPACE_WIDTH))
    x = x0.copy()
    varying = dist.shape[0] > 1
    for s in range(substeps):
        j = 2 * s if varying else 0
        jm = j + 1 if varying else 0
        je = j + 2 if varying else 0
        _rigid_rate(chain, x, u, dist[j], k1, tau, qdd, W)
        for i in range(m):
            xs[i] = x[i] + 0.5 * h * k1[i]
        _rigid_rate(chain, xs, u, dist[jm], k2, tau, qdd, W)
        for i in range(m):
            xs[i] = x[i] + 0.5 * h * k2[i]
        _rigid_rate(chain, xs, u, dist[jm], k3, tau, qdd, W)
        for i in range(m):
            xs[i] = x[i] + h * k3[i]
        _rigid_rate(chain, xs, u, dist[je], k4, tau, qdd, W)
        for i in range(m):
            x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    for i in range(m):
        out[i] = x[i]
