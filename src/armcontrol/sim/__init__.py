"""Simulation: plants, sensors, actuation, the sampled-data simulator, results and metrics."""

from .actuation import Actuation
from .loop_parts import SimulationError
from .plants import Plant, RigidArm
from .result import Result
from .sensors import Sensors
from .simulate import simulate

__all__ = ["Actuation", "Plant", "RigidArm", "Result", "Sensors", "SimulationError", "simulate"]
