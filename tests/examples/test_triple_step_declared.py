"""The triple-step examples' declarations, without simulating: their runs and claims under
stable keys, the full run's extra variants and their claims, every ts-4.3 comparison line
judged again in ts-variants under both of the baseline's gain choices."""

from armcontrol.examples import get
from armcontrol.examples.declaration import _claims_of, _runs_of
from armcontrol.examples.triple_step import circle


def _keys(example_id: str, quick: bool) -> tuple[list[str], list[str]]:
    example = get(example_id).EXAMPLE
    runs = [r.key for r in _runs_of(example, quick)]
    return runs, [c.key for c in _claims_of(example, quick)]


def test_ts_4_3_judges_each_paper_claim_against_both_baselines():
    runs, claims = _keys("ts-4.3", False)
    controllers = ("ts", "smc_sign", "smc_bl")
    assert runs == [f"{c}_{s}" for s in ("0kg", "10kg", "0kg_d") for c in controllers]
    # (3 claims × 2 situations + the disturbance claim) × 2 baselines, and the analytic check
    assert len(claims) == 15 and claims[-1] == "analytic_error"
    sources = {c.key: c.source for c in _claims_of(get("ts-4.3").EXAMPLE, False)}
    assert all(sources[line.key] == "book" for line in circle.lines())


def test_ts_variants_full_run_adds_the_expensive_variants_and_their_pole_checks():
    quick_runs, quick_claims = _keys("ts-variants", True)
    full_runs, full_claims = _keys("ts-variants", False)
    assert set(full_runs) - set(quick_runs) == {"control_10khz", "continuous"}
    assert set(full_claims) - set(quick_claims) == {
        "poles_settling_control_10khz",
        "poles_settling_continuous",
    }
    assert [k for k in full_claims if k.startswith("gains_")] == [
        f"gains_{line.key}" for line in circle.lines()
    ]


def test_every_ts_4_3_line_has_its_runs_in_ts_variants():
    from armcontrol.examples.triple_step.variants import baseline_key

    runs, _ = _keys("ts-variants", True)
    for line in circle.lines():
        for gains in ("5.116", "notes"):
            assert baseline_key("ts", line.situation, gains) in runs
            assert baseline_key(line.baseline, line.situation, gains) in runs
