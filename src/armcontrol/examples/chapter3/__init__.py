"""Chapter 3's worked examples (robot dynamics): closed forms beside the book's printed forms.

Each module ``ex_3_*`` derives what its example derives — M(q), V_m(q, q̇), G(q), and where the
example has them the kinematics, Jacobian, Lagrangian terms, bounds, structure matrices,
regressor, Cartesian inertia or actuator model — with armcontrol's own symbolic engine
(:mod:`armcontrol.model.symbolic`) from the arm description of :mod:`armcontrol.model.arms`,
and compares every printed form (typed from the translation) with it. A printed form that
differs is marked as a misprint with the corrected (derived) form and the reason, and the
derived form is checked independently (numeric dynamics, identities). :mod:`.forms` holds the
comparison and the report (``example.md``: LaTeX of both forms and a numbers table);
:mod:`.declare` makes each module's ``EXAMPLE`` declaration (one keyed claim per form, no runs:
its ``measure`` derives); :mod:`.arm` holds the set-up the arm examples share.

The examples: 3.2-1 (polar RP arm), 3.2-2 (two-link planar arm), 3.2-3 (cylindrical arm),
3.3-1 (structure and bounds of the two-link arm), 3.5-1 (Cartesian dynamics of the cylindrical
arm), 3.6-1 (DC motor with a flexible shaft). Section 3.4 has no worked example.
"""
