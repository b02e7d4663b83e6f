"""``armcontrol platform`` and ``armcontrol log`` (table 10.4.1): configuration errors are
refused before anything moves (exit 2, no traceback); a run logs and reads back."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
import urllib.request

import pytest
import tomli_w
from core_helpers import RELAXED

CLI = [sys.executable, "-m", "armcontrol"]


def run(args, timeout=180, **kw):
    return subprocess.run(CLI + args, capture_output=True, text=True, timeout=timeout, **kw)


def write(path, data):
    path.write_text(tomli_w.dumps(data))
    return path


GOOD = {
    "arm": {"class": "TwoLink", "q0": [0.1, 0.2], "safety": dict(RELAXED)},
    "program": {
        "steps": [
            {"object": "arm", "command": "move_to", "args": {"q": [0.5, -0.2]}},
            {"object": "arm", "command": "move_to", "args": {"position": [1.5, 0.9, 0.0]}},
        ]
    },
}


@pytest.mark.slow
@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda d: d["arm"].update(controller={"type": "pd", "kp": -1, "kv": 2}),
         "arm.controller.kp = -1"),
        (lambda d: d["arm"].update(rate="fast"), 'arm.rate = "fast"'),
        (lambda d: d["arm"].update({"class": "Puma"}), 'arm.class = "Puma"'),
        (lambda d: d["program"]["steps"][1]["args"].update(position=[5.0, 0.0, 0.0]),
         "program.steps[1].args.position = [5.0, 0.0, 0.0]: not reachable"),
        (lambda d: d["program"]["steps"][0].update(command="fly"),
         'program.steps[0].command = "fly"'),
        (lambda d: d["arm"].update(safety={"action": "panic"}), 'arm.safety.action = "panic"'),
    ],
)  # fmt: skip
def test_configuration_errors_are_refused_before_anything_moves(tmp_path, mutate, expected):
    data = json.loads(json.dumps(GOOD))
    mutate(data)
    cfg = write(tmp_path / "bad.toml", data)
    log = tmp_path / "never.mcap"
    out = run(["platform", "--config", str(cfg), "--log", str(log)])
    assert out.returncode == 2, out.stderr
    assert expected in out.stderr
    assert "Traceback" not in out.stderr + out.stdout
    assert not log.exists()  # nothing was started


@pytest.mark.slow
def test_a_toml_syntax_error_is_refused(tmp_path):
    cfg = tmp_path / "broken.toml"
    cfg.write_text("[arm\nclass = 'TwoLink'\n")
    out = run(["platform", "--config", str(cfg)])
    assert out.returncode == 2 and "not valid TOML" in out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.slow
def test_a_run_with_simulation_and_log_then_log_summary_and_plot(tmp_path):
    data = json.loads(json.dumps(GOOD))
    data["arm"]["backend"] = "remote"  # --simulation puts it on backend (a)
    cfg = write(tmp_path / "good.toml", data)
    log = tmp_path / "run.mcap"
    out = run(["platform", "--config", str(cfg), "--simulation", "--log", str(log)])
    assert out.returncode == 0, out.stderr
    assert re.search(r"control socket http://127\.0\.0\.1:\d+ +token \S+", out.stdout)
    assert "step 1: arm.move_to" in out.stdout
    summary = run(["log", "summary", str(log)])
    assert summary.returncode == 0 and "complete" in summary.stdout
    assert "/arm/servo" in summary.stdout
    png = tmp_path / "run.png"
    plot = run(["log", "plot", str(log), "--out", str(png)])
    assert plot.returncode == 0 and png.stat().st_size > 10_000
    assert run(["log", "summary", str(tmp_path / "missing.mcap")]).returncode == 2


@pytest.mark.slow
def test_wait_starts_on_the_tokened_start_request(tmp_path):
    cfg = write(tmp_path / "good.toml", GOOD)
    proc = subprocess.Popen(CLI + ["platform", "--config", str(cfg), "--simulation", "--wait"],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        line = ""
        end = time.monotonic() + 120
        while "token" not in line and time.monotonic() < end:
            line = proc.stdout.readline()
        m = re.search(r"(http://\S+) +token (\S+)", line)
        assert m, line
        url, token = m.groups()

        def post(tok):
            req = urllib.request.Request(url + "/start", data=b"{}", method="POST")
            if tok:
                req.add_header("Authorization", f"Bearer {tok}")
            try:
                with urllib.request.urlopen(req, timeout=10) as r:
                    return r.status
            except urllib.error.HTTPError as exc:
                return exc.code

        assert post(None) == 401
        assert post(token) == 200
        # read on through the text buffer that already holds the lines after the token's:
        # communicate() would read the pipe beneath it and lose them
        out = proc.stdout.read()
        err = proc.stderr.read()
        assert proc.wait(timeout=120) == 0, err
        assert "waiting for start" in out and "done" in out
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
