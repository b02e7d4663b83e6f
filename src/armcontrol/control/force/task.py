"""The task space of the force laws: x = h(q), ẋ = J(q)q̇ (book (9.9)–(9.11)).

The task frame is a fixed orthonormal frame in the world, axes A = [a₁ a₂ a₃] (columns, world
frame) at an origin o, chosen so that its axes separate the directions of motion along a surface
from the normal one (fig. 9.2.5: u normal to the incline, v along it). The task coordinates are
rows of

    position rows r = 0, 1, 2:     x_r = a_rᵀ (p(q) − o),     J_r = a_rᵀ J_p(q)
    orientation rows r = 3, 4, 5:  e_r = a_{r−3}ᵀ e_o(q),     J_r = a_{r−3}ᵀ J_o(q),
                                   e_o = ½ Σᵢ Rᵢ × R_d,i

with p, R the tool pose and J_p, J_o the rows of the geometric Jacobian, so J = (I ⊕ T) ∂h/∂q of
(9.11) with T = I (the book's choice for its planar examples). Orientation has no global
coordinate: its rows are held at a fixed desired orientation R_d and carry the error e_o of
(4.148) instead of a coordinate (as in Cartesian computed torque, §4.7); they are always
position-controlled. The task Jacobian must be square (n rows for n joints) and nonsingular,
the book's assumption of §9.2.2.

Ex. 9.2-1's h(q) = (1/√2)[q₁ − q₂, q₁ + q₂] (9.20) for the Cartesian arm (tool at (q₂, q₁, 0))
is ``TaskFrame.create([(-1, 1, 0), (1, 1, 0)], rows=(0, 1))`` (u along (−1, 1)/√2 into the
incline, v along (1, 1)/√2), whose J = (1/√2)[[1, −1], [1, 1]] is (9.21).

Forces: the laws read ``measured.force`` as the force the arm exerts on the environment at the
tool point, in the world frame (3 components: the contact is a point at the tool, where the
moment is zero), as :mod:`armcontrol.sim.plants.arm_in_contact` reports it; its task components
are f_r = a_rᵀ f (0 on orientation rows), and its joint-space image J_pᵀ f is τ_e of (9.15).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...jit import kernel
from ...model import Robot
from ...model import kernels as mk
from ...model.kernels import TOOL

#: Layout of the packed task frame: axes (9, row-major: column r of A is entries r, 3 + r,
#: 6 + r), origin (3), has orientation (1), R_d (9), then the rows (n).
TASK_HEAD = 22


@kernel
def tool_pose(chain, q, Rw, pw, p, R):
    """p, R ← the tool's position and rotation in the world; Rw, pw ← every joint frame."""
    n = chain.shape[0] - 1
    mk.frames_world(chain, q, Rw, pw)
    for a in range(3):
        s = pw[n - 1, a]
        for k in range(3):
            s += Rw[n - 1, a, k] * chain[n, TOOL + 4 * k + 3]
        p[a] = s
        for b in range(3):
            s = 0.0
            for k in range(3):
                s += Rw[n - 1, a, k] * chain[n, TOOL + 4 * k + b]
            R[a, b] = s


@kernel
def tool_jacobian(chain, Rw, pw, p, J6):
    """J6 (6×n) ← the geometric Jacobian of the tool point p from the joint frames (A.3.34)."""
    n = chain.shape[0] - 1
    for i in range(n):
        zx, zy, zz = Rw[i, 0, 2], Rw[i, 1, 2], Rw[i, 2, 2]
        if chain[i, mk.TYPE] == mk.REVOLUTE:
            dx, dy, dz = p[0] - pw[i, 0], p[1] - pw[i, 1], p[2] - pw[i, 2]
            J6[0, i] = zy * dz - zz * dy
            J6[1, i] = zz * dx - zx * dz
            J6[2, i] = zx * dy - zy * dx
            J6[3, i], J6[4, i], J6[5, i] = zx, zy, zz
        else:
            J6[0, i], J6[1, i], J6[2, i] = zx, zy, zz
            J6[3, i], J6[4, i], J6[5, i] = 0.0, 0.0, 0.0


