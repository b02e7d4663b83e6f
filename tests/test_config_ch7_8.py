"""Job files name the chapter 7–8 controllers (issue 15): DCAL, RCL, adaptive robust, the NN
controllers and the RLED / RLFJ corrective controllers on the motor-driven plants; every bad
value is refused naming its key, the value and what is allowed (exit 2 from the CLI)."""

from __future__ import annotations

import numpy as np
import pytest
import tomli_w

from armcontrol.cli import EXIT_INVALID, main
from armcontrol.config import ConfigError, build_job, load_config
from armcontrol.sim import simulate

BASE = {
    "robot": {"arm": "two_link"},
    "reference": {"type": "sinusoid", "amplitude": 0.3, "period": 2.0},
    "simulation": {"duration": 0.05, "period": 0.002},
    "outputs": {"figures": False},
}
MOTORS = {
    "torque_constant": 2.0,
    "back_emf": 0.3,
    "resistance": 5.0,
    "rotor_inertia": 0.2,
    "gear_ratio": 1.0,
}
RLED_ROBOT = {"arm": "two_link", "motors": MOTORS | {"inductance": 0.1}}
RLFJ_ROBOT = {"arm": "two_link", "motors": MOTORS | {"stiffness": 100.0}}

#: name → (controller table, robot table or None, the controller's class, the plant's class)
CASES = {
    "dcal": (
        {"type": "dcal", "kv": 20.0, "kp": 100.0, "ka": 1.0, "gamma": 5.0,
         "estimate": "link_masses"},
        None, "DesiredCompensation", "RigidArm",
    ),
    "rcl": (
        {"type": "rcl", "kv": 20.0, "kp": 100.0, "ka": 1.0, "kl": 10.0, "learning_period": 2.0},
        None, "RepetitiveControl", "RigidArm",
    ),
    "adaptive_robust": (
        {"type": "adaptive_robust", "kv": 20.0, "gamma": 5.0, "k_eps": 1.0, "eps0": 1.0},
        None, "AdaptiveRobust", "RigidArm",
    ),
    "flnn_rbf": (
        {"type": "flnn", "lam": 5.0, "kv": 20.0, "F": 100.0, "kappa": 0.01,
         "grid_inputs": ["q_d1", "q_d2"], "grid_nodes": 3},
        None, "FunctionalLinkNN", "RigidArm",
    ),
    "flnn_random": (
        {"type": "flnn", "lam": 5.0, "kv": 20.0, "F": 100.0, "kappa": 0.01, "basis": "tanh",
         "hidden": 6},
        None, "FunctionalLinkNN", "RigidArm",
    ),
    "two_layer_nn": (
        {"type": "two_layer_nn", "lam": 5.0, "kv": 20.0, "F": 50.0, "G": 50.0, "kappa": 0.05,
         "kz": 0.1, "zb": 10.0, "hidden": 4},
        None, "TwoLayerNN", "RigidArm",
    ),
    "rled": (
        {"type": "rled", "klp": 5.0, "klv": 5.0, "kep": 5.0},
        RLED_ROBOT, "RLEDCorrective", "ElectricallyDrivenArm",
    ),
    "rlfj": (
        {"type": "rlfj", "klp": 5.0, "klv": 5.0, "kfp": 10.0, "kfv": 10.0},
        RLFJ_ROBOT, "RLFJCorrective", "ElasticJointArm",
    ),
    "rled_pd_link_law": (
        {"type": "rled", "kep": 5.0, "link_law": {"type": "pd", "kp": 100.0, "kv": 20.0}},
        RLED_ROBOT, "RLEDLinkLaw", "ElectricallyDrivenArm",
    ),
    "rlfj_slotine_li_link_law": (
        {"type": "rlfj", "kfp": 100.0, "kfv": 20.0,
         "link_law": {"type": "slotine_li", "lam": 5.0, "kv": 20.0}},
        RLFJ_ROBOT, "RLFJLinkLaw", "ElasticJointArm",
    ),
}  # fmt: skip


def job(controller: dict, robot: dict | None = None, **sections) -> dict:
    out = {k: dict(v) for k, v in BASE.items()} | {"controller": controller}
    if robot is not None:
        out["robot"] = robot
    return out | sections


def refused(data: dict) -> list:
    with pytest.raises(ConfigError) as exc:
        build_job(data)
    return exc.value.issues


@pytest.mark.parametrize("name", CASES)
def test_each_new_type_builds_from_a_job_file(name):
    table, robot, cls, plant = CASES[name]
    built = build_job(job(table, robot))
    assert type(built.controller).__name__ == cls
    assert type(built.plant).__name__ == plant


