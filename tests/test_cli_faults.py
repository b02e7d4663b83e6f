"""Faults around a run (issue 12): Ctrl-C mid-run, a second Ctrl-C, two runs into one folder,
an output location that cannot work, a file that cannot be written, stale files of an earlier
run, a job too large for the machine.

The Ctrl-C and concurrency tests start real ``armcontrol run`` processes (bounded by timeouts);
the others run the command line in this process.
"""

from __future__ import annotations

import importlib
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from armcontrol.cli import (
    EXIT_INTERRUPTED,
    EXIT_INVALID,
    EXIT_OK,
    EXIT_OUTPUT,
    main,
)
from armcontrol.config import load_config
from armcontrol.config.output import OutputFolder
from armcontrol.sim import Result

JOB = """
title = "{title}"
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
duration = {duration}
period = 0.001
substeps = 2
[outputs]
folder = "out"
figures = {figures}
"""

PNG_END = b"IEND\xaeB`\x82"
SIMULATE = importlib.import_module("armcontrol.sim.simulate")


def job_file(tmp_path, name="job.toml", *, duration=0.2, figures='["tracking"]', title="t"):
    path = tmp_path / name
    path.write_text(JOB.format(duration=duration, figures=figures, title=title))
    return path


def start_run(job: Path, out: Path, *, progress: bool = False) -> subprocess.Popen:
    """``armcontrol run JOB --out OUT`` in a new process; with ``progress``, a progress line on
    stderr every 0.2 s of simulation (no terminal: lines, not a bar)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1", ARMCONTROL_PROGRESS_EVERY="0.2")
    argv = [sys.executable, "-m", "armcontrol", "run", str(job), "--out", str(out)]
    return subprocess.Popen(
        argv + ([] if progress else ["--no-progress"]),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def wait_for_line(stream, proc: subprocess.Popen, text: str, timeout: float) -> list[str]:
    """Read ``stream`` (proc's stdout or stderr) until a line holds ``text``; the lines read."""
    deadline = time.monotonic() + timeout
    lines = []
    while time.monotonic() < deadline:
        line = stream.readline()
        lines.append(line)
        if text in line:
            return lines
        if not line and proc.poll() is not None:
            break
    proc.kill()
    pytest.fail(f"no line with {text!r} from the run: {''.join(lines)}")


def assert_only_complete_files(folder: Path) -> None:
    """Nothing half-written: no temporary part, every PNG ends, every result loads."""
    assert not [p.name for p in folder.iterdir() if ".part-" in p.name]
    for png in folder.glob("*.png"):
        assert png.read_bytes().endswith(PNG_END), png
    for h5 in folder.glob("*.h5"):
        Result.load(h5)


def assert_one_run(folder: Path) -> dict:
    """The folder holds one run's files: those its config.toml lists, and the result was
    written by that same run. Returns the configuration."""
    config_text = (folder / "config.toml").read_text()
    config = tomllib.loads(config_text)
    result = Result.load(folder / config["outputs"]["result"])
    assert result.info["config"] == config_text  # the result and config.toml are one run's
    pngs = sorted(p.name for p in folder.glob("*.png"))
    assert pngs == sorted(f"{name}.png" for name in config["outputs"]["figures"])
    assert (folder / config["outputs"]["summary"]).is_file()
    return config


# --- Ctrl-C ----------------------------------------------------------------------------------
@pytest.mark.slow
def test_ctrl_c_mid_run_keeps_a_loadable_partial_result_and_its_figures(tmp_path):
    duration = 2000.0  # 2·10⁶ samples: far longer than the 1.5 s before the Ctrl-C
    job = job_file(tmp_path, duration=duration, figures='["tracking", "errors"]')
    out = tmp_path / "out"
    proc = start_run(job, out, progress=True)
    seen = wait_for_line(proc.stderr, proc, "armcontrol: simulating: sample", timeout=240)
    proc.send_signal(signal.SIGINT)  # the simulation is running: a progress line came
    _, err = proc.communicate(timeout=300)
    err = "".join(seen) + err
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert "Traceback" not in err
    assert err.count("Ctrl-C: stopping the simulation") == 1
    assert "simulation interrupted (Ctrl-C) at t =" in err
    result = Result.load(out / "result.h5")
    assert not result.completed and result.info["status"].startswith("interrupted at t = ")
    assert 1000 < len(result) < int(duration / 1e-3) + 1  # beyond the first chunk
    assert np.all(np.isfinite(result.state))
    t_reached = float(result.info["status"].split("= ")[1].split(" s")[0])
    assert t_reached == pytest.approx(result.t[-1], rel=1e-5)
    assert "interrupted at t =" in (out / "summary.txt").read_text()
    for name in ("tracking.png", "errors.png"):
        assert (out / name).read_bytes().endswith(PNG_END)
    assert_one_run(out)
    assert_only_complete_files(out)


@pytest.mark.slow
def test_a_second_ctrl_c_aborts_leaving_only_complete_files(tmp_path):
    job = job_file(tmp_path, duration=2000.0, figures="true")
    out = tmp_path / "out"
    proc = start_run(job, out, progress=True)
    seen = wait_for_line(proc.stderr, proc, "armcontrol: simulating: sample", timeout=240)
    proc.send_signal(signal.SIGINT)
    seen += wait_for_line(proc.stderr, proc, "Ctrl-C: stopping", timeout=60)
    time.sleep(0.2)  # the simulation stops; its files are being written
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    err = "".join(seen) + err
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert "Traceback" not in err
    assert "aborted (Ctrl-C); files already complete are intact" in err
    assert "drawing 4 figures: done" not in err  # it did not go on
    assert_only_complete_files(out)


# --- one run per folder ----------------------------------------------------------------------
@pytest.mark.slow
def test_two_concurrent_runs_into_one_folder_never_mix(tmp_path):
    a = job_file(tmp_path, "a.toml", duration=200.0, figures='["tracking", "errors"]', title="a")
    b = job_file(tmp_path, "b.toml", duration=200.0, figures='["torques"]', title="b")
    out = tmp_path / "shared"
    runs = [start_run(a, out), start_run(b, out)]
    outcomes = [(p.wait(timeout=300), p.stderr.read()) for p in runs]
    for p in runs:
        p.stdout.close()
        p.stderr.close()
    codes = sorted(code for code, _ in outcomes)
    assert codes in ([EXIT_OK, EXIT_OK], [EXIT_OK, EXIT_OUTPUT]), outcomes
    for code, err in outcomes:
        assert "Traceback" not in err
        if code == EXIT_OUTPUT:
            assert "in use by another armcontrol run" in err
    config = assert_one_run(out)
    assert config["title"] in ("a", "b")
    assert_only_complete_files(out)


def test_a_folder_held_by_another_run_is_refused_before_any_work(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(SIMULATE, "simulate", _must_not_run)
    out = tmp_path / "out"
    with OutputFolder(out, ()):  # another run holds it
        assert main(["run", str(job_file(tmp_path)), "--out", str(out)]) == EXIT_OUTPUT
    assert "is in use by another armcontrol run" in capsys.readouterr().err
    assert list(out.iterdir()) == []


def _must_not_run(*args, **kwargs):
    raise AssertionError("the simulation started although the output was refused")


@pytest.mark.slow
def test_a_reused_folder_holds_only_the_new_runs_files(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")  # not armcontrol's: left alone
    first = job_file(tmp_path, "a.toml", figures="true")
    assert main(["run", str(first), "--out", str(out), "--no-progress"]) == EXIT_OK
    assert (out / "errors.png").exists() and (out / "end_effector.png").exists()
    second = job_file(tmp_path, "b.toml", figures='["torques"]', title="second")
    assert main(["run", str(second), "--out", str(out), "--no-progress"]) == EXIT_OK
    assert assert_one_run(out)["title"] == "second"
    assert (out / "notes.txt").read_text() == "mine"


# --- the output location, checked before any work ------------------------------------------
@pytest.mark.parametrize(
    "where, message",
    [
        ("file/sub", "is a file, not a folder"),
        ("/proc/armcontrol-test", "output folder /proc/armcontrol-test"),
        ("blocked", "result.h5 would be a file, but"),
    ],
)
def test_an_unusable_output_location_is_refused_before_any_work(
    tmp_path, monkeypatch, capsys, where, message
):
    monkeypatch.setattr(SIMULATE, "simulate", _must_not_run)
    (tmp_path / "file").write_text("a regular file")
    (tmp_path / "blocked" / "result.h5").mkdir(parents=True)
    out = where if where.startswith("/") else str(tmp_path / where)
    assert main(["run", str(job_file(tmp_path)), "--out", out]) == EXIT_INVALID
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_validate_checks_the_output_location_too(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    job = job_file(tmp_path)
    job.write_text(job.read_text().replace('folder = "out"', f'folder = "{tmp_path}/file/out"'))
    assert main(["validate", str(job)]) == EXIT_INVALID
    assert "outputs.folder" in capsys.readouterr().err


def test_example_out_under_a_file_is_refused_before_the_example_runs(tmp_path, monkeypatch):
    import armcontrol.examples as examples

    monkeypatch.setattr(examples, "get", _must_not_run)
    (tmp_path / "file").write_text("x")
    assert main(["example", "4.4-1", "--out", str(tmp_path / "file" / "out")]) == EXIT_INVALID


@pytest.mark.slow
def test_a_file_that_cannot_be_written_costs_only_itself(tmp_path, monkeypatch, capsys):
    def no_room(self, path):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Result, "save", no_room)
    out = tmp_path / "out"
    assert main(["run", str(job_file(tmp_path)), "--out", str(out)]) == EXIT_OUTPUT
    captured = capsys.readouterr()
    assert "rms error" in captured.out  # the summary is still printed
    assert "not written: result.h5: No space left on device" in captured.err
    assert sorted(p.name for p in out.iterdir()) == ["config.toml", "summary.txt", "tracking.png"]


# --- a job too large for the machine -------------------------------------------------------
def test_a_job_too_large_is_refused_by_validate_before_any_allocation(
    tmp_path, monkeypatch, capsys
):
    from armcontrol.sim import loop_parts

    monkeypatch.setattr(loop_parts, "new_log", _must_not_run)
    job = job_file(tmp_path, duration=1000.0).read_text().replace("period = 0.001", "period = 1e-7")
    (tmp_path / "big.toml").write_text(job)
    assert main(["validate", str(tmp_path / "big.toml")]) == EXIT_INVALID
    err = capsys.readouterr().err
    assert "simulation.duration = 1000.0: the run would log 10,000,000,001 samples" in err
    assert "lengthen period to" in err
    assert main(["run", str(tmp_path / "big.toml"), "--out", str(tmp_path / "o")]) == EXIT_INVALID
    assert not (tmp_path / "o").exists()


def test_a_continuous_job_too_large_is_told_an_output_interval_that_fits(tmp_path, monkeypatch):
    from armcontrol.config import ConfigError
    from armcontrol.sim import budget

    monkeypatch.setattr(budget, "available_memory", lambda: 50 * 2**20)  # a 50 MiB machine
    text = job_file(tmp_path, duration=1000.0).read_text().replace("period = 0.001\n", "")
    (tmp_path / "c.toml").write_text(text)
    with pytest.raises(ConfigError) as refused:
        load_config(tmp_path / "c.toml")
    (issue,) = refused.value.issues
    assert issue.path == "simulation.output_interval"
    interval = float(issue.allowed.split("set output_interval = ")[1].split(" s")[0])
    fits = text.replace("substeps = 2", f"substeps = 2\noutput_interval = {interval}")
    (tmp_path / "c.toml").write_text(fits)
    assert load_config(tmp_path / "c.toml").settings["output_interval"] == interval  # it fits
    tighter = fits.replace(f"output_interval = {interval}", f"output_interval = {interval / 2}")
    (tmp_path / "c.toml").write_text(tighter)
    with pytest.raises(ConfigError, match="memory"):  # and it is (about) the tightest that does
        load_config(tmp_path / "c.toml")


def test_an_example_whose_figures_cannot_be_written_still_prints_its_verdict(
    tmp_path, monkeypatch, capsys
):
    from matplotlib.figure import Figure

    def no_room(self, *args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", no_room)
    assert main(["example", "4.4-1", "--quick", "--out", str(tmp_path)]) == EXIT_OUTPUT
    captured = capsys.readouterr()
    assert "Statements of the book" in captured.out  # the verdict
    assert "not written:" in captured.err and "No space left on device" in captured.err
    assert "Traceback" not in captured.err
