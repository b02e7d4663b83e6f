"""Batches: scenarios, seeds, gain grids, and identical runs serially, in processes and on Dask."""

import csv
import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import arms
from armcontrol.sim import Sensors, SimulationError
from armcontrol.sim.batch import (
    BatchJob,
    BatchResult,
    RunRecord,
    Scenario,
    gain_sweep,
    monte_carlo,
    pd,
    run_batch,
    run_metrics,
    run_seed_sequences,
)
from armcontrol.sim.batch.monte_carlo import STREAMS, integer_seed
from armcontrol.sim.result import ARRAYS
from armcontrol.trajectory.sinusoid import Sinusoid

pytestmark = pytest.mark.slow

DURATION = 0.5
REFERENCE = Sinusoid.create([0.1, 0.2], 0.5, 5.0)


def two_link_job(**changes) -> BatchJob:
    """Computed torque on the two-link arm, 1 kHz, noisy encoders (seeded per scenario)."""
    kw = dict(
        robot="two_link",
        reference=REFERENCE,
        duration=DURATION,
        gains={"kp": 100.0, "kv": 20.0},
        options={"period": 1e-3, "substeps": 5, "sensors": Sensors(position_noise=1e-4)},
    )
    kw.update(changes)
    return BatchJob(**kw)


def mixed_scenarios() -> list[Scenario]:
    """Four Monte Carlo runs (payload, parameter errors, q0 offset, noise) and one that diverges."""
    runs = monte_carlo(
        4,
        seed=2024,
        payload_mass=(0.0, 2.0),
        parameter_error=0.3,
        initial_offset=0.05,
        joints=2,
        sensor_noise=True,
    )
    diverging = Scenario(
        index=4,
        label="diverges",
        gains={"kp": -2000.0},
        sensor_seed=5,
        settings={"state_bound": 100.0},
    )
    return [*runs, diverging]


def assert_same_runs(a: BatchResult, b: BatchResult) -> None:
    """Per-run records equal: status, message and every result array bit for bit; metrics to
    1e-13 relative. (A metric is a numpy reduction over the arrays; its last bit can depend on
    the arrays' memory alignment in each process, through numpy's SIMD summation. Measured:
    an RMS of 0.027607431379052777 against ...277 for bitwise-equal errors.)"""
    assert len(a) == len(b)
    for ra, rb in zip(a.runs, b.runs, strict=True):
        assert (ra.index, ra.scenario, ra.status, ra.message) == (
            rb.index,
            rb.scenario,
            rb.status,
            rb.message,
        )
        assert ra.metrics.keys() == rb.metrics.keys()
        for k in ra.metrics:
            np.testing.assert_allclose(
                ra.metrics[k], rb.metrics[k], rtol=1e-13, atol=0, equal_nan=True, err_msg=k
            )
        if ra.result is not None or rb.result is not None:
            for name in ARRAYS:
                x, y = getattr(ra.result, name), getattr(rb.result, name)
                assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True), name


@pytest.fixture(scope="module")
def serial_batch() -> BatchResult:
    return run_batch(
        two_link_job(), mixed_scenarios(), workers=1, progress=False, keep_results=True
    )


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        host="127.0.0.1",
        dashboard_address=None,
        processes=True,
    ) as c:
        yield c


# --- seeds and generators ---------------------------------------------------------------------


def test_monte_carlo_seeds_follow_the_seed_sequence_tree():
    runs = monte_carlo(6, 11, payload_mass=(1.0, 3.0), parameter_error=0.2, sensor_noise=True)
    for i, s in enumerate(runs):
        # independent derivation: child i of SeedSequence(11), then its sub-streams
        streams = np.random.SeedSequence(11).spawn(6)[i].spawn(len(STREAMS))
        expected_mass = np.random.default_rng(streams[0]).uniform(1.0, 3.0)
        assert s.payload_mass == expected_mass
        assert s.parameter_seed == integer_seed(streams[1])
        assert s.sensor_seed == integer_seed(streams[3])
        assert (s.index, s.parameter_error) == (i, 0.2)
    assert len({s.parameter_seed for s in runs}) == 6
    assert len({s.sensor_seed for s in runs}) == 6


