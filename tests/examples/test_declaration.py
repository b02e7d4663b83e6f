"""The declaration layer of the examples: an Example's runs, measurements and claims read by one
runner (armcontrol.examples.declaration), and its coexistence with examples not yet declared."""

from types import SimpleNamespace

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, get
from armcontrol.examples.declaration import Claim, Example, Metric, Run, run_example


def _result(value: float) -> SimpleNamespace:
    """A stand-in for a run's Result: the runner only hands it to the measurements."""
    return SimpleNamespace(q=np.full((3, 1), value))


def _example(threshold: float = 1.0) -> Example:
    return Example(
        id="test-1",
        title="a toy",
        runs=(Run("small", lambda quick: _result(0.5 if quick else 0.1), "small run"),),
        measure=lambda m: {"peak": float(np.max(np.abs(m.runs["small"].q)))},
        claims=(
            Claim(
                "peak_below",
                f"peak below {threshold}",
                "book",
                lambda m: (m.peak < threshold, f"peak = {m.peak:g}"),
            ),  # fmt: skip
            Claim("quick_seen", "quick is passed", "own", lambda m: (m.quick, f"{m.quick}")),
        ),
        metrics=(Metric("small run", "peak", lambda m: f"{m.peak:g}"),),
        notes=("fixed", lambda m: f"peak {m.peak:g}"),
    )


def test_runner_judges_each_claim_on_the_measured_runs():
    outcome = run_example(_example(), quick=True)
    assert list(outcome.results) == ["small"] and outcome.labels == {"small": "small run"}
    assert outcome.statement("peak_below").reproduced
    assert outcome.statement("peak_below").measured == "peak = 0.5"
    assert outcome.statement("quick_seen").reproduced
    assert outcome.metrics == [("small run", "peak", "0.5")]
    assert outcome.notes == ["fixed", "peak 0.5"]
    assert "[REPRODUCED] peak below 1" in outcome.verdict


def test_a_claim_that_fails_is_reported_not_reproduced():
    outcome = run_example(_example(threshold=0.2), quick=True)
    assert not outcome.statement("peak_below").reproduced
    assert "[NOT REPRODUCED] peak below 0.2" in outcome.verdict
    assert "0 of 1 statements of the book reproduced" in outcome.verdict


def test_statements_are_found_by_key_not_by_text():
    outcome = run_example(_example(), quick=False)
    with pytest.raises(KeyError, match="no statement 'peak'"):
        outcome.statement("peak")  # a prefix of the text is not a key


@pytest.mark.parametrize("key", ["T = 5 ms", "Upper", "", "a-b"])
def test_keys_are_identifiers(key):
    with pytest.raises(ValueError, match="lower-case ASCII identifier"):
        Run(key, lambda quick: None)
    with pytest.raises(ValueError, match="lower-case ASCII identifier"):
        Claim(key, "text", "book", lambda m: (True, ""))


def test_doubled_keys_and_unknown_sources_are_refused():
    with pytest.raises(ValueError, match="Claim.source"):
        Claim("a", "text", "paper", lambda m: (True, ""))
    claim = Claim("a", "text", "own", lambda m: (True, ""))
    with pytest.raises(ValueError, match="claim keys used twice"):
        Example("x", "t", runs=(), claims=(claim, claim))
    run = Run("r", lambda quick: _result(0.0))
    with pytest.raises(ValueError, match="run keys used twice"):
        run_example(Example("x", "t", runs=(run, run), claims=()))


def test_every_example_is_a_declaration_without_a_procedural_run():
    """Issue #11: every worked example is a declaration read by the one runner (53 of them: the
    book's chapters 3-10 and the paper's section 4), none keeps a run() of its own."""
    assert len(EXAMPLES) == 53
    for name in EXAMPLES:
        module = get(name)
        assert isinstance(getattr(module, "EXAMPLE", None), Example), name
        assert module.EXAMPLE.id == name
        assert not hasattr(module, "run"), name


def test_claims_and_metrics_may_depend_on_quick():
    """A claim about the long run only (e.g. the final value of a 20 s run) is left out of the
    quick run, and doubled keys are refused at run time."""
    base = _example()
    extra = Claim("long_only", "long run only", "own", lambda m: (True, ""))
    example = Example(
        base.id, base.title, base.runs, measure=base.measure,
        claims=lambda quick: base.claims if quick else (*base.claims, extra),
        metrics=lambda quick: base.metrics if quick else (),
    )  # fmt: skip
    assert [s.key for s in run_example(example, quick=True).statements] == [
        "peak_below",
        "quick_seen",
    ]
    full = run_example(example, quick=False)
    assert full.statement("long_only").reproduced and full.metrics == []
    doubled = Example("x", "t", runs=(), claims=lambda quick: (extra, extra))
    with pytest.raises(ValueError, match="claim keys used twice"):
        run_example(doubled)
