"""Streaming a run's result to its file as it runs (issue 12, item 6), digital or continuous:
the file equals the in-memory run's result, the run holds one chunk of samples (not N + 1),
and a run that diverges or is interrupted still leaves a complete file with its status."""

from __future__ import annotations

import pickle
import tracemalloc

import numpy as np
import pytest

from armcontrol.control import PD, ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.sim import (
    Actuation,
    RigidArm,
    SimulationError,
    SimulationInterrupted,
    simulate,
    stop_on_interrupt,
)
from armcontrol.sim.budget import log_bytes
from armcontrol.sim.interrupt import request_stop
from armcontrol.sim.result import ARRAYS, SUBSTEP_ARRAYS, Result, StoredResult
from armcontrol.trajectory import Sinusoid

ROBOT = get("two_link")
SINE = Sinusoid.create(np.array([0.3, -0.2]), 0.4, 2.0)
T = 1e-3


def run(duration, compiled=True, **kw):
    controller = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    return simulate(
        RigidArm(ROBOT), controller, SINE, duration, period=T, compiled=compiled,
        actuation=Actuation(delay=2, rate_limit=500.0), **kw,
    )  # fmt: skip


def leftovers(folder):
    return [p.name for p in folder.iterdir() if ".part-" in p.name]


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
@pytest.mark.parametrize("every", [1, 7])
def test_a_streamed_run_file_equals_the_in_memory_result(tmp_path, compiled, every):
    duration = 3.0 if compiled else 0.5
    kw = dict(output_interval=every * T) if every > 1 else {}
    memory = run(duration, compiled, **kw)
    streamed = run(duration, compiled, stream_to=tmp_path / "r.h5", **kw)
    assert isinstance(streamed, StoredResult) and streamed.path == tmp_path / "r.h5"
    assert not any(name in vars(streamed) for name in ARRAYS)  # nothing read yet
    loaded = Result.load(tmp_path / "r.h5")  # the existing loader reads it
    for name in ARRAYS:
        assert np.array_equal(getattr(loaded, name), getattr(memory, name)), name
        assert np.array_equal(getattr(streamed, name), getattr(memory, name)), name
    assert loaded.info["status"] == memory.info["status"] == "completed"
    assert loaded.state_names == memory.state_names
    assert loaded.plant_state_names == memory.plant_state_names
    assert len(streamed) == len(memory)
    assert leftovers(tmp_path) == []
    with __import__("h5py").File(tmp_path / "r.h5") as f:  # the format of Result.save
        d = f["q"]
        assert d.chunks and d.compression == "gzip" and d.fletcher32


def test_a_streamed_result_pickles_as_its_path_and_reads_lazily(tmp_path):
    streamed = run(0.5, stream_to=tmp_path / "r.h5")
    _ = streamed.q  # read and kept
    clone = pickle.loads(pickle.dumps(streamed))
    assert len(pickle.dumps(streamed)) < 10_000  # the arrays stay in the file
    assert "q" not in vars(clone)
    assert np.array_equal(clone.q, streamed.q)


@pytest.mark.slow
def test_a_streamed_run_holds_one_chunk_not_its_whole_log(tmp_path):
    """Peak memory (tracemalloc, numpy's buffers included) of a streamed run does not grow with
    its length, and is a small part of the log it writes."""

    def peak(duration):
        run(0.01)  # compiled and imported before measuring
        tracemalloc.start()
        run(duration, stream_to=tmp_path / f"r{duration}.h5")
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    short, long = peak(20.0), peak(80.0)
    whole = log_bytes(80_001, 2, 4, 0)  # the 80 s log in memory: 14.7 MB
    assert long < 0.2 * whole
    assert long < short + 1e6  # four times the samples, not more memory (1 MB of slack)


