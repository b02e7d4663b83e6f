"""Output decimation of digital runs (issue 12, item 6): ``output_interval = k·T`` computes
every sample and keeps every k-th (and the last), bitwise the rows of the full run; the
metrics that need every sample come from every sample; a job too large is told the
output_interval that fits."""

from __future__ import annotations

import numpy as np
import pytest

from armcontrol.control import PD, ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.sim import (
    Actuation,
    RigidArm,
    Sensors,
    SimulationError,
    digital_loop,
    python_loop,
    simulate,
)
from armcontrol.sim.metrics import (
    control_total_variation,
    max_error,
    peak_torque,
    rms_error,
    settling_time,
    summary,
)
from armcontrol.sim.result import ARRAYS
from armcontrol.trajectory import Sinusoid

ROBOT = get("two_link")
SINE = Sinusoid.create(np.array([0.3, -0.2]), 0.4, 2.0)
T = 1e-3
# a delay and a rate limit read the torques of earlier samples (across chunk boundaries), the
# noise a random stream drawn chunk by chunk
HARD = dict(
    actuation=Actuation(delay=3, rate_limit=200.0, torque_limit=40.0),
    sensors=Sensors(position_noise=1e-4, seed=4),
)


def kept(N: int, k: int) -> np.ndarray:
    """The sample indices a run of N + 1 samples keeps: 0, k, 2k, … and N."""
    return np.unique(np.r_[np.arange(0, N + 1, k), N])


def run(duration=1.0, **kw):
    controller = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    return simulate(RigidArm(ROBOT), controller, SINE, duration, period=T, **kw)


