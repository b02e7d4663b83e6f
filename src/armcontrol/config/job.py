"""A checked configuration turned into the objects of one run: plant, controller, reference,
simulator settings and outputs.

:func:`build_job` checks everything before anything runs: the schema (unknown sections and
keys, types, ranges), then what needs the arm (lengths of per-joint vectors, gains, the arm's
own options, the payload), then the simulator settings against each other. Every problem is
collected; a :class:`~armcontrol.config.issues.ConfigError` lists them all.
"""

from __future__ import annotations

import inspect
import math
import re
from dataclasses import dataclass, field
from importlib import import_module
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..sim.loop_parts import state_logging
from .actuators import check_plant, make_plant, with_drives
from .context import BuildContext
from .fields import INVALID, Gain, check_table, unknown_key
from .issues import ConfigError, Issue, Issues
from .schema import CONTROLLER_COMMON, REFERENCE_COMMON, SENSORS, TOP

if TYPE_CHECKING:
    from ..control.base import Controller
    from ..model.robot import Robot
    from ..sim.plants.base import Plant


@dataclass(frozen=True)
class Outputs:
    """Where a run writes: ``folder``, the figure names, the result and summary file names."""

    folder: Path
    figures: tuple[str, ...]
    result: str
    summary: str


@dataclass(frozen=True, eq=False)
class Job:
    """One run, ready to go.

    ``config`` is the checked configuration with every default filled in (TOML-native, so
    :func:`~armcontrol.config.dumps` writes it back); ``robot`` the plant's true arm (payload and
    parameter errors included), ``model`` the controller's arm; ``settings`` the keyword
    arguments of :func:`~armcontrol.sim.simulate`.
    """

    config: dict
    robot: Robot
    model: Robot
    plant: Plant
    controller: Controller
    reference: Any  # a trajectory: t ↦ (q_d, q̇_d, q̈_d)
    settings: dict
    outputs: Outputs
    source: str | None = None
    title: str = field(default="")

    def describe(self) -> str:
        s = self.settings
        mode = (
            f"digital, T = {s['period']:g} s, {s['substeps']} {s['method']} substeps"
            if s["period"] is not None
            else f"continuous ({s['method']})"
        )
        c = self.config["controller"]
        return (
            f"{self.robot.name} ({self.robot.n} joints), {c['type']} controller "
            f"(model: {c['model']}), {self.config['reference']['type']} reference, "
            f"{s['duration']:g} s {mode}"
        )


