"""Simulation: plants, sensors, actuation, the sampled-data simulator, results and metrics."""

from .actuation import Actuation
from .plant import RigidArm
from .result import Result
from .sensors import Sensors
from .simulate import SimulationError, simulate

__all__ = ["Actuation", "RigidArm", "Result", "Sensors", "SimulationError", "simulate"]
