"""Page benchmark (issue 14): the servo loop's lateness without the page and with it open.

The job of ``bench_platform.py``: the PUMA 560 (``friction=False``), computed torque, K_p = 100,
K_v = 20, following q_d = q_n + 0.2 − 0.2 cos(2πt/4), at 1 kHz against backend (c) (a robot
server in another process, started by the platform), with the control socket served. Two rows
of ``--seconds`` each (default 30):

(a) nobody attached;
(b) the page attached (``armcontrol ui --attach``, its own process, as ``platform --ui`` starts
    it), no browser: the page reads the socket's stream of servo rows (10 events a second,
    every 10th row, the plotted signals as base64 float64) and polls its status and events
    once a second (the platform process serves those requests);
(c) the same page open in headless Chromium (software WebGL) for the whole row: it also
    redraws scene and plots (CPU the browser takes from the two cores).

Reported per row: lateness (cycle start − its deadline) median, p99, p99.9, max; late cycles
(> 10 % of T) and missed deadlines per 10 000 cycles; the load average at the start; the CPU
time the control socket's threads spent serving, per second of the row (less sensitive to
the machine's load than the lateness). The
machine is shared (two cores): the figures move with whatever else runs.

Then the socket's answers themselves (``--answers``, default on): the CPU time (thread time,
median of 200) the platform's process spends making one answer while the loop runs — 50 rows
of /signals in the JSON of the first version (every field, through the generic walk), as JSON
now (every field; the page's fields), as base64 bytes (the page's fields), and /status — and
the longest single call among them that holds the interpreter lock (the servo thread waits for
it): wall time of the biggest piece.

    python benchmarks/bench_ui.py --seconds 30
"""

from __future__ import annotations

import argparse
import os
import shutil
import time

import numpy as np


def job(rate: float) -> dict:
    from armcontrol.model.arms.puma560 import nominal_configuration

    return {
        "platform": {},
        "puma": {
            "class": "Puma560",
            "backend": "remote",
            "rate": rate,
            "arm_options": {"friction": False},
            "q0": nominal_configuration().tolist(),
            "controller": {"type": "computed_torque", "kp": 100.0, "kv": 20.0},
            "safety": {"deadline_tolerance": 5.0, "max_dropped": 100000, "watchdog": 5.0,
                       "late_tolerance": 5.0},
            "robot_watchdog": 5.0,
        },
    }  # fmt: skip


def run_row(seconds: float, with_page: bool, with_browser: bool = False,
            rate: float = 1000.0) -> dict:  # fmt: skip
    from armcontrol.model.arms.puma560 import nominal_configuration
    from armcontrol.platform.config import build_platform
    from armcontrol.platform.control_socket import ControlSocket
    from armcontrol.trajectory import Sinusoid

    load = os.getloadavg()[0]
    plat = build_platform(job(rate))
    arm = plat.manager.get("puma")
    arm.tragen.follow(Sinusoid.create(nominal_configuration() + 0.2, 0.2, 4.0, -np.pi / 2))
    page = pw = browser = None
    with plat:
        sock = ControlSocket(plat.manager).start()
        try:
            if with_page:
                from armcontrol.platform.ui.launch import start_page

                page = start_page(sock.url, port=0)
                if with_browser:
                    browser, pw = _open_browser(page.url)
            loop = arm.loop
            t_start = time.monotonic()
            c0 = loop.monitor.cycles
            end = time.monotonic() + seconds * 5 + 60
            while loop.monitor.cycles - c0 < seconds * rate and time.monotonic() < end:
                if loop.done.is_set():
                    break
                time.sleep(0.05)
            cycles = loop.monitor.cycles - c0
            values = loop.monitor.recent()[-cycles:] if cycles else np.zeros(0)
            wall = time.monotonic() - t_start
        finally:
            if browser is not None:
                browser.close()
                pw.stop()
            if page is not None:
                page.stop()
            sock.close()
            time.sleep(0.5)  # the streams end at their next event
    socket_cpu, requests = sock.cpu, sock.requests
    T = 1.0 / rate
    p = np.percentile(values, [50, 99, 99.9]) if values.size else [np.nan] * 3
    return dict(
        cycles=int(cycles), load=load, median=p[0], p99=p[1], p999=p[2],
        max=float(values.max()) if values.size else np.nan,
        late=int(np.sum(values > 0.1 * T)), missed=int(np.sum(np.floor(values[values > T] / T))),
        fault=plat.fault, rate=rate, socket_cpu=socket_cpu / max(wall, 1e-9), requests=requests,
    )  # fmt: skip