@kernel
def tool_bias(chain, q, qd, jdqd):
    """jdqd (6) ← J̇(q, q̇) q̇, the tool's acceleration when q̈ = 0."""
    n = chain.shape[0] - 1
    Jd = np.empty((6, n))
    mk.jacobian_dot_world(chain, q, qd, Jd)
    for a in range(6):
        s = 0.0
        for j in range(n):
            s += Jd[a, j] * qd[j]
        jdqd[a] = s


@kernel
def task_state(chain, task, q, qd, force, x, e_o, xdot, J, jdqd, f_task):
    """The task quantities at (q, q̇) for the packed ``task`` (module docstring).

    x (n) ← position coordinates (0 on orientation rows), e_o (n) ← orientation errors (0 on
    position rows), xdot ← J q̇, J (n×n) ← the task Jacobian, jdqd ← J̇ q̇, f_task ← the task
    components of the measured world ``force`` (zero if the plant measures none). Returns the
    tool point's Jacobian J_p (3×n), for τ_e = J_pᵀ f.
    """
    n = q.shape[0]
    axes = task[0:9]
    has_orientation = task[12] != 0.0
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    p = np.empty(3)
    R = np.empty((3, 3))
    J6 = np.empty((6, n))
    b6 = np.empty(6)
    tool_pose(chain, q, Rw, pw, p, R)
    tool_jacobian(chain, Rw, pw, p, J6)
    tool_bias(chain, q, qd, b6)
    eo = np.zeros(3)
    if has_orientation:
        for c in range(3):
            c1, c2 = (c + 1) % 3, (c + 2) % 3
            s = 0.0
            for i in range(3):  # ½ Σ_i (R[:, i] × R_d[:, i])_c
                s += R[c1, i] * task[13 + 3 * c2 + i] - R[c2, i] * task[13 + 3 * c1 + i]
            eo[c] = 0.5 * s
    has_force = force.shape[0] >= 3
    for k in range(n):
        r = int(task[TASK_HEAD + k])
        c = r if r < 3 else r - 3
        base = 0 if r < 3 else 3
        xk = 0.0
        ek = 0.0
        fk = 0.0
        bk = 0.0
        for a in range(3):
            axis = axes[3 * a + c]
            if r < 3:
                xk += axis * (p[a] - task[9 + a])
                if has_force:
                    fk += axis * force[a]
            else:
                ek += axis * eo[a]
            bk += axis * b6[base + a]
        x[k] = xk
        e_o[k] = ek
        f_task[k] = fk
        jdqd[k] = bk
        v = 0.0
        for j in range(n):
            s = 0.0
            for a in range(3):
                s += axes[3 * a + c] * J6[base + a, j]
            J[k, j] = s
            v += s * qd[j]
        xdot[k] = v
    Jp = np.empty((3, n))
    for a in range(3):
        for j in range(n):
            Jp[a, j] = J6[a, j]
    return Jp


