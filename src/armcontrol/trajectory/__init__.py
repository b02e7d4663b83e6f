"""Reference trajectories (book §4.2): samples of q_d and its derivatives."""

from ..lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "Reference": ".reference",
    "Trajectory": ".reference",
    "Sinusoid": ".sinusoid",
    "PiecewisePolynomial": ".piecewise",
    "CubicViaPoints": ".cubic",
    "via_velocities": ".cubic",
    "QuinticViaPoints": ".quintic",
    "LSPB": ".lspb",
    "MinimumTime": ".minimum_time",
    "SynchronisedLSPB": ".synchronised",
    "CartesianPath": ".cartesian",
    "LinePath": ".cartesian",
    "CirclePath": ".cartesian",
    "JointSpacePath": ".cartesian",
    "example_4_2_1": ".cartesian",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