def build_job(data: dict, *, source: str | None = None, base_dir=None) -> Job:
    """Check ``data`` (a parsed TOML document) and build the run it describes.

    Parameters
    ----------
    data : dict
        The configuration.
    source : str, optional
        Its file name, for messages.
    base_dir : path-like, optional
        Folder against which a relative ``robot.urdf`` is read (default: the working directory).

    Raises
    ------
    ConfigError
        Listing every refused field (path, value, what is allowed).
    """
    issues = Issues()
    base_dir = Path(base_dir) if base_dir is not None else Path.cwd()
    config = check_table(data, TOP, "", issues, what="section")
    if config is INVALID:
        raise ConfigError(issues, source)
    if "controller" in config:
        config["controller"] = _check_typed(
            config["controller"], "controller", CONTROLLER_COMMON, _controller_fields, issues
        )
    if "reference" in config:
        config["reference"] = _check_typed(
            config["reference"], "reference", REFERENCE_COMMON, _reference_fields, issues
        )
    sim = config.get("simulation", INVALID)
    if sim is not INVALID:
        _check_timing(sim, issues)

    robot = model = nominal = None
    if config.get("robot", INVALID) is not INVALID:
        raw = data.get("robot", {})
        robot, model, nominal = _build_robots(config["robot"], raw, config, base_dir, issues)
    n = None if robot is None else robot.n

    controller = reference = settings = None
    c = config.get("controller", INVALID)
    if c is not INVALID and "type" in c:
        from .controllers import CONTROLLERS

        kind = CONTROLLERS[c["type"]]
        ctx = BuildContext(
            "controller", c, n, nominal, issues, c.get("allow_unstable", False), config
        )
        fits = robot is None or check_plant(kind.plant, config["robot"], c["type"], issues)
        if n is None or not fits:  # no arm: check what needs no arm (the signs of the gains)
            for key, spec in kind.fields.items():
                if isinstance(spec, Gain):
                    ctx.gain(key)
        else:
            controller = _built(kind.build, model, ctx, issues)
    r = config.get("reference", INVALID)
    if n is not None and r is not INVALID and "type" in r:
        from .references import REFERENCES

        ref_ctx = BuildContext("reference", r, n, nominal, issues)
        reference = _built(REFERENCES[r["type"]].build, None, ref_ctx, issues)
    if n is not None and sim is not INVALID:
        settings = _build_settings(sim, n, issues)
    if controller is not None and sim is not INVALID and "period" not in sim:
        if not getattr(controller, "continuous", True):
            issues.add("controller.type", c["type"], "is discrete by nature: set simulation.period")

    plant = None
    if robot is not None and controller is not None and not issues:  # a plant that can run
        plant = make_plant(robot, config["robot"], issues)
    if issues:
        raise ConfigError(_in_file_order(issues), source)

    out = config["outputs"]
    outputs = Outputs(
        folder=Path(out["folder"]),
        figures=tuple(out["figures"]),
        result=out["result"],
        summary=out["summary"],
    )
    # no issues: every part was built
    assert robot is not None and model is not None and plant is not None and controller is not None
    assert settings is not None and sim is not INVALID
    _check_budget(sim, settings, robot.n, plant.state_size(), state_logging(controller)[0],
                  controller.state_size(), source)  # fmt: skip
    return Job(
        config=config,
        robot=robot,
        model=model,
        plant=plant,
        controller=controller,
        reference=reference,
        settings=settings,
        outputs=outputs,
        source=source,
        title=config.get("title", ""),
    )


# --- controller and reference tables ---------------------------------------------------------
def _built(build, model, ctx: BuildContext, issues: Issues):
    """``build(model, ctx)`` (a reference builder takes ctx only), or None after recording the
    constructor's refusal: a :class:`~armcontrol.control.base.GainError` at its key (the same
    words the Python API prints), any other ValueError at the section."""
    from ..control.base import GainError

    try:
        return build(ctx) if model is None else build(model, ctx)
    except GainError as exc:
        key = exc.name if exc.name in ctx.params else None
        if key is None:
            issues.add(ctx.section, "...", str(exc))
        else:
            ctx.issue(key, ctx.params[key], exc.allowed)
    except ValueError as exc:  # a ModelError, or the constructor's own check
        issues.add(ctx.section, "...", f"refused by its constructor: {exc}")
    return None


def _controller_fields(kind: str) -> dict:
    from .controllers import CONTROLLERS

    return CONTROLLERS[kind].fields


def _reference_fields(kind: str) -> dict:
    from .references import REFERENCES

    return REFERENCES[kind].fields


def _check_typed(table: dict, path: str, common: dict, fields_of, issues: Issues):
    """A table whose keys depend on its ``type``: check ``type`` first, then the rest."""
    checked = check_table({"type": table["type"]} if "type" in table else {}, common, path, issues)
    assert checked is not INVALID  # (a table is given)
    head = {k: v for k, v in checked.items() if k == "type"}
    if "type" not in head:
        return {}  # the type's issue is recorded; its other keys cannot be judged
    spec = dict(common) | dict(fields_of(head["type"]))
    return check_table(table, spec, path, issues, what=f"key for {path} type {head['type']!r}")


