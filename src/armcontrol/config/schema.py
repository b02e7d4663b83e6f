"""The keys of each configuration section, their kinds, defaults and allowed ranges.

``controller`` and ``reference`` tables depend on their ``type`` and are described by the
registries in :mod:`~armcontrol.config.controllers` and :mod:`~armcontrol.config.references`.
Registries are read when a file is checked, so names added later are accepted.
"""

from __future__ import annotations

from .fields import AnyTable, Choice, Field, Flag, Integer, Names, Numbers, Real, Table, Text
from .issues import MISSING


def _arm_names() -> list[str]:
    from ..model.arms import ARMS

    return sorted(ARMS)


def _methods() -> tuple[str, ...]:
    from ..sim.simulate import METHODS

    return METHODS


def controller_types() -> list[str]:
    from .controllers import CONTROLLERS

    return list(CONTROLLERS)


def reference_types() -> list[str]:
    from .references import REFERENCES

    return list(REFERENCES)


PAYLOAD: dict[str, Field] = {
    "mass": Real(MISSING, "payload mass [kg], >= 0", ge=0),
    "com": Numbers([0.0, 0.0, 0.0], "centre of mass in the tool frame [m]", ranks=(1,), length=3),
    "inertia": Numbers(
        doc="3 numbers (diagonal) or a 3×3 matrix about the centre of mass [kg m²]",
        ranks=(1, 2),
    ),
}

ERRORS = {
    "relative": Real(MISSING, "relative parameter error, in [0, 1)", ge=0, lt=1),
    "seed": Integer(0, "seed of the random parameter errors", ge=0),
}

#: ``[robot.motors]``: DC motors at the joints (the plant then takes voltages, book §7.4;
#: :mod:`~armcontrol.config.actuators`).
MOTORS: dict[str, Field] = {
    "torque_constant": Numbers(MISSING, "K_T [N m/A]: a number or n numbers, > 0", gt=0),
    "resistance": Numbers(MISSING, "armature resistance R_a [Ω]: a number or n numbers", gt=0),
    "back_emf": Numbers(0.0, "back-emf constant K_b [V s/rad], >= 0", ge=0),
    "inductance": Numbers(0.0, "armature inductance L [H], >= 0 (0: neglected)", ge=0),
    "damping": Numbers(0.0, "rotor viscous damping B_M [N m s/rad, at the motor], >= 0", ge=0),
    "coulomb": Numbers(0.0, "rotor Coulomb friction F_M [N m, at the motor], >= 0", ge=0),
    "rotor_inertia": Numbers(doc="rotor inertia J_M [kg m², at the motor], >= 0", ge=0),
    "gear_ratio": Numbers(doc="gear ratio N (motor turns per joint turn, nonzero)"),
    "stiffness": Numbers(doc="joint stiffness K [N m/rad]: flexible joints (RLFJ), > 0", gt=0),
}

ROBOT = {
    "arm": Choice(_arm_names, doc="a named arm"),
    "urdf": Text(doc="a URDF file (relative to the configuration file)", suffixes=(".urdf",)),
    "options": AnyTable(doc="keyword options of the named arm's constructor"),
    "base_link": Text(doc="URDF link fixed to the world"),
    "tip_link": Text(doc="URDF link at the end of the chain"),
    "gravity": Numbers(doc="gravity in the URDF base frame [m/s²]", ranks=(1,), length=3),
    "locked_joints": AnyTable(doc="URDF joints held at a value [rad or m]: {joint = value, ...}"),
    "payload": Table(PAYLOAD, doc="payload carried by the plant (unknown to the controller)"),
    "errors": Table(ERRORS, doc="parameter errors of the plant (unknown to the controller)"),
    "motors": Table(MOTORS, doc="DC motors at the joints: the plant takes voltages (§7.4)"),
}

CONTROLLER_COMMON = {
    "type": Choice(controller_types, MISSING, "the controller family"),
    "model": Choice(("nominal", "plant"), "nominal", "the arm the controller's model is"),
    "allow_unstable": Flag(False, "accept gains that are not positive"),
}

REFERENCE_COMMON = {
    "type": Choice(reference_types, MISSING, "the reference family"),
}

SENSORS = {
    "counts_per_revolution": Integer(doc="encoder counts per revolution", ge=1),
    "resolution": Real(doc="quantization step [rad or m]", gt=0),
    "position_noise": Real(0.0, "standard deviation [rad or m]", ge=0),
    "velocity_noise": Real(0.0, "standard deviation [rad/s or m/s]", ge=0),
    "velocity": Choice(("measured", "difference"), "measured", "velocity source"),
    "filter_alpha": Real(0.0, "α of the velocity filter", ge=0),
    "seed": Integer(0, "seed of the measurement noise", ge=0),
}

ACTUATION = {
    "torque_limit": Numbers(doc="|τ_i| limit: a number or n numbers", gt=0),
    "rate_limit": Numbers(doc="|dτ_i/dt| limit [N m/s]: a number or n numbers", gt=0),
    "delay": Integer(0, "computation delay [samples]", ge=0),
}

SIMULATION = {
    "duration": Real(MISSING, "the simulated time [s], > 0", gt=0),
    "period": Real(doc="sample period T of the digital controller [s]", gt=0),
    "substeps": Integer(5, "RK4 steps per period", ge=1),
    "method": Choice(_methods, "rk4", "integrator"),
    "output_interval": Real(
        doc="logging interval [s]: continuous mode (default 1 ms), or a whole number of "
        "periods in digital mode (default: every period)",
        gt=0,
    ),
    "state_bound": Real(1e6, "largest |state| before the run counts as diverged", gt=0),
    "rtol": Real(1e-8, "relative tolerance of scipy's solvers", gt=0),
    "atol": Real(1e-10, "absolute tolerance of scipy's solvers", gt=0),
    "q0": Numbers(doc="initial joint positions (default: the reference at t = 0)", ranks=(1,)),
    "qd0": Numbers(doc="initial joint velocities (default: 0)", ranks=(1,)),
    "sensors": Table(SENSORS, {}, "sensor models (digital mode)"),
    "actuation": Table(ACTUATION, {}, "actuator limits and delay"),
}

#: Figure names of ``outputs.figures`` (files ``<name>.png``).
FIGURES = ("tracking", "errors", "torques", "states", "end_effector")

OUTPUTS = {
    "folder": Text("results", "output folder (relative to the working directory)"),
    "figures": Names(FIGURES, True, "which figures to write"),
    "result": Text("result.h5", "result file name (HDF5)", suffixes=(".h5", ".hdf5")),
    "summary": Text("summary.txt", "metric summary file name"),
}

TOP = {
    "title": Text(doc="a name for the job"),
    "robot": Table(ROBOT, MISSING, "the [robot] section"),
    "controller": AnyTable(MISSING, "the [controller] section"),
    "reference": AnyTable(MISSING, "the [reference] section"),
    "simulation": Table(SIMULATION, MISSING, "the [simulation] section"),
    "outputs": Table(OUTPUTS, {}, "the [outputs] section"),
}