@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_each_new_type_runs_a_short_job(name):
    table, robot, _, _ = CASES[name]
    built = build_job(job(table, robot))
    result = simulate(built.plant, built.controller, built.reference, **built.settings)
    assert result.t[-1] == pytest.approx(0.05)
    assert np.all(np.isfinite(result.torque))
    # 25 samples from rest on the reference: the error stays of the reference's size (0.3 rad)
    assert np.abs(result.error).max() < 0.3


BAD = [
    # (controller table, robot table or None, the key refused, a word of the message)
    ({"type": "dcal", "kv": 20.0, "kp": 100.0, "ka": -1.0, "gamma": 5.0}, None, "ka",
     "must be >= 0"),
    ({"type": "dcal", "kv": 20.0, "kp": -100.0, "ka": 1.0, "gamma": 5.0}, None, "kp",
     "must be > 0"),
    ({"type": "rcl", "kv": 20.0, "kp": 100.0, "ka": 1.0, "kl": 10.0, "learning_period": 2.001},
     None, "learning_period", "not a whole number of samples"),
    ({"type": "rcl", "kv": 20.0, "kp": 100.0, "ka": 1.0, "kl": [1.0, 0.0],
      "learning_period": 2.0}, None, "kl", "every entry must be > 0"),
    ({"type": "adaptive_robust", "kv": 20.0, "gamma": 0.0, "k_eps": 1.0, "eps0": 1.0}, None,
     "gamma", "must be > 0"),
    ({"type": "adaptive_robust", "kv": 20.0, "gamma": 1.0, "k_eps": 1.0, "eps0": 1.0,
      "theta0": [0.0, -1.0, 0.0]}, None, "theta0", "every entry must be >= 0"),
    ({"type": "flnn", "kv": 20.0, "F": 100.0, "kappa": 0.01, "grid_inputs": ["qd1"]}, None,
     "grid_inputs", "unknown name 'qd1'"),
    ({"type": "flnn", "kv": 20.0, "F": 100.0, "kappa": 0.01}, None, "grid_inputs",
     "required with basis"),
    ({"type": "flnn", "kv": 20.0, "F": 100.0, "kappa": 0.01, "basis": "sigmoid"}, None,
     "hidden", "required with basis 'sigmoid'"),
    ({"type": "two_layer_nn", "kv": 20.0, "F": 50.0, "G": 50.0, "kappa": 0.0, "hidden": 0},
     None, "hidden", "must be an integer >= 1"),
    ({"type": "two_layer_nn", "kv": 20.0, "F": 50.0, "G": -5.0, "kappa": 0.0}, None, "G",
     "must be > 0"),
    ({"type": "two_layer_nn", "kv": 20.0, "F": 50.0, "G": 5.0, "kappa": 0.0,
      "activation": "relu"}, None, "activation", "must be one of: sigmoid, tanh, gaussian"),
    ({"type": "rled", "klp": 5.0, "klv": 5.0, "kep": 0.0}, RLED_ROBOT, "kep", "must be > 0"),
    ({"type": "rled", "klp": [[5.0, 1.0], [1.0, 5.0]], "klv": 5.0, "kep": 5.0}, RLED_ROBOT,
     "klp", "must be diagonal"),
    ({"type": "rled", "klv": 5.0, "kep": 5.0}, RLED_ROBOT, "klp", "required without"),
    ({"type": "rled", "kep": 5.0, "klp": 5.0, "link_law": {"type": "pd", "kp": 1.0, "kv": 1.0}},
     RLED_ROBOT, "klp", "applies to the computed-torque u_L only"),
    ({"type": "rlfj", "klp": 5.0, "klv": 5.0, "kfp": 10.0, "kfv": -1.0}, RLFJ_ROBOT, "kfv",
     "must be > 0"),
    ({"type": "rled", "klp": 5.0, "klv": 5.0, "kep": 5.0}, None, "type",
     "drives motor voltages of an electrically driven arm"),
    ({"type": "pd", "kp": 5.0, "kv": 5.0}, RLED_ROBOT, "type", "drives joint torques"),
    ({"type": "rlfj", "klp": 5.0, "klv": 5.0, "kfp": 10.0, "kfv": 10.0}, RLED_ROBOT, "type",
     "flexible-joint arm"),
]  # fmt: skip


@pytest.mark.parametrize("table, robot, key, words", BAD)
def test_bad_values_are_refused_naming_the_key(table, robot, key, words):
    issues = refused(job(table, robot))
    paths = [i.path for i in issues]
    assert f"controller.{key}" in paths, issues
    issue = issues[paths.index(f"controller.{key}")]
    assert words in issue.allowed
    if key in table:
        assert issue.value == table[key]


