"""What the scene draws of an arm: rigid parts attached to its joint frames (no viewer here).

An arm is drawn as parts, each rigidly attached to one *anchor*: the world (anchor −1) or a
joint frame i (the world pose J_i(q) that :func:`armcontrol.model.kinematics.joint_frames`
returns: z along joint i's axis, after its motion). A part's world pose is J_anchor(q) · offset,
so moving the arm moves n frames and nothing else; the viewer (:mod:`.scene`) makes each joint
frame a node of its scene tree and each part a child of its node.

Two sources of parts:

- **URDF visuals** (:func:`urdf_geometry`): every ``<visual>`` of the links the arm's chain
  carries (box, cylinder, sphere, mesh — a mesh file is read with trimesh; ``package://`` and
  ``file://`` names are resolved against the URDF's folder and its parents). A URDF link's frame
  is the link frame T_i = J_i · post_i of the moving joint whose child it is
  (:func:`~armcontrol.model.kinematics.link_frames`), or its parent's frame times the fixed
  joint's ``<origin>`` for links fixed to it (a flange, a tool). This is the URDF's own
  kinematics, checked against Pinocchio in the tests.
- **Solids from the kinematics** (:func:`solid_geometry`), for any Robot (DH tables, URDFs
  without visuals): a cylinder along each revolute joint's axis, a sleeve and a ram for each
  prismatic joint, and links as cylinders from each joint frame's origin through its link
  frame's origin (DH: along a_i x_i) to the next joint frame's origin, then to the tool.
  The offsets are taken from the joint frames at q = 0 (J_i⁻¹ J_{i+1} does not depend on q
  when joint i+1 is revolute; for a prismatic joint it is the q_{i+1} = 0 point, from which the
  joint's ram slides along its axis).
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...model.kinematics import joint_frames
from ...model.robot import Robot
from ...model.spatial import homogeneous, rpy_to_rotation

#: Colours of the solids (RGB, 0–255): links, revolute joints, prismatic joints, base, tool.
LINK_COLOURS = ((222, 120, 40), (70, 130, 200))
JOINT_COLOUR = (90, 90, 90)
PRISMATIC_COLOUR = (120, 120, 120)
BASE_COLOUR = (60, 60, 60)
URDF_COLOUR = (180, 180, 190)


@dataclass(frozen=True, eq=False)
class Part:
    """One rigid solid of the drawing.

    ``kind`` is ``"cylinder"`` (``size`` = (radius, height), axis z, centred), ``"box"``
    (``size`` = (x, y, z), centred), ``"sphere"`` (``size`` = (radius,)) or ``"mesh"``
    (``mesh``: a ``trimesh.Trimesh`` in the part's frame, already scaled). ``offset`` (4×4) is
    the part's pose in its anchor's frame: the world for ``anchor == -1``, joint frame
    ``anchor`` otherwise.
    """

    name: str
    anchor: int
    offset: np.ndarray
    kind: str
    size: tuple[float, ...] = ()
    colour: tuple[int, int, int] = URDF_COLOUR
    opacity: float | None = None
    mesh: Any = None  # a trimesh.Trimesh for kind "mesh"


@dataclass(eq=False)
class ArmGeometry:
    """The parts of one arm and the names of its joint frames (scene-tree node names)."""

    robot: Robot
    parts: list[Part]
    frame_names: list[str]
    source: str  # "urdf" (the URDF's visuals) or "solids"
    reach: float
    notes: list[str] = field(default_factory=list)

    def frames(self, q) -> np.ndarray:
        """World poses (n,4,4) of the joint frames at q (the scene's moving nodes)."""
        return joint_frames(self.robot, q)

    def part_poses(self, q) -> list[np.ndarray]:
        """World pose of every part at q, in the order of :attr:`parts`."""
        J = self.frames(q)
        return [(J[p.anchor] if p.anchor >= 0 else np.eye(4)) @ p.offset for p in self.parts]


# --- small transforms -----------------------------------------------------------------------
def _inverse(T: np.ndarray) -> np.ndarray:
    R, p = T[:3, :3], T[:3, 3]
    return homogeneous(R.T, -R.T @ p)


def segment_pose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The pose of a z-axis cylinder centred between points a and b, reaching from a to b."""
    d = b - a
    length = float(np.linalg.norm(d))
    z = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return homogeneous(np.column_stack([x, y, z]), (a + b) / 2)


def _frames_at_zero(robot: Robot) -> np.ndarray:
    return joint_frames(robot, np.zeros(robot.n))


def arm_reach(robot: Robot) -> float:
    """Length of the kinematic chain at q = 0: base → joint origins → tool (m), ≥ 0.1."""
    J = _frames_at_zero(robot)
    points = [robot.base[:3, 3], *J[:, :3, 3], (J[-1] @ robot.kin.tool)[:3, 3]]
    total = sum(float(np.linalg.norm(b - a)) for a, b in zip(points[:-1], points[1:], strict=True))
    return max(total, 0.1)


# --- solids from the kinematics -------------------------------------------------------------
def solid_geometry(robot: Robot, radius: float | None = None) -> ArmGeometry:
    """Cylinders and boxes between the joint frames of any Robot (see the module docstring).

    ``radius`` is the links' radius (m); default 3 % of the chain's length at q = 0, between
    5 mm and 6 cm.
    """
    reach = arm_reach(robot)
    r = radius if radius is not None else min(max(0.03 * reach, 0.005), 0.06)
    k = robot.kin
    J0 = _frames_at_zero(robot)
    parts: list[Part] = []
    names = [_frame_name(robot, i) for i in range(robot.n)]

    def segments(anchor: int, points, label: str, colour) -> None:
        for s, (a, b) in enumerate(zip(points[:-1], points[1:], strict=True)):
            length = float(np.linalg.norm(b - a))
            if length < 1e-9:
                continue
            parts.append(
                Part(f"{label}_{s}", anchor, segment_pose(a, b), "cylinder", (r, length), colour)
            )

    # the base: a plinth at the base frame, and the pedestal up to joint 1 (at q_1 = 0)
    base = robot.base
    plinth = base @ homogeneous(np.eye(3), [0.0, 0.0, -0.5 * r])
    parts.append(Part("plinth", -1, plinth, "cylinder", (3.0 * r, r), BASE_COLOUR))
    segments(-1, [base[:3, 3], J0[0][:3, 3]], "pedestal", BASE_COLOUR)

    span = _prismatic_spans(robot, reach)
    for i in range(robot.n):
        colour = LINK_COLOURS[i % 2]
        if robot.links[i].joint == "R":
            parts.append(Part("joint", i, np.eye(4), "cylinder", (1.6 * r, 3.2 * r), JOINT_COLOUR))
        else:
            # the ram slides with the joint; the sleeve stays on the parent side, at q_i = 0
            lo, hi = span[i]
            ram = homogeneous(np.eye(3), [0.0, 0.0, -(lo + hi) / 2])
            parts.append(Part("ram", i, ram, "cylinder", (0.7 * r, hi - lo), PRISMATIC_COLOUR))
            parent = i - 1
            P = J0[parent] if parent >= 0 else np.eye(4)
            sleeve = _inverse(P) @ J0[i]
            parts.append(
                Part(f"sleeve{i + 1}", parent, sleeve, "box", (2.4 * r, 2.4 * r, 4 * r),
                     PRISMATIC_COLOUR)
            )  # fmt: skip
        inv_i = _inverse(J0[i])
        link_origin = k.post[i][:3, 3]
        if i + 1 < robot.n:
            end = (inv_i @ J0[i + 1])[:3, 3]
        else:
            end = k.tool[:3, 3]
        segments(i, [np.zeros(3), link_origin, end], "link", colour)
    parts.append(Part("tool", robot.n - 1, k.tool.copy(), "sphere", (1.2 * r,), LINK_COLOURS[0]))
    return ArmGeometry(robot, parts, names, "solids", reach)


def _prismatic_spans(robot: Robot, reach: float) -> dict[int, tuple[float, float]]:
    """For each prismatic joint, the range (lo, hi) ∋ 0 of q_i the ram must cover: its limits,
    or ±reach/2 where unlimited. In joint frame i the sleeve (the q_i = 0 point) sits at
    z = −q_i, so a ram over z ∈ [−hi, −lo] always reaches it."""
    out = {}
    for i, link in enumerate(robot.links):
        if link.joint != "P":
            continue
        lo, hi = link.qlim
        lo = lo if math.isfinite(lo) else -reach / 2
        hi = hi if math.isfinite(hi) else reach / 2
        out[i] = (min(lo, 0.0), max(hi, 0.0))
    return out


def _frame_name(robot: Robot, i: int) -> str:
    name = robot.links[i].name or f"joint{i + 1}"
    return "".join(c if c.isalnum() or c in "_-" else "_" for c in name)


# --- URDF visuals ---------------------------------------------------------------------------
def _origin(pose) -> np.ndarray:
    if pose is None:
        return np.eye(4)
    xyz = pose.xyz if pose.xyz is not None else (0.0, 0.0, 0.0)
    rpy = pose.rpy if pose.rpy is not None else (0.0, 0.0, 0.0)
    return homogeneous(rpy_to_rotation(rpy), xyz)


def _resolve_mesh(filename: str, urdf_dir: Path) -> Path | None:
    """The file a URDF mesh name points to, or None (``package://pkg/x`` is looked for in the
    URDF's folder and its parents, and in ``ROS_PACKAGE_PATH``)."""
    if filename.startswith("file://"):
        path = Path(filename[len("file://") :])
        return path if path.is_file() else None
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://") :].partition("/")
        roots = [urdf_dir, *urdf_dir.parents]
        roots += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
        for root in roots:
            for candidate in (root / package / rest, root / rest):
                if candidate.is_file():
                    return candidate
            if root.name == package and (root / rest).is_file():
                return root / rest
        return None
    path = Path(filename)
    path = path if path.is_absolute() else urdf_dir / path
    return path if path.is_file() else None


def _material_colour(visual, materials: dict) -> tuple[tuple[int, int, int], float | None]:
    material = visual.material
    rgba = None
    if material is not None:
        if material.color is not None:
            rgba = material.color.rgba
        elif material.name in materials and materials[material.name].color is not None:
            rgba = materials[material.name].color.rgba
    if rgba is None:
        return URDF_COLOUR, None
    r, g, b = (int(round(255 * float(c))) for c in rgba[:3])
    colour = (r, g, b)
    alpha = float(rgba[3]) if len(rgba) > 3 else 1.0
    return colour, (alpha if alpha < 1.0 else None)


def _load_mesh(path: Path, scale):
    import trimesh

    loaded = trimesh.load(str(path), force="mesh")
    if scale is not None:
        loaded.apply_scale(np.asarray(scale, dtype=float))
    return loaded


def urdf_geometry(
    robot: Robot,
    urdf,
    *,
    base_link: str | None = None,
    locked_joints: dict[str, float] | None = None,
) -> ArmGeometry:
    """The visuals of a URDF, placed by ``robot``'s kinematics (see the module docstring).

    Parameters
    ----------
    robot : Robot
        The arm :func:`~armcontrol.model.urdf.load_urdf` built from this URDF (``convention ==
        "urdf"``; its links are named after the URDF links they move).
    urdf : path-like or str
        The URDF file (mesh names are resolved against its folder), or its text.
    base_link, locked_joints
        As given to ``load_urdf``. Joints that are neither on the chain nor locked are drawn
        at 0.

    Falls back to :func:`solid_geometry` (with a note saying why) when the URDF has no visual,
    or no visual could be loaded.
    """
    from urdf_parser_py import urdf as urdf_parser
    from urdf_parser_py.xml_reflection import core as xml_core

    if robot.convention != "urdf":
        raise ValueError(f"urdf_geometry: {robot.name} is a {robot.convention}-DH arm, not URDF")
    text = os.fspath(urdf) if not isinstance(urdf, str) else urdf
    if text.lstrip().startswith("<"):
        data, urdf_dir = text.encode(), Path.cwd()
    else:
        data, urdf_dir = Path(text).read_bytes(), Path(text).resolve().parent
    previous = xml_core.on_error
    xml_core.on_error = lambda message: None  # load_urdf already reported what it ignores
    try:
        model = urdf_parser.Robot.from_xml_string(data)
    finally:
        xml_core.on_error = previous
    locked = dict(locked_joints or {})
    chain = {link.name: i for i, link in enumerate(robot.links)}
    post = robot.kin.post
    materials = {m.name: m for m in (model.materials or [])}
    parts: list[Part] = []
    notes: list[str] = []
    root = base_link or model.get_root()
    stack: list[tuple[str, int, np.ndarray]] = [(root, -1, np.eye(4))]
    while stack:
        link_name, anchor, T = stack.pop()
        link = model.link_map[link_name]
        for v, visual in enumerate(link.visuals or []):
            pose = T @ _origin(visual.origin)
            offset = (post[anchor] @ pose) if anchor >= 0 else pose
            colour, opacity = _material_colour(visual, materials)
            part = _visual_part(f"{link_name}_{v}", anchor, offset, visual.geometry, colour,
                                opacity, urdf_dir, notes)  # fmt: skip
            if part is not None:
                parts.append(part)
        for joint_name, child in model.child_map.get(link_name, []):
            joint = model.joint_map[joint_name]
            if child in chain and joint.type != "fixed" and joint_name not in locked:
                stack.append((child, chain[child], np.eye(4)))
                continue
            X = _origin(joint.origin)
            if joint.type != "fixed":
                X = X @ _joint_motion(joint, locked.get(joint_name, 0.0))
            stack.append((child, anchor, T @ X))
    names = [_frame_name(robot, i) for i in range(robot.n)]
    if not parts:
        solids = solid_geometry(robot)
        solids.notes.extend(notes + ["the URDF has no visual that could be drawn: solids drawn"])
        return solids
    return ArmGeometry(robot, parts, names, "urdf", arm_reach(robot), notes)


def _joint_motion(joint, value: float) -> np.ndarray:
    axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float)
    axis = axis / np.linalg.norm(axis)
    if joint.type == "prismatic":
        return homogeneous(np.eye(3), value * axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    R = np.eye(3) + math.sin(value) * K + (1 - math.cos(value)) * K @ K
    return homogeneous(R, np.zeros(3))


def _visual_part(name, anchor, offset, geometry, colour, opacity, urdf_dir, notes) -> Part | None:
    from urdf_parser_py import urdf as urdf_parser

    if isinstance(geometry, urdf_parser.Box):
        return Part(name, anchor, offset, "box", tuple(map(float, geometry.size)), colour, opacity)
    if isinstance(geometry, urdf_parser.Cylinder):
        size = (float(geometry.radius), float(geometry.length))
        return Part(name, anchor, offset, "cylinder", size, colour, opacity)
    if isinstance(geometry, urdf_parser.Sphere):
        return Part(name, anchor, offset, "sphere", (float(geometry.radius),), colour, opacity)
    if isinstance(geometry, urdf_parser.Mesh):
        path = _resolve_mesh(geometry.filename, urdf_dir)
        if path is None:
            notes.append(f"mesh {geometry.filename!r} not found: {name} not drawn")
            return None
        try:
            mesh = _load_mesh(path, geometry.scale)
        except Exception as exc:  # trimesh raises many kinds for unreadable files
            notes.append(f"mesh {path} cannot be read ({exc}): {name} not drawn")
            return None
        return Part(name, anchor, offset, "mesh", (), colour, opacity, mesh)
    notes.append(f"{name}: geometry {type(geometry).__name__} not drawn")
    return None


def arm_geometry(robot: Robot, urdf=None, **urdf_options) -> ArmGeometry:
    """The URDF's visuals when ``urdf`` is given (and has any), solids otherwise."""
    if urdf is not None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return urdf_geometry(robot, urdf, **urdf_options)
    return solid_geometry(robot)
