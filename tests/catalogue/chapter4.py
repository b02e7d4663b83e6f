"""Chapter 4: PD-gravity, classical joint PD/PID, anti-windup PID, digital LTI compensators,
Cartesian computed torque and every row of the computed-torque-like table."""

from __future__ import annotations

import numpy as np

from armcontrol.control import (
    AntiWindupPID,
    CartesianComputedTorque,
    ClassicalJointPD,
    ClassicalJointPID,
    ComputedTorqueLike,
    DigitalLTIController,
    PDGravity,
    StateSpace,
    discretise,
    pd_lead,
)
from armcontrol.control.cartesian_computed_torque import TaskSinusoid
from armcontrol.control.computed_torque_like import LAWS
from armcontrol.model import fkine
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.model.spatial import rotx, roty, rotz
from armcontrol.sim import Actuation, RigidArm
from armcontrol.trajectory import Sinusoid

from .example import TWO_LINK, Example

_T = 1e-3  # the examples' sample period (a digital compensator is discretised for it)


def _pid_compensator():
    """ẋ = e, v = K_i x + K_p e + K_v ė: a PID on ξ = [e; ė] (the derivative measured)."""
    n, eye = 2, np.eye(2)
    A, B = np.zeros((n, n)), np.hstack([eye, np.zeros((n, n))])
    return StateSpace.create(A, B, 50.0 * eye, np.hstack([100.0 * eye, 20.0 * eye]))


# two-link: a circle of radius 0.1 m about the tool point near q_d(0), once every 2 s
_CIRCLE = TaskSinusoid.create([1.19, 1.35], 0.1, 2.0, phase=[np.pi / 2, 0.0])

# PUMA 560: hold a pose rotated by a few degrees from the start, the tool point swaying
_PUMA_Q0 = nominal_configuration() + np.array([0.1, -0.2, 0.3, 0.2, -0.3, 0.1])


def _puma_pose_reference():
    robot = puma560(friction=False)
    T0 = fkine(robot, _PUMA_Q0)
    R = rotz(0.05) @ roty(-0.04) @ rotx(0.03) @ T0[:3, :3]
    return TaskSinusoid.create(T0[:3, 3], [0.02, 0.01, 0.0], 1.0, [0.0, 0.5, 0.0], R)


def _puma_plant():
    """The controller's own PUMA (a payload at the wrist leaves it a large steady error)."""
    return RigidArm(puma560(friction=False))


EXAMPLES = [
    Example("PDGravity", lambda: PDGravity.create(TWO_LINK, 400.0, 40.0)),
    Example(
        "ClassicalJointPD", lambda: ClassicalJointPD.create(2, 100.0, 10.0, gear_ratio=[2.0, 1.5])
    ),
    Example(
        "ClassicalJointPID",
        lambda: ClassicalJointPID.create(2, 100.0, 10.0, 50.0, gear_ratio=[2.0, 1.5]),
    ),
    Example(
        "AntiWindupPID",
        lambda: AntiWindupPID.create(2, 400.0, 40.0, 200.0, [40.0, 15.0], 0.2),
        continuous=False,
    ),
    Example(
        "AntiWindupPID (windup)",
        lambda: AntiWindupPID.create(2, 400.0, 40.0, 200.0, [40.0, 15.0], anti_windup=False),
        continuous=False,
    ),
    Example(
        "DigitalLTIController (PD-lead, independent joints)",
        lambda: DigitalLTIController.create(
            discretise(pd_lead([400.0, 200.0], [40.0, 20.0], 100.0, n=2), _T), 2
        ),
        continuous=False,
    ),
    Example(
        "DigitalLTIController (PID on [e; ė], computed torque)",
        lambda: DigitalLTIController.create(
            discretise(_pid_compensator(), _T, "euler"), 2, model=TWO_LINK, use_velocity=True
        ),
        continuous=False,
    ),
    Example(
        "CartesianComputedTorque (two-link circle)",
        lambda: CartesianComputedTorque.create(TWO_LINK, 100.0, 20.0, _CIRCLE, rows=(0, 1)),
    ),
    Example(
        "CartesianComputedTorque (PUMA 560 pose)",
        lambda: CartesianComputedTorque.create(
            puma560(friction=False), 100.0, 20.0, _puma_pose_reference()
        ),
        plant=_puma_plant,
        reference=Sinusoid.create(_PUMA_Q0, amplitude=0.0),
        q0=tuple(_PUMA_Q0),
        actuation=Actuation(delay=1),
    ),
] + [
    Example(
        f"ComputedTorqueLike ({law})",
        lambda law=law: ComputedTorqueLike.create(
            TWO_LINK, 100.0, 20.0, law, **({"at": [0.4, 0.9]} if law == "fixed_inertia" else {})
        ),
    )
    for law in LAWS
]