def diverged_in_memory_and_streamed(tmp_path, **kw):
    """An unstable PD run (negative gains) held in memory and streamed: the same error, and
    the file holds the same samples and status; returns the file's result."""
    controller = PD.create(2, -100.0, -10.0, allow_unstable=True)
    kw = dict(q0=[0.4, -0.3], state_bound=1e3, **kw)
    with pytest.raises(SimulationError) as memory:
        simulate(RigidArm(ROBOT), controller, SINE, 5.0, **kw)
    with pytest.raises(SimulationError) as streamed:
        simulate(RigidArm(ROBOT), controller, SINE, 5.0, stream_to=tmp_path / "d.h5", **kw)
    assert str(streamed.value) == str(memory.value)
    back = Result.load(tmp_path / "d.h5")
    assert back.info["status"] == memory.value.result.info["status"]
    assert "stopped at t = " in back.info["status"]
    for name in ARRAYS:
        assert np.array_equal(getattr(back, name), getattr(memory.value.result, name)), name
    assert leftovers(tmp_path) == []
    return back


def test_a_diverged_streamed_run_leaves_its_complete_file_with_its_status(tmp_path):
    diverged_in_memory_and_streamed(tmp_path, period=T)


class StopAfter:
    def __init__(self, t_stop):
        self.t_stop = t_stop

    def __call__(self, t, order=0):
        if t > self.t_stop:
            request_stop()
        return SINE(t)


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_an_interrupted_streamed_run_leaves_a_loadable_partial_file(tmp_path, compiled):
    controller = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    full = simulate(RigidArm(ROBOT), controller, SINE, 3.0, period=T, compiled=compiled)
    with stop_on_interrupt():
        with pytest.raises(SimulationInterrupted) as stopped:
            simulate(
                RigidArm(ROBOT), controller, StopAfter(1.2), 3.0, period=T, compiled=compiled,
                stream_to=tmp_path / "i.h5",
            )  # fmt: skip
    back = Result.load(tmp_path / "i.h5")
    assert 1 < len(back) < len(full)
    assert back.info["status"] == f"interrupted at t = {back.t[-1]:.6g} s"
    assert stopped.value.result.info["status"] == back.info["status"]
    for name in ARRAYS:
        assert np.array_equal(getattr(back, name), getattr(full, name)[: len(back)]), name
    assert leftovers(tmp_path) == []


def test_a_run_that_fails_mid_stream_leaves_no_file(tmp_path):
    def broken(t, order=0):
        if t > 1.5:
            raise RuntimeError("the reference broke")
        return SINE(t)

    controller = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    with pytest.raises(RuntimeError, match="the reference broke"):
        simulate(RigidArm(ROBOT), controller, broken, 3.0, period=T, stream_to=tmp_path / "x.h5")
    assert list(tmp_path.iterdir()) == []


# --- continuous runs: the output grid is known ahead, so they stream alike ----------------------
CONTINUOUS = [(True, "rk4"), (True, "RK45"), (False, "rk4"), (False, "RK45")]
CONTINUOUS_IDS = ["compiled-rk4", "compiled-RK45", "python-rk4", "python-RK45"]


def run_continuous(duration, compiled, method, reference=SINE, **kw):
    controller = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    return simulate(
        RigidArm(ROBOT), controller, reference, duration, compiled=compiled, method=method,
        actuation=Actuation(torque_limit=[40.0, 15.0]), **kw,
    )  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("compiled, method", CONTINUOUS, ids=CONTINUOUS_IDS)
def test_a_streamed_continuous_run_file_equals_the_in_memory_result(tmp_path, compiled, method):
    """2.5 s at 1 ms: 2501 samples, two whole chunks of 1000 and a part, streamed."""
    memory = run_continuous(2.5, compiled, method)
    assert memory.info["loop"] == ("compiled" if compiled else "python")
    streamed = run_continuous(2.5, compiled, method, stream_to=tmp_path / "c.h5")
    assert isinstance(streamed, StoredResult) and len(streamed) == len(memory) == 2501
    loaded = Result.load(tmp_path / "c.h5")
    for name in ARRAYS:
        assert np.array_equal(getattr(loaded, name), getattr(memory, name)), name
        assert np.array_equal(getattr(streamed, name), getattr(memory, name)), name
    assert loaded.info == memory.info and loaded.info["mode"] == "continuous"
    assert loaded.state_names == memory.state_names
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("compiled, method", CONTINUOUS, ids=CONTINUOUS_IDS)
def test_a_diverged_streamed_continuous_run_leaves_its_file_with_its_status(
    tmp_path, compiled, method
):
    back = diverged_in_memory_and_streamed(tmp_path, compiled=compiled, method=method)
    assert 1 < len(back) < 5001


