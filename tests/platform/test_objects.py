"""Objects with a lifecycle, their commands, and the object manager (book ch. 10, §10.3)."""

from __future__ import annotations

import pytest

from armcontrol.config.fields import Real, Text
from armcontrol.config.issues import MISSING, ConfigError
from armcontrol.platform.manager import ObjectManager
from armcontrol.platform.manipulator import Manipulator
from armcontrol.platform.objects import (
    CommandError,
    LifecycleError,
    RoboticObject,
    State,
    register_class,
)


@register_class("TestRecorder")
class Recorder(RoboticObject):
    """An object that records the order in which it was stopped."""

    CONFIG = {"order": Real(50.0, "shutdown order"), "label": Text("x", "a label")}
    log: list = []

    def on_configure(self, config):
        self.SHUTDOWN_ORDER = int(config["order"])
        self.add_command(
            "scale", lambda factor: {"scaled": 2.0 * factor},
            {"factor": Real(MISSING, "a factor", gt=0)}, "doubles", moves=True,
        )  # fmt: skip

    def on_shutdown(self, reason):
        Recorder.log.append((self.name, reason))


def test_lifecycle_runs_in_order_and_refuses_out_of_order_calls():
    obj = Recorder("a")
    assert obj.state is State.CREATED
    with pytest.raises(LifecycleError):
        obj.start()
    obj.configure({"order": 5})
    assert obj.state is State.CONFIGURED
    obj.start()
    assert obj.state is State.RUNNING
    assert not obj.is_shutdown_complete()
    obj.start_shutdown("done")
    assert obj.state is State.SHUTTING_DOWN
    assert obj.is_shutdown_complete()
    assert obj.state is State.SHUTDOWN_COMPLETE
    assert obj.status()["state"] == "shutdown complete"


def test_commands_check_their_arguments():
    obj = Recorder("a")
    obj.configure({})
    assert obj.call("scale", {"factor": 1.5}) == {"scaled": 3.0}
    with pytest.raises(CommandError, match=r"a.scale.factor = -1.*must be > 0"):
        obj.call("scale", {"factor": -1})
    with pytest.raises(CommandError, match="required"):
        obj.call("scale", {})
    with pytest.raises(CommandError, match="no command 'spin'.*scale"):
        obj.call("spin")
    described = obj.commands["scale"].describe()
    assert described["moves"] is True and described["arguments"]["factor"]["required"]


def test_configuration_errors_name_field_and_value():
    with pytest.raises(ConfigError) as err:
        ObjectManager.from_config({
            "a": {"class": "TestRecorder", "order": "soon"},
            "b": {"class": "Puma56"},
            "c": {"class": "TwoLink", "rate": -5, "q0": [1.0]},
        })  # fmt: skip
    text = str(err.value)
    assert 'a.order = "soon": must be a finite number' in text
    assert 'b.class = "Puma56"' in text and "did you mean 'Puma560'" in text
    assert "c.rate = -5" in text and "c.q0 = [1.0]: must have 2 entries" in text


def test_a_reference_to_an_object_of_the_wrong_class_is_a_configuration_error():
    """A ``manipulator`` / ``trajectory_generator`` key naming an object of another class is
    refused with the field and the value (it crashed with an AttributeError in _connect)."""
    with pytest.raises(ConfigError) as err:
        ObjectManager.from_config({
            "arm": {"class": "Puma560", "trajectory_generator": "other"},
            "other": {"class": "TwoLink"},
            "tg": {"class": "DefaultTrajectoryGenerator", "manipulator": "hand"},
            "hand": {"class": "DefaultGripper", "manipulator": "tg"},
        })  # fmt: skip
    text = str(err.value)
    assert 'arm.trajectory_generator = "other": is a TwoLink, not a TrajectoryGenerator' in text
    assert 'tg.manipulator = "hand": is a DefaultGripper, not a Manipulator' in text
    assert 'hand.manipulator = "tg": is a DefaultTrajectoryGenerator, not a Manipulator' in text
    assert "the Manipulator objects: arm, other" in text


def test_the_same_program_drives_whichever_arm_the_file_names():
    """Listing 10.1: ``get("leader", Manipulator)`` returns the arm the file names."""
    sizes = {}
    for table in ({"class": "Puma560"}, {"class": "Manipulator", "arm": "two_link"}):
        manager = ObjectManager.from_config({"leader": table})
        leader = manager.get("leader", Manipulator)
        sizes[table["class"]] = leader.robot.n
        with pytest.raises(TypeError, match="not a Recorder"):
            manager.get("leader", Recorder)
    assert sizes == {"Puma560": 6, "Manipulator": 2}


def test_a_fatal_error_shuts_every_object_down_in_order():
    Recorder.log.clear()
    manager = ObjectManager.from_config({
        "late": {"class": "TestRecorder", "order": 80},
        "early": {"class": "TestRecorder", "order": 10},
        "middle": {"class": "TestRecorder", "order": 40},
    })  # fmt: skip
    manager.start()
    manager.objects["middle"].fail("torque over its limit", kind="torque")
    assert manager.wait_shutdown(10.0)
    assert [name for name, _ in Recorder.log] == ["early", "middle", "late"]
    assert all("torque over its limit" in reason for _, reason in Recorder.log)
    assert all(o.state is State.SHUTDOWN_COMPLETE for o in manager.objects.values())
    assert manager.fault["source"] == "middle" and manager.fault["kind"] == "torque"
    kinds = [e["kind"] for e in manager.events]
    assert "fatal" in kinds and "platform.shutdown" in kinds
