"""The computed-torque-like controllers of table 4.4.1 (book §4.4.4–§4.4.6, (4.73)–(4.105)).

The table is cited but not printed in the translation; this module implements the rows of its
reconstruction (notes-ch4 §3, [inferred]) that are laws on the joint error, all as instances of
the approximate computed-torque law (4.73), with e = q_d − q and the outer loop written with the
stabilising sign (notes-ch4 §5 #16, #18):

    τ = M̂ (q̈_d + K_v ė + K_p e) + N̂                                           (4.73)

and the plant M q̈ + N = τ − τ_d (4.28). Each law is one choice of (M̂, N̂):

=========================== ======================= =================================== ==========
``law``                     M̂                       N̂                                   source
=========================== ======================= =================================== ==========
``"computed_torque"``       M(q)                    N(q, q̇)                             (4.41)
``"desired_computed_torque"`` M(q_d)                N(q_d, q̇_d)                         (4.73) [1]
``"pd_feedforward"``        I                       M(q_d) q̈_d + N(q_d, q̇_d) − q̈_d      (4.73) [1]
``"fixed_inertia"``         M̂₀ (constant)           N(q, q̇)                             (4.73) [2]
``"pd_gravity_acceleration"`` I                     G(q)                                (4.98) [3]
``"pd_gravity"``            I                       G(q) − q̈_d                          (4.88)
``"pd_acceleration"``       I                       0                                   (4.98)
``"pd"``                    I                       −q̈_d                                (4.91)
=========================== ======================= =================================== ==========

so, written out, ``"pd_feedforward"`` is τ = K_v ė + K_p e + M(q_d) q̈_d + N(q_d, q̇_d) (PD plus the
full inverse dynamics of the desired trajectory, which can be computed off line), ``"pd_gravity"``
is τ = K_v ė + K_p e + G(q) (same law as :class:`~armcontrol.control.PDGravity`), ``"pd"`` is the
classical joint PD τ = K_v ė + K_p e ((4.90)–(4.91) with the sign corrected; the note's remark
that M̂ = I, N̂ = 0 really gives q̈_d + K_v ė + K_p e is the ``"pd_acceleration"`` row, Paul's
acceleration feed-forward (4.98)).

[1] The model evaluated on the desired trajectory instead of the measured state: no measured
    quantity enters M̂ or N̂, so they can be tabulated before the motion.
[2] A constant inertia estimate (M(q) at a given configuration, or any symmetric positive
    definite matrix), the usual "approximate computed torque" when M(q) is too
    expensive to evaluate on line.
[3] Paul's two improvements of the classical loop combined: gravity compensation and
    acceleration feed-forward u = k_v ė + k_p e + q̈_d (4.98).

With Δ = I − M⁻¹M̂, δ = M⁻¹(N̂ − N), w = M⁻¹τ_d (notes-ch4 §1.3 C4 form A, which corrects the
text's (4.74)/(4.77), §5 #14–15), every row has the error dynamics

    ë + (I − Δ)(K_v ė + K_p e) = Δ q̈_d − δ + w,

which :meth:`ComputedTorqueLike.error_acceleration` evaluates. For ``"computed_torque"`` with an
exact model Δ = 0, δ = 0 and the error decays to zero; ``"desired_computed_torque"`` and
``"pd_feedforward"`` have Δ = δ = 0 on the trajectory, so e = 0 is an equilibrium; the
others leave a bounded tracking error driven by q̈_d and the model terms they omit. The
predicted ordering on the ex. 4.4-1 arm (ex. 4.4-3, 4.4-4): computed torque ≺ PD-gravity ≺
classical PD (which carries the gravity offset |e| ≲ g_b/k_p (4.97)), each shrinking as the
gains grow.

Every row is one kernel, :func:`computed_torque_like_law`, the row a code in its parameters; it
evaluates M̂ a + N̂ in its cheap form (one Newton–Euler pass of the model where M̂ or N̂ needs
it, the ``"pd_gravity"`` row the very code of :class:`~armcontrol.control.PDGravity`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from ..model import Robot, gravity, inertia, two_velocity
from ..model import kernels as mk
from .base import Controller, Measurement, Reference, as_gain, tracking_error
from .computed_torque import model_torque
from .law import Law, pack, take_matrix
from .pd_gravity import pd_gravity_torque

#: The laws of table 4.4.1 (reconstructed) this class implements; see the module docstring.
LAWS = (
    "computed_torque",
    "desired_computed_torque",
    "pd_feedforward",
    "fixed_inertia",
    "pd_gravity_acceleration",
    "pd_gravity",
    "pd_acceleration",
    "pd",
)


@kernel
def computed_torque_like_law(t, period, measured, reference, state, params, work):
    """τ = M̂ a + N̂, a = q̈_d + K_v ė + K_p e (4.73), for the row of table 4.4.1 coded by
    params[0] (its index in :data:`LAWS`); params (code, K_p, K_v, model chain, M̂₀ (n × n,
    zeros unless ``"fixed_inertia"``)). Model terms include friction at the velocity they are
    evaluated at (q̇, or q̇_d on the desired trajectory). Static: ``work`` holds a, τ, scratch.

    0 computed_torque          τ = M(q)a + N(q, q̇)                   (one Newton–Euler pass)
    1 desired_computed_torque  τ = M(q_d)a + N(q_d, q̇_d)
    2 pd_feedforward           τ = a − q̈_d + M(q_d)q̈_d + N(q_d, q̇_d)
    3 fixed_inertia            τ = M̂₀ a + N(q, q̇)
    4 pd_gravity_acceleration  τ = a + G(q)
    5 pd_gravity               τ = K_v ė + K_p e + G(q)                (:class:`PDGravity`'s code)
    6 pd_acceleration          τ = a
    7 pd                       τ = a − q̈_d
    """
    n = measured.q.shape[0]
    code = int(params[0])
    kp, o = take_matrix(params, 1, n, n)
    kv, o = take_matrix(params, o, n, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    m0, o = take_matrix(params, o, n, n)
    q, qd = measured.q, measured.qd
    a = work[:n]
    tau = work[n : 2 * n]
    tmp = work[2 * n : 3 * n]
    if code == 5:
        pd_gravity_torque(kp, kv, chain, q, qd, reference[0], reference[1], tau)
        return tau, state
    for i in range(n):
        sv = 0.0
        sp = 0.0
        for j in range(n):
            sv += kv[i, j] * (reference[1, j] - qd[j])
            sp += kp[i, j] * (reference[0, j] - q[j])
        a[i] = reference[2, i] + sv + sp
    if code == 0:
        model_torque(chain, q, qd, a, tau)
    elif code == 1:
        model_torque(chain, reference[0], reference[1], a, tau)
    elif code == 2:
        model_torque(chain, reference[0], reference[1], reference[2], tmp)
        for i in range(n):
            tau[i] = (a[i] - reference[2, i]) + tmp[i]
    elif code == 3:
        for i in range(n):
            tmp[i] = 0.0
        model_torque(chain, q, qd, tmp, tau)  # N(q, q̇): zero acceleration
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += m0[i, j] * a[j]
            tau[i] = s + tau[i]
    elif code == 4:
        mk.gravity_torque(chain, q, tmp)
        for i in range(n):
            tau[i] = a[i] + tmp[i]
    elif code == 6:
        for i in range(n):
            tau[i] = a[i]
    else:  # 7, "pd"
        for i in range(n):
            tau[i] = a[i] - reference[2, i]
    return tau, state


@dataclass(frozen=True, eq=False)
class ComputedTorqueLike(Controller):
    """τ = M̂(q̈_d + K_v ė + K_p e) + N̂ (4.73) for one row ``law`` of table 4.4.1.

    ``model`` is the controller's arm (it supplies M, N, G); ``inertia_estimate`` is M̂₀ for
    ``law="fixed_inertia"`` (given directly, or as M(at) through :meth:`create`'s ``at``).
    """

    model: Robot
    kp: np.ndarray
    kv: np.ndarray
    law: str
    inertia_estimate: np.ndarray | None = None

    @classmethod
    def create(
        cls,
        model: Robot,
        kp: ArrayLike,
        kv: ArrayLike,
        law: str = "computed_torque",
        *,
        inertia_estimate=None,
        at=None,
    ) -> ComputedTorqueLike:
        """Build one law of :data:`LAWS`.

        For ``"fixed_inertia"`` give either ``inertia_estimate`` (n × n, symmetric positive
        definite) or ``at`` (a configuration; M̂₀ = M(at) from ``model``).
        """
        if law not in LAWS:
            raise ValueError(f"law must be one of {list(LAWS)}, got {law!r}")
        n = model.n
        kp_, kv_ = as_gain(kp, n, "kp"), as_gain(kv, n, "kv")
        m0 = None
        if law == "fixed_inertia":
            if (inertia_estimate is None) == (at is None):
                raise ValueError(
                    "law 'fixed_inertia' needs exactly one of inertia_estimate (an n×n matrix) "
                    f"or at (a configuration); got inertia_estimate={inertia_estimate!r}, at={at!r}"
                )
            if at is not None:
                q0 = np.asarray(at, dtype=float)
                if q0.shape != (n,) or not np.all(np.isfinite(q0)):
                    raise ValueError(f"at must be {n} finite joint values, got {q0.tolist()}")
                m0 = inertia(model, q0)
            else:
                m0 = np.array(inertia_estimate, dtype=float)
            if m0.shape != (n, n) or not np.all(np.isfinite(m0)):
                raise ValueError(
                    f"inertia_estimate must be a finite {n}×{n} matrix, got {m0.tolist()}"
                )
            if (
                not np.allclose(m0, m0.T, rtol=1e-12, atol=1e-12)
                or np.min(np.linalg.eigvalsh(0.5 * (m0 + m0.T))) <= 0
            ):
                raise ValueError(
                    f"inertia_estimate must be symmetric positive definite, got {m0.tolist()}"
                )
            m0 = 0.5 * (m0 + m0.T)
            m0.setflags(write=False)
        elif inertia_estimate is not None or at is not None:
            raise ValueError(
                f"inertia_estimate/at are only used by law 'fixed_inertia', not {law!r}"
            )
        return cls(model=model, kp=kp_, kv=kv_, law=law, inertia_estimate=m0)

    @property
    def n(self) -> int:
        return self.model.n

    def model_terms(
        self, measurement: Measurement, reference: Reference
    ) -> tuple[np.ndarray, np.ndarray]:
        """(M̂, N̂) of this law at the given state and reference (table in the module docstring)."""
        q, qd = measurement.q, measurement.qd
        n, law, zero = self.n, self.law, np.zeros(self.n)
        eye = np.eye(n)
        if law == "computed_torque":
            return inertia(self.model, q), two_velocity(self.model, q, qd, qd, zero)
        if law == "desired_computed_torque":
            qr, qdr = reference.q, reference.qd
            return inertia(self.model, qr), two_velocity(self.model, qr, qdr, qdr, zero)
        if law == "pd_feedforward":
            qr, qdr = reference.q, reference.qd
            ff = two_velocity(self.model, qr, qdr, qdr, reference.qdd)
            return eye, ff - reference.qdd
        if law == "fixed_inertia":
            m0 = np.zeros((n, n)) if self.inertia_estimate is None else self.inertia_estimate
            return m0, two_velocity(self.model, q, qd, qd, zero)  # M̂₀ as compiled_law packs it
        if law == "pd_gravity_acceleration":
            return eye, gravity(self.model, q)
        if law == "pd_gravity":
            return eye, gravity(self.model, q) - reference.qdd
        if law == "pd_acceleration":
            return eye, zero
        return eye, -reference.qdd  # "pd"

    def compiled_law(self) -> Law:
        """:func:`computed_torque_like_law` for this row (its index in :data:`LAWS`)."""
        n = self.n
        m0 = np.zeros((n, n)) if self.inertia_estimate is None else self.inertia_estimate
        params = pack(LAWS.index(self.law), self.kp, self.kv, self.model.kin.chain, m0)
        name = f"ComputedTorqueLike({self.law})"
        return Law(computed_torque_like_law, params, work_size=3 * n, name=name)

    def error_acceleration(
        self, plant: Robot, measurement: Measurement, reference: Reference, disturbance=None
    ) -> np.ndarray:
        """ë = (I − Δ)u + Δ q̈_d − δ + w with u = −K_v ė − K_p e (notes-ch4 C4, form A).

        Δ = I − M⁻¹M̂, δ = M⁻¹(N̂ − N), w = M⁻¹τ_d, M and N from ``plant``; τ_d enters the plant
        as M q̈ + N = τ − τ_d (4.28). The tests check it against the plant's forward dynamics.
        """
        q, qd = measurement.q, measurement.qd
        n = self.n
        tau_d = np.zeros(n) if disturbance is None else np.asarray(disturbance, dtype=float)
        m = inertia(plant, q)
        nn = two_velocity(plant, q, qd, qd, np.zeros(n))
        m_hat, n_hat = self.model_terms(measurement, reference)
        delta_m = np.eye(n) - np.linalg.solve(m, m_hat)
        delta_n = np.linalg.solve(m, n_hat - nn)
        w = np.linalg.solve(m, tau_d)
        e, ed = tracking_error(measurement, reference)
        u = -self.kv @ ed - self.kp @ e
        return (np.eye(n) - delta_m) @ u + delta_m @ reference.qdd - delta_n + w