@pytest.mark.slow
@pytest.mark.parametrize("compiled, method", CONTINUOUS, ids=CONTINUOUS_IDS)
def test_an_interrupted_streamed_continuous_run_leaves_a_loadable_partial_file(
    tmp_path, compiled, method
):
    def stopped(**kw):
        with stop_on_interrupt():
            with pytest.raises(SimulationInterrupted) as stop:
                run_continuous(3.0, compiled, method, StopAfter(1.2), **kw)
        return stop.value

    memory = stopped()
    streamed = stopped(stream_to=tmp_path / "i.h5")
    back = Result.load(tmp_path / "i.h5")
    assert 1 < len(back) < 3001 and len(back) == len(memory.result)
    assert back.info["status"] == memory.result.info["status"]
    assert back.info["status"] == f"interrupted at t = {back.t[-1]:.6g} s"
    assert streamed.result.info["status"] == back.info["status"]
    for name in ARRAYS:
        assert np.array_equal(getattr(back, name), getattr(memory.result, name)), name
    assert leftovers(tmp_path) == []


@pytest.mark.slow
def test_a_streamed_continuous_run_holds_one_chunk_not_its_whole_log(tmp_path):
    """As the digital test above: the peak memory of a streamed RK4 run does not grow with its
    length (its fixed part is larger: a chunk also holds the reference at every RK4 stage,
    measured 3.4 MB, so the runs are twice as long)."""

    def peak(duration):
        run_continuous(0.01, True, "rk4", stream_to=tmp_path / "warm.h5")  # compiled, imported
        tracemalloc.start()
        run_continuous(duration, True, "rk4", stream_to=tmp_path / f"r{duration}.h5")
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    short, long = peak(40.0), peak(160.0)
    whole = log_bytes(160_001, 2, 4, 0)  # the 160 s log in memory: 29.4 MB
    assert long < 0.2 * whole
    assert long < short + 1e6  # four times the samples, not more memory (1 MB of slack)


# --- log_substeps: the integration steps stream with the samples -----------------------------
@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_a_streamed_run_keeps_its_integration_steps_as_the_in_memory_run(tmp_path, compiled):
    """2.5 s at T = 1 ms, 5 steps a sample: 12 501 steps over three chunks, as in memory."""
    memory = run(2.5, compiled, log_substeps=True)
    streamed = run(2.5, compiled, log_substeps=True, stream_to=tmp_path / "s.h5")
    assert "state_substeps" not in vars(streamed)  # read from the file when used
    loaded = Result.load(tmp_path / "s.h5")
    assert memory.state_substeps.shape == (2500 * 5 + 1, 4)
    for name in ARRAYS + SUBSTEP_ARRAYS:
        assert np.array_equal(getattr(loaded, name), getattr(memory, name)), name
        assert np.array_equal(getattr(streamed, name), getattr(memory, name)), name
    clone = pickle.loads(pickle.dumps(streamed))
    assert np.array_equal(clone.t_substeps, memory.t_substeps)
    assert leftovers(tmp_path) == []


def test_a_diverged_streamed_run_keeps_the_steps_before_its_last_sample(tmp_path):
    controller = PD.create(2, -100.0, -10.0, allow_unstable=True)
    kw = dict(q0=[0.4, -0.3], state_bound=1e3, period=T, log_substeps=True)
    with pytest.raises(SimulationError) as memory:
        simulate(RigidArm(ROBOT), controller, SINE, 5.0, **kw)
    with pytest.raises(SimulationError):
        simulate(RigidArm(ROBOT), controller, SINE, 5.0, stream_to=tmp_path / "d.h5", **kw)
    back, part = Result.load(tmp_path / "d.h5"), memory.value.result
    assert back.state_substeps.shape[0] == (len(part) - 1) * 5 + 1
    for name in ARRAYS + SUBSTEP_ARRAYS:
        assert np.array_equal(getattr(back, name), getattr(part, name)), name


