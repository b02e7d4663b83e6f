"""Reference trajectories (book §4.2): samples of q_d and its derivatives."""

from .reference import Reference, Trajectory
from .sinusoid import Sinusoid

__all__ = ["Reference", "Trajectory", "Sinusoid"]
