"""The functional-link (linear-in-the-parameters) NN controller of Theorem 8.4-1 (§8.2.2, §8.4).

With e = q_d − q (8.22), r = ė + Λe (8.23) and the NN input x̄ = [1, e, ė, q_d, q̇_d, q̈_d] (8.26),
a fixed basis φ̄(x) = [1, φ(x)] (the leading 1 carries the output thresholds, requirement 1 of
§8.2.2: constants are representable) and the tuned output weights Ŵ ((L+1) × n):

    τ = Ŵᵀφ̄(x) + K_v r                                                      (8.36), v = 0
    Ŵ̇ = F φ̄(x) rᵀ H − κ F ‖r‖ Ŵ H                                          (8.40)

F = Fᵀ > 0, κ > 0 small (Narendra's e-modification; κ = 0 is the plain gradient law, passive
but not state-strictly passive, §8.5.1). H = Hᵀ > 0 (n × n, default I: the print) is an output
gain beyond the print: (8.40) in vec form is vec Ŵ̇ = (H ⊗ F) vec(φ̄rᵀ − κ‖r‖Ŵ), and the proof
holds for any symmetric positive-definite gain on vec Ŵ, with ½tr{W̃ᵀF⁻¹W̃H⁻¹} in (8.41). It
sets the learning speed per joint, which an arm whose joint inertias span four decades (the
PUMA 560: 2.9 kg m² at the waist, 4·10⁻⁵ kg m² at the last wrist joint) needs in a sampled
loop. Theorem 8.4-1 sets v = 0: the law has no robustifying
term. The closed loop is M ṙ = −(V_m + K_v) r + W̃ᵀφ̄ + τ_d + ε (8.37) and
L = ½rᵀMr + ½tr{W̃ᵀF⁻¹W̃H⁻¹} (8.41) has L̇ = −rᵀK_v r + κ‖r‖tr{W̃ᵀ(W − W̃)} + rᵀ(τ_d + ε) (8.44), so
r and Ŵ are uniformly ultimately bounded with the bounds (8.49) and (8.50) (the latter
corrected: see :func:`~.analysis.flnn_residual_bounds`), without persistent excitation.

The basis φ, chosen by name (``basis``):

* ``"rbf"``: a grid of separable Gaussians (8.20) over chosen components of x,
  φ_j(x) = ∏_k exp(−(x_k − x̄_jk)² / (2 p_k)) with the centres x̄_jk on a grid (图 8.2.2's 5 × 5
  grid on [−1, 1]² is ``RBFGrid.create([a, b], -1, 1, 5)``). (8.19) prints the full form
  without the ½ of (8.18)/(8.20) (notes N1); the ½ is kept, so the separable product equals
  exp(−½(x − x̄_j)ᵀP⁻¹(x − x̄_j)) (tested).
* ``"sigmoid"``, ``"tanh"``, ``"gaussian"``: φ = σ(V₀ᵀx̄) with a fixed random first layer V₀
  (§8.2.2: "φ(x) = σ(Vᵀx) with V fixed").

The law is the kernel :func:`functional_link_law` (update ``"rate"``; state: Ŵ row-major).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...jit import kernel
from ..base import Controller, Measurement, Reference, check_gain
from ..law import Law, pack, take_matrix, take_vector
from .common import (
    ACTIVATIONS,
    activate,
    activation_code,
    apply_gains,
    check_scalar,
    gain_params,
    input_size,
    nn_input,
    tuning_gain,
    unpack_gain,
)

#: The bases of the functional-link net, by name.
BASES = ("rbf", *ACTIVATIONS)


@dataclass(frozen=True, eq=False)
class RBFGrid:
    """A grid of separable Gaussian RBFs (8.20) over components ``inputs`` of x (indices into
    x = [e, ė, q_d, q̇_d, q̈_d], see :func:`~.common.input_index`).

    ``centres[k]`` are the node positions along input k, ``variances[k]`` its p_k; the grid has
    ∏_k len(centres[k]) units, the last input varying fastest.
    """

    inputs: tuple
    centres: tuple
    variances: np.ndarray

    @classmethod
    def create(cls, inputs, lower, upper, nodes=5, variance=None) -> RBFGrid:
        """``nodes`` evenly spaced centres on [lower_k, upper_k] per input (scalars broadcast);
        p_k defaults to the squared spacing Δ_k² (neighbours overlap at e^{−1/2})."""
        inputs = tuple(int(i) for i in np.atleast_1d(inputs))
        m = len(inputs)
        if m == 0:
            raise ValueError("RBFGrid needs at least one input")
        lo = np.broadcast_to(np.asarray(lower, dtype=float), (m,))
        hi = np.broadcast_to(np.asarray(upper, dtype=float), (m,))
        count = np.broadcast_to(np.asarray(nodes), (m,))
        if np.any(count < 1) or np.any(count != np.round(count)):
            raise ValueError(f"nodes must be whole numbers >= 1, got {nodes!r}")
        if not np.all(np.isfinite(lo)) or not np.all(np.isfinite(hi)) or np.any(hi < lo):
            raise ValueError("RBFGrid needs finite bounds with lower <= upper")
        centres = tuple(np.linspace(lo[k], hi[k], int(count[k])) for k in range(m))
        if variance is None:
            spacing = np.array(
                [(hi[k] - lo[k]) / (count[k] - 1) if count[k] > 1 else 1.0 for k in range(m)]
            )
            variance = np.where(spacing > 0, spacing, 1.0) ** 2
        p = np.broadcast_to(np.asarray(variance, dtype=float), (m,)).copy()
        if not np.all(np.isfinite(p)) or np.any(p <= 0):
            raise ValueError(f"RBF variances must be > 0, got {variance!r}")
        return cls(inputs, centres, p)

    @property
    def size(self) -> int:
        """L, the number of RBF units."""
        return int(np.prod([c.size for c in self.centres]))

    def check(self, n: int) -> None:
        bad = [i for i in self.inputs if not 0 <= i < 5 * n]
        if bad:
            raise ValueError(f"RBFGrid inputs must index x (0 … {5 * n - 1}), got {bad}")

    def packed(self) -> np.ndarray:
        """(code 0, m, inputs, counts, centres, variances) flat, as :func:`basis_features`
        reads them."""
        counts = [c.size for c in self.centres]
        return pack(0.0, len(self.inputs), self.inputs, counts, *self.centres, self.variances)

    def scratch(self) -> int:
        return sum(c.size for c in self.centres)


@dataclass(frozen=True, eq=False)
class RandomFeatures:
    """φ = σ(V₀ᵀx̄) with a fixed first layer V₀ ((5n+1) × L) and the activation ``activation``."""

    activation: str
    weights: np.ndarray

    @classmethod
    def create(cls, n: int, hidden: int, activation: str = "sigmoid", scale: float = 0.5,
               seed: int = 0, weights=None) -> RandomFeatures:  # fmt: skip
        """V₀ ~ U(−scale, scale) (seeded), or the given ``weights``."""
        activation_code(activation, "basis", BASES)
        nx = input_size(n)
        if weights is None:
            if int(hidden) != hidden or hidden < 1:
                raise ValueError(f"hidden must be a whole number >= 1, got {hidden!r}")
            rng = np.random.default_rng(seed)
            weights = rng.uniform(-scale, scale, size=(nx, int(hidden)))
        v = np.array(weights, dtype=float)
        if v.ndim != 2 or v.shape[0] != nx or not np.all(np.isfinite(v)):
            raise ValueError(f"first-layer weights must be finite, shape ({nx}, L), got {v.shape}")
        v.setflags(write=False)
        return cls(activation, v)

    @property
    def size(self) -> int:
        return self.weights.shape[1]

    def check(self, n: int) -> None:
        if self.weights.shape[0] != input_size(n):
            raise ValueError(f"first-layer weights need {input_size(n)} rows for {n} joints")

    def packed(self) -> np.ndarray:
        """(code 1 + activation, L, V₀) flat."""
        code = 1 + activation_code(self.activation, "basis", ACTIVATIONS)
        return pack(code, self.size, self.weights)

    def scratch(self) -> int:
        return self.size


@kernel
def basis_features(params, o, x, phi, scratch):
    """phi ← φ̄(x̄) = [1, φ(x̄)] of the basis stored at ``params[o:]`` (:meth:`RBFGrid.packed`
    or :meth:`RandomFeatures.packed`); ``scratch`` holds at least the basis's ``scratch()``."""
    code = int(params[o])
    phi[0] = 1.0
    if code == 0:
        m = int(params[o + 1])
        o += 2
        o_inputs = o
        o_counts = o + m
        oc = o + 2 * m
        total = 0
        for k in range(m):
            total += int(params[o_counts + k])
        o_var = oc + total
        # per-input Gaussians exp(−(x_k − c)²/(2p_k)), (8.20)
        c = 0
        for k in range(m):
            xk = x[1 + int(params[o_inputs + k])]
            pk = params[o_var + k]
            for _ in range(int(params[o_counts + k])):
                d = xk - params[oc + c]
                scratch[c] = math.exp(-0.5 * d * d / pk)
                c += 1
        # their products over the grid, expanded in place (last input fastest)
        size = 1
        phi[1] = 1.0
        c = 0
        for k in range(m):
            count = int(params[o_counts + k])
            for a in range(size - 1, -1, -1):
                v = phi[1 + a]
                for b in range(count - 1, -1, -1):
                    phi[1 + a * count + b] = v * scratch[c + b]
            size *= count
            c += count
    else:
        L = int(params[o + 1])
        nx = x.shape[0]
        V, _ = take_matrix(params, o + 2, nx, L)
        z = phi[1 : 1 + L]
        for j in range(L):
            s = 0.0
            for i in range(nx):
                s += V[i, j] * x[i]
            z[j] = s
        activate(code - 1, z, z, scratch[:L])


