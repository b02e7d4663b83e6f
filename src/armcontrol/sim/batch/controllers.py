"""Controller factories for batch jobs: ``factory(model_robot, **gains) -> Controller``.

A :class:`~armcontrol.sim.batch.job.BatchJob` builds each run's controller by calling its factory
with the controller's (nominal) model and the run's gains. Factories are module-level functions
so that a job pickles by reference into worker processes and Dask workers. Any function with
this signature works, e.g. ``functools.partial`` of a module-level function.
"""

from __future__ import annotations

from ...control import PD, ComputedTorquePD
from ...model import Robot


def computed_torque_pd(model: Robot, kp, kv, allow_unstable: bool = True) -> ComputedTorquePD:
    """τ = M̂(q̈_d + K_v ė + K_p e) + N̂ (book (4.32)–(4.37)) with ``model`` as M̂, N̂.

    A sweep may cross into unstable gains on purpose (its diverging runs are reported as
    such), so any finite gains are accepted unless ``allow_unstable=False``."""
    return ComputedTorquePD.create(model, kp, kv, allow_unstable=allow_unstable)


def pd(model: Robot, kp, kv, allow_unstable: bool = True) -> PD:
    """τ = K_p e + K_v ė (book §4.4); ``model`` only gives the number of joints. Any finite
    gains, as :func:`computed_torque_pd`, unless ``allow_unstable=False``."""
    return PD.create(model.n, kp, kv, allow_unstable=allow_unstable)
