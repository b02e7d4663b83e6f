"""A person's wait at the terminal: `import armcontrol`, `armcontrol --help`, and `armcontrol demo`
from a cold and from a warm numba cache (issue 10, "Start-up").

Each command runs in a fresh process (wall time, the median of ``--repeats`` runs; the cold
demo once per empty cache directory), as ``python -m armcontrol``, which is what the
``armcontrol`` script runs (:func:`armcontrol.cli.entry`). The cold run compiles what the
demo uses (the computed-torque law, the rigid-arm plant, the digital loop, the forward
kinematics of the figures) into ``$ARMCONTROL_CACHE_DIR``; the warm run loads it. Targets:
cold < 20 s, warm < 3 s on the project's 2-core machine; import and --help well under 1 s.

The machine's load average is printed with the times (a shared machine: wall times grow with
it). The warm demo is then split into its phases (``--phases``, default 5 runs): the same
``armcontrol.cli.main`` in a fresh process with timers around the job's building, the kernels'
loading, the simulation, the result file, the summary and the wait for the figures, giving for
each the wall time and this process's CPU time (user + sys), plus the CPU of the figure
processes; on a quiet machine the wall time of a phase approaches its CPU time. The same job
without figures (``outputs.figures = []``, through ``armcontrol run``) separates their cost.

``pip install .`` byte-compiles the package; an editable install run with
``PYTHONDONTWRITEBYTECODE=1`` has no ``__pycache__`` and compiles every armcontrol module it
imports, every run (~0.6 s of CPU for the demo): the report says which case it measured.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Runs ``armcontrol.cli.main(argv)`` with timers around its phases; prints "PHASE name|wall|cpu".
DRIVER = r"""
import resource, sys, time
T0 = time.perf_counter()
def cpu(who=resource.RUSAGE_SELF):
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime
rows = {}
def add(label, w, c):
    w0, c0 = rows.get(label, (0.0, 0.0))
    rows[label] = (w0 + w, c0 + c)
def timed(owner, name, label):
    f = getattr(owner, name)
    def wrapper(*a, **k):
        t, c = time.perf_counter(), cpu()
        try:
            return f(*a, **k)
        finally:
            add(label, time.perf_counter() - t, cpu() - c)
    setattr(owner, name, wrapper)
import armcontrol.cli as cli, armcontrol.config as config, armcontrol.config.run as run
import armcontrol.jit as jit, armcontrol.sim.result as result
import armcontrol.sim.simulate
add("imports (cli, config, model)", time.perf_counter() - T0, cpu())
timed(config, "load_demo", "build the job")
timed(sys.modules["armcontrol.sim.simulate"], "simulate", "simulate (kernels + loop)")
timed(result.Result, "save", "write the result file")
timed(run, "_summary", "summary")
timed(run.FigureWorkers, "results", "wait for the figures")
enter, leave = jit.compile_notice.__enter__, jit.compile_notice.__exit__
def notice_enter(self):
    self._bench = (time.perf_counter(), cpu())
    return enter(self)
def notice_exit(self, *exc):
    add("  of which: load the kernels", time.perf_counter() - self._bench[0],
        cpu() - self._bench[1])
    return leave(self, *exc)
jit.compile_notice.__enter__, jit.compile_notice.__exit__ = notice_enter, notice_exit
def report():
    rows["main (all the above)"] = (time.perf_counter() - T0, cpu())
    order = ["imports (cli, config, model)", "build the job", "simulate (kernels + loop)",
             "  of which: load the kernels"]
    for label, (w, c) in sorted(rows.items(), key=lambda kv: order.index(kv[0])
                                if kv[0] in order else len(order)):
        print(f"PHASE {label}|{w:.4f}|{c:.4f}", file=sys.stderr)
    print(f"PHASE figure processes (CPU)||{cpu(resource.RUSAGE_CHILDREN):.4f}", file=sys.stderr)
import atexit
atexit.register(report)  # entry() runs it after main(), before the process ends
cli.entry()
"""

TARGETS = {"demo, cold cache": 20.0, "demo, warm cache": 3.0, "import armcontrol": 1.0,
           "armcontrol --help": 1.0}  # fmt: skip


def timed(cmd: list[str], env: dict) -> float:
    return run(cmd, env)[0]


def run(cmd: list[str], env: dict) -> tuple[float, str]:
    """(wall time, stderr) of ``cmd`` in a fresh process."""
    t0 = time.perf_counter()
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{out.stdout}\n{out.stderr}")
    return dt, out.stderr


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} cores"


def bytecode() -> str:
    """Whether armcontrol's modules are imported from bytecode caches or compiled each run."""
    import importlib.util

    import armcontrol

    cli = Path(armcontrol.__file__).parent / "cli.py"
    cached = Path(importlib.util.cache_from_source(str(cli))).is_file()
    return ("armcontrol bytecode: " + ("present (__pycache__), as after `pip install .`"
            if cached else "ABSENT: every run compiles armcontrol's sources (editable install "
            "with PYTHONDONTWRITEBYTECODE=1); `python -m compileall src` to measure a user's "
            "install"))  # fmt: skip


