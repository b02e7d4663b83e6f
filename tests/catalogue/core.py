"""PD, computed torque (PD and PID), Slotine–Li, the triple-step controller, a user's kernel."""

from __future__ import annotations

import numpy as np
from numba import njit

from armcontrol.control import PD, ComputedTorquePD, ComputedTorquePID, LawController, pack
from armcontrol.control.adaptive import LinearParametrisation, SlotineLi
from armcontrol.control.gravity_compensation import GravityCompensation
from armcontrol.control.triple_step import RigidArmForm, TripleStep
from armcontrol.model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm
from armcontrol.model.kernels import gravity_torque
from armcontrol.sim import Actuation, RigidArm
from armcontrol.trajectory import Sinusoid

from .example import TWO_LINK, Example


@njit(cache=True)
def pd_gravity_by_hand(t, period, measured, reference, state, params, work):
    """τ = K_p e + K_v ė + G(q), with scalar gains and the model chain in ``params``."""
    n = measured.q.shape[0]
    tau = np.empty(n)
    gravity_torque(params[2:].reshape((n + 1, -1)), measured.q, tau)
    for i in range(n):
        e = reference[0, i] - measured.q[i]
        ed = reference[1, i] - measured.qd[i]
        tau[i] += params[0] * e + params[1] * ed
    return tau, state


def _triple_step_plant():
    return RigidArm(triple_step_arm(payload=2.0), smooth_friction=PAPER_FRICTION_LAW)


_TS_REFERENCE = Sinusoid.create([0.2, 0.4, 0.8], amplitude=0.3, period=3.0)
_TS_FORM = RigidArmForm(triple_step_arm(), extra_friction=PAPER_FRICTION_LAW)

EXAMPLES = [
    Example("PD", lambda: PD.create(2, 400.0, 40.0)),
    Example("ComputedTorquePD", lambda: ComputedTorquePD.create(TWO_LINK, 100.0, 20.0)),
    Example("ComputedTorquePID", lambda: ComputedTorquePID.create(TWO_LINK, 100.0, 20.0, 50.0)),
    Example(
        "SlotineLi",
        lambda: SlotineLi.create(LinearParametrisation.link_masses(TWO_LINK), 5.0, 20.0, 2.0),
    ),
    Example(
        "TripleStep (parts)",
        lambda: TripleStep.create(_TS_FORM),
        plant=_triple_step_plant,
        reference=_TS_REFERENCE,
        q0=(0.3, 0.3, 0.9),
        actuation=Actuation(delay=1),
    ),  # fmt: skip
    Example(
        "TripleStep (reduced)",
        lambda: TripleStep.create(_TS_FORM, reduced=True),
        plant=_triple_step_plant,
        reference=_TS_REFERENCE,
        q0=(0.3, 0.3, 0.9),
        actuation=Actuation(delay=1),
    ),  # fmt: skip
    Example(
        "GravityCompensation (damped, half the friction)",
        lambda: GravityCompensation.create(TWO_LINK, 2.0, 0.5),
    ),
    Example(
        "LawController (a user's PD + gravity)",
        lambda: LawController.create(
            pd_gravity_by_hand, pack(400.0, 40.0, TWO_LINK.kin.chain), n=2
        ),
    ),
]
