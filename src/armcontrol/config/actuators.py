"""Motors at the joints in a job file (``[robot.motors]``), the plant they make, and the
corrective controllers of book §7.4 that drive it.

``[robot.motors]`` gives armature-controlled DC motors (:class:`~armcontrol.model.actuators.
DCMotors`); with them the plant takes motor voltages, not joint torques:

* ``inductance`` > 0 and no ``stiffness``: the rigid-link electrically driven arm (RLED,
  :class:`~armcontrol.sim.plants.ElectricallyDrivenArm`, x = [q, q̇, I]), for the ``rled``
  controller;
* ``stiffness`` given (inductance 0): the rigid-link flexible-joint arm (RLFJ,
  :class:`~armcontrol.sim.plants.ElasticJointArm`, x = [q, q_M, q̇, q̇_M]), for ``rlfj``.

``rotor_inertia`` J_M and ``gear_ratio`` N (motor turns per joint turn) replace the arm's own
values (a URDF or most named arms have none). Without ``[robot.motors]`` the plant is the
rigid arm driven by joint torques, which every other controller needs.
"""

from __future__ import annotations

import numpy as np

from .context import BuildContext
from .controllers import ControllerType, register_controller
from .fields import AnyTable, Choice, Gain
from .issues import MISSING, Issues

#: The plant a configuration makes, by what ``[robot.motors]`` holds.
RIGID, RLED, RLFJ, MOTOR = "rigid", "rled", "rlfj", "motor"
_PLANT_NEEDS = {
    RIGID: "joint torques (no [robot.motors])",
    RLED: "motor voltages of an electrically driven arm ([robot.motors] with inductance > 0)",
    RLFJ: "motor voltages of a flexible-joint arm ([robot.motors] with stiffness)",
}


def plant_kind(robot_table: dict) -> str:
    """:data:`RIGID`, :data:`RLED`, :data:`RLFJ` or :data:`MOTOR` (L = 0, no stiffness)."""
    motors = robot_table.get("motors")
    if not motors:
        return RIGID
    if "stiffness" in motors:
        return RLFJ
    if np.any(np.asarray(motors.get("inductance", 0.0)) > 0):
        return RLED
    return MOTOR


def check_plant(needed: str, robot_table: dict, controller_type: str, issues: Issues) -> bool:
    """Refuse a controller whose plant is not the one the robot section makes."""
    have = plant_kind(robot_table)
    if have == MOTOR:
        issues.add(
            "robot.motors.inductance",
            robot_table["motors"].get("inductance", 0.0),
            "must be > 0 (an RLED arm, controller type 'rled'), or give robot.motors.stiffness "
            "(an RLFJ arm, 'rlfj'): no controller of a job file drives motors with L = 0",
        )
        return False
    if have != needed:
        issues.add(
            "controller.type",
            controller_type,
            f"drives {_PLANT_NEEDS[needed]}; the [robot] section makes a plant taking "
            f"{_PLANT_NEEDS[have]}",
        )
        return False
    return True


def _per_joint(motors: dict, key: str, n: int, issues: Issues):
    value = motors[key]
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        issues.add(
            f"robot.motors.{key}",
            value,
            f"must be a number or {n} numbers (one per joint of this {n}-joint arm)",
        )
        return None
    return a


def with_drives(robot, motors: dict, issues: Issues):
    """``robot`` with ``rotor_inertia`` and ``gear_ratio`` of ``motors`` on its links (the
    arm unchanged where they are not given); None after an issue."""
    changes = {}
    for key, field in (("rotor_inertia", "motor_inertia"), ("gear_ratio", "gear_ratio")):
        if key in motors:
            values = _per_joint(motors, key, robot.n, issues)
            if values is None:
                return None
            if key == "gear_ratio" and np.any(values == 0):
                issues.add("robot.motors.gear_ratio", motors[key], "every entry must be nonzero")
                return None
            changes[field] = values
    for i in range(robot.n):
        robot = robot.replace_link(i, **{f: float(v[i]) for f, v in changes.items()})
    return robot


