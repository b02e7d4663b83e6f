"""Controllers, one family per module, mirroring the book's chapters."""

from .base import Controller, Measurement, Reference
from .computed_torque import ComputedTorquePD
from .pd import PD

__all__ = ["Controller", "Measurement", "Reference", "PD", "ComputedTorquePD"]