def phases(cmd_tail: list[str], env: dict, repeats: int, tmp: Path) -> dict[str, list]:
    """Per phase, the (wall, cpu) of each of ``repeats`` runs of :data:`DRIVER`."""
    found: dict[str, list] = {}
    for r in range(repeats):
        wall, err = run([sys.executable, "-c", DRIVER, *cmd_tail, "--out", str(tmp / f"p{r}")],
                        env)  # fmt: skip
        inside = 0.0
        for line in err.splitlines():
            if line.startswith("PHASE "):
                label, w, c = line[len("PHASE ") :].split("|")
                found.setdefault(label, []).append((float(w or "nan"), float(c)))
                if label.startswith("main"):
                    inside = float(w)
        found.setdefault("interpreter start + exit", []).append((wall - inside, float("nan")))
        found.setdefault("whole command (wall)", []).append((wall, float("nan")))
    return found


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="warm runs, imports, --help")
    ap.add_argument("--cold-repeats", type=int, default=3, help="cold runs (0: none)")
    ap.add_argument("--phases", type=int, default=5, help="runs split into phases (0: none)")
    args = ap.parse_args(argv)
    exe = [sys.executable, "-m", "armcontrol"]  # what the `armcontrol` script runs: cli.entry
    rows = {}
    loads = [load()]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cold, warm = [], []
        for r in range(max(args.cold_repeats, 1)):
            env = {**os.environ, "ARMCONTROL_CACHE_DIR": str(tmp / f"cache{r}")}
            t = timed([*exe, "demo", "--out", str(tmp / f"cold{r}")], env)
            if args.cold_repeats:
                cold.append(t)
        env = {**os.environ, "ARMCONTROL_CACHE_DIR": str(tmp / "cache0")}
        loads.append(load())
        for r in range(args.repeats):
            warm.append(timed([*exe, "demo", "--out", str(tmp / f"warm{r}")], env))
        if cold:
            rows["demo, cold cache"] = cold
        rows["demo, warm cache"] = warm
        from armcontrol.config import demo_text

        job = tmp / "no-figures.toml"
        job.write_text(demo_text().replace("figures = true", "figures = []"), encoding="utf-8")
        rows["(warm, no figures)"] = [
            timed([*exe, "run", str(job), "--out", str(tmp / f"nofig{r}")], env)
            for r in range(args.repeats)
        ]
        rows["import armcontrol"] = [
            timed([sys.executable, "-c", "import armcontrol"], env) for _ in range(args.repeats)
        ]
        rows["armcontrol --help"] = [timed([*exe, "--help"], env) for _ in range(args.repeats)]
        loads.append(load())
        split = phases(["demo"], env, args.phases, tmp) if args.phases else {}
        loads.append(load())
    print(f"armcontrol start-up, wall time, median of the runs (fresh processes); {loads[0]}")
    print(f"{'command':24s} {'median s':>9s} {'runs':>36s}  target")
    missed = []
    for name, times in rows.items():
        med = statistics.median(times)
        runs = ", ".join(f"{t:.2f}" for t in times)
        if name not in TARGETS:
            print(f"{name:24s} {med:9.2f} {runs:>36s}")
            continue
        ok = med < TARGETS[name]
        if not ok:
            missed.append(name)
        verdict = "met" if ok else "MISSED"
        print(f"{name:24s} {med:9.2f} {runs:>36s}  < {TARGETS[name]:g} s {verdict}")
    print("missed targets: " + (", ".join(missed) if missed else "none"))
    print(bytecode())
    print("machine: " + "; ".join(loads[1:]))
    if split:
        print(f"\nwarm `armcontrol demo` by phase, median of {args.phases} runs (CPU: user + sys "
              "of the main process; the figure processes run alongside it)")  # fmt: skip
        print(f"{'phase':40s} {'wall s':>8s} {'CPU s':>8s}")
        for label, values in split.items():
            w = statistics.median(v[0] for v in values)
            c = statistics.median(v[1] for v in values)
            print(f"{label:40s} {w:8.3f} {c:8.3f}".replace("nan", "   "))
    return 0


if __name__ == "__main__":
    sys.exit(main())
