"""One controller on one small job: what the loop-equality test runs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from armcontrol.model.arms import get
from armcontrol.sim import Actuation, RigidArm, Sensors
from armcontrol.trajectory import Sinusoid

TWO_LINK = get("two_link")
#: q_d = q_c + 0.3 sin(2πt/2): joints away from singular poses, speeds of ~1 rad/s
TWO_LINK_REFERENCE = Sinusoid.create([0.4, 0.9], amplitude=0.3, period=2.0)


def disturbance(t):
    """τ_d = 0.5 sin 3t on every joint of the two-link arm (shape (len(t), 2))."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.repeat((0.5 * np.sin(3.0 * t))[:, None], 2, axis=1)


def two_link_plant():
    """The two-link arm with a 0.3 kg payload the controllers do not know, and τ_d."""
    return RigidArm(TWO_LINK.with_payload(0.3), disturbance=disturbance)


@dataclass(frozen=True)
class Example:
    """``build()`` → the controller; ``plant()`` → the plant; the reference and start.

    The digital comparison runs with ``sensors`` and ``actuation`` (by default encoder
    quantization, seeded noise, one sample of delay and a saturation that rarely binds);
    ``continuous`` also compares the continuous-time runs (for laws with a continuous form).
    """

    name: str
    build: Callable
    plant: Callable = two_link_plant
    reference: object = TWO_LINK_REFERENCE
    q0: tuple | None = (0.5, 0.8)
    period: float = 1e-3
    duration: float = 0.3
    continuous: bool = True
    sensors: Sensors = field(
        default_factory=lambda: Sensors(resolution=1e-6, position_noise=1e-6, seed=1)
    )
    actuation: Actuation = field(
        default_factory=lambda: Actuation(delay=1, torque_limit=[400.0, 200.0])
    )
