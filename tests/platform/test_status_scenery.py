"""The workspace box and the virtual walls are in a manipulator's status (and so in the
control socket's /status), as the safety checks them: a client (the page) draws them from
there."""

from __future__ import annotations

import numpy as np
import pytest
from core_helpers import two_link

from armcontrol.platform.config import build_platform
from armcontrol.platform.control_socket import Client, ControlSocket
from armcontrol.platform.ui.replay import Scenery

BOX = {"min": [-1.0, -1.0, -0.5], "max": [1.0, 1.0, 1.0]}
WALLS = [{"normal": [3.0, 4.0, 0.0], "offset": 0.5}, {"normal": [0, 0, 1], "offset": 0.25}]


@pytest.mark.slow
def test_status_carries_the_workspace_and_the_walls():
    plat = build_platform(two_link(safety={"workspace": BOX, "walls": WALLS}))
    with plat, ControlSocket(plat.manager) as sock:
        code, status = Client(sock.url).get("/status")  # no token: read-only
    assert code == 200
    safety = status["objects"]["arm"]["safety"]
    assert safety["workspace"] == BOX
    # the normal as the safety checks it: normalised (3, 4, 0)/5
    assert np.allclose(safety["walls"][0]["normal"], [0.6, 0.8, 0.0])
    assert safety["walls"][0]["offset"] == 0.5 and safety["walls"][1]["offset"] == 0.25
    scenery = Scenery.from_safety(safety)  # what the page draws
    assert np.array_equal(scenery.box_min, BOX["min"]) and scenery.walls.shape == (2, 4)


def test_an_arm_without_limits_says_so():
    plat = build_platform(two_link(), simulation=True)
    safety = plat.manager.get("arm").status()["safety"]
    assert safety == {"workspace": None, "walls": []}
    assert Scenery.from_safety(safety).box_min is None
