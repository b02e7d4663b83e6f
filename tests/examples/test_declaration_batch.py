"""An Example's optional ``batch``: the runner hands it every run at once (e.g. one batch on
worker processes, ex. ch5-6-mismatch) instead of simulating them one by one."""

from types import SimpleNamespace

import numpy as np
import pytest

from armcontrol.examples.declaration import Claim, Example, Run, run_example


def _refused(quick):
    raise AssertionError("a run of a batched example was simulated on its own")


def _example(batch) -> Example:
    return Example(
        id="test-batch",
        title="a batched toy",
        runs=(Run("a", _refused), Run("b", _refused)),
        claims=(Claim("sum", "a + b = 3", "own", lambda m: (m.total == 3.0, f"{m.total:g}")),),
        measure=lambda m: {"total": float(sum(r.q[0, 0] for r in m.runs.values()))},
        batch=batch,
    )


def test_the_batch_makes_every_run_and_gets_quick():
    seen = []

    def batch(runs, quick):
        seen.append(([r.key for r in runs], quick))
        return {"a": SimpleNamespace(q=np.ones((1, 1))), "b": SimpleNamespace(q=np.full((1, 1), 2))}

    outcome = run_example(_example(batch), quick=True)
    assert seen == [(["a", "b"], True)]
    assert list(outcome.results) == ["a", "b"] and outcome.statement("sum").reproduced


def test_a_batch_that_returns_other_runs_is_refused():
    def batch(runs, quick):
        return {"a": SimpleNamespace(q=np.ones((1, 1)))}

    with pytest.raises(ValueError, match=r"batch\(\) returned \['a'\], not the runs \['a', 'b'\]"):
        run_example(_example(batch))
