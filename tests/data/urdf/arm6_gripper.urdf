<?xml version="1.0"?>
<!--
  A 6-joint arm with +-pi/2 rpy joint origins and a gripper, written for armcontrol's tests.
  Kinematics: the joint placements of the Universal Robots UR5 (its published DH table:
  d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 m),
  the base turned by pi, the last joint continuous. The gripper: a jaw on a revolute joint and
  a finger on a fixed joint that carries a <mimic> tag of it, as TALOS' grippers do (a
  fixed joint cannot move).
  Transmissions carry tags the URDF spec does not define (hardwareInterface).
  Inertial values: invented (uniform boxes), not Universal Robots'.
-->
<robot name="arm6_gripper">
  <link name="world"/>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00963333" ixy="0" ixz="0" iyy="0.00963333" iyz="0" izz="0.015"/>
    </inertial>
  </link>
  <joint name="base_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0113775" ixy="0" ixz="0" iyy="0.0113775" iyz="0" izz="0.00888"/>
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
    <dynamics damping="0.5" friction="0.2"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.221645" ixy="0" ixz="0" iyy="0.221645" iyz="0" izz="0.0201432"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
    <dynamics damping="0.5" friction="0.2"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0.1 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.0486092" ixy="0" ixz="0" iyy="0.0486092" iyz="0" izz="0.00242667"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="150" velocity="3.15"/>
    <dynamics damping="0.5" friction="0.2"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0.1 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00151359" ixy="0" ixz="0" iyy="0.000995517" iyz="0" izz="0.00151359"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
    <dynamics damping="0.5" friction="0.2"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0.3 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00151359" ixy="0" ixz="0" iyy="0.00151359" iyz="0" izz="0.000995517"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
    <dynamics damping="0.5" friction="0.2"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0.07 0" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="9.08183e-05" ixy="0" ixz="0" iyy="0.000153452" iyz="0" izz="9.08183e-05"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="continuous">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.5" friction="0.2"/>
  </joint>
  <link name="tool0"/>
  <joint name="tool0_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="gripper_base">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000426667" ixy="0" ixz="0" iyy="0.000426667" iyz="0" izz="0.000426667"/>
    </inertial>
  </link>
  <joint name="gripper_mount" type="fixed">
    <parent link="tool0"/>
    <child link="gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="gripper_jaw">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="4e-05" ixy="0" ixz="0" iyy="4.5e-05" iyz="0" izz="1.3e-05"/>
    </inertial>
  </link>
  <joint name="gripper_joint" type="revolute">
    <parent link="gripper_base"/>
    <child link="gripper_jaw"/>
    <origin xyz="-0.02 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.8" effort="10" velocity="1.0"/>
  </joint>
  <link name="gripper_finger">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.66667e-05" ixy="0" ixz="0" iyy="1.66667e-05" iyz="0" izz="3.33333e-06"/>
    </inertial>
  </link>
  <joint name="gripper_finger_joint" type="fixed">
    <parent link="gripper_base"/>
    <child link="gripper_finger"/>
    <origin xyz="0.02 0 0.08" rpy="0 0 0"/>
    <mimic joint="gripper_joint" multiplier="-1.0" offset="0.0"/>
  </joint>
  <transmission name="trans1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_pan_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>101</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="trans2">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_lift_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>101</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="trans3">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="elbow_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>101</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="trans4">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_1_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor4">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>50</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="trans5">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_2_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor5">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>50</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="trans6">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_3_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor6">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>50</mechanicalReduction>
    </actuator>
  </transmission>
</robot>
