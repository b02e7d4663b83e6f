"""Reference trajectories (book §4.2): samples of q_d and its derivatives."""

from .cartesian import CartesianPath, CirclePath, JointSpacePath, LinePath, example_4_2_1
from .cubic import CubicViaPoints, via_velocities
from .lspb import LSPB
from .minimum_time import MinimumTime
from .piecewise import PiecewisePolynomial
from .quintic import QuinticViaPoints
from .reference import Reference, Trajectory
from .sinusoid import Sinusoid
from .synchronised import SynchronisedLSPB

__all__ = [
    "Reference",
    "Trajectory",
    "Sinusoid",
    "PiecewisePolynomial",
    "CubicViaPoints",
    "via_velocities",
    "QuinticViaPoints",
    "LSPB",
    "MinimumTime",
    "SynchronisedLSPB",
    "CartesianPath",
    "LinePath",
    "CirclePath",
    "JointSpacePath",
    "example_4_2_1",
]