def _open_browser(url: str):
    from playwright.sync_api import sync_playwright

    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    pw = sync_playwright().start()
    browser = pw.chromium.launch(
        executable_path=chromium,
        args=["--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
    )
    page = browser.new_page(viewport={"width": 1024, "height": 700})
    page.set_default_timeout(180_000)
    page.goto(url)
    page.get_by_text("platform: running").wait_for()
    return browser, pw


def answer_costs(seconds: float = 3.0, rate: float = 1000.0) -> dict:
    """CPU time [s] per answer of the socket, the loop running (module docstring)."""
    import json

    from armcontrol.model.arms.puma560 import nominal_configuration
    from armcontrol.platform import signal_rows
    from armcontrol.platform.config import build_platform
    from armcontrol.platform.control_socket import ControlSocket, _jsonable, encode_json
    from armcontrol.platform.ui.live import STREAM_FIELDS
    from armcontrol.trajectory import Sinusoid

    data = job(rate)
    data["puma"]["backend"] = "simulated"
    plat = build_platform(data)
    arm = plat.manager.get("puma")
    arm.tragen.follow(Sinusoid.create(nominal_configuration() + 0.2, 0.2, 4.0, -np.pi / 2))
    fields = list(STREAM_FIELDS)
    out = {}
    with plat:
        sock = ControlSocket(plat.manager)
        time.sleep(seconds)
        ring = arm.loop.log

        def first_version():  # the answer of the first version: every value walked in Python
            first, rows = ring.read(ring.count - 50, 50)
            payload = {"fields": [list(f) for f in ring.fields], "first": first,
                       "rows": _jsonable(rows)}  # fmt: skip
            return json.dumps(_jsonable(payload), default=str).encode()

        cases = {
            "50 rows, first version's JSON": first_version,
            "50 rows, JSON, every field": lambda: encode_json(sock.signals("puma", None, 50)),
            "50 rows, JSON, the page's fields": lambda: encode_json(
                sock.signals("puma", None, 50, fields)
            ),
            "50 rows, base64, the page's fields": lambda: encode_json(
                sock.signals("puma", None, 50, fields, 1, "b64")
            ),
            "/status": lambda: encode_json(plat.manager.status()),
        }
        for name, fn in cases.items():
            fn()
            cpu = []
            for _ in range(200):
                t0 = time.thread_time()
                fn()
                cpu.append(time.thread_time() - t0)
            out[name] = (float(np.median(cpu)), len(fn()))
        first, rows = ring.read(ring.count - 50, 50)
        block = signal_rows.take(rows, first, signal_rows.select(ring.fields, fields)[0], 1)
        piece = block[: max(1, signal_rows.JSON_PIECE // block.shape[1])]
        walls = []
        for _ in range(200):
            t0 = time.perf_counter()
            json.dumps(piece.tolist())
            walls.append(time.perf_counter() - t0)
        out["longest piece (JSON)"] = (float(np.min(walls)), piece.size)
    return out


def print_row(name: str, r: dict) -> None:
    us = lambda x: f"{x * 1e6:8.1f}"  # noqa: E731
    per10k = lambda k: 1e4 * k / max(r["cycles"], 1)  # noqa: E731
    print(f"{name}: {r['cycles']} cycles at {r['rate'] / 1e3:g} kHz (load average "
          f"{r['load']:.2f})")  # fmt: skip
    print(f"   lateness [µs]: median {us(r['median'])}  p99 {us(r['p99'])}  p99.9 "
          f"{us(r['p999'])}  max {us(r['max'])}")  # fmt: skip
    print(f"   late (> 10 % T): {per10k(r['late']):.2f} per 10 000; missed deadlines: "
          f"{r['missed']} ({per10k(r['missed']):.2f} per 10 000)")  # fmt: skip
    print(f"   the control socket: {r['requests']} requests, {1e3 * r['socket_cpu']:.2f} ms of "
          "CPU per second of the row (page start and end included)")  # fmt: skip
    if r["fault"]:
        print(f"   FAULT: {r['fault']}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0, help="each row [s]")
    ap.add_argument("--no-answers", action="store_true", help="skip the answers' costs")
    ap.add_argument("--rows", default="abc", help="which rows to run (default: abc)")
    args = ap.parse_args(argv)
    print(f"bench_ui: {os.cpu_count()} CPUs")
    if "a" in args.rows:
        print_row("(a) no page", run_row(args.seconds, with_page=False))
    if "b" in args.rows:
        print_row("(b) page attached, no browser", run_row(args.seconds, True))
    if "c" in args.rows:
        print_row("(c) page attached and open in headless Chromium",
                  run_row(args.seconds, True, True))  # fmt: skip
    if not args.no_answers:
        load = os.getloadavg()[0]
        print(f"the socket's answers (CPU per answer, median of 200; load average {load:.2f}):")
        for name, (cpu, size) in answer_costs().items():
            unit = "numbers" if name.startswith("longest") else "bytes"
            what = "wall, min of 200" if name.startswith("longest") else "CPU"
            print(f"   {name:38s} {cpu * 1e6:9.1f} µs {what}  ({size} {unit})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
