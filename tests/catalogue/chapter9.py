"""The force laws of chapter 9, each on a contact plant: stiffness control, hybrid
position/force, hybrid impedance (on :class:`~armcontrol.sim.plants.ArmInContact`) and the
reduced-state controller (on :class:`~armcontrol.sim.plants.ConstrainedArm`).

The contact plants carry the catalogue's disturbance and, where the law reads the force, a
wrist sensor with bandwidth, noise (a seeded table read by t), bias and saturation, so both
loops see the sensor's filter state and its noise. The arm starts in contact (or 5 mm off the
wall: the run includes the impact); the tangential references move it within the 0.3 s job.
"""

from __future__ import annotations

import math

from armcontrol.control.force import (
    HybridImpedance,
    HybridPositionForce,
    Impedance,
    StiffnessControl,
    TaskFrame,
    ellipse,
    plane,
)
from armcontrol.control.force.reduced_state import HolonomicConstraint, ReducedStatePositionForce
from armcontrol.model.arms import get
from armcontrol.sim.environments.contact import CompliantSurface, ViscousMedium, inclined_plane
from armcontrol.sim.force_sensor import ForceSensor
from armcontrol.sim.plants.arm_in_contact import ArmInContact
from armcontrol.sim.plants.constrained_arm import ConstrainedArm
from armcontrol.trajectory import Sinusoid

from .example import TWO_LINK, Example, disturbance

CARTESIAN = get("cartesian_pp")
SQRT2 = math.sqrt(2.0)
INCLINE_TASK = TaskFrame.create([(-1.0, 1.0, 0.0), (1.0, 1.0, 0.0)], rows=(0, 1))
WALL_TASK = TaskFrame.create(None, rows=(0, 1))
WALL = CompliantSurface(plane((1.2, 0.0, 0.0), (1.0, 0.0, 0.0)), 5000.0, damping=20.0,
                        friction=0.1, name="wall")  # fmt: skip
SENSOR = ForceSensor(bandwidth=200.0, noise=0.02, bias=0.05, saturation=50.0, seed=4)
#: the two-link tool 5 mm off the wall at y = 0 (elbow up)
WALL_Q0 = (-0.9304165732, 1.8608331464)


def _incline_plant():
    return ArmInContact(CARTESIAN, (inclined_plane(1000.0, damping=5.0, friction=0.2),),
                        disturbance=disturbance)  # fmt: skip


def _wall_plant():
    medium = ViscousMedium.along((0.0, 1.0, 0.0), 2.0)  # a resistive environment along y
    return ArmInContact(TWO_LINK, (WALL, medium), sensor=SENSOR, disturbance=disturbance)


def _ellipse_plant():
    return ConstrainedArm(CARTESIAN, ellipse((0.0, 0.0), (1.0, 2.0)),
                          sensor=ForceSensor(bandwidth=200.0, noise=0.01, seed=2),
                          stabilisation=(5.0, 5.0), disturbance=disturbance)  # fmt: skip


EXAMPLES = [
    Example(
        "StiffnessControl (Cartesian arm on the incline)",
        lambda: StiffnessControl.create(CARTESIAN, INCLINE_TASK, 10.0, 10.0),
        plant=_incline_plant,
        reference=Sinusoid.create([0.2 + 1 / SQRT2, 3.0], 0.0, 1.0),
        q0=(0.5, -0.5),
    ),
    Example(
        "StiffnessControl (two-link arm on the wall, sensor with dynamics)",
        lambda: StiffnessControl.create(TWO_LINK, WALL_TASK, [200.0, 100.0], [30.0, 20.0]),
        plant=_wall_plant,
        reference=Sinusoid.create([1.25, 0.0], [0.0, 0.2], 1.0),
        q0=WALL_Q0,
    ),
    Example(
        "HybridPositionForce (two-link arm on the wall)",
        lambda: HybridPositionForce.create(
            TWO_LINK, WALL_TASK, [0, 1], 100.0, 20.0, 400.0, 40.0, [5000.0, 0.0]
        ),  # fmt: skip
        plant=_wall_plant,
        reference=Sinusoid.create([10.0, 0.0], [0.0, 0.2], 1.0),
        q0=WALL_Q0,
    ),
    Example(
        "HybridImpedance (two-link arm on the wall)",
        lambda: HybridImpedance.create(
            TWO_LINK, WALL_TASK, [0, 1], [Impedance(1.0, 100.0), Impedance(1.0, 20.0, 100.0)]
        ),
        plant=_wall_plant,
        reference=Sinusoid.create([10.0, 0.0], [0.0, 0.2], 1.0),
        q0=WALL_Q0,
    ),  # fmt: skip
    Example(
        "ReducedStatePositionForce (Cartesian arm held on the ellipse)",
        lambda: ReducedStatePositionForce.create(
            CARTESIAN,
            HolonomicConstraint.create(ellipse((0.0, 0.0), (1.0, 2.0)), (1,), 2),
            25.0,
            10.0,
            0.5,
        ),  # fmt: skip
        plant=_ellipse_plant,
        reference=Sinusoid.create([0.1, 2.0], [0.2, 0.0], 1.0),
        q0=(2.0 * math.sqrt(1.0 - 0.01), 0.1),
    ),
]