def test_monte_carlo_run_i_depends_only_on_master_seed_and_i():
    full = monte_carlo(8, 3, payload_mass=(0, 1), initial_offset=[0.1, 0.2], sensor_noise=True)
    assert (
        monte_carlo(8, 3, payload_mass=(0, 1), initial_offset=[0.1, 0.2], sensor_noise=True) == full
    )
    # a shorter batch is a prefix
    assert (
        monte_carlo(3, 3, payload_mass=(0, 1), initial_offset=[0.1, 0.2], sensor_noise=True)
        == (full[:3])
    )
    # switching an option on or off leaves the other draws unchanged (separate sub-streams)
    no_payload = monte_carlo(8, 3, initial_offset=[0.1, 0.2], sensor_noise=True)
    assert [s.initial_offset for s in no_payload] == [s.initial_offset for s in full]
    assert [s.sensor_seed for s in no_payload] == [s.sensor_seed for s in full]
    other = monte_carlo(8, 4, payload_mass=(0, 1), initial_offset=[0.1, 0.2], sensor_noise=True)
    assert all(a.payload_mass != b.payload_mass for a, b in zip(full, other, strict=True))
    for s in full:
        assert 0 <= s.payload_mass <= 1
        assert abs(s.initial_offset[0]) <= 0.1 and abs(s.initial_offset[1]) <= 0.2


def test_run_seed_sequences_refuse_bad_input():
    with pytest.raises(ValueError, match="seed must be an integer"):
        run_seed_sequences(-1, 3)
    with pytest.raises(ValueError, match="needs joints"):
        monte_carlo(2, 0, initial_offset=0.1)
    with pytest.raises(ValueError, match="payload_mass"):
        monte_carlo(2, 0, payload_mass=(2.0, 1.0))


@given(
    st.lists(
        st.lists(st.floats(0.1, 1e3), min_size=1, max_size=4, unique=True),
        min_size=1,
        max_size=3,
    ),
    st.integers(1, 3),
)
def test_gain_sweep_covers_every_combination_once(axes, bases):
    names = [f"k{i}" for i in range(len(axes))]
    grid = dict(zip(names, axes, strict=True))
    base = [Scenario(label=f"b{j}", payload_mass=j, gains={"other": 7.0}) for j in range(bases)]
    runs = gain_sweep(grid, base)
    assert len(runs) == bases * math.prod(len(a) for a in axes)
    assert [s.index for s in runs] == list(range(len(runs)))
    got = {(s.payload_mass, tuple(s.gain_values[k] for k in names)) for s in runs}
    want = {(float(j), p) for j in range(bases) for p in itertools.product(*axes)}
    assert got == want
    assert all(s.gain_values["other"] == 7.0 for s in runs)


def test_gain_sweep_order_and_labels():
    runs = gain_sweep({"kp": [50, 100], "kv": [10, (20, 30)]})
    assert [s.label for s in runs] == [
        "kp=50, kv=10",
        "kp=50, kv=[20, 30]",
        "kp=100, kv=10",
        "kp=100, kv=[20, 30]",
    ]
    with pytest.raises(ValueError, match=r"grid\['kp'\]"):
        gain_sweep({"kp": []})


def test_scenario_validates_and_normalizes():
    s = Scenario(gains={"kv": np.array([1, 2]), "kp": 3}, initial_offset=np.array([0.1, 0.2]))
    assert s.gains == (("kp", 3.0), ("kv", (1.0, 2.0)))
    assert s.initial_offset == (0.1, 0.2)
    assert s == Scenario(gains=[("kp", 3.0), ("kv", [1.0, 2.0])], initial_offset=[0.1, 0.2])
    hash(s)
    for kw, field in (
        ({"payload_mass": -1.0}, "payload_mass"),
        ({"parameter_error": 1.0}, "parameter_error"),
        ({"parameter_seed": 1.5}, "parameter_seed"),
        ({"initial_offset": [np.nan]}, "initial_offset"),
        ({"gains": {"kp": "high"}}, "gains"),
        ({"gains": {"2kp": 1.0}}, "gains"),
    ):
        with pytest.raises(ValueError, match=f"scenario.{field}"):
            Scenario(**kw)


# --- the job ----------------------------------------------------------------------------------


