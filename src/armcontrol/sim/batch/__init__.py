"""Batches: many scenarios of one job, over every local core or a Dask cluster (issue 3, item 5).

* :class:`Scenario`: what one run changes (payload, parameter errors, initial offset, noise
  seed, gains, simulate() settings), a frozen value;
* :func:`monte_carlo` (one master seed → per-run seeds by ``numpy.random.SeedSequence``) and
  :func:`gain_sweep` (the full grid over named gains) generate them;
* :class:`BatchJob`: a declarative, picklable ``make_run`` (robot, controller factory, reference,
  simulate() keywords);
* :func:`run_batch` runs them serially, in local processes or on Dask, and returns a
  :class:`BatchResult` (per-run metrics, percentiles, worst case, CSV, summary text).

Example::

    job = BatchJob("two_link", Sinusoid.create([0.1, 0.2]), 0.5, gains={"kp": 100, "kv": 20},
                   options={"period": 1e-3})
    batch = run_batch(job, monte_carlo(100, seed=1, payload_mass=(0, 2), parameter_error=0.2))
    print(batch.summary())
"""

from .batch_result import BatchResult
from .controllers import computed_torque_pd, pd
from .gain_sweep import gain_sweep
from .job import BatchJob
from .monte_carlo import monte_carlo, run_seed_sequences
from .per_run_metrics import run_metrics
from .run_record import RunRecord
from .runner import run_batch
from .scenario import Scenario

__all__ = [
    "BatchJob",
    "BatchResult",
    "RunRecord",
    "Scenario",
    "computed_torque_pd",
    "gain_sweep",
    "monte_carlo",
    "pd",
    "run_batch",
    "run_metrics",
    "run_seed_sequences",
]
