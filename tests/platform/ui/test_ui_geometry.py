"""The parts the page draws: solids connect the chain; URDF visuals sit where Pinocchio says."""

from __future__ import annotations

import numpy as np
import pytest

from armcontrol.model.arms import ARMS, get
from armcontrol.model.kinematics import fkine, joint_frames
from armcontrol.model.urdf import load_urdf, shipped_path
from armcontrol.platform.ui.geometry import solid_geometry, urdf_geometry


def _q(robot, rng):
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    lo = np.where(np.isfinite(lo), lo, -1.0)
    hi = np.where(np.isfinite(hi), hi, 1.0)
    return rng.uniform(lo, hi)


def _ends(pose, part):
    """World end points (a, b) of a z-axis cylinder part at ``pose``."""
    h = part.size[1]
    return (pose @ [0, 0, -h / 2, 1])[:3], (pose @ [0, 0, h / 2, 1])[:3]


@pytest.mark.parametrize("name", sorted(ARMS))
def test_solids_form_one_chain_from_base_to_tool(name):
    """Each frame's link cylinders end where the next joint frame is (for a prismatic next
    joint: on its axis, at the q = 0 point the ram slides from), and the last ends at the
    tool: the solids follow the kinematics at any q, not only at q = 0."""
    robot = get(name)
    geometry = solid_geometry(robot)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = _q(robot, rng)
        J = joint_frames(robot, q)
        poses = geometry.part_poses(q)
        by_anchor: dict[int, list] = {}
        for part, pose in zip(geometry.parts, poses, strict=True):
            if part.kind == "cylinder" and part.name.startswith(("link", "pedestal")):
                by_anchor.setdefault(part.anchor, []).append(_ends(pose, part))
        for i in range(-1, robot.n):
            start = robot.base[:3, 3] if i < 0 else J[i][:3, 3]
            target = fkine(robot, q)[:3, 3] if i == robot.n - 1 else J[i + 1][:3, 3]
            chain = by_anchor.get(i, [])
            if chain:
                assert np.allclose(chain[0][0], start, atol=1e-9), (name, i)
                for (_, b), (a, _) in zip(chain[:-1], chain[1:], strict=True):
                    assert np.allclose(a, b, atol=1e-9), (name, i)
                end = chain[-1][1]
            else:  # coincident frames (a spherical wrist): nothing drawn
                end = start
            if i == robot.n - 1 or robot.links[i + 1].joint == "R":
                assert np.allclose(end, target, atol=1e-9), (name, i)
            else:  # the next joint slides along its axis z_{i+1} from ``end``
                z = J[i + 1][:3, 2]
                d = target - end
                assert np.allclose(d - (d @ z) * z, 0.0, atol=1e-9), (name, i)


def test_prismatic_ram_reaches_its_sleeve_over_the_joint_range():
    robot = get("cartesian_pp")
    geometry = solid_geometry(robot)
    for part in geometry.parts:
        if part.name != "ram":
            continue
        lo, hi = robot.qlim[part.anchor]
        lo = lo if np.isfinite(lo) else -geometry.reach / 2
        hi = hi if np.isfinite(hi) else geometry.reach / 2
        centre, h = -part.offset[2, 3], part.size[1]
        # the ram covers z ∈ [−hi, −lo] of its frame: the sleeve sits at z = −q_i
        assert centre - h / 2 <= min(lo, 0) + 1e-12 and centre + h / 2 >= max(hi, 0) - 1e-12


URDF = """<?xml version="1.0"?>
<robot name="vis_arm">
  <material name="steel"><color rgba="0.6 0.6 0.65 1"/></material>
  <link name="world_plate">
    <visual><geometry><box size="0.4 0.4 0.02"/></geometry></visual>
  </link>
  <link name="base_link">
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.05" length="0.2"/></geometry>
      <material name="steel"/></visual>
  </link>
  <joint name="mount" type="fixed">
    <parent link="world_plate"/><child link="base_link"/><origin xyz="0.1 0 0.02" rpy="0 0 0.3"/>
  </joint>
  <link name="upper">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/>
      <geometry>
        <mesh filename="package://vis_pkg/meshes/part.stl" scale="0.3 0.05 0.05"/>
      </geometry>
      <material name="orange"><color rgba="1 0.5 0 0.5"/></material></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="upper"/><origin xyz="0 0 0.2" rpy="0.2 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <link name="slide">
    <inertial><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><box size="0.03 0.03 0.1"/></geometry></visual>
  </link>
  <joint name="extend" type="prismatic">
    <parent link="upper"/><child link="slide"/><origin xyz="0.3 0 0" rpy="0 0.4 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="10" velocity="1"/>
  </joint>
  <link name="flange">
    <visual><origin xyz="0 0 0.01"/><geometry><sphere radius="0.02"/></geometry></visual>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="slide"/><child link="flange"/><origin xyz="0 0.02 0.1" rpy="0.1 0.2 0.3"/>
  </joint>
  <link name="wrist">
    <inertial><mass value="0.2"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0"
    iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.015" length="0.05"/></geometry></visual>
  </link>
  <joint name="twist" type="continuous">
    <parent link="flange"/><child link="wrist"/><origin xyz="0 0 0.03"/><axis xyz="0 0 1"/>
  </joint>
</robot>
"""


