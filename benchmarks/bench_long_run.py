"""A long digital run through `armcontrol run`: wall time and peak memory, with the log held in
memory, streamed to the result file, and decimated (issue 12, item 6).

The job: the PUMA 560 under computed torque along a sinusoid, T = 1 ms, 2 RK4 substeps,
``--duration`` seconds (default 2000 s: 2·10⁶ samples, a 1.07 GB log). Each mode runs
`armcontrol run` in a fresh process (warm numba cache: one short run first) and reports its
wall time, the peak resident memory of the run's process and of its figure workers
(``ru_maxrss``), and the size of ``result.h5``:

* ``memory``: the log held in memory (the streaming threshold raised above the log);
* ``streamed``: streamed to the file (the threshold at 0; by default a log beyond
  :data:`armcontrol.sim.budget.STREAM_BYTES` streams);
* ``decimated``: ``output_interval = 10·T`` (every sample computed, one in 10 kept; the
  default threshold).

Timings on a shared machine are noisy; memory is not.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

JOB = """
[robot]
arm = "puma560"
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
{extra}
"""

CHILD = """
import json, resource, sys
from armcontrol.sim import budget
default = getattr(budget, "STREAM_BYTES", 0)  # (an armcontrol before streaming has none)
budget.STREAM_BYTES = {"memory": 2**62, "streamed": 0}.get(sys.argv[1], default)
from armcontrol.cli import main
code = main(["run", sys.argv[2], "--out", sys.argv[3], "--no-progress"])
me = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
print(json.dumps(dict(code=code, rss=me * 1024, workers=kids * 1024)), file=sys.stderr)
"""


def run(mode: str, duration: float, folder: Path) -> dict:
    extra = "output_interval = 0.01" if mode == "decimated" else ""
    job = folder / f"{mode}.toml"
    job.write_text(JOB.format(duration=duration, extra=extra))
    out = folder / mode
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, mode, str(job), str(out)], capture_output=True, text=True
    )
    wall = time.perf_counter() - t0
    report = json.loads(proc.stderr.strip().splitlines()[-1])
    if report["code"] != 0:
        raise SystemExit(f"{mode}: armcontrol run exited {report['code']}:\n{proc.stderr}")
    report.update(wall=wall, file=(out / "result.h5").stat().st_size)
    return report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=2000.0)
    ap.add_argument("--modes", default="memory,streamed,decimated")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        run("streamed", 0.1, folder)  # compile / load the caches first
        print(f"PUMA 560, {args.duration:g} s at T = 1 ms; load {os.getloadavg()[0]:.1f}")
        print(f"{'mode':<10} {'wall [s]':>9} {'peak RSS':>10} {'workers':>10} {'result.h5':>10}")
        for mode in args.modes.split(","):
            r = run(mode, args.duration, folder)
            print(
                f"{mode:<10} {r['wall']:9.1f} {r['rss'] / 2**20:8.0f} MiB "
                f"{r['workers'] / 2**20:6.0f} MiB {r['file'] / 2**20:6.0f} MiB",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
