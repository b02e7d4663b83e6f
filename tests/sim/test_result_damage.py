"""A result file that is damaged, truncated, empty, foreign or not HDF5 at all is refused with
one clear error naming the file and what is wrong; an intact file is compressed, chunked and
checksummed (issue 12)."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_result import assert_same, random_result

from armcontrol.sim.result import ARRAYS, FORMAT_VERSION, Result, ResultFileError

DAMAGE = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)


def simulated_result() -> Result:
    """A run's result (what compression meets in practice): two-link arm, computed torque,
    3 s at 1 kHz, a torque limit so that applied and commanded torques differ."""
    from armcontrol.control import ComputedTorquePD
    from armcontrol.model.arms import get
    from armcontrol.sim import Actuation, RigidArm, simulate
    from armcontrol.trajectory import Sinusoid

    robot = get("two_link")
    return simulate(
        RigidArm(robot.with_payload(1.0)),
        ComputedTorquePD.create(robot, 100.0, 20.0),
        Sinusoid.create(np.array([0.3, -0.2]), 0.5, 2.0),
        3.0,
        period=1e-3,
        actuation=Actuation(torque_limit=60.0),
    )


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    path = tmp_path_factory.mktemp("damage") / "r.h5"
    original = simulated_result()
    original.save(path)
    return original, path.read_bytes()


def test_datasets_are_compressed_chunked_and_checksummed(tmp_path):
    r = simulated_result()
    r.save(tmp_path / "r.h5")
    raw = sum(getattr(r, name).nbytes for name in ARRAYS)
    assert (tmp_path / "r.h5").stat().st_size < 0.9 * raw  # smaller than the bare arrays
    with h5py.File(tmp_path / "r.h5", "r") as f:
        assert f.attrs["version"] == FORMAT_VERSION
        for name in ARRAYS:
            d = f[name]
            if d.size:  # (an empty array has nothing to compress or check)
                assert d.fletcher32 and d.compression == "gzip" and d.chunks, name
    assert_same(r, Result.load(tmp_path / "r.h5"))


@pytest.mark.slow
@DAMAGE
@given(
    offset=st.floats(0.0, 1.0, exclude_max=True),
    length=st.integers(1, 4096),
    seed=st.integers(0, 2**16),
)
def test_a_file_damaged_at_a_random_offset_is_refused_or_read_intact(
    saved, tmp_path, offset, length, seed
):
    original, data = saved
    start = int(offset * len(data))
    damaged = bytearray(data)
    noise = np.random.default_rng(seed).integers(0, 256, size=len(damaged[start : start + length]))
    damaged[start : start + length] = noise.astype(np.uint8).tobytes()
    path = tmp_path / "damaged.h5"
    path.write_bytes(bytes(damaged))
    try:
        back = Result.load(path)
    except ResultFileError as exc:
        assert str(exc).startswith(f"{path}: ") and exc.problem
        return
    assert_same(original, back)  # bytes HDF5 does not use (padding, free space): nothing changed


@DAMAGE
@given(st.integers(0, 10**9))
def test_a_truncated_file_is_refused(saved, tmp_path, cut):
    _, data = saved
    path = tmp_path / "cut.h5"
    path.write_bytes(data[: cut % len(data)])
    with pytest.raises(ResultFileError, match="cut.h5: is (empty|damaged|not an HDF5)"):
        Result.load(path)


@pytest.mark.parametrize(
    "make, problem",
    [
        (lambda p: p.write_bytes(b""), "is empty"),
        (lambda p: p.write_text("time,q\n0,1\n"), "is not an HDF5 file"),
        (lambda p: p.mkdir(), "is a folder"),
        (lambda p: None, "no such file"),
    ],
)
def test_what_is_no_result_file_at_all_is_refused_clearly(tmp_path, make, problem):
    path = tmp_path / "x.h5"
    make(path)
    with pytest.raises(ResultFileError, match=problem) as refused:
        Result.load(path)
    assert str(refused.value).startswith(str(path))


def test_a_result_without_a_dataset_or_from_a_newer_version_is_refused(tmp_path):
    path = tmp_path / "r.h5"
    random_result().save(path)
    with h5py.File(path, "a") as f:
        del f["torque"]
    with pytest.raises(ResultFileError, match="lacks the dataset 'torque'"):
        Result.load(path)
    random_result().save(path)
    with h5py.File(path, "a") as f:
        f.attrs["version"] = FORMAT_VERSION + 1
    with pytest.raises(
        ResultFileError, match=f"format version {FORMAT_VERSION + 1}; this armcontrol reads"
    ):
        Result.load(path)


def test_altered_info_is_caught_by_its_checksum(tmp_path):
    path = tmp_path / "r.h5"
    random_result().save(path)
    with h5py.File(path, "a") as f:
        f.attrs["info"] = f.attrs["info"].replace("completed", "complete!")
    with pytest.raises(ResultFileError, match="checksum of info and state names"):
        Result.load(path)
