"""The same bad value refused alike by the Python API, the TOML layer and the command line:
each check lives where its object is built (the controllers' constructors, the Robot, the
simulator's size check), and the job file and the command line print that check's own words
(issue 12)."""

from __future__ import annotations

import pytest
import tomli_w

from armcontrol.cli import EXIT_INVALID, main
from armcontrol.config import ConfigError, build_job
from armcontrol.control import PD, ComputedTorquePD
from armcontrol.control.base import POSITIVE_GAIN, GainError
from armcontrol.control.computed_torque_pid import ComputedTorquePID
from armcontrol.model.arms import get
from armcontrol.model.link import ModelError
from armcontrol.model.urdf import load_urdf
from armcontrol.sim import RigidArm, simulate
from armcontrol.sim.budget import BudgetError
from armcontrol.trajectory import Sinusoid

TWO_LINK = get("two_link")

BASE = {
    "robot": {"arm": "two_link"},
    "controller": {"type": "pd", "kp": 100.0, "kv": 20.0},
    "reference": {"type": "sinusoid", "amplitude": 0.3, "period": 2.0},
    "simulation": {"duration": 0.2, "period": 0.002},
    "outputs": {"figures": False},
}

MASSLESS = """<robot name="massless">
  <link name="base"/><link name="l1"/><link name="l2"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/>
    <axis xyz="0 0 1"/></joint>
</robot>"""


def job(**sections) -> dict:
    out = {k: dict(v) for k, v in BASE.items()}
    for name, table in sections.items():
        out[name] = table
    return out


def toml_refusal(data: dict, base_dir=None):
    with pytest.raises(ConfigError) as refused:
        build_job(data, base_dir=base_dir)
    return refused.value.issues


def cli_refusal(tmp_path, data: dict, capsys) -> str:
    path = tmp_path / "job.toml"
    path.write_text(tomli_w.dumps(data))
    assert main(["validate", str(path)]) == EXIT_INVALID
    return capsys.readouterr().err


GAINS = [
    # (controller table, the API call, the gain refused, its value)
    (
        {"type": "pd", "kp": -1.0, "kv": 20.0},
        lambda **kw: PD.create(2, -1.0, 20.0, **kw),
        "kp",
        -1.0,
    ),
    (
        {"type": "pd", "kp": 100.0, "kv": 0.0},
        lambda **kw: PD.create(2, 100.0, 0.0, **kw),
        "kv",
        0.0,
    ),
    (
        {"type": "computed_torque", "kp": [[1.0, 3.0], [3.0, 1.0]], "kv": 20.0},
        lambda **kw: ComputedTorquePD.create(TWO_LINK, [[1.0, 3.0], [3.0, 1.0]], 20.0, **kw),
        "kp",
        [[1.0, 3.0], [3.0, 1.0]],
    ),
    (
        {"type": "computed_torque_pid", "kp": 100.0, "kv": 20.0, "ki": [5.0, -5.0]},
        lambda **kw: ComputedTorquePID.create(TWO_LINK, 100.0, 20.0, [5.0, -5.0], **kw),
        "ki",
        [5.0, -5.0],
    ),
]


@pytest.mark.parametrize("table, api, key, value", GAINS)
def test_a_bad_gain_gets_the_same_words_from_api_toml_and_cli(
    tmp_path, capsys, table, api, key, value
):
    with pytest.raises(GainError) as api_refusal:
        api()
    assert api_refusal.value.allowed == POSITIVE_GAIN
    assert str(api_refusal.value) == f"gain {key} = {value!r}: {POSITIVE_GAIN}"
    (issue,) = toml_refusal(job(controller=table))
    assert (issue.path, issue.allowed) == (f"controller.{key}", api_refusal.value.allowed)
    err = cli_refusal(tmp_path, job(controller=table), capsys)
    assert f"controller.{key} = {value!r}: {POSITIVE_GAIN}" in err


@pytest.mark.parametrize("table, api, key, value", GAINS)
def test_allow_unstable_accepts_it_in_the_api_and_the_toml_alike(table, api, key, value):
    controller = api(allow_unstable=True)
    built = build_job(job(controller=table | {"allow_unstable": True})).controller
    assert type(built) is type(controller)
    assert (getattr(built, key) == getattr(controller, key)).all()


def test_a_huge_but_positive_gain_is_judged_without_overflow():
    PD.create(2, [[1e308, 0.0], [0.0, 1e308]], 1.0)
    ComputedTorquePD.create(TWO_LINK, [[1e308, 1e307], [1e307, 1e308]], 1.0)
    build_job(job(controller={"type": "computed_torque", "kp": 1e308, "kv": 1.0}))


