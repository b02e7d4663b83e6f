"""The 3-D scene: arms as viser scene-tree nodes, the workspace box and the virtual walls.

Each arm is a subtree ``/arms/<name>``: a node per joint frame (``/arms/<name>/<link>``, moved
by :meth:`ArmScene.set_q`) with the arm's parts (:mod:`.geometry`) as children, and the base
parts under ``/arms/<name>/base``. Moving the arm sends n poses; the parts follow in the
browser's scene graph.
"""

from __future__ import annotations

import numpy as np

from ...model.spatial import homogeneous
from .geometry import ArmGeometry, Part, segment_pose

WORKSPACE_COLOUR = (40, 160, 60)
WALL_COLOUR = (220, 60, 60)


def _wxyz(R: np.ndarray) -> np.ndarray:
    from viser import transforms as tf

    return tf.SO3.from_matrix(R).wxyz


class ArmScene:
    """One arm in a viser scene.

    Parameters
    ----------
    server : viser.ViserServer
    geometry : ArmGeometry
    name : str
        The subtree's name (default the robot's).
    opacity : float, optional
        Draw every part translucent (a reference or "ghost" arm); ``colour`` overrides the
        parts' colours.
    """

    def __init__(self, server, geometry: ArmGeometry, name: str | None = None, *,
                 opacity: float | None = None, colour=None, q=None):  # fmt: skip
        self.server = server
        self.geometry = geometry
        self.name = name or geometry.robot.name
        self.root = f"/arms/{self.name}"
        scene = server.scene
        self.frames = [scene.add_frame(f"{self.root}/{f}", show_axes=False)
                       for f in geometry.frame_names]  # fmt: skip
        self.base = scene.add_frame(f"{self.root}/base", show_axes=False)
        self.parts = []
        for part in geometry.parts:
            parent = geometry.frame_names[part.anchor] if part.anchor >= 0 else "base"
            self.parts.append(
                _add_part(scene, f"{self.root}/{parent}/{part.name}", part, opacity, colour)
            )
        r = geometry.reach
        self.tool_axes = scene.add_frame(
            f"{self.root}/{geometry.frame_names[-1]}/tool_axes",
            axes_length=0.08 * r, axes_radius=0.004 * r,
            wxyz=_wxyz(geometry.robot.kin.tool[:3, :3]),
            position=geometry.robot.kin.tool[:3, 3],
        )  # fmt: skip
        self.q = None
        self.set_q(np.zeros(geometry.robot.n) if q is None else q)

    @property
    def node_names(self) -> list[str]:
        """The scene-tree names of the arm's joint-frame nodes."""
        return [f"{self.root}/{f}" for f in self.geometry.frame_names]

    def set_q(self, q) -> None:
        """Move the arm to q (n,): n node poses, sent at once."""
        q = np.asarray(q, dtype=float)
        if not np.all(np.isfinite(q)):
            return  # a NaN sample: keep the last pose rather than break the scene
        J = self.geometry.frames(q)
        with self.server.atomic():
            for node, T in zip(self.frames, J, strict=True):
                node.wxyz = _wxyz(T[:3, :3])
                node.position = T[:3, 3]
        self.q = q

    def set_visible(self, visible: bool) -> None:
        """Show or hide the whole arm (its frame nodes; the parts follow their parents)."""
        for node in [self.base, *self.frames]:
            node.visible = visible

    def remove(self) -> None:
        for handle in self.parts:
            handle.remove()
        for node in [self.base, *self.frames]:
            node.remove()


