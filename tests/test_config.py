"""Job files: every refusal names the field, the value and what is allowed, all at once; a valid
file builds exactly the objects it describes and survives a round trip through TOML."""

import copy
import math
import tomllib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.config import (
    CONTROLLERS,
    ConfigError,
    ControllerType,
    build_job,
    dumps,
    load_config,
    load_demo,
    loads_config,
)
from armcontrol.config.fields import Gain
from armcontrol.control import PD, ComputedTorquePD
from armcontrol.model import inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration

BASE = {
    "robot": {"arm": "two_link"},
    "controller": {"type": "pd", "kp": 100.0, "kv": 20.0},
    "reference": {"type": "hold"},
    "simulation": {"duration": 0.01, "period": 0.001},
}
DELETE = object()


def variant(changes: dict) -> dict:
    """BASE with dotted paths set (or removed with DELETE)."""
    data = copy.deepcopy(BASE)
    for path, value in changes.items():
        *head, last = path.split(".")
        table = data
        for key in head:
            table = table.setdefault(key, {})
        if value is DELETE:
            del table[last]
        else:
            table[last] = value
    return data


CONTINUOUS = {"simulation.period": DELETE}

# (changes to BASE, the refused field, a fragment of what is allowed)
REFUSALS = [
    # sections and keys
    ({"colour": "red"}, "colour", "unknown section; allowed: title, robot"),
    ({"title": 3}, "title", "must be a non-empty string"),
    ({"robot": DELETE}, "robot", "required"),
    ({"robot": "puma560"}, "robot", "must be a table"),
    ({"controller.kpp": 1.0}, "controller.kpp", "did you mean 'kp'?"),
    ({"simulation.sensors.noise": 0.1}, "simulation.sensors.noise", "unknown key; allowed:"),
    # robot
    ({"robot.arm": "puma56"}, "robot.arm", "one of: cartesian_pp, cylindrical"),
    ({"robot.arm": DELETE}, "robot", "exactly one of robot.arm"),
    ({"robot.urdf": "a.urdf"}, "robot", "exactly one of robot.arm"),
    ({"robot.arm": DELETE, "robot.urdf": "missing.urdf"}, "robot.urdf", "no such file"),
    ({"robot.arm": DELETE, "robot.urdf": "arm.xml"}, "robot.urdf", "must end with one of: .urdf"),
    ({"robot.arm": DELETE, "robot.urdf": "garbage.urdf"}, "robot.urdf", "cannot be loaded"),
    ({"robot.options": {"colour": 1}}, "robot.options.colour", "unknown option of arm"),
    ({"robot.options": {"m1": -1.0}}, "robot.options.m1", "m1"),
    ({"robot.options": {"parameter_set": "x"}}, "robot.options.parameter_set", "must be one of"),
    ({"robot.options": {"qlim": 3.0}}, "robot.options.qlim", "not iterable"),
    ({"robot.options": {"qlim": 3.0, "m2": 1.0}}, "robot.options", "refused by arm 'two_link'"),
    ({"robot.options": {"m1": "heavy"}}, "robot.options.m1", "must be a number"),
    ({"robot.options": 3}, "robot.options", "must be a table"),
    (
        {"robot.arm": "puma560", "robot.options": {"friction": "no"}},
        "robot.options.friction",
        "must be true or false",
    ),
    ({"robot.base_link": "base"}, "robot.base_link", "applies to robot.urdf only"),
    ({"robot.payload": {"mass": -1.0}}, "robot.payload.mass", "must be >= 0"),
    ({"robot.payload": {"com": [0, 0, 0]}}, "robot.payload.mass", "required"),
    ({"robot.payload": {"mass": 1.0, "com": [0, 0]}}, "robot.payload.com", "must have 3 entries"),
    (
        {"robot.payload": {"mass": 1.0, "inertia": [1, 2]}},
        "robot.payload.inertia",
        "3 numbers (diagonal) or a 3×3 matrix",
    ),
    (
        {"robot.payload": {"mass": 1.0, "inertia": [1.0, 1.0, 5.0]}},
        "robot.payload",
        "inertia",
    ),  # the triangle inequality of a rigid body fails
    ({"robot.errors": {"relative": 1.0}}, "robot.errors.relative", "must be >= 0 and < 1"),
    (
        {"robot.errors": {"relative": 0.1, "seed": -1}},
        "robot.errors.seed",
        "must be an integer >= 0",
    ),
    # controller
    ({"controller.type": "pid"}, "controller.type", "one of: pd, computed_torque"),
    ({"controller.type": DELETE}, "controller.type", "required"),
    ({"controller.kp": -1.0}, "controller.kp", "must be > 0"),
    ({"controller.kp": [100.0, 0.0]}, "controller.kp", "must be > 0"),
    ({"controller.kp": [[1.0, 0.0], [0.0, -1.0]]}, "controller.kp", "positive definite"),
    (
        {"controller.kp": [1.0, 2.0, 3.0]},
        "controller.kp",
        "a number, 2 numbers (diagonal) or a 2×2",
    ),
    ({"controller.kp": "high"}, "controller.kp", "must be a number or a list of numbers"),
    ({"controller.kp": [1.0, math.nan]}, "controller.kp", "entries must be finite"),
    ({"controller.kv": DELETE}, "controller.kv", "required"),
    ({"controller.model": "true"}, "controller.model", "one of: nominal, plant"),
    ({"controller.allow_unstable": "yes"}, "controller.allow_unstable", "must be true or false"),
    # reference
    ({"reference.type": "spline"}, "reference.type", "one of: sinusoid, hold"),
    ({"reference": {"type": "sinusoid", "period": 0}}, "reference.period", "must be > 0"),
    ({"reference": {"type": "sinusoid", "center": [0.0]}}, "reference.center", "must be 2 numbers"),
    (
        {"reference": {"type": "sinusoid", "amplitude": [1, 2, 3]}},
        "reference.amplitude",
        "must be a number or 2 numbers",
    ),
    ({"reference.position": [0.0, 0.0, 0.0]}, "reference.position", "must be 2 numbers"),
    (
        {"reference": {"type": "sinusoid", "position": [0, 0]}},
        "reference.position",
        "unknown key for reference type 'sinusoid'",
    ),
    # simulation
    ({"simulation": DELETE}, "simulation", "required"),
    ({"simulation.duration": DELETE}, "simulation.duration", "required"),
    ({"simulation.duration": -1.0}, "simulation.duration", "must be > 0"),
    ({"simulation.duration": math.inf}, "simulation.duration", "must be a finite number"),
    ({"simulation.period": 0.1}, "simulation.period", "must be <= the duration"),
    ({"simulation.period": 0.003}, "simulation.duration", "whole number of periods"),
    ({"simulation.substeps": 0}, "simulation.substeps", "must be an integer >= 1"),
    ({"simulation.substeps": 2.5}, "simulation.substeps", "must be an integer"),
    ({"simulation.substeps": True}, "simulation.substeps", "must be an integer"),
    ({"simulation.method": "euler"}, "simulation.method", "one of: rk4, RK45"),
    ({"simulation.state_bound": 0}, "simulation.state_bound", "must be > 0"),
    (
        {"simulation.output_interval": 0.0025},
        "simulation.output_interval",
        "must be a whole number of periods (period = 0.001 s) in digital mode",
    ),
    (
        {**CONTINUOUS, "simulation.output_interval": 0.003},
        "simulation.duration",
        "whole number of output intervals",
    ),
    ({"simulation.q0": [0.0]}, "simulation.q0", "must be 2 numbers"),
    ({"simulation.qd0": 0.0}, "simulation.qd0", "must be a list of numbers"),
    (
        {"simulation.sensors": {"velocity": "tacho"}},
        "simulation.sensors.velocity",
        "one of: measured, difference",
    ),
    (
        {"simulation.sensors": {"counts_per_revolution": 0}},
        "simulation.sensors.counts_per_revolution",
        "must be an integer >= 1",
    ),
    (
        {"simulation.sensors": {"position_noise": -0.1}},
        "simulation.sensors.position_noise",
        "must be >= 0",
    ),
    (
        {**CONTINUOUS, "simulation.sensors": {"position_noise": 0.1}},
        "simulation.sensors.position_noise",
        "needs a digital controller",
    ),
    (
        {"simulation.actuation": {"torque_limit": -5.0}},
        "simulation.actuation.torque_limit",
        "every entry must be > 0",
    ),
    (
        {"simulation.actuation": {"torque_limit": [1.0, 2.0, 3.0]}},
        "simulation.actuation.torque_limit",
        "a number or 2 numbers",
    ),
    (
        {"simulation.actuation": {"delay": -1}},
        "simulation.actuation.delay",
        "must be an integer >= 0",
    ),
    (
        {**CONTINUOUS, "simulation.actuation": {"delay": 1}},
        "simulation.actuation.delay",
        "needs a digital controller",
    ),
    # outputs
    ({"outputs": {"figures": ["tracking", "bode"]}}, "outputs.figures", "unknown name 'bode'"),
    ({"outputs": {"figures": 3}}, "outputs.figures", "true, false or a list of: tracking"),
    ({"outputs": {"result": "result.csv"}}, "outputs.result", "must end with one of: .h5"),
    ({"outputs": {"folder": ""}}, "outputs.folder", "must be a non-empty string"),
]