@dataclass(frozen=True, eq=False)
class TaskFrame:
    """A fixed task frame (axes, origin) and the task rows (see the module docstring)."""

    axes: np.ndarray
    origin: np.ndarray
    rows: tuple[int, ...]
    orientation: np.ndarray | None = None

    @classmethod
    def create(
        cls, axes=None, origin=(0.0, 0.0, 0.0), rows=(0, 1, 2), orientation=None
    ) -> TaskFrame:
        """``axes``: up to three world directions (normalised; completed to an orthonormal
        frame by the cross product), default the world axes; ``rows``: the task rows
        (0–2 position along the axes, 3–5 orientation about them, held at ``orientation``)."""
        A = _axes(axes)
        o = np.array(origin, dtype=float).reshape(-1)
        if o.shape == (2,):
            o = np.array([o[0], o[1], 0.0])
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise ValueError(f"TaskFrame.origin must be 2 or 3 finite numbers, got {origin!r}")
        rows_ = tuple(int(r) for r in rows)
        if not rows_ or len(set(rows_)) != len(rows_) or any(not 0 <= r < 6 for r in rows_):
            raise ValueError(f"TaskFrame.rows must be distinct indices in 0..5, got {rows!r}")
        Rd = None
        if any(r >= 3 for r in rows_):
            if orientation is None:
                raise ValueError(
                    "TaskFrame.orientation (the 3×3 desired tool rotation) is needed with "
                    "orientation rows 3..5"
                )
            Rd = np.array(orientation, dtype=float)
            if Rd.shape != (3, 3) or not np.allclose(Rd.T @ Rd, np.eye(3), atol=1e-9):
                raise ValueError(
                    f"TaskFrame.orientation must be a 3×3 rotation, got {np.asarray(orientation)!r}"
                )
        elif orientation is not None:
            raise ValueError("TaskFrame.orientation is only used with orientation rows 3..5")
        A.setflags(write=False)
        o.setflags(write=False)
        return cls(A, o, rows_, Rd)

    @property
    def size(self) -> int:
        return len(self.rows)

    @property
    def position_rows(self) -> np.ndarray:
        """Mask of the task rows that are positions (rows 0–2)."""
        return np.array([r < 3 for r in self.rows])

    def check(self, model: Robot, owner: str) -> None:
        if self.size != model.n:
            raise ValueError(
                f"{owner}: the task Jacobian must be square: {model.name} has n = {model.n} "
                f"joints but task.rows = {self.rows} selects {self.size} task coordinates"
            )

    def packed(self) -> np.ndarray:
        Rd = np.eye(3) if self.orientation is None else self.orientation
        flag = 0.0 if self.orientation is None else 1.0
        return np.concatenate(
            [self.axes.ravel(), self.origin, [flag], Rd.ravel(), np.array(self.rows, float)]
        )

    def state(self, model: Robot, q, qd=None, force=None) -> dict:
        """The task quantities at (q, q̇) as a dict: x, e_o, xdot, J, jdqd, f_task, Jp."""
        n = model.n
        q = np.ascontiguousarray(q, dtype=float)
        qd = np.zeros(n) if qd is None else np.ascontiguousarray(qd, dtype=float)
        f = np.zeros(0) if force is None else np.ascontiguousarray(force, dtype=float)
        out = {k: np.empty(n) for k in ("x", "e_o", "xdot", "jdqd", "f_task")}
        J = np.empty((n, n))
        Jp = task_state(
            model.kin.chain, self.packed(), q, qd, f, out["x"], out["e_o"], out["xdot"], J,
            out["jdqd"], out["f_task"],
        )  # fmt: skip
        return {**out, "J": J, "Jp": np.array(Jp)}


def _axes(axes) -> np.ndarray:
    """An orthonormal 3×3 matrix whose columns are the given directions (completed)."""
    if axes is None:
        return np.eye(3)
    cols = [np.array(a, dtype=float).reshape(-1) for a in np.atleast_2d(np.asarray(axes, float))]
    cols = [np.array([c[0], c[1], 0.0]) if c.shape == (2,) else c for c in cols]
    if not 1 <= len(cols) <= 3 or any(c.shape != (3,) or not np.all(np.isfinite(c)) for c in cols):
        raise ValueError(f"TaskFrame.axes must be 1 to 3 finite directions, got {axes!r}")
    out = []
    for c in cols:
        length = float(np.linalg.norm(c))
        if not length > 1e-12:
            raise ValueError(f"TaskFrame.axes: a direction of zero length, got {axes!r}")
        out.append(c / length)
    for i in range(len(out)):
        for j in range(i):
            if abs(out[i] @ out[j]) > 1e-9:
                raise ValueError(f"TaskFrame.axes must be orthogonal, got {axes!r}")
    if len(out) == 1:
        helper = np.eye(3)[int(np.argmin(np.abs(out[0])))]
        second = np.cross(out[0], helper)
        out.append(second / np.linalg.norm(second))
    if len(out) == 2:
        out.append(np.cross(out[0], out[1]))
    return np.ascontiguousarray(np.column_stack(out))


__all__ = ["TASK_HEAD", "TaskFrame", "task_state", "tool_bias", "tool_jacobian", "tool_pose"]
