"""Job files: a TOML document describing robot, controller, reference, simulation and outputs.

Everything is checked before anything runs; :class:`ConfigError` lists every refused field
with its path (``controller.kp``), its value and what is allowed. See ``armcontrol/data/
demo.toml`` for a complete, commented example.

>>> from armcontrol.config import load_config, run_job     # doctest: +SKIP
>>> outcome = run_job(load_config("job.toml"))              # doctest: +SKIP
"""

from .controllers import CONTROLLERS, ControllerType, register_controller
from .issues import ConfigError, Issue
from .job import Job, Outputs, build_job
from .load import demo_text, dumps, load_config, load_demo, loads_config, read_toml
from .references import REFERENCES, ReferenceType, register_reference
from .run import RunOutcome, run_job

__all__ = [
    "CONTROLLERS",
    "REFERENCES",
    "ConfigError",
    "ControllerType",
    "Issue",
    "Job",
    "Outputs",
    "ReferenceType",
    "RunOutcome",
    "build_job",
    "demo_text",
    "dumps",
    "load_config",
    "load_demo",
    "loads_config",
    "read_toml",
    "register_controller",
    "register_reference",
    "run_job",
]