@pytest.fixture
def urdf_file(tmp_path):
    import trimesh

    package = tmp_path / "vis_pkg"
    (package / "meshes").mkdir(parents=True)
    (package / "urdf").mkdir()
    trimesh.creation.box(extents=(1.0, 1.0, 1.0)).export(package / "meshes" / "part.stl")
    path = package / "urdf" / "vis_arm.urdf"
    path.write_text(URDF)
    return path


def _visual_origins():
    """link → visual origin (4×4) in the link frame, read from the URDF text by hand."""
    from armcontrol.model.spatial import homogeneous, rpy_to_rotation

    return {
        "world_plate": np.eye(4),
        "base_link": homogeneous(np.eye(3), [0, 0, 0.1]),
        "upper": homogeneous(rpy_to_rotation([0, 1.5707963, 0]), [0.15, 0, 0]),
        "slide": homogeneous(np.eye(3), [0, 0, 0.05]),
        "flange": homogeneous(np.eye(3), [0, 0, 0.01]),
        "wrist": np.eye(4),
    }


@pytest.mark.oracle
def test_urdf_visuals_are_placed_as_pinocchio_places_their_links(urdf_file):
    pin = pytest.importorskip("pinocchio")
    robot = load_urdf(urdf_file)
    geometry = urdf_geometry(robot, urdf_file)
    assert geometry.source == "urdf" and not geometry.notes
    assert sorted(p.name.rsplit("_", 1)[0] for p in geometry.parts) == sorted(_visual_origins())
    model = pin.buildModelFromUrdf(str(urdf_file))
    data = model.createData()
    origins = _visual_origins()
    rng = np.random.default_rng(3)
    for _ in range(6):
        q = _q(robot, rng)
        # Pinocchio's configuration: a continuous joint is (cos, sin)
        qp = []
        for i, j in enumerate(model.joints[1:]):
            value = q[i]
            qp.extend([np.cos(value), np.sin(value)] if j.nq == 2 else [value])
        pin.forwardKinematics(model, data, np.array(qp))
        pin.updateFramePlacements(model, data)
        for part, pose in zip(geometry.parts, geometry.part_poses(q), strict=True):
            link = part.name.rsplit("_", 1)[0]
            expected = data.oMf[model.getFrameId(link)].homogeneous @ origins[link]
            assert np.allclose(pose, expected, atol=1e-9), (link, q)


def test_urdf_mesh_is_loaded_scaled_and_coloured(urdf_file):
    robot = load_urdf(urdf_file)
    geometry = urdf_geometry(robot, urdf_file)
    (mesh_part,) = [p for p in geometry.parts if p.kind == "mesh"]
    extents = mesh_part.mesh.bounds[1] - mesh_part.mesh.bounds[0]
    assert np.allclose(extents, [0.3, 0.05, 0.05])
    assert mesh_part.colour == (255, 128, 0) and mesh_part.opacity == pytest.approx(0.5)
    (base,) = [p for p in geometry.parts if p.name.startswith("base_link")]
    assert base.colour == (153, 153, 166)  # the named material defined at the top


def test_missing_mesh_is_noted_and_the_rest_drawn(urdf_file):
    (urdf_file.parent.parent / "meshes" / "part.stl").unlink()
    robot = load_urdf(urdf_file)
    geometry = urdf_geometry(robot, urdf_file)
    assert geometry.source == "urdf"
    assert any("part.stl" in note and "not found" in note for note in geometry.notes)
    assert not any(p.kind == "mesh" for p in geometry.parts)
    assert len(geometry.parts) == len(_visual_origins()) - 1


def test_urdf_without_visuals_falls_back_to_solids():
    path = shipped_path("puma560")
    robot = load_urdf(path)
    geometry = urdf_geometry(robot, path)
    assert geometry.source == "solids"
    assert any("no visual" in note for note in geometry.notes)
    assert geometry.frame_names == [link.name for link in robot.links]


def test_dh_arm_refused_by_urdf_geometry():
    with pytest.raises(ValueError, match="not URDF"):
        urdf_geometry(get("puma560"), shipped_path("puma560"))
