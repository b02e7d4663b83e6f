<?xml version="1.0"?>
<robot name="two_link_planar" version="1.0">
  <!--
  two_link_planar: written by armcontrol.model.urdf.to_urdf from a standard-convention Robot.
  Source: Lewis–Dawson–Abdallah ex. 3.2-2, (3.47)–(3.49); defaults
  Regenerate: python -m armcontrol.model.urdf write two_link src/armcontrol/data/urdf/two_link.urdf
  URDF has no gravity: the model assumes gravity = (0, -9.8, 0) m/s^2 in the base_link frame; load with armcontrol.model.urdf.load_urdf(path, gravity=(0, -9.8, 0)).
  Not representable in URDF, so not written: motor rotor inertia.
  -->
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <joint name="joint1" type="continuous">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <parent link="base_link"/>
    <child link="link1"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <joint name="joint2" type="continuous">
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <parent link="link1"/>
    <child link="link2"/>
  </joint>
  <link name="tool0"/>
  <joint name="tool_joint" type="fixed">
    <origin xyz="1.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <parent link="link2"/>
    <child link="tool0"/>
  </joint>
</robot>