def test_a_massless_arm_gets_the_same_words_from_api_toml_and_cli(tmp_path, capsys):
    urdf = tmp_path / "massless.urdf"
    urdf.write_text(MASSLESS)
    robot = load_urdf(str(urdf))  # a kinematic model: fine
    why = robot.dynamics_problem()
    assert why.startswith("link 2 (l2): joint 2 moves no mass")
    with pytest.raises(ModelError) as api_refusal:
        RigidArm(robot)  # a plant: refused where it is built
    assert why in str(api_refusal.value)
    data = job(robot={"urdf": "massless.urdf"})
    (issue,) = toml_refusal(data, base_dir=tmp_path)
    assert issue.path == "robot.urdf" and issue.allowed == f"cannot be simulated: {why}"
    assert why in cli_refusal(tmp_path, data, capsys)
    assert main(["model", str(urdf)]) == 0  # the model is shown, with the reason it cannot run
    assert f"cannot be simulated: {why}" in capsys.readouterr().out


def test_a_bad_urdf_gets_the_same_words_from_api_toml_and_cli(tmp_path, capsys):
    urdf = tmp_path / "bad.urdf"
    urdf.write_text(MASSLESS.replace('type="revolute"', 'type="floating"', 1))
    with pytest.raises(ModelError) as api_refusal:
        load_urdf(str(urdf))
    why = str(api_refusal.value).removeprefix(f"{urdf}: ")
    assert "'floating'" in why
    data = job(robot={"urdf": "bad.urdf"})
    (issue,) = toml_refusal(data, base_dir=tmp_path)
    assert issue.path == "robot.urdf" and why in issue.allowed
    assert why in cli_refusal(tmp_path, data, capsys)
    with pytest.raises(SystemExit) as cli:
        main(["model", str(urdf)])
    assert cli.value.code == EXIT_INVALID and why in str(cli.value)


def test_a_job_too_large_gets_the_same_words_from_api_toml_and_cli(tmp_path, capsys, monkeypatch):
    from armcontrol.sim import budget

    monkeypatch.setattr(budget, "available_memory", lambda: 8 * 2**30)  # the same machine
    reference = Sinusoid.create([0.0, 0.0], 0.3, 2.0)
    with pytest.raises(BudgetError) as api_refusal:  # the call `armcontrol run` makes: its
        simulate(  # log is large, so it streams the result to its file
            RigidArm(TWO_LINK), PD.create(2, 100.0, 20.0), reference, 1000.0, period=1e-7,
            stream_to=tmp_path / "result.h5",
        )  # fmt: skip
    data = job(simulation={"duration": 1000.0, "period": 1e-7})
    (issue,) = toml_refusal(data)
    assert issue.path == "simulation.duration" and issue.allowed == str(api_refusal.value)
    assert str(api_refusal.value) in cli_refusal(tmp_path, data, capsys)


# --- every controller family and the payload (issue 12: one helper, one message) -----------
def _sliding(**kw):
    from armcontrol.control.robust import SlotineSlidingMode

    args = {"lam": 5.0, "k": 2.0, "switching_function": "saturation", "width": 0.05} | kw
    return SlotineSlidingMode.create(TWO_LINK, **args)


def _slotine_li(**kw):
    from armcontrol.control.adaptive import LinearParametrisation, SlotineLi

    args = {"lam": 5.0, "kv": 20.0, "gamma": 10.0} | kw
    return SlotineLi.create(LinearParametrisation.payload(TWO_LINK), **args)


def _triple_step(**kw):
    from armcontrol.control.triple_step import RigidArmForm, TripleStep

    return TripleStep.create(RigidArmForm(TWO_LINK), **kw)


def _two_layer(**kw):
    from armcontrol.control.neural import TwoLayerNN

    args = {"lam": 5.0, "kv": 20.0, "F": 50.0, "G": 50.0, "kappa": 0.0, "kz": 0.0, "zb": 0.0}
    return TwoLayerNN.create(2, 10, **(args | kw))


def _adaptive_robust(**kw):
    from armcontrol.control.robust.adaptive_robust import AdaptiveRobust

    args = {"kv": 20.0, "gamma": 5.0, "k_eps": 1.0, "eps0": 1.0} | kw
    return AdaptiveRobust.create(2, **args)


