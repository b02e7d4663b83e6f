"""The neural-network laws of chapter 8, each with its important variants.

Every net starts from zero output weights on the catalogue's two-link job (payload and τ_d
unknown to it): the functional-link net on an RBF grid and on a fixed sigmoid layer, the
two-layer net with the augmented tuning (sigmoid; tanh with full F, G and H matrices) and with
direct back-propagation (gaussian units). Learning rates are high enough that the weights
move visibly within the 0.3 s job.
"""

from __future__ import annotations

import numpy as np

from armcontrol.control.neural import FunctionalLinkNN, RBFGrid, TwoLayerNN, input_index

from .example import Example


def _grid():
    """5 × 5 × 3 RBFs on (q_d1, q_d2, q̇_d1) around the catalogue reference."""
    inputs = [input_index(2, "q_d", 0), input_index(2, "q_d", 1), input_index(2, "qd_d", 0)]
    return RBFGrid.create(inputs, [0.0, 0.5, -1.0], [0.8, 1.3, 1.0], [5, 5, 3])


def _spd(size: int, scale: float, seed: int) -> np.ndarray:
    """A full symmetric positive-definite gain (off-diagonal entries exercise the full path)."""
    a = np.random.default_rng(seed).uniform(-0.3, 0.3, size=(size, size))
    return scale * (np.eye(size) + 0.5 * (a @ a.T) / size)


EXAMPLES = [
    Example(
        "FunctionalLinkNN (RBF grid, e-modification)",
        lambda: FunctionalLinkNN.create(2, 5.0, 20.0, 200.0, 0.05, grid=_grid()),
    ),
    Example(
        "FunctionalLinkNN (fixed sigmoid layer, output gain H)",
        lambda: FunctionalLinkNN.create(
            2, 5.0, 20.0, 50.0, 0.1, basis="sigmoid", hidden=8, seed=3, H=[1.0, 0.5]
        ),
    ),
    Example(
        "TwoLayerNN (augmented, sigmoid)",
        lambda: TwoLayerNN.create(2, 10, 5.0, 20.0, 50.0, 50.0, 0.05, 0.1, 10.0, seed=1),
    ),
    Example(
        "TwoLayerNN (augmented, tanh, full F, G, H)",
        lambda: TwoLayerNN.create(
            2,
            6,
            5.0,
            20.0,
            _spd(7, 40.0, 1),
            _spd(11, 20.0, 2),
            0.02,
            [0.1, 0.2],
            5.0,
            activation="tanh",
            H=_spd(2, 1.0, 3),
            seed=2,
        ),
    ),
    Example(
        "TwoLayerNN (direct backprop, gaussian)",
        lambda: TwoLayerNN.backprop(2, 8, 5.0, 20.0, 50.0, 50.0, activation="gaussian", seed=4),
    ),
]