@kernel
def basis_features_rows(params, o, X, out, scratch):
    """out[k] ← φ̄(X[k]) for every row of X (:func:`basis_features`, for Python callers)."""
    for k in range(X.shape[0]):
        basis_features(params, o, X[k], out[k], scratch)


@kernel
def functional_link_law(t, period, measured, reference, state, params, work):
    """τ = Ŵᵀφ̄(x) + K_v r (8.36, v = 0), Ŵ̇ = F(φ̄ rᵀ − κ‖r‖Ŵ)H (8.40); state Ŵ ((L+1) × n,
    row-major); params (Λ, K_v, κ, F, H, the basis)."""
    n = measured.q.shape[0]
    nx = 5 * n + 1
    p = state.shape[0]
    L1 = p // n
    lam, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    kappa = params[o]
    full, fdiag, fmat, o = unpack_gain(params, o + 1, L1)
    hfull, hdiag, hmat, o = unpack_gain(params, o, n)
    x, w = take_vector(work, 0, nx)
    r, w = take_vector(work, w, n)
    phi, w = take_vector(work, w, L1)
    tau, w = take_vector(work, w, n)
    rate, w = take_vector(work, w, p)
    grad, w = take_matrix(work, w, L1, n)
    tmp, w = take_matrix(work, w, L1, n)
    scratch = work[w:]
    nn_input(lam, measured, reference, x, r)
    basis_features(params, o, x, phi, scratch)
    W = state.reshape((L1, n))
    rn = 0.0
    for j in range(n):
        rn += r[j] * r[j]
    rn = math.sqrt(rn)
    for j in range(n):
        s = 0.0
        for i in range(L1):
            s += W[i, j] * phi[i]
        for k in range(n):
            s += kv[j, k] * r[k]
        tau[j] = s
    for i in range(L1):
        for j in range(n):
            grad[i, j] = phi[i] * r[j] - kappa * rn * W[i, j]
    apply_gains(full, fdiag, fmat, hfull, hdiag, hmat, grad, tmp, rate.reshape((L1, n)))
    return tau, rate