def test_job_applies_each_scenario_field():
    job = two_link_job(payload_com=(0.0, 0.0, 0.0))
    nominal = arms.get("two_link")
    s = Scenario(
        payload_mass=0.5,
        parameter_error=0.2,
        parameter_seed=9,
        initial_offset=(0.03, -0.02),
        sensor_seed=4,
        gains={"kp": 80.0},
        settings={"duration": 0.1},
    )
    plant = job.plant_robot(s)
    expected = nominal.perturbed(0.2, 9).with_payload(0.5)
    for a, b in zip(plant.links, expected.links, strict=True):
        assert a.mass == b.mass and np.array_equal(a.inertia, b.inertia)
    assert plant.links[-1].mass == nominal.perturbed(0.2, 9).links[-1].mass + 0.5
    controller = job.make_controller(s)
    assert controller.model is job.robot  # the controller knows the nominal arm only
    assert np.array_equal(controller.kp, 80.0 * np.eye(2)) and np.array_equal(
        controller.kv, 20.0 * np.eye(2)
    )
    result = job(s)
    assert result.t[-1] == pytest.approx(0.1)
    assert np.array_equal(result.q[0], REFERENCE(0.0).q + np.array([0.03, -0.02]))
    other_noise = job(s.replace(sensor_seed=5))
    assert not np.array_equal(result.q_measured, other_noise.q_measured)
    assert np.array_equal(job(s).q_measured, result.q_measured)


def test_job_refuses_bad_options_and_unseeded_noise():
    with pytest.raises(ValueError, match="'periode' is not a simulate"):
        two_link_job(options={"periode": 1e-3})
    with pytest.raises(ValueError, match="unknown arm"):
        two_link_job(robot="no_such_arm")
    job = two_link_job()
    with pytest.raises(ValueError, match="noise but no seed"):
        job(Scenario())
    with pytest.raises(ValueError, match="initial_offset has 3 entries"):
        job(Scenario(sensor_seed=1, initial_offset=(0.1, 0.1, 0.1)))


# --- running batches --------------------------------------------------------------------------


def test_serial_batch_equals_single_runs(serial_batch):
    job = two_link_job()
    for record, s in zip(serial_batch.runs, mixed_scenarios(), strict=True):
        try:
            single = job(s)
        except SimulationError as exc:
            single = exc.result
        for name in ARRAYS:
            assert np.array_equal(getattr(record.result, name), getattr(single, name)), name
        expected = run_metrics(single)
        assert record.metrics.keys() == expected.keys()
        for k in expected:  # reductions: last bit may follow memory alignment (see above)
            np.testing.assert_allclose(
                record.metrics[k], expected[k], rtol=1e-13, atol=0, err_msg=k
            )


def test_process_pool_gives_identical_runs(serial_batch):
    batch = run_batch(
        two_link_job(), mixed_scenarios(), workers=2, progress=False, keep_results=True
    )
    assert (batch.backend, batch.workers) == ("processes", 2)
    assert_same_runs(batch, serial_batch)


def test_dask_cluster_gives_identical_runs(serial_batch, cluster):
    distributed = pytest.importorskip("distributed")
    with distributed.Client(cluster) as client:
        batch = run_batch(
            two_link_job(), mixed_scenarios(), client=client, progress=False, keep_results=True
        )
    assert (batch.backend, batch.workers) == ("dask", 2)
    assert_same_runs(batch, serial_batch)
    # the same call given only the scheduler's address
    by_address = run_batch(
        two_link_job(), mixed_scenarios(), client=cluster.scheduler_address, progress=False
    )
    assert by_address.backend == "dask"
    assert all(r.result is None for r in by_address.runs)
    for a, b in zip(by_address.runs, serial_batch.runs, strict=True):
        assert a.status == b.status and a.metrics.keys() == b.metrics.keys()
        assert all(np.array_equal(a.metrics[k], b.metrics[k]) for k in a.metrics)


def test_a_failing_run_is_recorded_and_the_batch_goes_on(serial_batch):
    failed = serial_batch.failures
    assert [r.index for r in failed] == [4]
    r = failed[0]
    assert r.status == "failed"
    assert "simulation stopped at t =" in r.message and "state_bound = 100" in r.message
    # the partial result's metrics are kept: fewer samples than a full run, a large error
    assert 1 <= r.metrics["samples"] < DURATION / 1e-3 + 1
    assert r.metrics["max_error"] > 1.0
    assert len(r.result) == r.metrics["samples"]
    assert [x.status for x in serial_batch.completed] == ["completed"] * 4
    assert all(x.metrics["samples"] == DURATION / 1e-3 + 1 for x in serial_batch.completed)
    text = serial_batch.summary()
    assert "4 completed, 1 not" in text and "run 4 failed" in text


def test_an_exception_other_than_simulation_error_is_recorded():
    scenarios = [Scenario(index=0, sensor_seed=1), Scenario(index=1)]  # run 1: unseeded noise
    batch = run_batch(two_link_job(), scenarios, workers=1, progress=False)
    assert [r.status for r in batch.runs] == ["completed", "error"]
    assert batch.runs[1].message.startswith("ValueError: scenario 1: the sensors have noise")
    assert batch.runs[1].metrics == {}


