"""Force control, book chapter 9: the arm in contact with its environment.

Stiffness control (§9.2, table 9.2.1 rebuilt), hybrid position/force control with a selection
matrix (§9.3, table 9.3.1), hybrid impedance control with impedance classes and the duality
principle (§9.4, table 9.4.1), and reduced-state position/force control under holonomic
constraints (§9.5, table 9.5.1), every law in the task coordinates of a :class:`TaskFrame`
(x = h(q), ẋ = J q̇, (9.9)–(9.11)) on any arm with a square task Jacobian. The surfaces
(:mod:`.geometry`) describe where an environment begins, for the plants of
:mod:`armcontrol.sim.environments` and for the controller's model of a constraint. The tables
the translation lost are rebuilt from the prose (``notes-ch9-10-app.md`` §1); each module's
docstring says what was corrected.
"""

from ...lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "Surface": ".geometry",
    "plane": ".geometry",
    "ellipse": ".geometry",
    "sphere": ".geometry",
    "TaskFrame": ".task",
    "StiffnessControl": ".stiffness",
    "HybridPositionForce": ".hybrid",
    "Impedance": ".impedance",
    "HybridImpedance": ".impedance",
    "duality": ".impedance",
    "step_error": ".impedance",
    "HolonomicConstraint": ".reduced_state",
    "ReducedStatePositionForce": ".reduced_state",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
