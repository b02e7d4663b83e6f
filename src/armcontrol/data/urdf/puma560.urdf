<?xml version="1.0"?>
<robot name="puma560" version="1.0">
  <!--
  puma560: written by armcontrol.model.urdf.to_urdf from a standard-convention Robot.
  Source: Armstrong, Khatib & Burdick 1986 via Corke's Robotics Toolbox (DH.Puma560); consistent inertia set
  Regenerate: python -m armcontrol.model.urdf write puma560 src/armcontrol/data/urdf/puma560.urdf
  URDF has no gravity: the model assumes gravity = (0, 0, -9.81) m/s^2 in the base_link frame; load with armcontrol.model.urdf.load_urdf(path, gravity=(0, 0, -9.81)).
  Not representable in URDF, so not written: motor rotor inertia.
  -->
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.175" ixy="0.0" ixz="0.0" iyy="0.35" iyz="0.0" izz="0.175"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <origin xyz="0.0 0.0 0.67183" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <limit effort="0.0" lower="-2.792526803190927" upper="2.792526803190927" velocity="0.0"/>
    <dynamics damping="5.8018217679508" friction="25.983606500000004"/>
  </joint>
  <transmission name="transmission1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor1">
      <mechanicalReduction>-62.6111</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0.0 0.0 0.0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0.0" ixz="0.0" iyy="0.524" iyz="0.0" izz="0.539"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <limit effort="0.0" lower="-0.7853981633974483" upper="3.9269908169872414" velocity="0.0"/>
    <dynamics damping="9.496868641825001" friction="10.6197775"/>
  </joint>
  <transmission name="transmission2">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor2">
      <mechanicalReduction>107.815</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="link3">
    <inertial>
      <origin xyz="0.0 0.07 0.014100000000000003" rpy="-1.5707963267948966 0.0 0.0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0.0" ixz="0.0" iyy="0.086" iyz="0.0" izz="0.0201"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <origin xyz="0.4318 0.0 0.15005" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <limit effort="0.0" lower="-3.9269908169872414" upper="0.7853981633974483" velocity="0.0"/>
    <dynamics damping="3.9804259903721997" friction="6.36419655"/>
  </joint>
  <transmission name="transmission3">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor3">
      <mechanicalReduction>-53.7063</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="link4">
    <inertial>
      <origin xyz="0.0 0.0 0.019" rpy="1.5707963267948966 0.0 0.0"/>
      <mass value="0.82"/>
      <inertia ixx="0.0018" ixy="0.0" ixz="0.0" iyy="0.0013" iyz="0.0" izz="0.0018"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <origin xyz="0.0203 0.4318 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <parent link="link3"/>
    <child link="link4"/>
    <limit effort="0.0" lower="-1.9198621771937625" upper="2.9670597283903604" velocity="0.0"/>
    <dynamics damping="0.41164522969715195" friction="1.06831142"/>
  </joint>
  <transmission name="transmission4">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint4">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor4">
      <mechanicalReduction>76.0364</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="link5">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <mass value="0.34"/>
      <inertia ixx="0.0003" ixy="0.0" ixz="0.0" iyy="0.0004" iyz="0.0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <parent link="link4"/>
    <child link="link5"/>
    <limit effort="0.0" lower="-1.7453292519943295" upper="1.7453292519943295" velocity="0.0"/>
    <dynamics damping="0.42728302093540005" friction="0.85444524"/>
  </joint>
  <transmission name="transmission5">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint5">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor5">
      <mechanicalReduction>71.923</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="link6">
    <inertial>
      <origin xyz="0.0 0.0 0.032" rpy="0.0 0.0 0.0"/>
      <mass value="0.09"/>
      <inertia ixx="0.00015" ixy="0.0" ixz="0.0" iyy="0.00015" iyz="0.0" izz="4e-05"/>
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <parent link="link5"/>
    <child link="link6"/>
    <limit effort="0.0" lower="-4.642575810304916" upper="4.642575810304916" velocity="0.0"/>
    <dynamics damping="0.2158232532732" friction="0.55443978"/>
  </joint>
  <transmission name="transmission6">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint6">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor6">
      <mechanicalReduction>76.686</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="tool0"/>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <parent link="link6"/>
    <child link="tool0"/>
  </joint>
</robot>