def test_an_interrupted_streamed_run_keeps_its_steps(tmp_path):
    controller = ComputedTorquePD.create(ROBOT, 100.0, 20.0)

    def stopped(**kw):
        with stop_on_interrupt():
            with pytest.raises(SimulationInterrupted) as stop:
                simulate(RigidArm(ROBOT), controller, StopAfter(1.2), 3.0, period=T,
                         log_substeps=True, **kw)  # fmt: skip
        return stop.value.result

    memory = stopped()
    stopped(stream_to=tmp_path / "i.h5")
    back = Result.load(tmp_path / "i.h5")
    assert back.info["status"].startswith("interrupted at t = ")
    for name in ARRAYS + SUBSTEP_ARRAYS:
        assert np.array_equal(getattr(back, name), getattr(memory, name)), name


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
duration = 2.0
period = 0.001
[outputs]
figures = ["tracking", "errors", "torques", "end_effector"]
"""


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["digital", "continuous"])
def test_armcontrol_run_streams_a_large_log_into_the_same_files(
    tmp_path, monkeypatch, capsys, mode
):
    """With the streaming threshold at 0 every run streams, digital or continuous: its folder
    holds the same result (bitwise), summary and figures as a run held in memory, and no
    temporary file."""
    from armcontrol.cli import EXIT_OK, main
    from armcontrol.config import run as run_module
    from armcontrol.sim import budget

    job = JOB if mode == "digital" else JOB.replace("period = 0.001", "output_interval = 0.001")
    assert job.count("output_interval") == (mode == "continuous")
    (tmp_path / "job.toml").write_text(job)
    assert main(["run", str(tmp_path / "job.toml"), "--out", str(tmp_path / "memory")]) == EXIT_OK
    monkeypatch.setattr(budget, "STREAM_BYTES", 0)
    streamed = []
    original = run_module.streamed
    monkeypatch.setattr(run_module, "streamed", lambda job: streamed.append(original(job)) or True)
    assert main(["run", str(tmp_path / "job.toml"), "--out", str(tmp_path / "stream")]) == EXIT_OK
    assert streamed == [True]
    a, b = tmp_path / "memory", tmp_path / "stream"
    assert sorted(p.name for p in a.iterdir()) == sorted(p.name for p in b.iterdir())
    assert leftovers(b) == []
    ra, rb = Result.load(a / "result.h5"), Result.load(b / "result.h5")
    for name in ARRAYS:
        assert np.array_equal(getattr(ra, name), getattr(rb, name)), name
    assert rb.info["config"] == ra.info["config"] and rb.info["status"] == "completed"
    assert rb.info["mode"] == mode
    summary = lambda folder: (folder / "summary.txt").read_text()
    assert summary(a) == summary(b)


def test_figures_of_a_streamed_result_read_only_what_they_draw(tmp_path, monkeypatch):
    from armcontrol.sim import figures

    monkeypatch.setattr(figures, "PATH_POINTS", 100)  # the path is drawn through a stride
    streamed = run(1.0, stream_to=tmp_path / "r.h5")
    figures.end_effector_path(streamed, ROBOT, path=tmp_path / "ee.png")
    assert [name for name in ARRAYS if name in vars(streamed)] == []  # only its rows were read
    figures.joint_tracking(streamed, ROBOT, path=tmp_path / "q.png")
    assert [name for name in ARRAYS if name in vars(streamed)] == ["t", "q", "q_ref"]
    memory = run(1.0)
    stride = figures._rows(memory, 11)
    for name in ARRAYS:  # the rows read from the file are those of the in-memory result
        assert np.array_equal(getattr(figures._rows(streamed, 11), name), getattr(stride, name))


def test_closing_the_output_folder_removes_a_result_still_being_streamed(tmp_path):
    """An abort (second Ctrl-C) closes the folder while the writer's temporary file exists."""
    from armcontrol.config.output import OutputFolder
    from armcontrol.sim.result import temporary_name

    out = OutputFolder(tmp_path / "o", ["result.h5"]).open()
    being_written = temporary_name(out.part("result.h5"))
    being_written.write_bytes(b"half a file")
    other = tmp_path / "o" / ".result.part-1.h5"  # another process's: not ours to remove
    other.write_bytes(b"")
    out.close()
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [other.name]