def _add_part(scene, name: str, part: Part, opacity, colour):
    wxyz = _wxyz(part.offset[:3, :3])
    position = part.offset[:3, 3]
    c = colour if colour is not None else part.colour
    a = opacity if opacity is not None else part.opacity
    # no shadows: they double the cost of a frame, and a browser without a GPU (software
    # WebGL) renders every frame on the CPU
    common = {"wxyz": wxyz, "position": position, "cast_shadow": False, "receive_shadow": False}
    if part.kind == "cylinder":
        return scene.add_cylinder(name, radius=part.size[0], height=part.size[1], color=c,
                                  opacity=a, **common)  # fmt: skip
    if part.kind == "box":
        return scene.add_box(name, color=c, dimensions=part.size, opacity=a, **common)
    if part.kind == "sphere":
        return scene.add_icosphere(name, radius=part.size[0], color=c, opacity=a, **common)
    if part.kind == "mesh":
        mesh = part.mesh
        return scene.add_mesh_simple(name, np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                     color=c, opacity=a, **common)  # fmt: skip
    raise ValueError(f"unknown part kind {part.kind!r}")


# --- the workspace box and the walls ----------------------------------------------------------
def box_edges(box_min, box_max) -> np.ndarray:
    """The 12 edges (12,2,3) of an axis-aligned box."""
    lo, hi = np.asarray(box_min, dtype=float), np.asarray(box_max, dtype=float)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])  # fmt: skip
    edges = []
    for a in range(8):
        for b in range(a + 1, 8):
            if np.count_nonzero(corners[a] != corners[b]) == 1:
                edges.append((corners[a], corners[b]))
    return np.array(edges)


def draw_workspace(server, box_min, box_max, name: str = "/safety/workspace"):
    """The allowed box drawn as its 12 edges (thin cylinders: viser's line segments wash the
    whole canvas out in headless Chromium's software WebGL)."""
    edges = box_edges(box_min, box_max)
    size = float(np.max(np.asarray(box_max) - np.asarray(box_min)))
    radius = max(0.002 * size, 0.001)
    handles = []
    for i, (a, b) in enumerate(edges):
        T = segment_pose(a, b)
        handles.append(server.scene.add_cylinder(
            f"{name}/edge{i}", radius=radius, height=float(np.linalg.norm(b - a)),
            color=WORKSPACE_COLOUR, cast_shadow=False, receive_shadow=False,
            wxyz=_wxyz(T[:3, :3]), position=T[:3, 3],
        ))  # fmt: skip
    return handles


def wall_pose(normal, offset: float, centre) -> np.ndarray:
    """Pose (4×4) of a wall plane nᵀx + d₀ = 0: z along n, origin the plane's point nearest
    ``centre``."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    c = np.asarray(centre, dtype=float)
    p = c - (n @ c + offset) * n
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, n)
    x /= np.linalg.norm(x)
    return homogeneous(np.column_stack([x, np.cross(n, x), n]), p)


def draw_walls(server, walls, size: float, centre=(0.0, 0.0, 0.0), name: str = "/safety/walls"):
    """Each wall (rows n₁ n₂ n₃ d₀) as a translucent square of side ``size`` with a short
    rod along n, towards the allowed side nᵀx + d₀ ≥ 0."""
    handles = []
    for i, row in enumerate(np.asarray(walls, dtype=float).reshape(-1, 4)):
        T = wall_pose(row[:3], row[3], centre)
        wxyz, p = _wxyz(T[:3, :3]), T[:3, 3]
        handles.append(server.scene.add_box(
            f"{name}/{i}", color=WALL_COLOUR, dimensions=(size, size, 0.002 * size),
            opacity=0.2, side="double", cast_shadow=False, receive_shadow=False, wxyz=wxyz,
            position=p,
        ))  # fmt: skip
        tip = p + 0.1 * size * T[:3, 2]
        S = segment_pose(p, tip)
        handles.append(server.scene.add_cylinder(
            f"{name}/{i}_normal", radius=0.004 * size, height=0.1 * size, color=WALL_COLOUR,
            cast_shadow=False, wxyz=_wxyz(S[:3, :3]), position=S[:3, 3],
        ))  # fmt: skip
    return handles


def draw_path(server, points, name: str, colour=(90, 90, 90), thickness: float = 0.003):
    """A polyline (k,3) (a tool path) as line segments."""
    pts = np.asarray(points, dtype=float)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if pts.shape[0] < 2:
        return None
    segments = np.stack([pts[:-1], pts[1:]], axis=1)
    return server.scene.add_line_segments(name, segments, colors=colour, thickness=thickness)
