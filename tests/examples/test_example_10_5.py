"""Examples 10.5.1 (pick-and-place on backends a and c) and 10.5.2 (the virtual wall).

The book prints no result for either (listings 10.3–10.5 only). Checked here:

* 10.5-1: every goal of listing 10.3 reached to 1 mm at the end of its move on both backends,
  the gripper closed then opened, the two runs' joint paths within the example's stated
  tolerance move by move, no fault, complete logs;
* 10.5-2: the tool stops at the wall x = −0.5 m and settles at the spring's give F/K_p
  (K_p = 100 N/m, F = 5 N: 0.05 m) to 20 %; without the wall the push carries it through.
"""

from __future__ import annotations

import numpy as np
import pytest

from armcontrol.examples import ex_10_5_1, ex_10_5_2
from armcontrol.platform.log import read_log

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def pick_and_place(tmp_path_factory):
    return ex_10_5_1.run(tmp_path_factory.mktemp("ex1051"), quick=True)


@pytest.fixture(scope="module")
def wall(tmp_path_factory):
    return ex_10_5_2.run(tmp_path_factory.mktemp("ex1052"), quick=True)


def test_pick_and_place_on_both_backends(pick_and_place):
    out = pick_and_place
    failed = [s.text for s in out.statements if not s.reproduced]
    assert not failed, out.verdict
    # the reference is the program's alone: the same function of servo time on both backends
    # (bit-identical: both evaluate the same plan at the same samples)
    a, c = out.results["backend simulated"], out.results["backend remote"]
    logs = [read_log(p) for p in out.notes[0].split("logs: ")[1].split(", ")]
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
    for name in ("backend simulated", "backend remote"):
        res = out.results[name]
        assert np.max(np.abs(res.q_ref - res.q)) < 0.02
    logs = [p for p in out.notes[0].split("logs: ")[1].split(", ")]
    for path in logs:
        data = read_log(path)
        kinds = [e["kind"] for e in data.events]
        assert kinds.index("gripper.closed") < kinds.index("gripper.open")
    assert all(f.exists() for f in out.files)


def test_the_virtual_wall_holds_the_tool(wall):
    out = wall
    failed = [s.text for s in out.statements if not s.reproduced]
    assert not failed, out.verdict
    res = wall.results["virtual wall"]
    x = ex_10_5_2.tool_x(ex_10_5_2._arm(), res.q)
    d = x[:, 0] + ex_10_5_2.D0
    give = ex_10_5_2.PUSH / ex_10_5_2.KP
    assert d[0] > 0.1 and d.min() > -2 * give
    assert abs(np.mean(d[res.t > res.t[-1] - 1.0]) + give) < 0.2 * give