def dc_motors(motors: dict, n: int, issues: Issues):
    """The :class:`~armcontrol.model.actuators.DCMotors` of the table (n joints), or None."""
    from ..model.actuators import DCMotors

    keys = ("torque_constant", "back_emf", "resistance", "inductance", "damping", "coulomb")
    if any(k not in motors for k in ("torque_constant", "resistance")):
        return None  # the schema recorded it
    values = {k: _per_joint(motors, k, n, issues) for k in keys if k in motors}
    if any(v is None for v in values.values()):
        return None
    return DCMotors(**values)


def actuator_model(kind: str, robot, motors: dict, issues: Issues):
    """The arm-plus-motor model of ``kind`` (RLED: ThirdOrderArmWithMotors, RLFJ:
    FlexibleJointArm) on ``robot`` (its drives already set), or None after an issue."""
    from ..model.actuators import FlexibleJointArm, ThirdOrderArmWithMotors
    from ..model.link import ModelError

    dc = dc_motors(motors, robot.n, issues)
    if dc is None:
        return None
    try:
        if kind == RLED:
            return ThirdOrderArmWithMotors(robot, dc)
        stiffness = _per_joint(motors, "stiffness", robot.n, issues)
        return None if stiffness is None else FlexibleJointArm(robot, dc, stiffness)
    except (ModelError, ValueError) as exc:
        key = "rotor_inertia" if "motor_inertia" in str(exc) else None
        issues.add(f"robot.motors.{key}" if key else "robot.motors", "...", str(exc))
        return None


def make_plant(robot, robot_table: dict, issues: Issues):
    """The plant of the checked robot section: a RigidArm, or the RLED / RLFJ arm."""
    from ..sim.plants import ElasticJointArm, ElectricallyDrivenArm, RigidArm

    kind = plant_kind(robot_table)
    if kind == RIGID:
        return RigidArm(robot)
    model = actuator_model(kind, robot, robot_table["motors"], issues)
    if model is None:
        return None
    return ElectricallyDrivenArm(model) if kind == RLED else ElasticJointArm(model)


def _diagonal(doc: str, default=MISSING) -> Gain:
    return Gain(default, doc + ": a number or n numbers (diagonal), > 0")


def _link_law_table(ctx: BuildContext):
    """(the controller type, its checked table) of ``controller.link_law``, or None after
    recording what is wrong with it (its keys checked as a controller table's)."""
    from .controllers import CONTROLLERS
    from .fields import INVALID, check_table
    from .schema import CONTROLLER_COMMON

    path = ctx.path("link_law")
    table = ctx.params["link_law"]
    inner = [k for k in CONTROLLERS if CONTROLLERS[k].plant == RIGID]
    head = check_table(
        {"type": table.get("type")} if "type" in table else {},
        {"type": Choice(inner, MISSING, "the rigid-link law u_L")},
        path,
        ctx.issues,
    )
    if head is INVALID or "type" not in head:  # (a table is given: never INVALID)
        return None
    kind = CONTROLLERS[head["type"]]
    spec = {"type": CONTROLLER_COMMON["type"], "model": CONTROLLER_COMMON["model"]} | kind.fields
    before = len(ctx.issues)
    params = check_table(
        table, spec, path, ctx.issues, what=f"key for {path} type {head['type']!r}"
    )
    if params is INVALID or len(ctx.issues) > before:
        return None
    return kind, params


def _link_law(arm, ctx: BuildContext, order: int, checked):
    """The controller of ``controller.link_law`` (u_L), built on the link-side arm of ``arm``
    and admitted by :func:`~armcontrol.control.actuator.link_law.link_law_problem`; None after
    an issue (recorded at its keys)."""
    from ..control.actuator.link_law import link_law_problem, link_side_robot
    from .job import _built

    kind, params = checked
    path = ctx.path("link_law")
    inner_ctx = BuildContext(path, params, ctx.n, ctx.nominal, ctx.issues, ctx.allow_unstable,
                             ctx.config)  # fmt: skip
    law = _built(kind.build, link_side_robot(arm), inner_ctx, ctx.issues)
    if law is None:
        return None
    why = link_law_problem(law, order)
    if why:
        ctx.issues.add(f"{path}.type", kind.name, why)
        return None
    return law