@dataclass(frozen=True, eq=False)
class FunctionalLinkNN(Controller):
    """The FLNN controller of Theorem 8.4-1 (module docstring). State: Ŵ ((L+1) × n).

    ``lam`` Λ, ``kv`` K_v (n × n, positive definite), ``F`` ((L+1) × (L+1)), ``H`` (n × n, the
    output gain, I in the book), ``kappa`` κ ≥ 0,
    ``basis`` an :class:`RBFGrid` or :class:`RandomFeatures`, ``W0`` Ŵ(0) (zero by default:
    the controller starts as the PD law τ = K_v r, §8.4).
    """

    n: int
    basis: RBFGrid | RandomFeatures
    lam: np.ndarray
    kv: np.ndarray
    F: np.ndarray
    H: np.ndarray
    kappa: float
    W0: np.ndarray = field(repr=False)

    @classmethod
    def create(
        cls,
        n: int,
        lam,
        kv,
        F,
        kappa: float,
        *,
        basis: str = "rbf",
        grid: RBFGrid | None = None,
        hidden: int | None = None,
        scale: float = 0.5,
        seed: int = 0,
        input_weights=None,
        W0=None,
        H=1.0,
    ) -> FunctionalLinkNN:
        """``basis`` one of :data:`BASES`: "rbf" needs ``grid``; the others build
        :class:`RandomFeatures` of ``hidden`` units (V₀ ~ U(−scale, scale), ``seed``) or take
        ``input_weights``."""
        activation_code(basis, "basis", BASES)
        if basis == "rbf":
            if not isinstance(grid, RBFGrid):
                raise ValueError('basis "rbf" needs grid=RBFGrid.create(...)')
            spec: RBFGrid | RandomFeatures = grid
        else:
            if grid is not None:
                raise ValueError(f'grid is for basis "rbf", not {basis!r}')
            if hidden is None and input_weights is None:
                raise ValueError(f"basis {basis!r} needs hidden (the number of units)")
            spec = RandomFeatures.create(n, hidden or 0, basis, scale, seed, input_weights)
        spec.check(n)
        L1 = spec.size + 1
        lam, kv = check_gain(lam, n, "lam"), check_gain(kv, n, "kv")
        F, H = tuning_gain(F, L1, "F"), tuning_gain(H, n, "H")
        kappa = check_scalar(kappa, "kappa")
        W0 = np.zeros((L1, n)) if W0 is None else np.array(W0, dtype=float)
        if W0.shape != (L1, n) or not np.all(np.isfinite(W0)):
            raise ValueError(f"W0 must be finite, shape ({L1}, {n}), got {W0.shape}")
        W0.setflags(write=False)
        return cls(n, spec, lam, kv, F, H, kappa, W0)

    @property
    def hidden(self) -> int:
        """L, the number of basis functions (without the constant)."""
        return self.basis.size

    def state_size(self) -> int:
        return (self.hidden + 1) * self.n

    def state_names(self) -> list[str]:
        return [f"W[{i},{j + 1}]" for i in range(self.hidden + 1) for j in range(self.n)]

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        return np.array(self.W0, dtype=float).ravel()

    def weights(self, state) -> np.ndarray:
        """Ŵ ((L+1) × n) of a state vector (or of each row of a logged state, (N, L+1, n))."""
        z = np.asarray(state, dtype=float)
        return z.reshape(*z.shape[:-1], self.hidden + 1, self.n)

    def _basis_offset(self) -> int:
        return 2 * self.n * self.n + 1 + gain_params(self.F).size + gain_params(self.H).size

    def features(self, x) -> np.ndarray:
        """φ̄(x̄) = [1, φ(x̄)] for an augmented input x̄ (5n+1,) or rows of them (N, 5n+1),
        evaluated by the law's own kernel :func:`basis_features`."""
        law = self.built_law()
        assert law is not None  # compiled_law always builds one
        xs = np.ascontiguousarray(np.atleast_2d(np.asarray(x, dtype=float)))
        out = np.empty((xs.shape[0], self.hidden + 1))
        scratch = np.zeros(max(1, self.basis.scratch()))
        basis_features_rows(law.params, self._basis_offset(), xs, out, scratch)
        return out if np.ndim(x) == 2 else out[0]

    def compiled_law(self) -> Law:
        """:func:`functional_link_law` with (Λ, K_v, κ, F, H, basis)."""
        n, L1 = self.n, self.hidden + 1
        params = pack(
            self.lam, self.kv, self.kappa, gain_params(self.F), gain_params(self.H),
            self.basis.packed(),
        )  # fmt: skip
        work = input_size(n) + 2 * n + L1 + 3 * L1 * n + max(1, self.basis.scratch())
        return Law(functional_link_law, params, L1 * n, "rate", work, name="FunctionalLinkNN")


__all__ = ["BASES", "FunctionalLinkNN", "RBFGrid", "RandomFeatures", "basis_features"]
