"""A person's wait at the terminal: `import armcontrol`, `armcontrol --help`, and `armcontrol demo`
from a cold and from a warm numba cache (issue 10, "Start-up").

Each command runs in a fresh process (wall time, the median of ``--repeats`` runs; the cold
demo once per empty cache directory). The cold run compiles what the demo uses (the
computed-torque law, the rigid-arm plant, the digital loop, the forward kinematics of the
figures) into ``$ARMCONTROL_CACHE_DIR``; the warm run loads it. Targets: cold < 20 s, warm
< 3 s on the project's 2-core machine; import and --help well under 1 s.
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

TARGETS = {"demo, cold cache": 20.0, "demo, warm cache": 3.0, "import armcontrol": 1.0,
           "armcontrol --help": 1.0}  # fmt: skip


def timed(cmd: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{out.stdout}\n{out.stderr}")
    return dt


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    exe = Path(sys.executable).parent / "armcontrol"
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cold, warm = [], []
        for r in range(args.repeats):
            env = {**os.environ, "ARMCONTROL_CACHE_DIR": str(tmp / f"cache{r}")}
            cold.append(timed([str(exe), "demo", "--out", str(tmp / f"cold{r}")], env))
            warm.append(timed([str(exe), "demo", "--out", str(tmp / f"warm{r}")], env))
        env = {**os.environ, "ARMCONTROL_CACHE_DIR": str(tmp / "cache0")}
        rows["demo, cold cache"] = cold
        rows["demo, warm cache"] = warm
        rows["import armcontrol"] = [
            timed([sys.executable, "-c", "import armcontrol"], env) for _ in range(args.repeats)
        ]
        rows["armcontrol --help"] = [
            timed([str(exe), "--help"], env) for _ in range(args.repeats)
        ]
    print(f"armcontrol start-up, wall time, median of {args.repeats} (fresh processes)")
    print(f"{'command':24s} {'median s':>9s} {'runs':>24s}  target")
    missed = []
    for name, times in rows.items():
        med = statistics.median(times)
        ok = med < TARGETS[name]
        if not ok:
            missed.append(name)
        runs = ", ".join(f"{t:.2f}" for t in times)
        verdict = "met" if ok else "MISSED"
        print(f"{name:24s} {med:9.2f} {runs:>24s}  < {TARGETS[name]:g} s {verdict}")
    print("missed targets: " + (", ".join(missed) if missed else "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
