"""A declarative batch job: the nominal run, turned into one run per :class:`Scenario`."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from ...model import Robot
from ..plants import RigidArm
from ..result import Result
from ..simulate import simulate
from .controllers import computed_torque_pd
from .scenario import Scenario

#: simulate() keywords a job or a scenario may set.
SIMULATE_OPTIONS = tuple(
    name
    for name in inspect.signature(simulate).parameters
    if name not in ("plant", "controller", "reference", "progress")
)


@dataclass(frozen=True, eq=False)
class BatchJob:
    """The nominal run of a batch; ``job(scenario)`` simulates one scenario of it.

    For a scenario s the run is

    * plant: ``RigidArm(robot.perturbed(s.parameter_error, s.parameter_seed)
      .with_payload(s.payload_mass, payload_com), disturbance)`` (each step skipped when
      zero), the *true* arm;
    * controller: ``controller(robot, **{**gains, **s.gains})``, built on the *nominal* arm,
      so it knows neither the payload nor the parameter errors;
    * ``simulate(plant, controller, reference, duration, **{**options, **s.settings})`` with
      q0 = q_d(0) + s.initial_offset and the sensors' seed replaced by ``s.sensor_seed``
      (noisy sensors without any seed are refused: that run could not be repeated).

    Every field pickles (the factory and a disturbance by reference: define them at module
    level), so a job runs unchanged in worker processes and on a Dask cluster.

    Parameters
    ----------
    robot : Robot or str
        The nominal arm, or a name of :data:`armcontrol.model.arms.ARMS` (built with
        ``robot_options``).
    reference : Trajectory
        The reference, a callable t ↦ Reference.
    duration : float
        Simulated time [s].
    controller : callable (model, **gains) → Controller
        e.g. :func:`~armcontrol.sim.batch.controllers.computed_torque_pd` (the default).
    gains : mapping
        The nominal gains, e.g. ``{"kp": 100, "kv": 20}``.
    options : mapping
        Further simulate() keywords: ``period``, ``substeps``, ``sensors``, ``actuation``, ….
    payload_com : (3,) sequence
        Where the scenarios' payload sits, in the tool frame [m].
    disturbance : callable, optional
        τ_d(t) of the plant (see :class:`~armcontrol.sim.plants.RigidArm`).
    robot_options : mapping
        Keywords of the named arm's constructor.
    """

    robot: Robot | str
    reference: Callable
    duration: float
    controller: Callable = computed_torque_pd
    gains: Mapping = field(default_factory=dict)
    options: Mapping = field(default_factory=dict)
    payload_com: tuple = (0.0, 0.0, 0.0)
    disturbance: Callable | None = None
    robot_options: Mapping = field(default_factory=dict)

    def __post_init__(self):
        if isinstance(self.robot, str):
            from ...model import arms

            object.__setattr__(self, "robot", arms.get(self.robot, **dict(self.robot_options)))
        elif not isinstance(self.robot, Robot):
            raise ValueError(f"job.robot must be a Robot or an arm name, got {self.robot!r}")
        if not callable(self.reference):
            raise ValueError(
                f"job.reference must be callable t -> Reference, got {self.reference!r}"
            )
        if not callable(self.controller):
            raise ValueError(
                f"job.controller must be a factory (model, **gains) -> Controller, "
                f"got {self.controller!r}"
            )
        object.__setattr__(self, "gains", dict(self.gains))
        _check_options("job.options", self.options)
        object.__setattr__(self, "options", dict(self.options))
        com = np.asarray(self.payload_com, dtype=float)
        if com.shape != (3,) or not np.all(np.isfinite(com)):
            raise ValueError(f"job.payload_com must be 3 finite numbers, got {self.payload_com!r}")
        object.__setattr__(self, "payload_com", tuple(float(v) for v in com))

    def plant_robot(self, scenario: Scenario) -> Robot:
        """The true arm of the run: parameter errors first, then the payload."""
        robot = self.robot
        assert isinstance(robot, Robot)  # a name became the Robot in __post_init__
        if scenario.parameter_error:
            robot = robot.perturbed(scenario.parameter_error, scenario.parameter_seed)
        if scenario.payload_mass:
            robot = robot.with_payload(scenario.payload_mass, self.payload_com)
        return robot

    def make_controller(self, scenario: Scenario):
        return self.controller(self.robot, **{**self.gains, **scenario.gain_values})

    def simulate_options(self, scenario: Scenario) -> dict:
        """The simulate() keywords of the run (duration included)."""
        _check_options(f"scenario {scenario.index}: settings", scenario.setting_values)
        opts = {"duration": self.duration, **self.options, **scenario.setting_values}
        sensors = opts.get("sensors")
        if sensors is not None:
            if scenario.sensor_seed is not None:
                sensors = opts["sensors"] = replace(sensors, seed=scenario.sensor_seed)
            if (sensors.position_noise or sensors.velocity_noise) and sensors.seed is None:
                raise ValueError(
                    f"scenario {scenario.index}: the sensors have noise but no seed, so the run "
                    "could not be repeated; give Sensors(seed=...) or scenario.sensor_seed "
                    "(monte_carlo(..., sensor_noise=True))"
                )
        if scenario.initial_offset:
            offset = np.asarray(scenario.initial_offset)
            assert isinstance(self.robot, Robot)  # a name became the Robot in __post_init__
            if offset.shape != (self.robot.n,):
                raise ValueError(
                    f"scenario {scenario.index}: initial_offset has {offset.size} entries, "
                    f"the arm {self.robot.name!r} {self.robot.n} joints"
                )
            if opts.get("x0") is not None:
                raise ValueError(
                    f"scenario {scenario.index}: initial_offset cannot be combined with x0"
                )
            q0 = opts.get("q0")
            q0 = self.reference(0.0).q if q0 is None else np.asarray(q0, dtype=float)
            opts["q0"] = q0 + offset
        return opts

    def __call__(self, scenario: Scenario) -> Result:
        opts = self.simulate_options(scenario)
        duration = opts.pop("duration")
        plant = RigidArm(self.plant_robot(scenario), disturbance=self.disturbance)
        return simulate(plant, self.make_controller(scenario), self.reference, duration, **opts)


def _check_options(where: str, options: Mapping) -> None:
    if not isinstance(options, Mapping):
        raise ValueError(f"{where} must be a mapping of simulate() keywords, got {options!r}")
    for name in options:
        if name not in SIMULATE_OPTIONS:
            raise ValueError(
                f"{where}: {name!r} is not a simulate() keyword; allowed: "
                f"{', '.join(SIMULATE_OPTIONS)}"
            )