@pytest.fixture
def small_chunks(monkeypatch):
    """Chunks of 7 samples: every chunk boundary (and its torque history) is exercised."""
    monkeypatch.setattr(digital_loop, "CHUNK", 7)
    monkeypatch.setattr(python_loop, "CHUNK", 7)


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
@pytest.mark.parametrize("k", [1, 2, 3, 7, 250, 1000])
def test_a_decimated_run_is_every_kth_row_of_the_full_run_bitwise(compiled, k, small_chunks):
    duration = 0.3 if not compiled else 1.0
    full = run(duration, compiled=compiled, **HARD)
    part = run(duration, compiled=compiled, output_interval=k * T, **HARD)
    N = len(full) - 1
    rows = kept(N, k)
    assert len(part) == -(-N // k) + 1 == rows.size  # ⌈N/k⌉ + 1
    for name in ARRAYS:
        assert np.array_equal(getattr(part, name), getattr(full, name)[rows]), name
    if k > 1:
        assert part.info["output_interval"] == k * T and part.info["logged_every"] == k


def test_the_loop_keeps_one_chunk_not_the_whole_run_when_decimating(monkeypatch):
    """The compiled loop writes into a log of (history + CHUNK) rows, not N + 1."""
    from armcontrol.sim import sample_log

    sizes = []
    original = sample_log.new_log

    def recording(rows, *args, **kw):
        sizes.append(rows)
        return original(rows, *args, **kw)

    monkeypatch.setattr(sample_log, "new_log", recording)
    run(5.0, output_interval=100 * T)
    assert sizes == [1 + digital_loop.CHUNK]  # one history row (no delay) + one chunk


def test_metrics_needing_every_sample_are_computed_from_every_sample():
    """A torque that chatters (velocity noise through k_v): the TV of the kept samples is far
    below the run's; the summary of the decimated run reports the run's (the full run's metric
    functions are the reference values)."""
    noisy = dict(sensors=Sensors(velocity_noise=0.1, seed=4))
    full = run(2.0, **noisy)
    part = run(2.0, output_interval=50 * T, **noisy)
    s = summary(part)
    # (sums in another order: equal to rounding)
    np.testing.assert_allclose(s.control_total_variation, control_total_variation(full), rtol=1e-12)
    np.testing.assert_array_equal(s.peak_torque, peak_torque(full))
    np.testing.assert_array_equal(s.max_error, max_error(full))
    np.testing.assert_array_equal(s.settling_time, settling_time(full, s.tolerance))
    np.testing.assert_allclose(s.rms_error, rms_error(full), rtol=1e-12)
    assert np.all(control_total_variation(part) < 0.2 * control_total_variation(full))
    assert "from all 2,001 samples" in s.basis and "one in 50" in s.basis
    assert "metrics: rms, max error, settling, peak torque and TV from all" in str(s)
    assert summary(full).basis == ""


def test_a_diverging_decimated_run_keeps_its_last_sample(tmp_path):
    controller = PD.create(2, -100.0, -10.0, allow_unstable=True)
    kw = dict(q0=[0.4, -0.3], state_bound=1e3, period=T)
    with pytest.raises(SimulationError) as full:
        simulate(RigidArm(ROBOT), controller, SINE, 5.0, **kw)
    with pytest.raises(SimulationError) as part:
        simulate(RigidArm(ROBOT), controller, SINE, 5.0, output_interval=10 * T, **kw)
    f, p = full.value.result, part.value.result
    assert str(part.value) == str(full.value)  # the same stop, the same words
    assert p.info["status"] == f.info["status"] and "stopped" in p.info["status"]
    rows = kept(len(f) - 1, 10)
    for name in ARRAYS:
        assert np.array_equal(getattr(p, name), getattr(f, name)[rows]), name


@pytest.mark.parametrize("interval", [1.5e-3, 0.5e-3, 2.0000001e-3, 1e308])
def test_an_output_interval_that_is_not_whole_periods_is_refused(interval):
    with pytest.raises(ValueError, match="output_interval must be a whole number of periods"):
        run(0.1, output_interval=interval)


@pytest.mark.parametrize("stream", [False, True])
def test_log_substeps_and_decimation_are_refused_together_saying_why(tmp_path, stream):
    from armcontrol.sim.sample_log import SUBSTEPS_DECIMATED

    kw = dict(stream_to=tmp_path / "r.h5") if stream else {}
    with pytest.raises(ValueError) as refused:
        run(0.1, output_interval=2 * T, log_substeps=True, **kw)
    assert str(refused.value) == SUBSTEPS_DECIMATED
    assert "every integration step" in SUBSTEPS_DECIMATED and "alias" in SUBSTEPS_DECIMATED
    assert list(tmp_path.iterdir()) == []


# --- the budget ------------------------------------------------------------------------------
JOB = """
[robot]
arm = "two_link"
[controller]
type = "computed_torque"
kp = 100.0
kv = 20.0
[reference]
type = "sinusoid"
amplitude = 0.3
period = 2.0
[simulation]
duration = 1000.0
period = 0.001
{extra}
"""


def test_validate_proposes_an_output_interval_for_a_digital_job_too_large(tmp_path, monkeypatch):
    from armcontrol.config import ConfigError, load_config
    from armcontrol.sim import budget

    monkeypatch.setattr(budget, "available_memory", lambda: 50 * 2**20)  # a 50 MiB machine
    monkeypatch.setattr(budget, "STREAM_BYTES", 2**40)  # (kept in memory: memory decides)
    path = tmp_path / "job.toml"
    path.write_text(JOB.format(extra=""))
    with pytest.raises(ConfigError) as refused:
        load_config(path)
    (issue,) = refused.value.issues
    assert issue.path == "simulation.duration"
    assert "lengthen period to" in issue.allowed
    interval = float(issue.allowed.split("set output_interval = ")[1].split(" s")[0])
    k = round(interval / 1e-3)
    assert k > 1 and abs(k * 1e-3 - interval) < 1e-12  # a whole number of periods
    path.write_text(JOB.format(extra=f"output_interval = {interval}"))
    assert load_config(path).settings["output_interval"] == interval  # it fits
    # a smaller interval that does not fit is refused naming output_interval itself
    path.write_text(JOB.format(extra="output_interval = 0.002"))
    with pytest.raises(ConfigError) as again:
        load_config(path)
    assert again.value.issues[0].path == "simulation.output_interval"
    assert "set output_interval = " in again.value.issues[0].allowed


def test_the_toml_refuses_an_output_interval_as_simulate_does(tmp_path):
    from armcontrol.config import ConfigError, load_config

    path = tmp_path / "job.toml"
    path.write_text(JOB.format(extra="output_interval = 0.0015").replace("1000.0", "1.0"))
    with pytest.raises(ConfigError) as refused:
        load_config(path)
    (issue,) = refused.value.issues
    assert issue.path == "simulation.output_interval"
    with pytest.raises(ValueError) as api:
        run(1.0, output_interval=0.0015)
    assert issue.allowed in str(api.value)
