"""armcontrol: model, control and simulate serial robot manipulators.

Implements Lewis, Dawson & Abdallah, *Robot Manipulator Control: Theory and Practice* (2nd ed.)
and Yu et al., *Trajectory tracking control of manipulators with triple-step method* (2020).
Import cost is kept small: subpackages load on first use.
"""

__version__ = "0.1.0"
