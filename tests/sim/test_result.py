"""Result: the error convention, slicing, and the HDF5 save / load round trip."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.sim import Actuation, RigidArm, simulate
from armcontrol.sim.result import ARRAYS, Result
from armcontrol.trajectory import Sinusoid


def random_result(rows=40, n=3, s=2, seed=0) -> Result:
    rng = np.random.default_rng(seed)
    arrays = {name: rng.normal(size=(rows, n)) for name in ARRAYS}
    arrays["t"] = np.arange(rows) * 1e-3
    arrays["state"] = rng.normal(size=(rows, 2 * n))
    arrays["controller_state"] = rng.normal(size=(rows, s))
    return Result(
        **arrays,
        state_names=[f"θ̂{j}" for j in range(s)],
        info={"status": "completed", "period": 1e-3, "torque_limit": None, "mode": "digital"},
    )


def assert_same(a: Result, b: Result) -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.dtype == y.dtype, name
        np.testing.assert_array_equal(x, y, err_msg=name)
    assert a.state_names == b.state_names
    assert a.info == b.info


def test_round_trip_is_exact(tmp_path):
    r = random_result()
    r.save(tmp_path / "r.h5")
    assert_same(r, Result.load(tmp_path / "r.h5"))


def test_round_trip_of_a_simulation_with_nan_rows_and_no_state(tmp_path):
    robot = get("two_link")
    ref = Sinusoid.create(np.array([0.2, 0.1]), 0.3, 2.0)
    run = simulate(
        RigidArm(robot),
        ComputedTorquePD.create(robot, 100.0, 20.0),
        ref,
        0.05,
        period=1e-3,
        actuation=Actuation(torque_limit=50.0),
    )
    assert run.controller_state.shape == (51, 0)
    run.q[-1] = [np.nan, np.inf]  # what a diverging run leaves in its last row
    path = tmp_path / "run.h5"
    run.save(path)
    back = Result.load(path)
    assert_same(run, back)
    assert back.completed and back.info["torque_limit"] == 50.0


def test_file_is_self_describing(tmp_path):
    path = tmp_path / "r.h5"
    random_result().save(path)
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "armcontrol.sim.Result"
        assert f.attrs["version"] == 1
        assert set(f.keys()) == set(ARRAYS)
        assert all(f[name].attrs["description"] for name in ARRAYS)
        assert "[s]" in f["t"].attrs["description"]


def test_numpy_values_in_info_are_stored_as_plain_values(tmp_path):
    r = random_result()
    r.info.update(gain=np.array([1.0, 2.0]), count=np.int64(3), scale=np.float32(0.5))
    r.save(tmp_path / "r.h5")
    info = Result.load(tmp_path / "r.h5").info
    assert info["gain"] == [1.0, 2.0] and info["count"] == 3 and info["scale"] == 0.5


def test_load_refuses_a_foreign_file(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f["x"] = np.zeros(3)
    with pytest.raises(ValueError, match="not an armcontrol result"):
        Result.load(path)


def test_error_is_desired_minus_actual():
    r = random_result()
    np.testing.assert_array_equal(r.error, r.q_ref - r.q)
    np.testing.assert_array_equal(r.error_rate, r.qd_ref - r.qd)


def test_slice_keeps_the_first_samples_and_copies_metadata():
    r = random_result(rows=10)
    part = r.slice(4)
    assert len(part) == 4
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(part, name), getattr(r, name)[:4])
    part.info["status"] = "stopped"
    part.state_names.append("extra")
    assert r.info["status"] == "completed" and len(r.state_names) == 2


def test_end_effector_poses_follow_fkine():
    from armcontrol.model import fkine

    robot = get("two_link")
    r = random_result(rows=5, n=2)
    np.testing.assert_array_equal(r.end_effector(robot)[3], fkine(robot, r.q[3]))
    np.testing.assert_array_equal(r.end_effector_reference(robot)[2], fkine(robot, r.q_ref[2]))