# --- robot -----------------------------------------------------------------------------------
def _build_robots(r: dict, raw: dict, config: dict, base_dir: Path, issues: Issues):
    """(plant robot, controller model, nominal pose).

    When an arm option or the payload is refused, the arm is still built without it so that
    the per-joint checks of the other sections can run (the job itself is refused). Nones when
    no arm can be built at all.
    """
    from ..model.link import ModelError

    given = [k for k in ("arm", "urdf") if k in raw]
    if len(given) != 1:
        value = {k: raw[k] for k in given}
        issues.add(
            "robot", value, "give exactly one of robot.arm (a named arm) or robot.urdf (a file)"
        )
        return None, None, None
    if given[0] not in r:
        return None, None, None  # its value is refused (recorded)
    if "arm" in r:
        for key in ("base_link", "tip_link", "gravity", "locked_joints"):
            if key in r:
                issues.add(f"robot.{key}", r[key], "applies to robot.urdf only")
        nominal_robot = _named_arm(r["arm"], r.get("options", {}), issues)
    else:
        if "options" in r:
            issues.add("robot.options", r["options"], "applies to robot.arm only")
        nominal_robot = _urdf_arm(r, base_dir, issues)
    if nominal_robot is None:
        return None, None, None
    if "motors" in r:  # the rotors and gears the table gives (a URDF has none)
        nominal_robot = with_drives(nominal_robot, r["motors"], issues) or nominal_robot
    why = nominal_robot.dynamics_problem()  # what the plant (RigidArm) would refuse
    if why:
        key = "urdf" if "urdf" in r else "arm"
        issues.add(f"robot.{key}", r[key], f"cannot be simulated: {why}")
    if "urdf" in r:
        r["urdf"] = str(_urdf_path(r["urdf"], base_dir))  # the checked config is movable
    nominal = _nominal_pose(r.get("arm"), nominal_robot)

    def refused(prefix: str) -> bool:
        return any(i.path.startswith(prefix) for i in issues)

    plant = nominal_robot
    if "errors" in r and not refused("robot.errors"):
        e = r["errors"]
        plant = plant.perturbed(e["relative"], e["seed"])
    if "payload" in r and not refused("robot.payload"):
        p = r["payload"]
        inertia = p.get("inertia")
        if inertia is not None:
            inertia = np.asarray(inertia, dtype=float)
            inertia = np.diag(inertia) if inertia.ndim == 1 else inertia
        if inertia is not None and inertia.shape != (3, 3):
            issues.add(
                "robot.payload.inertia",
                p["inertia"],
                "must be 3 numbers (diagonal) or a 3×3 matrix",
            )
        else:
            try:
                plant = plant.with_payload(p["mass"], p["com"], inertia)
            except (ModelError, ValueError) as exc:
                issues.add("robot.payload", p, str(exc))
    model_choice = config.get("controller", {}).get("model", "nominal")
    model = plant if model_choice == "plant" else nominal_robot
    return plant, model, nominal


def _arm_constructor(name: str):
    from ..model.arms import ARMS

    module, func = ARMS[name].split(":")
    return getattr(import_module(f"armcontrol.model.arms.{module}"), func)


def _named_arm(name: str, options: dict, issues: Issues):
    """The named arm with ``options``; after a refused option, the arm with its defaults."""
    from ..model.arms import get
    from ..model.link import ModelError

    params = {
        p.name: p
        for p in inspect.signature(_arm_constructor(name)).parameters.values()
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    }
    ok = True
    for key, value in options.items():
        if key not in params:
            unknown_key(
                "robot.options", key, value, list(params), issues, f"option of arm {name!r}"
            )
            ok = False
            continue
        why = _option_type_problem(params[key], value)
        if why:
            issues.add(f"robot.options.{key}", value, why)
            ok = False
    if ok:
        try:
            return get(name, **options)
        except (ModelError, TypeError, ValueError) as exc:
            message = str(exc)
            named = [k for k in options if re.search(rf"\b{re.escape(k)}\b", message)]
            if len(named) != 1 and len(options) == 1:
                named = list(options)
            else:
                message = f"refused by arm {name!r}: {message}"
            if len(named) == 1:  # the option the constructor's message names, or the only one
                issues.add(f"robot.options.{named[0]}", options[named[0]], message)
            else:
                issues.add("robot.options", options, message)
    try:
        return get(name)
    except (ModelError, TypeError, ValueError):
        return None


