"""Platform benchmark (issue 13, "Speed"): the servo loop's timing on the PUMA 560.

The job: the PUMA 560 (``puma560(friction=False)``), computed torque with the arm's own model,
K_p = 100, K_v = 20 (book (4.32)–(4.37)), following q_d = q_n + 0.2 − 0.2 cos(2πt/4) per joint
(starting at q_n at rest), run by the platform as ``armcontrol platform`` runs it: servo loop
(SCHED_FIFO where permitted), trajectory generator, and (unless ``--no-log``) the MCAP log
writer.

Rows:

(a) ``--seconds`` (default 60) at 1 kHz against backend (a), the plant in this process;
(b) the same against backend (c), a robot server in another process (started by the platform,
    SCHED_FIFO asked for it too), with the round trip measured from the protocol's echoes;
(c) a rate sweep on backend (a): 1, 2, 4, 8 kHz for ``--sweep-seconds`` each (default 10);
    the highest rate whose p99 lateness is ≤ 10 % of the period.

Reported: lateness (cycle start − its deadline) median, p99, p99.9, max; late cycles (lateness
> 10 % of T) and missed deadlines (lateness > T, counted in periods) per 10 000 cycles; the busy
time of a cycle (read → write, wall clock) median and max; CPU per cycle (this process's CPU
time over the run / cycles: every thread, the loop's spin included). Targets (issue 13): at
1 kHz p99 lateness ≤ 100 µs and ≤ 1 missed deadline per 10 000 cycles; 4 kHz sustained on (a).
The machine is shared: the load average at the start of each row is printed beside it. Also
printed: how many cycles the compiled run served (backend (a): the loop's cycles run in machine
code without the GIL, ``armcontrol.platform.stepped_run``; the rest took the Python path) and,
against the robot process, how often the loop locked its phase to the robot's samples again.
``--switch-interval`` sets the servo loop's ``realtime.switch_interval`` (default 100 µs);
``--python-loop`` runs every cycle (and every robot tick) in Python, for comparison.

    python benchmarks/bench_platform.py --seconds 10
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def job(backend: str, rate: float, log: str | None, realtime: dict | None = None) -> dict:
    from armcontrol.model.arms.puma560 import nominal_configuration

    return {
        "platform": {"log": log} if log else {},
        "puma": {
            "class": "Puma560",
            "backend": backend,
            "rate": rate,
            "arm_options": {"friction": False},
            "q0": nominal_configuration().tolist(),
            "controller": {"type": "computed_torque", "kp": 100.0, "kv": 20.0},
            # the benchmark measures faults' causes; it must not stop on them
            "safety": {
                "deadline_tolerance": 5.0,
                "max_dropped": 100000,
                "watchdog": 5.0,
                "late_tolerance": 5.0,
            },
            "robot_watchdog": 5.0,
            **({"realtime": realtime} if realtime else {}),
        },
    }


def run_row(
    backend: str, rate: float, seconds: float, log: str | None, realtime: dict | None = None
) -> dict:
    from armcontrol.model.arms.puma560 import nominal_configuration
    from armcontrol.platform.config import build_platform
    from armcontrol.trajectory import Sinusoid

    load = os.getloadavg()[0]
    plat = build_platform(job(backend, rate, log, realtime))
    arm = plat.manager.get("puma")
    # q_d = q_n + 0.2 − 0.2 cos(2πt/4): starts at q_n at rest
    arm.tragen.follow(Sinusoid.create(nominal_configuration() + 0.2, 0.2, 4.0, -np.pi / 2))
    cpu0 = wall0 = 0.0
    with plat:
        loop = arm.loop
        end = time.monotonic() + seconds * 5 + 60
        cpu0, wall0 = time.process_time(), time.perf_counter()
        c0 = loop.monitor.cycles
        if hasattr(arm.hw, "reset_round_trip"):
            arm.hw.reset_round_trip()
        while loop.monitor.cycles - c0 < seconds * rate and time.monotonic() < end:
            if loop.done.is_set():
                break
            time.sleep(0.05)
        cpu = time.process_time() - cpu0
        wall = time.perf_counter() - wall0
        cycles = loop.monitor.cycles - c0
        summary = loop.monitor.summary(window=None)
        rt = arm.hw.round_trip() if hasattr(arm.hw, "round_trip") else None
        realtime = dict(loop.realtime)
        status = loop.status()
        logger = plat.manager.objects.get("log")
        encode = logger.extra_status()["rows_written"] if logger is not None else None
    values = loop.monitor.recent()[-cycles:] if cycles else np.zeros(0)
    busy = loop.monitor.busy[: min(loop.monitor.cycles, loop.monitor.capacity)][-cycles:]
    T = 1.0 / rate
    p = np.percentile(values, [50, 99, 99.9]) if values.size else [np.nan] * 3
    missed = int(np.sum(np.floor(values[values > T] / T)))
    return dict(
        backend=backend,
        rate=rate,
        cycles=int(cycles),
        wall=wall,
        load=load,
        median=p[0],
        p99=p[1],
        p999=p[2],
        max=float(values.max()) if values.size else np.nan,
        late=int(np.sum(values > 0.1 * T)),
        missed=missed,
        busy_median=float(np.median(busy)) if busy.size else np.nan,
        busy_max=float(np.max(busy)) if busy.size else np.nan,
        cpu_per_cycle=cpu / max(cycles, 1),
        fault=plat.fault,
        realtime=realtime,
        round_trip=rt,
        encode_us=encode,
        dropped=loop.dropped,
        underruns=loop.underruns,
        summary_cycles=summary["cycles"],
        compiled_run=status["compiled_run"],
        rephases=status["rephases"],
    )


def us(x: float) -> str:
    return f"{x * 1e6:8.1f}"


def print_row(name: str, r: dict) -> None:
    per10k = lambda k: 1e4 * k / max(r["cycles"], 1)  # noqa: E731
    print(
        f"{name}: {r['cycles']} cycles at {r['rate'] / 1e3:g} kHz in {r['wall']:.1f} s "
        f"(load average {r['load']:.2f}; servo thread {r['realtime'].get('scheduler', '?')})"
    )
    print(
        f"   lateness [µs]: median {us(r['median'])}  p99 {us(r['p99'])}  p99.9 "
        f"{us(r['p999'])}  max {us(r['max'])}"
    )
    print(
        f"   late (> 10 % T): {r['late']} ({per10k(r['late']):.2f} per 10 000); missed "
        f"deadlines: {r['missed']} ({per10k(r['missed']):.2f} per 10 000)"
    )
    print(
        f"   busy read→write [µs]: median {us(r['busy_median'])}  max {us(r['busy_max'])};"
        f" CPU per cycle (process, spin included) {us(r['cpu_per_cycle'])} µs"
    )
    print(
        f"   cycles served by the compiled run: {r['compiled_run']} of {r['summary_cycles']}"
        + (f"; phase re-locks to the robot: {r['rephases']}" if r["round_trip"] else "")
    )
    if r["encode_us"] is not None:
        print(f"   log: {r['encode_us']} rows sent to the writer process")
    if r["round_trip"] is not None:
        rt = r["round_trip"]
        print(f"   round trip to the robot process: wire {rt.wire}")
        print(f"                                    response {rt.response}")
        print(
            f"   states {rt.states}, lost {rt.lost}, commands on time {rt.on_time}, "
            f"late (robot held the previous one) {rt.stale}; loop cycles without a new "
            f"sample {r['dropped']}"
        )
    if r["fault"]:
        print(f"   FAULT: {r['fault']}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="rows (a), (b) [s]")
    ap.add_argument("--sweep-seconds", type=float, default=10.0, help="each rate of (c) [s]")
    ap.add_argument("--rates", default="1000,2000,4000,8000", help="rates of (c) [Hz]")
    ap.add_argument("--no-log", action="store_true", help="run without the MCAP writer")
    ap.add_argument("--skip", default="", help="rows to skip, e.g. b,c")
    ap.add_argument(
        "--switch-interval", type=float, help="the servo loop's switch interval [s] (realtime)"
    )
    ap.add_argument(
        "--python-loop", action="store_true",
        help="every servo cycle and robot tick in Python (realtime.compiled = false: the "
        "'before' of the compiled runs)",
    )  # fmt: skip
    args = ap.parse_args(argv)
    skip = set(args.skip.split(",")) - {""}
    tmp = Path(tempfile.mkdtemp(prefix="bench-platform-"))
    log = lambda name: None if args.no_log else str(tmp / f"{name}.mcap")  # noqa: E731
    rt: dict = {} if args.switch_interval is None else {"switch_interval": args.switch_interval}
    if args.python_loop:
        rt["compiled"] = False
    import numba

    print(
        f"bench_platform: Python {sys.version.split()[0]}, numba {numba.__version__}, "
        f"{os.cpu_count()} CPUs, log {'off' if args.no_log else 'on'}"
    )
    rows = {}
    if "a" not in skip:
        rows["a"] = run_row("simulated", 1000.0, args.seconds, log("a"), rt)
        print_row("(a) backend (a), 1 kHz", rows["a"])
    if "b" not in skip:
        rows["b"] = run_row("remote", 1000.0, args.seconds, log("b"), rt)
        print_row("(b) backend (c), robot process, 1 kHz", rows["b"])
    best = None
    if "c" not in skip:
        for rate in (float(r) for r in args.rates.split(",")):
            r = run_row("simulated", rate, args.sweep_seconds, log(f"c{int(rate)}"), rt)
            print_row(f"(c) backend (a), {rate / 1e3:g} kHz", r)
            ok = r["p99"] <= 0.1 / rate and not r["fault"]
            print(f"   p99 ≤ 10 % of T = {0.1 / rate * 1e6:.0f} µs: {'yes' if ok else 'NO'}")
            if ok:
                best = rate
        print(
            f"(c) highest rate meeting p99 ≤ 10 % of T: "
            f"{'none' if best is None else f'{best / 1e3:g} kHz'}"
        )
    print("\ntargets:")
    for key in ("a", "b"):
        if key in rows:
            r = rows[key]
            per10k = 1e4 * r["missed"] / max(r["cycles"], 1)
            print(
                f"   ({key}) p99 ≤ 100 µs: {'met' if r['p99'] <= 1e-4 else 'NOT met'} "
                f"({r['p99'] * 1e6:.1f} µs); ≤ 1 missed per 10 000: "
                f"{'met' if per10k <= 1 else 'NOT met'} ({per10k:.2f})"
            )
    if "c" not in skip:
        print(
            f"   (c) 4 kHz sustained: {'met' if best is not None and best >= 4000 else 'NOT met'}"
        )
    print(f"logs in {tmp}" if not args.no_log else "")
    return 0


if __name__ == "__main__":
    sys.exit(main())
