"""The repetitive control law, RCL (Sadegh et al. 1990; book §7.2, 表 7.2.2 rebuilt).

For a reference of period T the repeatable dynamics (7.34)

    u_d(t) = M(q_d) q̈_d + V_m(q_d, q̇_d) q̇_d + G(q_d) + F_d q̇_d,   u_d(t) = u_d(t − T)  (7.35)

are learned pointwise, trial to trial, without any model or regressor. With e = q_d − q (7.2) and
r = ė + Λe (7.6; Λ = I in the book), the law (the table is missing from the translation; rebuilt
from (7.36), (7.37), (7.6), notes-ch7-8 §1.2) is

    τ = û_d(t) + K_v r + K_p e + k_a ‖e‖² r                                        (7.36)
    û_d(t) = û_d(t − T) + K_L r(t),   û_d = û_d0 on [t0 − T, t0) (0 in ex. 7.2-2)     (7.37)

with K_L = k_L (scalar in the book; n positive numbers allowed).

**A delay line as the controller's discrete state.** (7.37) is a delay recursion, not an
ODE: the law needs the learned torque over the whole last period. It is run digitally at a
sample period T_s with T = N T_s; the internal state holds û_d at the N previous samples as a
ring buffer with its position j, so that a sample costs O(n), not O(N n):

    z_k = (û_d(k − N) (n),  û_d(k − 1) (n),  j,  line (N × n, row-major))    p = N n + 2n + 1

where line row (j + i) mod N holds û_d(k − N + i), i = 0 … N − 1. At sample k

    û_d(k) = line[j] + K_L r_k,    τ_k = û_d(k) + K_v r_k + K_p e_k + k_a‖e_k‖² r_k,
    line[j] ← û_d(k),  j ← (j + 1) mod N,  z[0:n] ← line[j],  z[n:2n] ← û_d(k)

which is (7.37) exactly at the sample instants. The kernel advances z in place
(``in_place=True`` in :mod:`armcontrol.control.law`: ``Controller.discrete_update`` still
returns a new array, the loops advance theirs) and the loops log only the first 2n entries
(``logged_state``): û_d(t_k − T), the line's output applied at t_k before this sample's
correction (so û_d(t_k) = logged + K_L r_k), and û_d(t_k − T_s), the value stored last. Every
value stored is thus in the logged entries of the next state, which is what the loops check
against the state bound; the whole line at every sample is rebuilt from the logged history
where it is needed (:func:`rcl_lyapunov_history`, :meth:`RepetitiveControl.line` for one
state). **T must be a whole number of samples**
(|T/T_s − N| ≤ 1e-9 N): :meth:`RepetitiveControl.create` refuses any other pair with a
ValueError naming both, and :func:`sample_period_for` gives the nearest admissible T_s (e.g.
2π/6283 s for the book's T = 2π and a ~1 ms loop). An interpolating (fractional) delay line
was rejected: it applies a low-pass filter to û_d at every trial, so û_d no longer satisfies
(7.37), the learning error ũ_d = u_d − û_d no longer obeys ũ_d(t) = ũ_d(t − T) − K_L r (7.41)
and the Lyapunov argument below no longer holds. The kernel refuses to advance its state
with a sample period other than the one it was built for (ValueError, "sample_period").

**No continuous-time form.** The state is a function on [t − T, t), not a finite vector with a
rate; the class is ``continuous = False`` and a continuous simulation refuses it ("discrete by
nature; give period=T"). The book's continuous analysis corresponds to T_s → 0.

**Analysis, corrected** (notes T3, T5). In (7.1), with u_a of (7.43) (with Λ),
M ṙ = −V_m r − F_d r + u_a − τ, and u_a = u_d + ũ (7.45), so with (7.36)

    M ṙ = −(V_m + F_d + K_v) r − K_p e − k_a‖e‖² r + ũ_d + ũ                       (7.47) corr.

(the print has −ũ and drops −F_d r). With V = ½rᵀMr + ½eᵀK_p e + ½∫_{t−T}^t ũ_dᵀK_L⁻¹ũ_d dσ
(7.48) and ũ_d(t − T) = ũ_d(t) + K_L r (7.41), the learning terms give exactly
rᵀũ_d − rᵀũ_d − ½rᵀK_L r, so

    V̇ = −rᵀ(K_v + F_d + ½K_L) r − eᵀK_pΛ e − k_a‖e‖²‖r‖² + rᵀũ                  (7.51) corr.

— learning adds damping ½K_L, which the print omits (T5; its −(1/2k_L)‖ũ_d + k_L r‖² is not
what the terms give). ũ vanishes at e = ė = 0 (ζ₄ = 0) and is bounded as Ỹ of the DCAL
(:mod:`.desired_compensation`), so on a ball V̇ ≤ −λ₃(‖e‖² + ‖r‖²): x₀ = (‖e‖, ‖r‖) ∈ L₂,
∫₀^∞ eᵀK_pΛe dt ≤ V(0), ‖e(t)‖² ≤ 2V(0)/λ_min(K_p), and e → 0 (7.59)–(7.62); ė is only shown
bounded (unless û_d is kept bounded, ``learning_limit``: problem 7.2-4). In the sampled law
the integral is the sum T_s Σ ũ_dᵀK_L⁻¹ũ_d over the delay line (:func:`rcl_lyapunov_history`).

``learning_limit`` (optional, problem 7.2-4) saturates û_d(k) into [−L, L] per joint before it is
used and stored.

A run's log holds 2n numbers of the state a sample whatever N is (before the ring buffer, the
whole line was copied, checked and logged every sample: 0.02× the computed-torque job's
real-time factor for a 5 s period at 1 kHz on the PUMA 560; benchmarks/families.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...jit import kernel
from ...model import Robot, inertia, inverse_dynamics
from ...ranges import entries_problem
from ..base import Controller, GainError, Measurement, Reference, check_number, tracking_error
from ..law import Law, pack, take_matrix, take_vector
from .desired_compensation import check_feedback_gains, error_signals, pd_terms

#: |T/T_s − N| allowed, relative to N, for T to count as N samples.
WHOLE_SAMPLES = 1e-9


@kernel
def repetitive_law(t, period, measured, reference, state, params, work):
    """û_d(k) = line[j] + K_L r_k (7.37), τ = û_d(k) + K_v r + K_p e + k_a‖e‖²r (7.36); the
    state advanced in place (``update="next"``, ``in_place``): line[j] ← û_d(k), j ← j + 1 mod N,
    then the two logged blocks (module docstring).

    params (T_s, has-limit, Λ, K_v, K_p, k_a, K_L (n), limit (n)); the state (û_d(k − N),
    û_d(k − 1), j, line).
    """
    n = measured.q.shape[0]
    p = state.shape[0]
    N = (p - 2 * n - 1) // n
    ts = params[0]
    if period > 0.0 and abs(period - ts) > 1e-9 * ts:
        raise ValueError(
            "RepetitiveControl: the run's sample period differs from the sample_period its "
            "delay line was built for"
        )
    has_limit = params[1] != 0.0
    lam, o = take_matrix(params, 2, n, n)
    kv, o = take_matrix(params, o, n, n)
    kp, o = take_matrix(params, o, n, n)
    ka = params[o]
    kl, o = take_vector(params, o + 1, n)
    limit, o = take_vector(params, o, n)
    e, w = take_vector(work, 0, n)
    r, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    pos = state[2 * n]
    j = int(pos)
    if N < 1 or p != N * n + 2 * n + 1 or j != pos or j < 0 or j >= N:
        raise ValueError(
            "RepetitiveControl: the state is not (û_d(k − N), û_d(k − 1), j, line) with the "
            "line's position j a whole number in [0, N)"
        )
    error_signals(lam, measured, reference, e, r)
    line = 2 * n + 1
    at = line + j * n
    for i in range(n):
        u = state[at + i] + kl[i] * r[i]
        if has_limit:
            if u > limit[i]:
                u = limit[i]
            elif u < -limit[i]:
                u = -limit[i]
        tau[i] = u
        state[at + i] = u
        state[n + i] = u
    j = j + 1 if j + 1 < N else 0
    state[2 * n] = j
    at = line + j * n
    for i in range(n):
        state[i] = state[at + i]
    pd_terms(kv, kp, ka, e, r, tau)
    return tau, state


def samples_per_period(period: float, sample_period: float) -> int:
    """N = T/T_s, or a ValueError naming both when T is not a whole number of samples (a
    :class:`~armcontrol.control.base.GainError` in a job file's words for a T or T_s that is
    not a finite number > 0)."""
    period = check_number(period, "period", gt=0)
    sample_period = check_number(sample_period, "sample_period", gt=0)
    ratio = period / sample_period
    N = int(round(ratio))
    if N < 1 or abs(ratio - N) > WHOLE_SAMPLES * max(N, 1):
        raise ValueError(
            f"period T = {period!r} s is not a whole number of samples of sample_period "
            f"T_s = {sample_period!r} s (T/T_s = {ratio!r}); the delay line of (7.37) needs "
            f"T = N·T_s: use sample_period_for({period!r}, {sample_period!r}) = "
            f"{sample_period_for(period, sample_period)!r} s"
        )
    return N


def sample_period_for(period: float, approximate: float) -> float:
    """The sample period T/N nearest to ``approximate`` (N = round(T/approximate) ≥ 1)."""
    if not (math.isfinite(period) and period > 0 and math.isfinite(approximate)
            and approximate > 0):  # fmt: skip
        raise ValueError(
            f"period and approximate must be > 0 s, got {period!r} and {approximate!r}"
        )
    return period / max(1, round(period / approximate))


def _per_joint_positive(value, n: int, name: str, *, allow_none=False):
    """A number (broadcast) or n numbers, all finite and > 0, judged as a job file judges a
    list of numbers (``every entry must be > 0``, :func:`armcontrol.ranges.entries_problem`),
    scalar or not: K_L and the learning limit are lists of numbers in a job file."""
    if value is None and allow_none:
        return None
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise GainError(name, value, f"must be a number or {n} numbers") from None
    if a.ndim > 1 or a.size not in (1, n):
        raise GainError(name, value, f"must be a number or {n} numbers (one per joint of this "
                        f"{n}-joint arm)")  # fmt: skip
    why = entries_problem(a, gt=0)
    if why:
        raise GainError(name, value, why)
    a = np.full(n, float(a.ravel()[0])) if a.size == 1 else a
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class RepetitiveControl(Controller):
    """The repetitive control law (表 7.2.2 rebuilt), a digital law with the delay line as state.

    ``period`` T of the reference, ``sample_period`` T_s (T = N T_s), ``lam`` Λ, ``kv`` K_v,
    ``kp`` K_p (scalar, n numbers or n×n), ``ka`` k_a ≥ 0, ``kl`` K_L (n numbers > 0),
    ``initial_line`` û_d on [t0 − T, t0) at the N samples, oldest first (N × n),
    ``learning_limit`` the optional bound on |û_d| (problem 7.2-4), ``allow_unstable`` as for
    the DCAL.
    """

    n: int
    period: float
    sample_period: float
    samples: int
    lam: np.ndarray
    kv: np.ndarray
    kp: np.ndarray
    ka: float
    kl: np.ndarray
    initial_line: np.ndarray
    learning_limit: np.ndarray | None = None
    continuous = False

    @classmethod
    def create(
        cls, n: int, period: float, sample_period: float, kv, kp, ka, kl, *, lam=1.0,
        initial_line=None, learning_limit=None, allow_unstable: bool = False,
    ) -> RepetitiveControl:  # fmt: skip
        """Validate everything, naming the field and value of what is refused in the words of a
        job file (``allow_unstable`` accepts Λ, K_v, K_p that are not positive definite)."""
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"n must be a positive whole number of joints, got {n!r}")
        n = int(n)
        N = samples_per_period(period, sample_period)
        lam, kv, kp, ka = check_feedback_gains(n, lam, kv, kp, ka, allow_unstable=allow_unstable)
        kl = _per_joint_positive(kl, n, "kl")
        limit = _per_joint_positive(learning_limit, n, "learning_limit", allow_none=True)
        if initial_line is None:
            line = np.zeros((N, n))
        else:
            line = np.array(initial_line, dtype=float)
            if line.ndim == 0:
                line = np.full((N, n), float(line))
            if line.shape != (N, n) or not np.all(np.isfinite(line)):
                raise ValueError(
                    f"initial_line must be finite, of shape (N, n) = ({N}, {n}) (û_d at the N "
                    f"samples of [t0 − T, t0), oldest first), got shape {line.shape}"
                )
        line.setflags(write=False)
        return cls(n, float(period), float(sample_period), N, lam, kv, kp, ka, kl, line, limit)

    def state_size(self) -> int:
        return self.n * self.samples + 2 * self.n + 1

    def state_names(self) -> list[str]:
        """Names of the logged entries: û_d(t − T) (the line's output now), û_d(t − T_s)."""
        n = range(1, self.n + 1)
        return [f"u_hat{i}[k-N]" for i in n] + [f"u_hat{i}[k-1]" for i in n]

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        """(û_d0 at t0 − T, û_d0 at t0 − T_s, j = 0, the initial line)."""
        line = np.array(self.initial_line, dtype=float)
        return np.concatenate([line[0], line[-1], [0.0], line.ravel()])

    def compiled_law(self) -> Law:
        """:func:`repetitive_law` (``update="next"``, no continuous form)."""
        has = self.learning_limit is not None
        limit = self.learning_limit if has else np.zeros(self.n)
        params = pack(self.sample_period, 1.0 if has else 0.0, self.lam, self.kv, self.kp,
                      self.ka, self.kl, limit)  # fmt: skip
        return Law(repetitive_law, params, self.state_size(), "next", 3 * self.n,
                   name="RepetitiveControl", continuous=False, logged_state=2 * self.n,
                   in_place=True)  # fmt: skip

    # -- analysis -------------------------------------------------------------------------
    def line(self, state) -> np.ndarray:
        """The delay line of a (whole) state vector as N × n, oldest first (row i: û_d at
        sample k − N + i)."""
        z = np.asarray(state, dtype=float).reshape(-1)
        n, N = self.n, self.samples
        if z.shape != (self.state_size(),):
            raise ValueError(f"state must have {self.state_size()} entries, got {z.shape}")
        return np.roll(z[2 * n + 1 :].reshape(N, n), -int(z[2 * n]), axis=0)

    def logged_lines(self, result) -> np.ndarray:
        """û_d at samples −N … K − 2 of a K-sample digital ``result`` of this controller, run
        from its ``initial_line``: the line at sample k is rows k … k + N − 1 (the logged
        û_d(k − 1) of rows 1 … K − 1 after the initial line)."""
        n = self.n
        last = np.asarray(result.controller_state, dtype=float)[1:, n : 2 * n]
        return np.vstack([np.asarray(self.initial_line, dtype=float), last])

    def lyapunov(
        self, true_robot: Robot, measurement: Measurement, reference: Reference, state,
        u_d_line,
    ) -> float:  # fmt: skip
        """V = ½rᵀM(q)r + ½eᵀK_p e + ½ T_s Σ ũ_dᵀK_L⁻¹ũ_d (7.48, the integral as the sum over
        the delay line), ũ_d = u_d − û_d with ``u_d_line`` the true u_d at the line's samples."""
        ut = np.asarray(u_d_line, dtype=float) - self.line(state)
        learn = 0.5 * self.sample_period * float(np.sum(ut * ut / self.kl))
        return self.tracking_energy(true_robot, measurement, reference) + learn

    def tracking_energy(self, true_robot: Robot, measurement: Measurement, reference) -> float:
        """½rᵀM(q)r + ½eᵀK_p e, the part of (7.48) without the delay line."""
        e, ed = tracking_error(measurement, reference)
        r = ed + self.lam @ e
        M = inertia(true_robot, measurement.q)
        return float(0.5 * r @ M @ r + 0.5 * e @ self.kp @ e)


def repeatable_torque(true_robot: Robot, reference, times) -> np.ndarray:
    """u_d(t) = M(q_d)q̈_d + V_m(q_d, q̇_d)q̇_d + G(q_d) + F(q̇_d) (7.34) at ``times`` (k × n)."""
    out = np.empty((len(times), true_robot.n))
    for k, t in enumerate(times):
        ref = reference(float(t))
        out[k] = inverse_dynamics(true_robot, ref.q, ref.qd, ref.qdd)
    return out


def rcl_lyapunov_history(
    controller: RepetitiveControl, true_robot: Robot, result, u_d_period, first_sample: int = 0
) -> np.ndarray:
    """V(t_k) of (7.48) at every sample of a digital ``result`` of ``controller`` run from its
    ``initial_line`` (the line at each sample rebuilt from the logged û_d(k − 1),
    :meth:`RepetitiveControl.logged_lines`), ``u_d_period`` the true u_d at the N samples of
    one period (t = 0 … T − T_s); ``first_sample`` is the global index of the result's first
    sample (u_d's phase)."""
    c = controller
    N, K = c.samples, result.t.size
    u_d = np.asarray(u_d_period, dtype=float)
    seq = c.logged_lines(result)  # û_d at samples −N … K − 2
    idx = (first_sample + np.arange(-N, K - 1)) % N  # u_d is T-periodic
    ut = u_d[idx] - seq
    w = np.sum(ut * ut / c.kl, axis=1)
    sums = np.concatenate([[0.0], np.cumsum(w)])
    learn = 0.5 * c.sample_period * (sums[N : N + K] - sums[:K])  # Σ over rows k … k + N − 1
    out = np.empty(K)
    for k in range(K):
        meas = Measurement(q=result.q[k], qd=result.qd[k])
        ref = Reference(q=result.q_ref[k], qd=result.qd_ref[k], qdd=result.qdd_ref[k])
        out[k] = c.tracking_energy(true_robot, meas, ref) + learn[k]
    return out


__all__ = [
    "RepetitiveControl",
    "rcl_lyapunov_history",
    "repeatable_torque",
    "repetitive_law",
    "sample_period_for",
    "samples_per_period",
]
