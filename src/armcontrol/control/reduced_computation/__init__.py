"""Controllers with reduced online computation (book §7.2).

The desired compensation adaptation law (DCAL, 表 7.2.1), whose regressor depends on the
desired trajectory only and can be computed offline, and the repetitive control law (RCL,
表 7.2.2 rebuilt), which learns the periodic feedforward pointwise over a delay line of one
period, with no model at all. Sign convention: e = q_d − q, r = ė + Λe.
"""

from ...lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "DesiredCompensation": ".desired_compensation",
    "RepetitiveControl": ".repetitive",
    "repeatable_torque": ".repetitive",
    "sample_period_for": ".repetitive",
    "samples_per_period": ".repetitive",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