def test_the_base_configuration_is_valid():
    job = build_job(variant({}))
    assert isinstance(job.controller, PD) and job.robot.n == 2


@pytest.mark.parametrize(
    "changes, path, allowed", REFUSALS, ids=[f"{c[1]}:{c[2][:24]}" for c in REFUSALS]
)
def test_a_bad_field_is_refused_naming_path_value_and_rule(tmp_path, changes, path, allowed):
    (tmp_path / "garbage.urdf").write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ConfigError) as err:
        build_job(variant(changes), source="job.toml", base_dir=tmp_path)
    issues = err.value.issues
    assert [i.path for i in issues] == [path], [str(i) for i in issues]
    assert allowed in issues[0].allowed
    message = str(err.value)
    assert message.startswith("job.toml: 1 problem in the configuration")
    assert f"{path}" in message and allowed in message


def test_the_message_shows_the_value_as_written():
    with pytest.raises(ConfigError) as err:
        build_job(variant({"controller.type": "pid", "simulation.method": "euler"}))
    text = str(err.value)
    assert 'controller.type = "pid": must be one of: pd, computed_torque' in text
    assert 'simulation.method = "euler": must be one of: rk4' in text


def test_all_problems_are_reported_at_once():
    changes = {
        "colour": "red",
        "robot.options": {"m1": "heavy"},
        "controller.kp": [1.0, 2.0, 3.0],
        "controller.kv": -2.0,
        "reference.position": [0.0],
        "simulation.substeps": 0,
        "simulation.q0": [0.0, 0.0, 0.0],
        "outputs": {"result": "out.txt"},
    }
    with pytest.raises(ConfigError) as err:
        build_job(variant(changes))
    assert err.value.paths() == [
        "colour",
        "robot.options.m1",
        "controller.kp",
        "controller.kv",
        "reference.position",
        "simulation.substeps",
        "simulation.q0",
        "outputs.result",
    ]
    assert "8 problems" in str(err.value)


