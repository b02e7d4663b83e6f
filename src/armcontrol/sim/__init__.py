"""Simulation: plants, sensors, actuation, the sampled-data simulator, results and metrics."""

from .actuation import Actuation
from .interrupt import SimulationInterrupted, stop_on_interrupt
from .loop_parts import SimulationError
from .plants import Plant, RigidArm
from .result import Result, ResultFileError
from .sensors import Sensors
from .simulate import simulate

__all__ = [
    "Actuation",
    "Plant",
    "Result",
    "ResultFileError",
    "RigidArm",
    "Sensors",
    "SimulationError",
    "SimulationInterrupted",
    "simulate",
    "stop_on_interrupt",
]

from ..lazy import lazy_exports  # noqa: E402

#: chapter 9's contact plants and force sensor, loaded on first use (see armcontrol.lazy)
_LAZY = {
    "ArmInContact": ".plants.arm_in_contact",
    "ConstrainedArm": ".plants.constrained_arm",
    "ForceSensor": ".force_sensor",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ += list(_LAZY)
