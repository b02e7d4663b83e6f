"""`armcontrol run / demo / validate`: a job file in, result file + figures + summary out; a bad
file refused before anything runs; a diverging run still leaves its partial result."""

import io
import tomllib

import numpy as np
import pytest

from armcontrol.cli import main
from armcontrol.config import dumps, load_config, run_job
from armcontrol.config import run as run_module
from armcontrol.control import ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.sim import Result, RigidArm, simulate
from armcontrol.trajectory import Sinusoid

SHORT = """
title = "two-link check"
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
duration = 0.2
period = 0.002
substeps = 4
[outputs]
folder = "short-out"
figures = ["tracking", "torques"]
"""

DIVERGING = """
[robot]
arm = "two_link"
[controller]
type = "pd"
kp = -400.0
kv = 5.0
allow_unstable = true
[reference]
type = "hold"
[simulation]
duration = 2.0
period = 0.001
state_bound = 1e3
[outputs]
figures = ["tracking", "errors", "torques"]
"""


def write(tmp_path, text, name="job.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.slow
def test_run_writes_result_figures_and_summary(tmp_path, capsys):
    job_file = write(tmp_path, SHORT)
    out = tmp_path / "out"
    assert main(["run", str(job_file), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "two-link check" in printed and "rms error" in printed and "peak torque" in printed
    names = sorted(p.name for p in out.iterdir())
    assert names == ["config.toml", "result.h5", "summary.txt", "torques.png", "tracking.png"]
    assert all((out / n).stat().st_size > 0 for n in names)
    summary = (out / "summary.txt").read_text()
    assert "rms error" in summary and "status: completed" in summary

    # the run is exactly the simulation the file describes
    result = Result.load(out / "result.h5")
    robot = get("two_link")
    direct = simulate(
        RigidArm(robot),
        ComputedTorquePD.create(robot, 100.0, 20.0),
        Sinusoid.create(np.zeros(2), 0.3, 2.0),
        0.2,
        period=0.002,
        substeps=4,
    )
    assert len(result) == 101 and result.completed
    np.testing.assert_array_equal(result.q, direct.q)
    np.testing.assert_array_equal(result.torque, direct.torque)
    # the file describes itself: the checked configuration is stored in it and next to it
    stored = tomllib.loads(result.info["config"])
    assert stored == tomllib.loads((out / "config.toml").read_text())
    assert stored == load_config(job_file).config


@pytest.mark.slow
def test_the_written_configuration_repeats_the_run(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    assert main(["run", str(write(tmp_path, SHORT)), "--out", str(first), "--no-progress"]) == 0
    assert main(["run", str(first / "config.toml"), "--out", str(second), "--no-progress"]) == 0
    a, b = Result.load(first / "result.h5"), Result.load(second / "result.h5")
    np.testing.assert_array_equal(a.state, b.state)


def test_outputs_folder_is_relative_to_the_working_directory(tmp_path, monkeypatch):
    job_file = write(tmp_path, SHORT.replace('["tracking", "torques"]', "false"))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main(["run", str(job_file), "--no-progress"]) == 0
    assert (work / "short-out" / "result.h5").is_file()
    assert not list((work / "short-out").glob("*.png"))  # figures = false


@pytest.mark.slow
def test_a_diverging_run_writes_its_partial_result_and_exits_nonzero(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(write(tmp_path, DIVERGING)), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "simulation stopped at t =" in captured.err and "state_bound = 1000" in captured.err
    assert "partial result" in captured.err
    result = Result.load(out / "result.h5")
    assert 1 < len(result) < 2001 and not result.completed
    assert result.info["status"].startswith("stopped at t =")
    assert np.all(np.isfinite(result.state)) and np.max(np.abs(result.state)) <= 1e3
    for name in ("tracking.png", "errors.png", "torques.png", "summary.txt"):
        assert (out / name).stat().st_size > 0
    assert "stopped at t =" in (out / "summary.txt").read_text()
    assert "rms error" in captured.out


def test_a_bad_file_is_refused_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "out"
    bad = DIVERGING.replace("allow_unstable = true", "").replace("kv = 5.0", "kv = 5.0\nki = 1")
    assert main(["run", str(write(tmp_path, bad)), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "2 problems" in err
    assert "controller.kp = -400.0: must be > 0" in err
    assert "controller.ki = 1: unknown key for controller type 'pd'" in err
    assert not out.exists()


def test_validate_checks_only_and_shows_the_filled_in_file(tmp_path, capsys):
    job_file = write(tmp_path, SHORT)
    assert main(["validate", str(job_file), "--show"]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith(f"{job_file}: valid: two_link_planar (2 joints), computed_torque")
    shown = tomllib.loads(printed.split("\n", 2)[2])
    assert shown == load_config(job_file).config and shown["simulation"]["substeps"] == 4
    assert not (tmp_path / "short-out").exists()
    assert main(["validate", str(write(tmp_path, "[robot]\narm = 2\n", "bad.toml"))]) == 2
    err = capsys.readouterr().err
    assert "robot.arm = 2: must be one of:" in err and "controller: missing" in err


class _Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.mark.parametrize("enabled", [True, False])
def test_a_progress_bar_shows_on_a_terminal_when_asked(tmp_path, monkeypatch, enabled):
    monkeypatch.setattr(run_module, "PROGRESS_DELAY", 0.0)
    job = load_config(write(tmp_path, SHORT.replace('["tracking", "torques"]', "false")))
    stream = _Terminal()
    outcome = run_job(job, tmp_path / "out", progress=enabled, stream=stream)
    assert outcome.completed
    assert ("/101 [" in stream.getvalue()) is enabled  # a bar over the N + 1 samples


@pytest.mark.slow
def test_demo_runs_the_benchmark_job(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "PUMA 560, computed torque" in printed and "end-effector position error" in printed
    result = Result.load(out / "result.h5")
    assert result.completed and len(result) == 10001 and result.t[-1] == pytest.approx(10.0)
    assert (result.info["period"], result.info["substeps"]) == (1e-3, 5)
    assert result.info["controller"] == "ComputedTorquePD"
    # the reference starts moving at 2π·0.5/5 rad/s with the arm at rest; with the exact model
    # the error obeys ë + 20ė + 100e = 0, e(0) = 0, ė(0) = 0.2π: e(t) = ė(0) t e^{−10t},
    # largest at t = 0.1 s: 0.2π·0.1/e = 0.0231 rad, then it decays (4.37)
    peak = 0.2 * np.pi * 0.1 / np.e
    np.testing.assert_allclose(np.max(np.abs(result.error), axis=0), peak, rtol=0.01)
    assert np.max(np.abs(result.error[result.t > 5.0])) < 1e-3
    for name in ("tracking.png", "errors.png", "torques.png", "end_effector.png", "summary.txt"):
        assert (out / name).stat().st_size > 0
    assert tomllib.loads((out / "config.toml").read_text())["controller"]["kp"] == 100.0
    assert dumps(load_config(out / "config.toml").config) == (out / "config.toml").read_text()