def test_without_an_arm_the_gain_signs_are_still_checked():
    with pytest.raises(ConfigError) as err:
        build_job(variant({"robot.arm": "nosuch", "controller.kp": -1.0}))
    assert err.value.paths() == ["robot.arm", "controller.kp"]


def test_not_toml_is_refused_with_the_parser_message():
    with pytest.raises(ConfigError) as err:
        loads_config("[robot\narm = 1", source="x.toml")
    assert err.value.paths() == ["(file)"] and "not valid TOML" in str(err.value)


def test_a_missing_file_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="cannot be read"):
        load_config(tmp_path / "none.toml")


def test_allow_unstable_accepts_a_negative_gain():
    job = build_job(variant({"controller.kp": -1.0, "controller.allow_unstable": True}))
    np.testing.assert_array_equal(job.controller.kp, -np.eye(2))


def test_the_demo_is_the_benchmark_job():
    job = load_demo()
    robot = job.robot
    assert robot.name == "puma560" and all(L.coulomb == 0 and L.viscous == 0 for L in robot.links)
    assert isinstance(job.controller, ComputedTorquePD) and job.controller.model is job.model
    np.testing.assert_array_equal(job.controller.kp, 100 * np.eye(6))
    np.testing.assert_array_equal(job.controller.kv, 20 * np.eye(6))
    ref = job.reference
    np.testing.assert_array_equal(ref.center, nominal_configuration())
    np.testing.assert_array_equal(ref.amplitude, np.full(6, 0.5))
    assert ref.period == 5.0
    s = job.settings
    assert (s["duration"], s["period"], s["substeps"], s["method"]) == (10.0, 1e-3, 5, "rk4")
    assert s["q0"] is None and s["qd0"] is None


def test_gains_as_number_vector_and_matrix():
    K = [[50.0, 1.0], [1.0, 60.0]]
    job = build_job(variant({"controller.kp": [10.0, 20.0], "controller.kv": K}))
    np.testing.assert_array_equal(job.controller.kp, np.diag([10.0, 20.0]))
    np.testing.assert_array_equal(job.controller.kv, np.array(K))


