"""Gain sweeps: the full grid over named controller gains."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

from .scenario import Scenario, _format_value, _gain_value


def gain_sweep(
    grid: Mapping[str, Sequence], base: Scenario | Sequence[Scenario] | None = None
) -> list[Scenario]:
    """Every combination of the gain values in ``grid`` (a Cartesian product), for every base.

    ``gain_sweep({"kp": [50, 100], "kv": [10, 20]})`` gives 4 scenarios, the last name varying
    fastest (``itertools.product`` order). With a list of base scenarios (e.g. from
    :func:`monte_carlo`) each base is combined with each grid point: len(base) × Π len(values)
    runs, re-indexed 0, 1, …. A value may be a scalar or a per-joint vector / matrix.
    """
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError(f"grid must be a non-empty mapping of gain names to values, got {grid!r}")
    axes = {}
    for name, values in grid.items():
        if isinstance(values, str) or not isinstance(values, Sequence) or len(values) == 0:
            raise ValueError(f"grid[{name!r}] must be a non-empty list of values, got {values!r}")
        axes[name] = [_gain_value(name, v) for v in values]
    bases = [Scenario()] if base is None else [base] if isinstance(base, Scenario) else list(base)
    out: list[Scenario] = []
    for b in bases:
        for point in itertools.product(*axes.values()):
            gains = dict(zip(axes, point, strict=True))
            label = ", ".join(f"{k}={_format_value(v)}" for k, v in gains.items())
            if b.label:
                label = f"{b.label}; {label}"
            out.append(b.replace(index=len(out), label=label, gains={**b.gain_values, **gains}))
    return out
