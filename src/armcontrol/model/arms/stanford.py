"""The Stanford arm, first three joints (RRP), of book app. C (C.17)–(C.27), corrected.

The printed model (Bejczy 1974 / Paul 1981 form) is not usable (``notes-ch9-10-app.md`` §6.2,
§8 item 12):

* m12 = −m3 q3 C2 lacks a length factor; the correct entry is −m3 d2 q3 C2;
* m11's m2 d2² C2² produces no m2 terms in n1, n2 and there is no m3 d2² term; the correct
  entry has the constant (m2 + m3) d2²;
* the n_i are dimensionally wrong (m3 q3² q̇1q̇3 in n1; forces m3 q3 C2² q̇1², m3 q3 q̇2²/2 and
  m3 g C2 in the torque n2), n1 counts the link-3 inertia terms twice, and no potential gives
  the printed gravity pair (m3 g C2 in n2, −m3 g S2 in n3).

Corrected model [derived in the notes with sympy; reproduced here by the general engine]:
m3 is a point mass at Rz(q1)[q3 S2, d2, q3 C2] (q2 measured from the vertical, shoulder offset
d2), link 2's centre of mass lies on the joint-2 axis at the offset d2, links 2 and 3 share one
orientation whose angular velocity in body axes is (q̇1 S2, q̇1 C2, q̇2); I_x = Ixx2 + Ixx3,
I_y = Iyy2 + Iyy3::

    m11 = I_x S2² + I_y C2² + (m2 + m3) d2² + m3 q3² S2²
    m12 = −m3 d2 q3 C2,   m13 = −m3 d2 S2,   m22 = m3 q3² + Izz2 + Izz3,   m23 = 0,   m33 = m3
    n1 = 2(I_x − I_y + m3q3²) S2C2 q̇1q̇2 + 2m3q3S2² q̇1q̇3 − 2m3d2C2 q̇2q̇3 + m3d2q3S2 q̇2²
    n2 = −(I_x − I_y + m3q3²) S2C2 q̇1² + 2m3q3 q̇2q̇3 − m3 g q3 S2
    n3 = −m3q3(S2² q̇1² + q̇2²) + m3 g C2

Description: Paul's / Corke's standard DH (q1, d1, 0, −90°), (q2, d2, 0, 90°), (0, q3, 0, 0)
(Corke's θ3 = −90° is replaced by 0 so that links 2 and 3 share their frame, as the book
assumes). The book's body axes (x_B, y_B, z_B) are (−x2, z2, y2) of DH frame 2: y_B runs along
the boom and z_B is the joint-2 axis. So a book inertia diag(Ixx, Iyy, Izz) is the DH-frame
tensor diag(Ixx, Izz, Iyy). Link 1 is massless (the book's m11 has no link-1 term); link 2 is
mass m2 at the DH frame-2 origin (on the joint-2 axis at d2); link 3 is mass m3 at the boom
end. Gravity [0, 0, −g].

Defaults: Paul (1981) tables 6.5–6.6 via Corke's ``mdl_stanford``: m2 = 5.01, m3 = 4.25 kg,
d1 = 0.412, d2 = 0.154 m; link inertias (DH frames) I2 = diag(0.108, 0.018, 0.100),
I3 = diag(2.51, 2.51, 0.006), i.e. book axes Ixx2 = 0.108, Iyy2 = 0.100, Izz2 = 0.018,
Ixx3 = 2.51, Iyy3 = 0.006, Izz3 = 2.51; boom stroke q3 ∈ [12, 50] in = [0.3048, 1.27] m.
"""

from __future__ import annotations

import math

import numpy as np

from ..link import Link, ModelError
from ..robot import Robot
from ._parameters import check_parameter

_INCH = 0.0254


def _check(name: str, value: float, *, positive: bool) -> float:
    return check_parameter("stanford", name, value, positive=positive)


def stanford(
    *,
    m2: float = 5.01,
    m3: float = 4.25,
    d1: float = 0.412,
    d2: float = 0.154,
    Ixx2: float = 0.108,
    Iyy2: float = 0.100,
    Izz2: float = 0.018,
    Ixx3: float = 2.51,
    Iyy3: float = 0.006,
    Izz3: float = 2.51,
    g: float = 9.8,
    q3lim: tuple[float, float] = (12 * _INCH, 50 * _INCH),
) -> Robot:
    """The Stanford arm's first three joints, corrected app. C model (module docstring).

    Parameters
    ----------
    m2, m3 : float
        Masses of link 2 (on the joint-2 axis at offset d2) and of the boom (a point mass at
        its end), kg.
    d1, d2 : float
        Shoulder height (kinematic only) and shoulder offset, m.
    Ixx2, Iyy2, Izz2, Ixx3, Iyy3, Izz3 : float
        Principal inertias of links 2 and 3 in the book's body axes (y along the boom, z along
        the joint-2 axis), kg·m²; each triple must obey the triangle inequality.
    g : float
        Gravity, m/s², along −z (book value 9.8).
    q3lim : (float, float)
        Boom stroke limits, m.
    """
    m2, m3 = _check("m2", m2, positive=True), _check("m3", m3, positive=True)
    d2 = _check("d2", d2, positive=False)
    g = _check("g", g, positive=False)
    try:
        d1 = float(d1)
    except (TypeError, ValueError):
        d1 = math.nan
    if not math.isfinite(d1):
        raise ModelError(f"stanford: d1 must be a finite number, got {d1!r}")
    named = dict(Ixx2=Ixx2, Iyy2=Iyy2, Izz2=Izz2, Ixx3=Ixx3, Iyy3=Iyy3, Izz3=Izz3)
    I = {k: _check(k, v, positive=False) for k, v in named.items()}
    links = (
        Link(joint="R", d=d1, alpha=-math.pi / 2, name="waist"),
        Link(
            joint="R",
            d=d2,
            alpha=math.pi / 2,
            mass=m2,
            inertia=np.diag([I["Ixx2"], I["Izz2"], I["Iyy2"]]),
            name="shoulder",
        ),
        Link(
            joint="P",
            mass=m3,
            inertia=np.diag([I["Ixx3"], I["Izz3"], I["Iyy3"]]),
            qlim=(q3lim[0], q3lim[1]),
            name="boom",
        ),
    )
    return Robot(
        links=links,
        convention="standard",
        gravity=np.array([0.0, 0.0, -g]),
        name="stanford",
        source="Lewis–Dawson–Abdallah app. C (C.17)–(C.27), corrected (notes-ch9-10-app.md "
        "§6.2); data Paul 1981 via Corke's mdl_stanford",
    )


__all__ = ["stanford"]