def test_plant_carries_payload_and_errors_the_controller_does_not_know():
    changes = {
        "controller.type": "computed_torque",
        "robot.payload": {"mass": 2.0},
        "robot.errors": {"relative": 0.2, "seed": 3},
    }
    job = build_job(variant(changes))
    nominal = get("two_link")
    assert job.model is job.controller.model
    q = np.array([0.3, -0.4])
    np.testing.assert_allclose(inertia(job.model, q), inertia(nominal, q))
    expected = nominal.perturbed(0.2, 3).with_payload(2.0, (0.0, 0.0, 0.0))
    np.testing.assert_allclose(inertia(job.robot, q), inertia(expected, q), rtol=1e-12)
    assert not np.allclose(inertia(job.robot, q), inertia(nominal, q))
    assert job.plant.robot is job.robot
    known = build_job(variant({**changes, "controller.model": "plant"}))
    np.testing.assert_allclose(inertia(known.controller.model, q), inertia(expected, q))


def test_reference_centre_defaults_to_the_nominal_pose():
    # PUMA: the data file's nominal pose; Stanford: q = 0 except its prismatic joint, whose
    # limits exclude 0 (the middle of the limits instead); others: zeros
    puma = build_job(variant({"robot.arm": "puma560", "reference": {"type": "sinusoid"}}))
    np.testing.assert_array_equal(puma.reference.center, nominal_configuration())
    stanford = build_job(variant({"robot.arm": "stanford"}))
    lo, hi = stanford.robot.links[2].qlim
    expected = np.zeros(stanford.robot.n)
    expected[2] = 0.5 * (lo + hi)
    np.testing.assert_allclose(stanford.reference(0.7).q, expected)
    np.testing.assert_array_equal(stanford.reference(0.7).qd, np.zeros(stanford.robot.n))
    held = build_job(variant({"reference.position": [0.1, 0.2]}))
    np.testing.assert_array_equal(held.reference(3.0).q, [0.1, 0.2])


def test_sensors_and_actuation_reach_the_simulator():
    changes = {
        "simulation.sensors": {"counts_per_revolution": 4096, "velocity": "difference"},
        "simulation.actuation": {"torque_limit": [5.0, 3.0], "delay": 1},
        "simulation.q0": [0.1, 0.2],
    }
    s = build_job(variant(changes)).settings
    assert s["sensors"].counts_per_revolution == 4096 and s["sensors"].velocity == "difference"
    np.testing.assert_array_equal(s["actuation"].torque_limit, [5.0, 3.0])
    assert s["actuation"].delay == 1
    np.testing.assert_array_equal(s["q0"], [0.1, 0.2])


def test_a_urdf_path_is_read_from_the_configuration_folder(tmp_path):
    from importlib import resources

    folder = tmp_path / "jobs"
    folder.mkdir()
    urdf = resources.files("armcontrol.data").joinpath("urdf/two_link.urdf").read_text()
    (folder / "arm.urdf").write_text(urdf)
    text = dumps(variant({"robot.arm": DELETE, "robot.urdf": "arm.urdf"}))
    (folder / "job.toml").write_text(text)
    job = load_config(folder / "job.toml")
    assert job.robot.convention == "urdf" and job.robot.n == 2
    assert job.config["robot"]["urdf"] == str((folder / "arm.urdf").resolve())


@pytest.mark.parametrize(
    "data",
    [
        variant({}),
        variant(
            {
                "title": "round trip",
                "robot.payload": {"mass": 1.5, "inertia": [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]},
                "robot.errors": {"relative": 0.1},
                "controller": {"type": "computed_torque", "kp": [[100, 0], [0, 90]], "kv": 20},
                "reference": {"type": "sinusoid", "amplitude": [0.1, 0.2], "phase": 0.5},
                "simulation.sensors": {"resolution": 1e-4, "position_noise": 1e-5, "seed": 7},
                "simulation.actuation": {"rate_limit": 1e4},
                "outputs": {"figures": ["errors"], "folder": "out"},
            }
        ),
        variant({**CONTINUOUS, "simulation.method": "RK45", "simulation.output_interval": 0.005}),
    ],
    ids=["minimal", "everything", "continuous"],
)
def test_a_valid_configuration_survives_a_toml_round_trip(data):
    job = build_job(data)
    again = build_job(tomllib.loads(dumps(job.config)))
    assert again.config == job.config
    assert again.config is not job.config
    for t in (0.0, 0.37):
        np.testing.assert_array_equal(again.reference(t).q, job.reference(t).q)
    np.testing.assert_array_equal(again.controller.kp, job.controller.kp)
    q = np.array([0.2, 0.5])
    np.testing.assert_array_equal(inertia(again.robot, q), inertia(job.robot, q))
    assert again.settings.keys() == job.settings.keys()