def _build(kind: str, link: tuple[str, ...], own: tuple[str, ...]):
    def build(model, ctx: BuildContext):
        from ..control.actuator import RLEDCorrective, RLFJCorrective
        from ..control.actuator.link_law import RLEDLinkLaw, RLFJLinkLaw

        robot_table = ctx.config.get("robot", {})
        general = "link_law" in ctx.params
        for key in link:
            if general and key in ctx.params:
                ctx.issue(key, ctx.params[key], "applies to the computed-torque u_L only (set "
                          "the gains of controller.link_law instead)")  # fmt: skip
            elif not general and key not in ctx.params:
                ctx.issue(key, MISSING, f"required without controller.link_law: "
                          f"{kind.upper()}'s computed-torque u_L gain")  # fmt: skip
        checked = _link_law_table(ctx) if general else None
        maybe = [ctx.gain(k) for k in (own if general else link + own)]
        gains = [g for g in maybe if g is not None]
        if len(gains) < len(maybe) or plant_kind(robot_table) != kind:
            return None
        if any(i.path.startswith((ctx.section, "robot.motors")) for i in ctx.issues):
            return None  # (the drives' issues are recorded once, by the robot section)
        robot = with_drives(model, robot_table["motors"], ctx.issues)
        arm = None if robot is None else actuator_model(kind, robot, robot_table["motors"],
                                                        ctx.issues)  # fmt: skip
        if arm is None:
            return None
        if general:
            if checked is None:
                return None
            law = _link_law(arm, ctx, 1 if kind == RLED else 2, checked)
            if law is None:
                return None
            cls = RLEDLinkLaw if kind == RLED else RLFJLinkLaw
            return cls.create(arm, law, *gains, allow_unstable=ctx.allow_unstable)
        cls = RLEDCorrective if kind == RLED else RLFJCorrective
        return cls.create(arm, *gains, allow_unstable=ctx.allow_unstable)

    return build


LINK_LAW = AnyTable(
    doc="the rigid-link law u_L as a controller table (type and its keys), designed on the "
    "arm with its rotors; default: computed torque with klp, klv"
)

register_controller(
    ControllerType(
        name="rled",
        doc="RLED corrective (backstepping) controller: u_L computed torque, I_d = K⁻¹u_L, "
        "u_E = L(İ_d + K_Ep η) + R_a I + K_b'q̇ (table 7.4.1, corrected), or u_L any C¹ law "
        "of the library as controller.link_law; needs [robot.motors] with inductance > 0",
        fields={
            "klp": _diagonal("K_Lp of u_L = M̄(q̈_d + K_Lv ė + K_Lp e) + N (7.108)", None),
            "klv": _diagonal("K_Lv of u_L (7.108)", None),
            "kep": _diagonal("current-loop gain K_Ep, η̇ = −K_Ep η (7.113)"),
            "link_law": LINK_LAW,
        },
        build=_build(RLED, ("klp", "klv"), ("kep",)),
        plant=RLED,
    )
)
register_controller(
    ControllerType(
        name="rlfj",
        doc="RLFJ corrective controller: u_L computed torque, η = u_L − τ_s driven by "
        "η̈ + K_Fv η̇ + K_Fp η = 0 (table 7.4.2, corrected), or u_L any C² law of the library "
        "as controller.link_law; needs [robot.motors] with stiffness (and rotor_inertia > 0)",
        fields={
            "klp": _diagonal("K_Lp of u_L = M̄(q̈_d + K_Lv ė + K_Lp e) + N (7.136)", None),
            "klv": _diagonal("K_Lv of u_L (7.136)", None),
            "kfp": _diagonal("K_Fp of η̈ + K_Fv η̇ + K_Fp η = 0"),
            "kfv": _diagonal("K_Fv of η̈ + K_Fv η̇ + K_Fp η = 0"),
            "link_law": LINK_LAW,
        },
        build=_build(RLFJ, ("klp", "klv"), ("kfp", "kfv")),
        plant=RLFJ,
    )
)
