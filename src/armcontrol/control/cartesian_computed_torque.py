"""Cartesian computed-torque control (book §4.7, (4.137)–(4.150); task-space dynamics §3.5).

Task coordinates y are the rows ``rows`` of [p; orientation] (0–2 position of the tool point,
3–5 orientation), with ẏ = J q̇ (J the selected rows of the geometric Jacobian; square and
invertible). Errors (4.137)–(4.138), (4.146)–(4.150):

    e_p = p_d − p,   e_o = ½(n × n_d + o × o_d + a × a_d) = k sin φ,   ė_y = ẏ_d − J q̇

The PD law (4.142) is written with the task-space dynamics M'(q) ÿ + N'(q, q̇) = F, τ = Jᵀ F
of (3.239)–(3.252):

    a = ÿ_d + K_v ė_y + K_p e_y,   τ = Jᵀ (M' a + N') = M J⁻¹ (a − J̇ q̇) + N      (4.142)

(the two forms are identical: tests/model/test_cartesian.py). With an exact model ÿ = a,
hence for the position rows ë_y + K_v ė_y + K_p e_y = 0 exactly (w = J M⁻¹ τ_d: the text's
(4.141) adds a spurious −J̇q̇, notes-ch4 §5 #27). For orientation rows ė_o = ω_d − ω is the
derivative of e_o only to first order (C11), so the orientation error obeys that equation only
near e_o = 0.

The Cartesian reference is a callable t ↦ (y_d, ẏ_d, ÿ_d): y_d is either a vector of
len(rows) (position rows only) or a 4×4 desired pose T_d = [n o a p; 0 0 0 1] (4.145), from
which the selected entries of [e_p; e_o] are taken; ẏ_d, ÿ_d have len(rows) entries (linear
and angular velocity/acceleration). The joint reference given to the controller is ignored.

The law is one kernel, :func:`cartesian_computed_torque_law`, in the joint-space form
τ = M J⁻¹(a − J̇q̇) + N (one Newton–Euler pass of the model). The kernel evaluates the
Cartesian reference itself when it is data, a :class:`TaskSinusoid` (a sinusoid on the task
coordinates, or on the tool position under a fixed orientation; a set point with zero
amplitude): the controller then runs in the compiled loops. Any other callable is Python, so
that configuration runs in the Python loop: its ``torque`` samples (y_d, ẏ_d, ÿ_d) at t and
hands them to the same kernel as constants.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from ..model import Robot, fkine
from ..model import kernels as mk
from ..model.kernels import TOOL
from ..model.kinematics import orientation_error
from .base import Controller, Measurement, Reference, as_gain, python_fallback
from .computed_torque import model_torque
from .law import Law, pack, reference_rows, take_matrix, take_vector


@kernel
def cartesian_computed_torque_law(t, period, measured, reference, state, params, work):
    """τ = M̂ J⁻¹(a − J̇q̇) + N̂ = Jᵀ(M' a + N'), a = ÿ_d + K_v ė_y + K_p e_y (4.142), with
    e_y the selected rows of [p_d − p; ½(n × n_d + o × o_d + a × a_d)] (4.148), (4.150) and
    ė_y = ẏ_d − J q̇; J, J̇ the selected rows of the geometric Jacobian and its derivative.

    params (rows (m = n), K_p, K_v (m × m), model chain, then the Cartesian reference: pose flag;
    T_d (4 × 4) if 1, else y_d⁰ (m, position rows); ẏ_d⁰, ÿ_d⁰ (m); ω; amplitude A, phase φ (m)).
    The reference at t is y_d = y_d⁰ + A sin(ωt + φ) on the position rows (of T_d's position for
    a pose; A = 0 on orientation rows), ẏ_d = ẏ_d⁰ + A ω cos(ωt + φ), ÿ_d = ÿ_d⁰ − A ω² sin(ωt + φ).
    The joint reference is not read. Raises ValueError where J is singular (condition number
    above 1e12). Static: no state.
    """
    n = measured.q.shape[0]
    q, qd = measured.q, measured.qd
    rows, o = take_vector(params, 0, n)
    kp, o = take_matrix(params, o, n, n)
    kv, o = take_matrix(params, o, n, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    pose = params[o] != 0.0
    o += 1
    base, o = take_vector(params, o, 16 if pose else n)
    v0, o = take_vector(params, o, n)
    a0, o = take_vector(params, o, n)
    omega = params[o]
    amp, o = take_vector(params, o + 1, n)
    phase, o = take_vector(params, o, n)
    # the tool pose T = T_n · tool and the Jacobians (selected rows)
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    mk.frames_world(chain, q, Rw, pw)
    p = np.empty(3)
    R = np.empty((3, 3))
    for a in range(3):
        s = pw[n - 1, a]
        for k in range(3):
            s += Rw[n - 1, a, k] * chain[n, TOOL + 4 * k + 3]
        p[a] = s
        for b in range(3):
            s = 0.0
            for k in range(3):
                s += Rw[n - 1, a, k] * chain[n, TOOL + 4 * k + b]
            R[a, b] = s
    J6 = np.empty((6, n))
    Jd6 = np.empty((6, n))
    mk.jacobian_world(chain, q, J6)
    mk.jacobian_dot_world(chain, q, qd, Jd6)
    J = np.empty((n, n))
    rhs = np.empty(n)
    for k in range(n):
        r = int(rows[k])
        jdqd = 0.0
        for j in range(n):
            J[k, j] = J6[r, j]
            jdqd += Jd6[r, j] * qd[j]
        rhs[k] = jdqd
    sv = np.linalg.svd(J)[1]
    if not sv[0] < 1e12 * sv[n - 1]:
        raise ValueError(
            "CartesianComputedTorque: the task Jacobian is singular at this q (condition "
            "number above 1e12)"
        )
    # the errors and a = ÿ_d + K_v ė_y + K_p e_y
    e = np.empty(n)
    ed = np.empty(n)
    ydd = np.empty(n)
    for k in range(n):
        r = int(rows[k])
        arg = omega * t + phase[k]
        if r < 3:
            y = (base[4 * r + 3] if pose else base[k]) + amp[k] * np.sin(arg)
            e[k] = y - p[r]
        else:
            c = r - 3
            c1, c2 = (c + 1) % 3, (c + 2) % 3
            s = 0.0
            for i in range(3):  # ½ Σ_i (R[:, i] × R_d[:, i])_c
                s += R[c1, i] * base[4 * c2 + i] - R[c2, i] * base[4 * c1 + i]
            e[k] = 0.5 * s
        yv = 0.0
        for j in range(n):
            yv += J[k, j] * qd[j]
        ed[k] = (v0[k] + amp[k] * omega * np.cos(arg)) - yv
        ydd[k] = a0[k] - amp[k] * omega * omega * np.sin(arg)
    for k in range(n):
        sv_ = 0.0
        sp = 0.0
        for j in range(n):
            sv_ += kv[k, j] * ed[j]
            sp += kp[k, j] * e[j]
        rhs[k] = ydd[k] + sv_ + sp - rhs[k]
    acc = np.linalg.solve(J, rhs)
    tau = work[:n]
    model_torque(chain, q, qd, acc, tau)
    return tau, state


@dataclass(frozen=True, eq=False)
class TaskSinusoid:
    """A Cartesian reference as data, which the compiled law evaluates itself.

    Without ``orientation``: y_d(t) = c + A sin(2πt/P + φ) on the m task coordinates (position
    rows only), ẏ_d, ÿ_d its derivatives. With ``orientation`` R_d (3 × 3): the pose
    T_d(t) = [R_d, c + A sin(2πt/P + φ); 0 0 0 1] (c, A, φ of the tool position), with ẏ_d, ÿ_d the
    entries ``rows`` (default all six) of [ṗ_d; 0] and [p̈_d; 0] (the orientation is fixed).
    ``amplitude = 0`` is a set point. Called, it gives (y_d, ẏ_d, ÿ_d) as
    :class:`CartesianComputedTorque` expects; e.g. a circle of radius r about c:
    ``TaskSinusoid.create(c, r, 2π/ω, phase=(π/2, 0))``.
    """

    center: np.ndarray
    amplitude: np.ndarray
    period: float
    phase: np.ndarray
    orientation: np.ndarray | None = None
    rows: tuple[int, ...] | None = None

    @classmethod
    def create(
        cls,
        center: ArrayLike,
        amplitude: ArrayLike = 0.0,
        period=1.0,
        phase: ArrayLike = 0.0,
        orientation=None,
        rows=None,
    ) -> TaskSinusoid:
        c = np.array(center, dtype=float).reshape(-1)
        m = c.shape[0]
        a = np.broadcast_to(np.asarray(amplitude, dtype=float), (m,)).copy()
        ph = np.broadcast_to(np.asarray(phase, dtype=float), (m,)).copy()
        if not all(np.all(np.isfinite(v)) for v in (c, a, ph)):
            raise ValueError("center, amplitude and phase must be finite")
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be > 0 s, got {period!r}")
        R = None
        if orientation is not None:
            R = np.array(orientation, dtype=float)
            if R.shape != (3, 3) or not np.all(np.isfinite(R)):
                raise ValueError(f"orientation must be a finite 3×3 rotation, got {R.tolist()}")
            if m != 3:
                raise ValueError(f"with an orientation, center is the tool position (3), got {m}")
            rows = tuple(range(6)) if rows is None else tuple(int(r) for r in rows)
            if len(set(rows)) != len(rows) or any(not 0 <= r < 6 for r in rows):
                raise ValueError(f"rows must be distinct indices in 0..5, got {rows!r}")
        elif rows is not None:
            raise ValueError("rows are only given with an orientation (a pose reference)")
        return cls(c, a, float(period), ph, R, rows)

    @property
    def omega(self) -> float:
        return 2.0 * math.pi / self.period

    def _position(self, t: float, k: int) -> np.ndarray:
        """d^k/dt^k of c + A sin(ωt + φ)."""
        w = self.omega
        value = self.amplitude * w**k * np.sin(w * t + self.phase + 0.5 * k * math.pi)
        return self.center + value if k == 0 else value

    def __call__(self, t: float):
        if self.orientation is None:
            return tuple(self._position(t, k) for k in range(3))
        T = np.eye(4)
        T[:3, :3] = self.orientation
        T[:3, 3] = self._position(t, 0)
        assert self.rows is not None  # create() sets the rows of a pose reference
        rows = list(self.rows)
        rates = [np.concatenate([self._position(t, k), np.zeros(3)])[rows] for k in (1, 2)]
        return T, rates[0], rates[1]


def _reference_block(pose, values, v0, a0, omega, amp, phase) -> np.ndarray:
    """The Cartesian-reference part of the law's parameters (see the kernel's docstring)."""
    return pack(1.0 if pose else 0.0, values, v0, a0, omega, amp, phase)


@dataclass(frozen=True, eq=False)
class CartesianComputedTorque(Controller):
    """τ = Jᵀ(M'(ÿ_d + K_v ė_y + K_p e_y) + N') (4.142), ``model`` the controller's arm.

    Compiled when ``cartesian_reference`` is a :class:`TaskSinusoid`; any other callable runs
    through :meth:`torque` in Python (the same kernel on the sampled y_d, ẏ_d, ÿ_d).
    """

    model: Robot
    rows: tuple[int, ...]
    kp: np.ndarray
    kv: np.ndarray
    cartesian_reference: Callable

    @classmethod
    def create(
        cls, model: Robot, kp: ArrayLike, kv: ArrayLike, cartesian_reference: Callable, rows=None
    ) -> CartesianComputedTorque:
        rows_ = tuple(range(6)) if rows is None else tuple(int(r) for r in rows)
        if len(set(rows_)) != len(rows_) or any(not 0 <= r < 6 for r in rows_):
            raise ValueError(f"rows must be distinct indices in 0..5, got {rows!r}")
        if len(rows_) != model.n:
            raise ValueError(
                f"Cartesian computed torque needs a square task Jacobian: {model.name} has "
                f"n = {model.n} joints but rows={rows_} selects {len(rows_)} task coordinates"
            )
        if not callable(cartesian_reference):
            raise ValueError("cartesian_reference must be a callable t -> (y_d, yd_d, ydd_d)")
        m = len(rows_)
        return cls(model=model, rows=rows_, kp=as_gain(kp, m, "kp"), kv=as_gain(kv, m, "kv"),
                   cartesian_reference=cartesian_reference)  # fmt: skip

    def _desired_value(self, desired) -> np.ndarray:
        """y_d checked: a 4×4 pose, or len(rows) numbers when every row is a position row."""
        yd = np.asarray(desired, dtype=float)
        if yd.shape == (4, 4):
            return yd
        if yd.shape != (len(self.rows),):
            raise ValueError(
                f"y_d must be a 4x4 pose or {len(self.rows)} numbers, got shape {yd.shape}"
            )
        if any(r > 2 for r in self.rows):
            raise ValueError("orientation rows need y_d as a 4x4 desired pose")
        return yd

    def task_error(self, q: np.ndarray, desired) -> np.ndarray:
        """e_y: the selected rows of [p_d − p; ½(n × n_d + o × o_d + a × a_d)] (4.148), (4.150)."""
        T = fkine(self.model, q)
        yd = self._desired_value(desired)
        if yd.shape == (4, 4):
            full = np.concatenate([yd[:3, 3] - T[:3, 3], orientation_error(T[:3, :3], yd[:3, :3])])
            return full[list(self.rows)]
        return yd - T[:3, 3][list(self.rows)]

    def desired(self, t: float):
        y_d, yd_d, ydd_d = self.cartesian_reference(t)
        m = len(self.rows)
        yd_d, ydd_d = np.asarray(yd_d, dtype=float), np.asarray(ydd_d, dtype=float)
        if yd_d.shape != (m,) or ydd_d.shape != (m,):
            raise ValueError(
                f"the Cartesian reference must give ẏ_d and ÿ_d with {m} entries, got "
                f"{yd_d.shape} and {ydd_d.shape}"
            )
        return y_d, yd_d, ydd_d

    def _law(self, block: np.ndarray) -> Law:
        rows = np.array(self.rows, dtype=float)
        params = pack(rows, self.kp, self.kv, self.model.kin.chain, block)
        return Law(cartesian_computed_torque_law, params, work_size=self.model.n,
                   name="CartesianComputedTorque")  # fmt: skip

    def _sampled_block(self, y_d, yd_d, ydd_d) -> np.ndarray:
        """The reference block of constant (y_d, ẏ_d, ÿ_d) (one sample of a Python callable)."""
        yd = self._desired_value(y_d)
        m = len(self.rows)
        zero = np.zeros(m)
        return _reference_block(yd.shape == (4, 4), yd, yd_d, ydd_d, 0.0, zero, zero)

    def compiled_law(self) -> Law | None:
        """The kernel with a :class:`TaskSinusoid` reference as data; None for another callable
        (run in Python by :meth:`torque`)."""
        ref = self.cartesian_reference
        if not isinstance(ref, TaskSinusoid):
            return None
        if ref.orientation is not None and ref.rows != self.rows:
            raise ValueError(
                f"the TaskSinusoid pose reference gives rates for rows {ref.rows}, the "
                f"controller's rows are {self.rows}"
            )
        self._desired_value(self.desired(0.0)[0])  # the reference fits these rows
        m = len(self.rows)
        zero = np.zeros(m)
        if ref.orientation is None:
            block = _reference_block(False, ref.center, zero, zero, ref.omega, ref.amplitude,
                                     ref.phase)  # fmt: skip
        else:
            amp = np.array([ref.amplitude[r] if r < 3 else 0.0 for r in self.rows])
            phase = np.array([ref.phase[r] if r < 3 else 0.0 for r in self.rows])
            pose = np.eye(4)
            pose[:3, :3] = ref.orientation
            pose[:3, 3] = ref.center
            block = _reference_block(True, pose, zero, zero, ref.omega, amp, phase)
        return self._law(block)

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a Python ``cartesian_reference``, the kernel on (y_d, ẏ_d,
        ÿ_d) sampled at t."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        law = self._law(self._sampled_block(*self.desired(t)))
        meas = measurement.for_law()
        return law.evaluate(t, 0.0, meas, reference_rows(reference), state)[0]