def test_the_demo_round_trips():
    job = load_demo()
    assert build_job(tomllib.loads(dumps(job.config))).config == job.config


def test_a_registered_controller_is_accepted_and_its_keys_checked(monkeypatch):
    def build(model, ctx):
        gain = ctx.gain("k")
        return None if gain is None else PD.create(ctx.n, gain, 0.5 * gain)

    kind = ControllerType("p_half_d", "PD with K_v = K_p / 2", {"k": Gain(1.0)}, build)
    monkeypatch.setitem(CONTROLLERS, "p_half_d", kind)
    job = build_job(variant({"controller": {"type": "p_half_d", "k": 8.0}}))
    np.testing.assert_array_equal(job.controller.kv, 4.0 * np.eye(2))
    with pytest.raises(ConfigError) as err:
        build_job(variant({"controller": {"type": "p_half_d", "kp": 8.0}}))
    assert err.value.paths() == ["controller.kp"]
    assert "allowed: type, model, allow_unstable, k" in str(err.value)
    with pytest.raises(ConfigError, match="one of: pd, computed_torque, .*, p_half_d"):
        build_job(variant({"controller": {"type": "p_half"}}))


positive = st.floats(1e-3, 1e4)
finite = st.floats(-10.0, 10.0)


@pytest.mark.slow
@given(
    kp=st.one_of(positive, st.lists(positive, min_size=2, max_size=2)),
    amplitude=st.one_of(finite, st.lists(finite, min_size=2, max_size=2)),
    period=st.floats(0.01, 100.0),
    samples=st.integers(1, 50),
    T=st.sampled_from([1e-3, 2e-3, 5e-4, 0.01]),
)
def test_any_valid_configuration_round_trips(kp, amplitude, period, samples, T):
    data = variant(
        {
            "controller.kp": kp,
            "reference": {"type": "sinusoid", "amplitude": amplitude, "period": period},
            "simulation.period": T,
            "simulation.duration": samples * T,
        }
    )
    job = build_job(data)
    assert build_job(tomllib.loads(dumps(job.config))).config == job.config
    np.testing.assert_array_equal(np.diag(job.controller.kp), np.broadcast_to(kp, (2,)))


@given(
    bad=st.one_of(
        st.floats(max_value=0.0),
        st.just(math.nan),
        st.just(math.inf),
        st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=4),
        st.text(max_size=3),
        st.booleans(),
    )
)
def test_every_bad_gain_is_refused_at_its_path(bad):
    with pytest.raises(ConfigError) as err:
        build_job(variant({"controller.kv": bad}))
    assert err.value.paths() == ["controller.kv"]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("table", "cls"),
    [
        ({"type": "computed_torque_pid", "kp": 100.0, "kv": 20.0, "ki": 50.0}, "ComputedTorquePID"),
        ({"type": "triple_step"}, "TripleStep"),
        ({"type": "sliding_mode", "lam": 5.0, "k": [20.0, 10.0]}, "SlotineSlidingMode"),
        ({"type": "slotine_li", "lam": 5.0, "kv": 10.0, "estimate": "link_masses"}, "SlotineLi"),
    ],
)
def test_the_chapter_5_6_and_triple_step_controllers_are_configurable(table, cls, tmp_path):
    from armcontrol.config.run import run_job

    job = build_job(variant({"controller": table, "reference": {"type": "sinusoid"}}))
    assert type(job.controller).__name__ == cls
    outcome = run_job(job, tmp_path, progress=False)
    assert np.all(np.isfinite(outcome.result.error))


def test_new_controller_keys_are_checked():
    with pytest.raises(ConfigError) as err:
        build_job(variant({"controller": {"type": "triple_step", "k0": -1.0}}))
    assert err.value.paths() == ["controller.k0"]
    with pytest.raises(ConfigError) as err:
        build_job(
            variant(
                {"controller": {"type": "sliding_mode", "lam": 5.0, "k": 1.0, "switching": "sgn"}}
            )
        )
    assert "did you mean 'sign'?" in str(err.value)
