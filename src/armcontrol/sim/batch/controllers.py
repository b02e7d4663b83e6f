"""Controller factories for batch jobs: ``factory(model_robot, **gains) -> Controller``.

A :class:`~armcontrol.sim.batch.job.Job` builds each run's controller by calling its factory
with the controller's (nominal) model and the run's gains. Factories are module-level functions
so that a job pickles by reference into worker processes and Dask workers. Any function with
this signature works, e.g. ``functools.partial`` of a module-level function.
"""

from __future__ import annotations

from ...control import PD, ComputedTorquePD
from ...model import Robot


def computed_torque_pd(model: Robot, kp, kv) -> ComputedTorquePD:
    """τ = M̂(q̈_d + K_v ė + K_p e) + N̂ (book (4.32)–(4.37)) with ``model`` as M̂, N̂."""
    return ComputedTorquePD.create(model, kp, kv)


def pd(model: Robot, kp, kv) -> PD:
    """τ = K_p e + K_v ė (book §4.4); ``model`` only gives the number of joints."""
    return PD.create(model.n, kp, kv)