def test_the_rcl_needs_a_sample_period():
    table = CASES["rcl"][0]
    data = job(table, simulation={"duration": 0.05})
    (issue,) = refused(data)
    assert issue.path == "controller.type" and "set simulation.period" in issue.allowed


def test_bad_motor_values_are_refused_naming_the_key():
    bad = {
        "gear_ratio": ([1.0, 0.0], "every entry must be nonzero"),
        "resistance": (0.0, "every entry must be > 0"),
        "inductance": ([0.1, 0.1, 0.1], "must be a number or 2 numbers"),
    }
    for key, (value, words) in bad.items():
        robot = {"arm": "two_link", "motors": RLED_ROBOT["motors"] | {key: value}}
        issues = refused(job(CASES["rled"][0], robot))
        (issue,) = [i for i in issues if i.path == f"robot.motors.{key}"]  # reported once
        assert issue.value == value and words in issue.allowed
    # a flexible joint needs a rotor inertia (the arm's own is 0)
    robot = {"arm": "two_link", "motors": {k: v for k, v in RLFJ_ROBOT["motors"].items()
                                           if k != "rotor_inertia"}}  # fmt: skip
    issues = refused(job(CASES["rlfj"][0], robot))
    assert any(i.path == "robot.motors.rotor_inertia" for i in issues), issues
    # motors with L = 0 and no stiffness make a plant no job-file controller drives
    robot = {"arm": "two_link", "motors": MOTORS}
    issues = refused(job(CASES["rled"][0], robot))
    assert [i.path for i in issues] == ["robot.motors.inductance"]


@pytest.mark.parametrize(
    "link_law, kind, words",
    [
        ({"type": "sliding_mode", "lam": 5.0, "k": 2.0, "switching": "sign"}, "rled",
         "sgn(s) is discontinuous"),
        ({"type": "sliding_mode", "lam": 5.0, "k": 2.0}, "rlfj", "sat(s/φ) has kinks"),
        ({"type": "rcl", "kv": 20.0, "kp": 100.0, "ka": 1.0, "kl": 10.0,
          "learning_period": 2.0}, "rled", "not a continuous-time law"),
        ({"type": "adaptive_robust", "kv": 20.0, "gamma": 5.0, "k_eps": 1.0, "eps0": 1.0},
         "rlfj", "not differentiable at 0"),
    ],
)  # fmt: skip
def test_a_link_law_the_math_does_not_allow_is_refused_with_the_reason(link_law, kind, words):
    if kind == "rled":
        table, robot = {"type": "rled", "kep": 5.0, "link_law": link_law}, RLED_ROBOT
    else:
        table, robot = {"type": "rlfj", "kfp": 10.0, "kfv": 10.0, "link_law": link_law}, RLFJ_ROBOT
    (issue,) = refused(job(table, robot))
    assert issue.path == "controller.link_law.type" and issue.value == link_law["type"]
    assert words in issue.allowed


def test_a_bad_link_law_key_is_refused_at_its_path():
    table = {"type": "rled", "kep": 5.0, "link_law": {"type": "pd", "kp": 1.0, "kv": -1.0}}
    (issue,) = refused(job(table, RLED_ROBOT))
    assert issue.path == "controller.link_law.kv" and issue.value == -1.0
    table = {"type": "rled", "kep": 5.0, "link_law": {"type": "rled", "kep": 1.0}}
    (issue,) = refused(job(table, RLED_ROBOT))
    assert issue.path == "controller.link_law.type" and "must be one of" in issue.allowed


def test_the_cli_refuses_a_bad_new_controller_with_exit_2(tmp_path, capsys):
    path = tmp_path / "job.toml"
    path.write_text(tomli_w.dumps(job(BAD[0][0])))
    assert main(["validate", str(path)]) == EXIT_INVALID
    err = capsys.readouterr().err
    assert "controller.ka = -1.0: must be >= 0" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "name, controller, plant",
    [
        ("rled_two_link.toml", "RLEDLinkLaw", "ElectricallyDrivenArm"),
        ("nn_two_link.toml", "TwoLayerNN", "RigidArm"),
    ],
)
def test_the_shipped_example_jobs_build(name, controller, plant):
    from importlib import resources

    path = resources.files("armcontrol.data").joinpath(name)
    built = load_config(str(path))
    assert type(built.controller).__name__ == controller
    assert type(built.plant).__name__ == plant
