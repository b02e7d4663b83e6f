"""Neural-network controllers of book chapter 8 (Lewis, §8.3–§8.5).

The robot function f(x) = M(q)(q̈_d + Λė) + V_m(q, q̇)(q̇_d + Λe) + G(q) + F(q̇) (8.25) of the
error dynamics M ṙ = −V_m r + f(x) + τ_d − τ (8.24, corrected) is learned on line by a net on
x = [e, ė, q_d, q̇_d, q̈_d] (8.26) inside the control τ = f̂(x) + K_v r − v (8.27); no regressor,
no model, the weights are the controller's internal state (update ``"rate"``):

* :class:`FunctionalLinkNN`: a linear-in-the-parameters net with a fixed basis (an RBF grid
  (8.20), or a fixed random first layer) and Theorem 8.4-1's tuning with e-modification (8.40);
* :class:`TwoLayerNN`: the two-layer net with Theorem 8.5-1's augmented back-propagation tuning
  (8.60)–(8.61), corrected, and its robustifying term (8.58); or direct back-propagation (8.72)
  for comparison (``tuning="backprop"``, :meth:`TwoLayerNN.backprop`).

:mod:`.analysis` holds the proofs' quantities along a run: f(x), the Lyapunov functions (8.41),
(8.62), the residual-set bounds (8.49)–(8.50), (8.70)–(8.71), and the power forms of the
passivity theorems 8.5-2 to 8.5-4.
"""

from ...lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "ACTIVATIONS": ".common",
    "INPUT_SIGNALS": ".common",
    "activation": ".common",
    "input_index": ".common",
    "input_names": ".common",
    "BASES": ".functional_link",
    "FunctionalLinkNN": ".functional_link",
    "RBFGrid": ".functional_link",
    "RandomFeatures": ".functional_link",
    "TUNINGS": ".two_layer",
    "TwoLayerNN": ".two_layer",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