def _option_type_problem(parameter: inspect.Parameter, value) -> str | None:
    """Refuse a value whose kind (bool, number, string) differs from the one the constructor
    declares: by its default, or, for a default of None, by its annotation."""
    default = parameter.default
    if isinstance(default, bool):
        kind = "bool"
    elif isinstance(default, int | float):
        kind = "number"
    elif isinstance(default, str):
        kind = "str"
    else:
        words = set(re.findall(r"\w+", str(parameter.annotation)))
        kind = None
        if not words & {"tuple", "list", "Sequence", "dict"}:
            kind = next((k for k, names in _KINDS if words & names), None)
    is_number = isinstance(value, int | float) and not isinstance(value, bool)
    if kind == "bool" and not isinstance(value, bool):
        return "must be true or false"
    if kind == "number" and not is_number:
        return "must be a number"
    if kind == "str" and not isinstance(value, str):
        return "must be a string"
    if is_number and not math.isfinite(value):
        return "must be a finite number"
    return None


_KINDS = (("bool", {"bool"}), ("number", {"float", "int"}), ("str", {"str"}))


def _urdf_path(text: str, base_dir: Path) -> Path:
    path = Path(text).expanduser()
    return path if path.is_absolute() else (base_dir / path).resolve()


def _urdf_arm(r: dict, base_dir: Path, issues: Issues):
    from ..model.urdf import load_urdf

    path = _urdf_path(r["urdf"], base_dir)
    if not path.is_file():
        issues.add("robot.urdf", r["urdf"], f"no such file ({path})")
        return None
    kwargs = {k: r[k] for k in ("base_link", "tip_link", "gravity", "locked_joints") if k in r}
    for joint, value in kwargs.get("locked_joints", {}).items():
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or not math.isfinite(value):
            issues.add(f"robot.locked_joints.{joint}", value, "must be a finite number [rad or m]")
            return None
    try:
        return load_urdf(str(path), **kwargs)
    except Exception as exc:  # the parser's and the model's errors alike
        issues.add("robot.urdf", r["urdf"], f"cannot be loaded: {exc}")
        return None


def _nominal_pose(arm: str | None, robot) -> np.ndarray:
    """The arm module's ``nominal_configuration()`` if it has one; else zeros, moved to the
    middle of a joint's finite limits where 0 lies outside them."""
    if arm is not None:
        module = import_module(_arm_constructor(arm).__module__)
        pose = getattr(module, "nominal_configuration", None)
        if pose is not None:
            return np.asarray(pose(), dtype=float)
    q = np.zeros(robot.n)
    for i, link in enumerate(robot.links):
        lo, hi = link.qlim
        if not lo <= 0.0 <= hi:
            q[i] = (
                0.5 * (lo + hi)
                if math.isfinite(lo) and math.isfinite(hi)
                else (lo if math.isfinite(lo) else hi)
            )
    return q


# --- simulation --------------------------------------------------------------------------------
def _whole(duration: float, step: float) -> bool:
    ratio = duration / step
    if not math.isfinite(ratio):  # (too many samples: the budget check says so)
        return True
    k = round(ratio)
    return k >= 1 and abs(k * step - duration) <= 1e-9 * duration


def _check_timing(sim: dict, issues: Issues) -> None:
    """Settings that must agree with each other (no arm needed)."""
    duration = sim.get("duration")
    period = sim.get("period")
    if period is not None:
        if "output_interval" in sim:
            from ..sim.simulate import interval_rule, logged_every

            try:
                logged_every(period, sim["output_interval"])
            except ValueError:  # in the words simulate() uses
                issues.add("simulation.output_interval", sim["output_interval"],
                           interval_rule(period))  # fmt: skip
        if duration is not None:
            if period > duration:
                issues.add("simulation.period", period, f"must be <= the duration ({duration:g} s)")
            elif not _whole(duration, period):
                issues.add(
                    "simulation.duration",
                    duration,
                    f"must be a whole number of periods (period = {period:g} s)",
                )
        return
    interval = sim.get("output_interval", 1e-3)
    if duration is not None and not _whole(duration, interval):
        issues.add(
            "simulation.duration",
            duration,
            f"must be a whole number of output intervals ({interval:g} s) in continuous mode",
        )
    for key, value in sim.get("sensors", {}).items():
        default = SENSORS[key].default
        if value != default and key != "seed":
            issues.add(
                f"simulation.sensors.{key}",
                value,
                "needs a digital controller: set simulation.period (continuous mode measures "
                "q and q̇ exactly)",
            )
    act = sim.get("actuation", {})
    for key in ("delay", "rate_limit"):
        if act.get(key):
            issues.add(
                f"simulation.actuation.{key}",
                act[key],
                "needs a digital controller: set simulation.period",
            )