def test_diverging_pd_sweep_records_the_unstable_gains():
    job = BatchJob("two_link", REFERENCE, 0.2, controller=pd, options={"period": 1e-3})
    runs = gain_sweep(
        {"kp": [-3000.0, 400.0], "kv": [40.0]}, Scenario(settings={"state_bound": 50.0})
    )
    batch = run_batch(job, runs, workers=1, progress=False)
    assert [r.status for r in batch.runs] == ["failed", "completed"]
    assert batch.worst().index == 1  # the worst *completed* run


# --- aggregation ------------------------------------------------------------------------------


def synthetic_batch() -> BatchResult:
    values = [3.0, 1.0, 4.0, 1.5, 9.0, 2.6]
    runs = [
        RunRecord(
            index=i,
            scenario=Scenario(index=i, gains={"kp": float(i)}),
            status="completed",
            metrics={"max_error": v, "peak_torque": 10 - v},
        )
        for i, v in enumerate(values)
    ]
    runs.append(
        RunRecord(
            index=6,
            scenario=Scenario(index=6),
            status="failed",
            message="stopped",
            metrics={"max_error": 100.0},
        )
    )
    return BatchResult(runs=tuple(runs), wall_time=2.0, backend="serial", workers=1)


def test_percentiles_and_worst_case_over_completed_runs():
    b = synthetic_batch()
    completed = np.array([3.0, 1.0, 4.0, 1.5, 9.0, 2.6])
    pct = b.percentiles()
    for p in (5, 50, 95):
        assert pct["max_error"][p] == np.percentile(completed, p)
    assert pct["max_error"][50] == pytest.approx(2.8)
    assert b.worst("max_error").index == 4
    assert b.worst("peak_torque").index == 1
    assert b.throughput == 3.5
    assert np.isnan(b.metric("peak_torque")[6])
    with pytest.raises(KeyError, match="no run has metric 'rms'"):
        b.metric("rms")


def test_csv_round_trip(tmp_path, serial_batch):
    path = tmp_path / "batch.csv"
    serial_batch.to_csv(path)
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(serial_batch)
    for row, rec in zip(rows, serial_batch.runs, strict=True):
        assert int(row["run"]) == rec.index and row["status"] == rec.status
        for k, v in rec.metrics.items():
            assert float(row[k]) == v or (math.isnan(v) and math.isnan(float(row[k])))
        offset = [float(x) for x in row["initial_offset"].split()]
        assert tuple(offset) == rec.scenario.initial_offset
        assert row["message"] == rec.message
    assert rows[4]["gain_kp"] == "-2000.0" and rows[0]["gain_kp"] == ""


def test_summary_names_percentiles_and_the_worst_case():
    text = synthetic_batch().summary(metrics=("max_error",))
    lines = text.splitlines()
    assert lines[0].startswith("batch: 7 runs, 6 completed, 1 not")
    assert "p5" in lines[1] and "p95" in lines[1]
    assert lines[2].split()[-1] == "4"
    assert "worst case: run 4 (kp=4)" in text
    assert "run 6 failed (nominal): stopped" in text


def test_run_batch_refuses_bad_input():
    with pytest.raises(ValueError, match=r"scenarios\[0\] must be a Scenario"):
        run_batch(two_link_job(), [{"kp": 1}], progress=False)
    with pytest.raises(ValueError, match="workers must be a positive integer"):
        run_batch(two_link_job(), [Scenario()], workers=0, progress=False)
    with pytest.raises(ValueError, match="must be picklable"):
        run_batch(lambda s: None, [Scenario(), Scenario()], workers=2, progress=False)


def _dies_on_run_3(scenario: Scenario):
    """A make_run whose worker process dies (module level: it is pickled into the workers)."""
    import os

    if scenario.index == 3:
        os._exit(3)
    return two_link_job()(scenario)


def test_a_lost_worker_becomes_error_records_not_a_crash():
    scenarios = [Scenario(index=i, label=f"run {i}", sensor_seed=i) for i in range(6)]
    res = run_batch(_dies_on_run_3, scenarios, workers=2, progress=False)
    assert len(res.runs) == 6 and [r.index for r in res.runs] == list(range(6))
    lost = [r for r in res.runs if r.status == "error"]
    assert any(r.index == 3 for r in lost)
    assert all("the worker running it failed" in r.message for r in lost)
    assert all(r.status == "completed" for r in res.runs if r not in lost)