def _dcal(**kw):
    from armcontrol.control.adaptive import LinearParametrisation
    from armcontrol.control.reduced_computation import DesiredCompensation

    args = {"kv": 20.0, "kp": 100.0, "ka": 1.0, "gamma": 5.0} | kw
    return DesiredCompensation.create(LinearParametrisation.payload(TWO_LINK), **args)


def _rcl(**kw):
    from armcontrol.control.reduced_computation import RepetitiveControl

    args = {"kv": 20.0, "kp": 100.0, "ka": 1.0, "kl": 10.0} | kw
    return RepetitiveControl.create(2, 2.0, BASE["simulation"]["period"], **args)


def _rled(**kw):
    from armcontrol.control.actuator import RLEDCorrective
    from armcontrol.model.actuators import DCMotors, ThirdOrderArmWithMotors

    motors = DCMotors(torque_constant=2.0, back_emf=0.3, resistance=5.0, inductance=0.1)
    args = {"klp": 5.0, "klv": 5.0, "kep": 5.0} | kw
    return RLEDCorrective.create(ThirdOrderArmWithMotors(TWO_LINK, motors), **args)


RLED_ROBOT = {
    "arm": "two_link",
    "motors": {"torque_constant": 2.0, "back_emf": 0.3, "resistance": 5.0, "inductance": 0.1},
}
SLIDING = {"type": "sliding_mode", "lam": 5.0, "k": 2.0}
SLOTINE_LI = {"type": "slotine_li", "lam": 5.0, "kv": 20.0}
TWO_LAYER = {"type": "two_layer_nn", "lam": 5.0, "kv": 20.0, "F": 50.0, "G": 50.0, "kappa": 0.0}
ADAPTIVE_ROBUST = {"type": "adaptive_robust", "kv": 20.0, "gamma": 5.0, "k_eps": 1.0, "eps0": 1.0}
RLED = {"type": "rled", "klp": 5.0, "klv": 5.0, "kep": 5.0}
DCAL = {"type": "dcal", "kv": 20.0, "kp": 100.0, "ka": 1.0, "gamma": 5.0}
RCL = {"type": "rcl", "kv": 20.0, "kp": 100.0, "ka": 1.0, "kl": 10.0, "learning_period": 2.0}
LAM_3 = [1.0, 3.0]  # with OFF_DIAGONAL as kp: kp @ lam = [[2, 3], [1, 6]], not symmetric
SKEW = [[2.0, 1.0], [-1.0, 2.0]]  # positive definite symmetric part, not symmetric
OFF_DIAGONAL = [[2.0, 1.0], [1.0, 2.0]]  # symmetric positive definite, not diagonal

