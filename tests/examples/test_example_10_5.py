"""Examples 10.5.1 (pick-and-place on backends a and c) and 10.5.2 (the virtual wall).

The book prints no result for either (listings 10.3–10.5 only). Expected values and sources:

* 10.5-1: every goal of listing 10.3 (the book's positions) reached to 1 mm at the end of its
  move on both backends; the gripper closed then opened (the listing's order); the reference
  the same function of servo time on both backends, to the bit (derived: both evaluate the
  same plan at the same samples); the joint paths at the same servo times within the example's
  own tolerance ``ex_10_5_1.TOLERANCE`` (0.02 rad); tracking |q_d − q| < 0.02 rad (own); no
  fault, complete logs;
* 10.5-2: the tool stops at the wall x = −0.5 m, no deeper than twice the spring's give, and
  settles at the give F/K_p (derived from the listing's K_p = 100 N/m and the push F = 5 N:
  0.05 m) to 20 %; the tool starts more than 0.1 m in front of it (the set-up: 0.15 m); without
  the wall the push carries it more than twice the give through the plane (derived).
"""

from __future__ import annotations

import numpy as np
import pytest

from armcontrol.examples import ex_10_5_1, ex_10_5_2
from armcontrol.examples import run as run_example
from armcontrol.platform.log import read_log

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def pick_and_place(tmp_path_factory):
    return run_example("10.5-1", tmp_path_factory.mktemp("ex1051"), quick=True)


@pytest.fixture(scope="module")
def wall(tmp_path_factory):
    return run_example("10.5-2", tmp_path_factory.mktemp("ex1052"), quick=True)


def test_pick_and_place_on_both_backends(pick_and_place):
    out = pick_and_place
    assert out.all_reproduced, out.verdict
    a, c = out.results["simulated"], out.results["remote"]
    for res in (a, c):
        assert res.info["status"] == 0 and res.info["fault"] is None and res.info["complete"]
        assert np.max(np.abs(res.q_ref - res.q)) < 0.02  # own tracking bound
        assert res.info["gripper"] == ["gripper.closed", "gripper.open"]  # the listing's order
    # the goals (the book's positions), reached at the end of each move, to 1 mm
    from armcontrol.model.arms import get
    from armcontrol.model.kinematics import fkine_path

    robot = get("puma560")
    for res in (a, c):
        starts = ex_10_5_1.move_starts(res.qd_ref)
        assert len(starts) == 3
        ends = [s - 1 for s in starts[1:]] + [len(res.t) - 1]
        tool = fkine_path(robot, res.q[ends])[:, :3, 3]
        assert np.max(np.linalg.norm(tool - np.array(ex_10_5_1.GOALS), axis=1)) < 1e-3
    # the reference is the program's alone: the same function of servo time on both backends
    logs = [read_log(r.info["source"]) for r in (a, c)]
    common, xa, xc = ex_10_5_1.common_samples(*logs)  # samples both ran, before the stop
    assert common.size > 0.9 * a.t.size  # a loaded machine skips a few % of the robot samples
    assert np.array_equal(a.q_ref[xa], c.q_ref[xc])
    ka, kc = ex_10_5_1.sample_numbers(a.t), ex_10_5_1.sample_numbers(c.t)
    starts = ex_10_5_1.move_starts(a.qd_ref)
    assert [int(ka[k]) for k in starts] == [int(kc[k]) for k in ex_10_5_1.move_starts(c.qd_ref)]
    # the plants' paths at the same servo times: within the example's tolerance (own, stated
    # in ex_10_5_1.TOLERANCE: only late commands of the robot process may separate them)
    moving = common >= ka[starts[0]]
    diff = np.max(np.abs(a.q[xa[moving]] - c.q[xc[moving]]))
    print(f"ex. 10.5-1: max |q_a − q_c| = {diff:.3g} rad over {np.count_nonzero(moving)} samples")
    assert diff <= ex_10_5_1.TOLERANCE
    assert f"max |q_a − q_c| = {diff:.3g} rad" in out.statement("same_paths").measured
    names = {f.name for f in out.files}
    assert names == {
        "pick_and_place.png",
        "pick_and_place_simulated.mcap",
        "pick_and_place_remote.mcap",
    }
    assert all(f.exists() for f in out.files)


def test_the_virtual_wall_holds_the_tool(wall):
    out = wall
    assert out.all_reproduced, out.verdict
    res = out.results["virtual_wall"]
    x = ex_10_5_2.tool_x(ex_10_5_2._arm(), res.q)
    d = x[:, 0] + ex_10_5_2.D0
    give = ex_10_5_2.PUSH / ex_10_5_2.KP  # derived: F/K_p = 5 N / (100 N/m)
    assert give == pytest.approx(0.05)
    assert d[0] > 0.1 and d.min() > -2 * give
    assert abs(np.mean(d[res.t > res.t[-1] - 1.0]) + give) < 0.2 * give
    free = out.results["no_wall"]
    d_free = ex_10_5_2.tool_x(ex_10_5_2._arm(), free.q)[:, 0] + ex_10_5_2.D0
    assert np.nanmin(d_free) < -2 * give
    for r in (res, free):
        assert r.info["fault"] is None and r.info["complete"]
    assert {f.name for f in out.files} == {"virtual_wall.png", "virtual_wall.mcap", "no_wall.mcap"}
