<?xml version="1.0"?>
<!--
  A 4-joint SCARA-type arm (R R P R) written for armcontrol's tests: rpy (pi, 0, 0) turns the
  prismatic quill's frame upside down, a pi/2 roll and pitch sit between the joints, so the
  model is full of cos(pi) and cos(pi/2). Kinematics after the AdeptOne of the book's
  appendix C (a1 = 0.425, a2 = 0.375 m); inertial values invented (uniform boxes).
-->
<robot name="scara4">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.148333" ixy="0" ixz="0" iyy="0.148333" iyz="0" izz="0.0833333"/>
    </inertial>
  </link>
  <link name="arm1">
    <inertial>
      <origin xyz="0.21 0 0" rpy="0 0 0"/>
      <mass value="4.2"/>
      <inertia ixx="0.00574" ixy="0" ixz="0" iyy="0.08974" iyz="0" izz="0.091"/>
    </inertial>
  </link>
  <link name="arm2">
    <inertial>
      <origin xyz="0.18 0 0" rpy="0 0 0"/>
      <mass value="3.1"/>
      <inertia ixx="0.00374583" ixy="0" ixz="0" iyy="0.0539658" iyz="0" izz="0.054405"/>
    </inertial>
  </link>
  <link name="quill">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0.2"/>
      <mass value="0.8"/>
      <inertia ixx="0.00606" ixy="0" ixz="0" iyy="0.00606" iyz="0" izz="0.00012"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0 0.01 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001025" ixy="0" ixz="0" iyy="0.0001025" iyz="0" izz="0.000125"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="arm1"/>
    <origin xyz="0 0 0.877" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="200" velocity="3"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="arm1"/>
    <child link="arm2"/>
    <origin xyz="0.425 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" effort="100" velocity="3"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="arm2"/>
    <child link="quill"/>
    <origin xyz="0.375 0 0" rpy="-1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.195" effort="300" velocity="0.5"/>
    <dynamics damping="20" friction="5"/>
  </joint>
  <joint name="j4" type="continuous">
    <parent link="quill"/>
    <child link="wrist"/>
    <origin xyz="0 0 0.2" rpy="3.141592653589793 1.5707963267948966 0"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="wrist"/>
    <child link="tool"/>
    <origin xyz="0 0 0.05" rpy="0 -1.5707963267948966 0"/>
  </joint>
</robot>