SAME_WORDS = [
    # (the job's sections, the refused path, the API call with the same value, the value)
    ({"controller": SLIDING | {"lam": -1.0}}, "controller.lam", lambda: _sliding(lam=-1.0), -1.0),
    ({"controller": SLIDING | {"k": OFF_DIAGONAL}}, "controller.k",
     lambda: _sliding(k=OFF_DIAGONAL), OFF_DIAGONAL),
    ({"controller": SLIDING | {"width": 0.0}}, "controller.width", lambda: _sliding(width=0.0),
     0.0),
    ({"controller": SLOTINE_LI | {"kv": SKEW}}, "controller.kv", lambda: _slotine_li(kv=SKEW),
     SKEW),
    ({"controller": SLOTINE_LI | {"lam": [1.0, -1.0]}}, "controller.lam",
     lambda: _slotine_li(lam=[1.0, -1.0]), [1.0, -1.0]),
    ({"controller": SLOTINE_LI | {"gamma": -2.0}}, "controller.gamma",
     lambda: _slotine_li(gamma=-2.0), -2.0),
    ({"controller": {"type": "triple_step", "k1": -1.0}}, "controller.k1",
     lambda: _triple_step(k1=-1.0), -1.0),
    ({"controller": {"type": "triple_step", "k0": float("inf")}}, "controller.k0",
     lambda: _triple_step(k0=float("inf")), float("inf")),
    ({"controller": TWO_LAYER | {"F": -1.0}}, "controller.F", lambda: _two_layer(F=-1.0), -1.0),
    ({"controller": TWO_LAYER | {"kappa": -0.1}}, "controller.kappa",
     lambda: _two_layer(kappa=-0.1), -0.1),
    ({"controller": ADAPTIVE_ROBUST | {"eps0": 0.0}}, "controller.eps0",
     lambda: _adaptive_robust(eps0=0.0), 0.0),
    ({"controller": ADAPTIVE_ROBUST | {"kv": SKEW}}, "controller.kv",
     lambda: _adaptive_robust(kv=SKEW), SKEW),
    ({"robot": RLED_ROBOT, "controller": RLED | {"kep": 0.0}}, "controller.kep",
     lambda: _rled(kep=0.0), 0.0),
    ({"robot": RLED_ROBOT, "controller": RLED | {"klp": OFF_DIAGONAL}}, "controller.klp",
     lambda: _rled(klp=OFF_DIAGONAL), OFF_DIAGONAL),
    ({"controller": DCAL | {"ka": -1.0}}, "controller.ka", lambda: _dcal(ka=-1.0), -1.0),
    ({"controller": DCAL | {"ka": float("nan")}}, "controller.ka",
     lambda: _dcal(ka=float("nan")), float("nan")),
    ({"controller": DCAL | {"kp": [[1.0, 3.0], [3.0, 1.0]]}}, "controller.kp",
     lambda: _dcal(kp=[[1.0, 3.0], [3.0, 1.0]]), [[1.0, 3.0], [3.0, 1.0]]),
    ({"controller": DCAL | {"kv": SKEW}}, "controller.kv", lambda: _dcal(kv=SKEW), SKEW),
    ({"controller": DCAL | {"kp": OFF_DIAGONAL, "lam": LAM_3}}, "controller.kp",
     lambda: _dcal(kp=OFF_DIAGONAL, lam=LAM_3), OFF_DIAGONAL),
    ({"controller": DCAL | {"kp": OFF_DIAGONAL, "lam": LAM_3, "allow_unstable": True}},
     "controller.kp", lambda: _dcal(kp=OFF_DIAGONAL, lam=LAM_3, allow_unstable=True),
     OFF_DIAGONAL),
    ({"controller": DCAL | {"gamma": 0.0}}, "controller.gamma", lambda: _dcal(gamma=0.0), 0.0),
    ({"controller": RCL | {"ka": -1.0}}, "controller.ka", lambda: _rcl(ka=-1.0), -1.0),
    ({"controller": RCL | {"lam": -2.0}}, "controller.lam", lambda: _rcl(lam=-2.0), -2.0),
    ({"controller": RCL | {"kp": OFF_DIAGONAL, "lam": LAM_3}}, "controller.kp",
     lambda: _rcl(kp=OFF_DIAGONAL, lam=LAM_3), OFF_DIAGONAL),
    ({"controller": RCL | {"kl": -1.0}}, "controller.kl", lambda: _rcl(kl=-1.0), -1.0),
    ({"controller": RCL | {"kl": [10.0, 0.0]}}, "controller.kl", lambda: _rcl(kl=[10.0, 0.0]),
     [10.0, 0.0]),
    ({"controller": RCL | {"learning_limit": 0.0}}, "controller.learning_limit",
     lambda: _rcl(learning_limit=0.0), 0.0),
]  # fmt: skip


@pytest.mark.parametrize("sections, path, api, value", SAME_WORDS)
def test_every_controller_refuses_a_bad_value_in_the_words_of_the_toml_and_cli(
    tmp_path, capsys, sections, path, api, value
):
    from armcontrol.config.issues import show

    with pytest.raises(GainError) as api_refusal:
        api()
    key = path.split(".")[-1]
    assert api_refusal.value.name == key
    assert str(api_refusal.value) == f"gain {key} = {value!r}: {api_refusal.value.allowed}"
    (issue,) = toml_refusal(job(**sections))
    assert (issue.path, repr(issue.value), issue.allowed) == (  # repr: nan == nan
        path,
        repr(value),
        api_refusal.value.allowed,
    )
    err = cli_refusal(tmp_path, job(**sections), capsys)
    assert f"{path} = {show(value)}: {api_refusal.value.allowed}" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("mass", [-1.0, float("nan")])
def test_a_bad_payload_mass_gets_the_same_words_from_api_toml_and_cli(tmp_path, capsys, mass):
    from armcontrol.config.issues import show

    with pytest.raises(ModelError) as api_refusal:
        TWO_LINK.with_payload(mass)
    text = str(api_refusal.value)
    assert text.startswith(f"payload.mass = {mass!r}: ")
    allowed = text.removeprefix(f"payload.mass = {mass!r}: ")
    data = job(robot={"arm": "two_link", "payload": {"mass": mass}})
    (issue,) = toml_refusal(data)
    assert (issue.path, issue.allowed) == ("robot.payload.mass", allowed)
    assert f"robot.payload.mass = {show(mass)}: {allowed}" in cli_refusal(tmp_path, data, capsys)