def _build_settings(sim: dict, n: int, issues: Issues) -> dict | None:
    from ..sim.actuation import Actuation
    from ..sim.sensors import Sensors

    ctx = BuildContext("simulation", sim, n, np.zeros(n), issues)
    q0 = ctx.vector("q0")
    qd0 = ctx.vector("qd0")
    act_ctx = BuildContext("simulation.actuation", sim.get("actuation", {}), n, np.zeros(n), issues)
    limits = {k: act_ctx.vector(k, scalar=True) for k in ("torque_limit", "rate_limit")}
    before = len(issues)
    needed = ("duration", "substeps", "method", "state_bound", "rtol", "atol")
    if not all(k in sim for k in needed):
        return None  # a bad value of one of these is already recorded
    if ("q0" in sim and q0 is None) or ("qd0" in sim and qd0 is None):
        return None
    if any(k in act_ctx.params and v is None for k, v in limits.items()):
        return None
    digital = "period" in sim
    sensors = None
    actuation = None
    try:
        if digital:
            sensors = Sensors(**sim.get("sensors", {}))
        actuation = Actuation(delay=sim.get("actuation", {}).get("delay", 0), **limits)
    except ValueError as exc:  # the schema should have caught it; keep the message
        issues.add("simulation", "...", str(exc))
    if len(issues) > before:
        return None
    return dict(
        duration=sim["duration"],
        period=sim.get("period"),
        substeps=sim["substeps"],
        method=sim["method"],
        output_interval=sim.get("output_interval"),
        sensors=sensors,
        actuation=actuation,
        state_bound=sim["state_bound"],
        rtol=sim["rtol"],
        atol=sim["atol"],
        q0=q0,
        qd0=qd0,
    )


def _check_budget(sim: dict, settings: dict, n: int, m: int, p: int, z: int, source) -> None:
    """Refuse a run whose log would not fit in this machine's memory (what ``simulate``
    checks before it allocates; for a log ``armcontrol run`` streams to its file, the memory
    its summary needs), naming the setting to change (p: the law's logged state entries, z:
    its whole state, which a scipy solver holds at every output time of a continuous run)."""
    from ..sim.budget import BudgetError, check_budget, streams
    from ..sim.simulate import logged_every

    digital = settings["period"] is not None
    step = settings["period"] if digital else (settings["output_interval"] or 1e-3)
    every = logged_every(step, settings["output_interval"]) if digital else 1
    duration = settings["duration"]
    solution = m + z if not digital and settings["method"] != "rk4" else 0
    try:
        streamed = streams(duration, step, n, m, p, every=every)  # (as `armcontrol run` does)
        check_budget(duration, step, n, m, p, digital=digital, every=every, streamed=streamed,
                     solution=solution)  # fmt: skip
    except BudgetError as exc:
        key = "output_interval" if exc.key == "output_interval" else "duration"
        value = sim.get(key, step)
        raise ConfigError([Issue(f"simulation.{key}", value, str(exc))], source) from None


_SECTION_ORDER = ("(file)", "title", "robot", "controller", "reference", "simulation", "outputs")


def _in_file_order(issues: Issues) -> list:
    """Issues grouped by section in the order a job file lists them (unknown sections first)."""

    def rank(issue):
        head = issue.path.split(".")[0]
        return _SECTION_ORDER.index(head) if head in _SECTION_ORDER else -1

    return sorted(issues, key=rank)
