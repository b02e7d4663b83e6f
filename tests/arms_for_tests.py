"""Random physically valid arms for property and oracle tests."""

from __future__ import annotations

import numpy as np

from armcontrol.model import Link, Robot


def random_inertia(rng, scale=1.0) -> np.ndarray:
    """A physically valid inertia tensor: a random box's principal moments, randomly rotated."""
    m = rng.uniform(0.5, 3.0)
    a, b, c = rng.uniform(0.05, 0.5, size=3) * scale
    d = np.array([b * b + c * c, a * a + c * c, a * a + b * b]) * m / 12.0
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return Q @ np.diag(d) @ Q.T


def random_arm(
    seed: int,
    n: int = 7,
    joints: str | None = None,
    convention: str = "standard",
    friction: bool = False,
) -> Robot:
    """A random n-joint DH arm; ``joints`` like "RPRRPRR" (default: random mix, ≥ 1 of each)."""
    rng = np.random.default_rng(seed)
    if joints is None:
        joints = "".join(rng.choice(["R", "P"], size=n, p=[0.7, 0.3]))
        if "P" not in joints:
            joints = joints[:2] + "P" + joints[3:]
        if "R" not in joints:
            joints = "R" + joints[1:]
    links = []
    for jt in joints:
        links.append(
            Link(
                joint=jt,
                a=rng.uniform(-0.5, 0.5),
                alpha=rng.uniform(-np.pi, np.pi),
                d=rng.uniform(-0.5, 0.5),
                theta=rng.uniform(-np.pi, np.pi),
                mass=rng.uniform(0.5, 5.0),
                com=rng.uniform(-0.3, 0.3, size=3),
                inertia=random_inertia(rng),
                viscous=rng.uniform(0, 2) if friction else 0.0,
                coulomb=rng.uniform(0, 1) if friction else 0.0,
            )
        )
    base = np.eye(4)
    base[:3, 3] = rng.uniform(-0.2, 0.2, size=3)
    return Robot(
        links=tuple(links),
        convention=convention,
        base=base,
        gravity=np.array([0.3, -0.2, -9.81]),
        name=f"random{n}-{joints}",
    )


def random_state(robot: Robot, seed: int):
    """(q, q̇, q̈) with moderate values."""
    rng = np.random.default_rng(seed)
    n = robot.n
    return rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
