"""The PUMA 560, all six joints (book app. C; data of Armstrong, Khatib & Burdick 1986).

Standard DH kinematics and the Armstrong–Khatib–Burdick dynamic parameters as tabulated by Corke
(Robotics Toolbox, ``DH.Puma560``), shipped as ``armcontrol/data/puma560.toml``. The book's own
closed form (C.28)–(C.46) is not used: ``notes-ch9-10-app.md`` §6.3 shows it is inconsistent
(m₁₁ against n₁, incomplete gravity); the general engine built from this description is the
model.

Two tabulated inertias are not physically consistent (triangle inequality): link 1 lists only
I_yy = 0.35 (the only entry that matters for a link turning about its fixed axis) and link 3's
I_zz = 0.0125 is too small. ``variant="consistent"`` (default) uses diag(0.175, 0.35, 0.175) for
link 1 and I_zz = 0.0201 for link 3 (the data file's ``I_consistent``); the joint-1 inertia seen
by the dynamics is unchanged. ``variant="tabulated"`` keeps the printed numbers and warns.

Friction and drives are given at the motor (viscous B, Coulomb Tc⁺/Tc⁻, rotor inertia J_m, gear
ratio G); at the joint, F_v = B·G² and F_c = ½(|Tc⁺| + |Tc⁻|)·|G| (the two directions averaged,
since the model's Coulomb term is symmetric, (3.151)).
"""

from __future__ import annotations

import tomllib
from functools import lru_cache
from importlib import resources

import numpy as np

from ..link import Link, ModelError
from ..robot import Robot


@lru_cache(maxsize=1)
def _data() -> dict:
    with resources.files("armcontrol.data").joinpath("puma560.toml").open("rb") as f:
        return tomllib.load(f)


def nominal_configuration() -> np.ndarray:
    """The 'nominal' pose of the data file (Corke's qn): [0, π/4, −π, 0, π/4, 0]."""
    return np.array(_data()["q_nominal"], dtype=float)


def puma560(variant: str = "consistent", *, friction: bool = True) -> Robot:
    """The PUMA 560 (6R, standard DH).

    Parameters
    ----------
    variant : {"consistent", "tabulated"}
        Inertia set (see module docstring).
    friction : bool
        Include joint friction reflected from the motors.
    """
    if variant not in ("consistent", "tabulated"):
        raise ModelError(f"puma560: variant must be 'consistent' or 'tabulated', got {variant!r}")
    data = _data()
    links = []
    for i, row in enumerate(data["link"]):
        inertia = (
            row["I_consistent"] if variant == "consistent" and "I_consistent" in row else row["I"]
        )
        G = float(row["G"])
        tc = row["Tc"]
        links.append(
            Link(
                joint="R",
                a=row["a"],
                d=row["d"],
                alpha=row["alpha"],
                qlim=tuple(row["qlim"]),
                mass=row["m"],
                com=row["r"],
                inertia=np.diag(inertia),
                viscous=row["B"] * G**2 if friction else 0.0,
                coulomb=0.5 * (abs(tc[0]) + abs(tc[1])) * abs(G) if friction else 0.0,
                motor_inertia=row["Jm"],
                gear_ratio=G,
                name=f"link{i + 1}",
                check_inertia=variant == "consistent",
            )
        )
    return Robot(
        links=tuple(links),
        convention="standard",
        gravity=np.array(data["gravity"]),
        name="puma560",
        source="Armstrong, Khatib & Burdick 1986 via Corke's Robotics "
        f"Toolbox (DH.Puma560); {variant} inertia set",
    )
